from sb3_ais.ais_ppo.ais_ppo import AISPPO, NonFiniteLossError
from sb3_ais.ais_ppo.policies import AISGRUPolicy, CnnAISGRUPolicy, MultiInputAISGRUPolicy

__all__ = ["AISPPO", "AISGRUPolicy", "CnnAISGRUPolicy", "MultiInputAISGRUPolicy", "NonFiniteLossError"]

from sb3_ais.ais_ppo.ais_ppo import AISPPO
from sb3_ais.ais_ppo.policies import AISGRUPolicy, CnnAISGRUPolicy, MultiInputAISGRUPolicy
from sb3_ais.ais_ppo.statistics import NonFiniteLossError

__all__ = ["AISPPO", "AISGRUPolicy", "CnnAISGRUPolicy", "MultiInputAISGRUPolicy", "NonFiniteLossError"]

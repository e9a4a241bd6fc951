from sb3_ais.gru_ppo.gru_ppo import GRUPPO
from sb3_ais.gru_ppo.policies import AISGRUPolicy, CnnAISGRUPolicy, MultiInputAISGRUPolicy

__all__ = ["GRUPPO", "AISGRUPolicy", "CnnAISGRUPolicy", "MultiInputAISGRUPolicy"]

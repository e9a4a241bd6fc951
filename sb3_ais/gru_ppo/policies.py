"""
Policy aliases of GRUPPO: the same policies as AISPPO's (``sb3_ais.ais_ppo.policies``), since GRU-PPO is AISPPO's
code path with the AIS loss switched off; without it the policies build no AIS predictors.
"""

from sb3_ais.ais_ppo.policies import AISGRUPolicy, CnnAISGRUPolicy, MultiInputAISGRUPolicy

__all__ = ["AISGRUPolicy", "CnnAISGRUPolicy", "MultiInputAISGRUPolicy"]

"""
Policy aliases of AISPPO, named as SB3 names its own (``MlpPolicy``, ``CnnPolicy``, ``MultiInputPolicy``);
``sb3_ais.gru_ppo.policies`` re-exports them for GRUPPO.
"""

from sb3_ais.common.policies import AISActorCriticCnnPolicy, AISActorCriticPolicy, AISMultiInputActorCriticPolicy

AISGRUPolicy = AISActorCriticPolicy
CnnAISGRUPolicy = AISActorCriticCnnPolicy
MultiInputAISGRUPolicy = AISMultiInputActorCriticPolicy

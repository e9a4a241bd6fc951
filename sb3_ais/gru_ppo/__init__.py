from sb3_ais.gru_ppo.gru_ppo import GRUPPO

__all__ = ["GRUPPO"]

"""sb3-ais: approximate-information-state PPO for Stable-Baselines3."""

import sb3_ais.envs  # noqa: F401  (registers FourState-v0 and the partially observed MuJoCo ids)
from sb3_ais.ais_ppo import AISPPO, AISGRUPolicy, CnnAISGRUPolicy, MultiInputAISGRUPolicy, NonFiniteLossError
from sb3_ais.gru_ppo import GRUPPO
from sb3_ais.hyperparams import ShippedHyperparameters, make_shipped, shipped_hyperparameters
from sb3_ais.hyperparams.saving import load_shipped, save_shipped

__version__ = "0.1.0"

__all__ = [
    "AISPPO",
    "GRUPPO",
    "AISGRUPolicy",
    "CnnAISGRUPolicy",
    "MultiInputAISGRUPolicy",
    "NonFiniteLossError",
    "ShippedHyperparameters",
    "__version__",
    "load_shipped",
    "make_shipped",
    "save_shipped",
    "shipped_hyperparameters",
]

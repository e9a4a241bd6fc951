"""
Environments, registered with gymnasium on import (``import sb3_ais`` or ``import sb3_ais.envs``): the paper's
``FourState-v0``, and the partially observed MuJoCo tasks ``<Task>-P-v5`` / ``<Task>-V-v5`` (``mujoco_pomdp``).
"""

from gymnasium.envs.registration import register, registry

from sb3_ais.envs.four_state import FourStateEnv
from sb3_ais.envs.mujoco_pomdp import PARTIALLY_OBSERVED_IDS, PartialMuJoCoObservation, register_partially_observed_mujoco

if "FourState-v0" not in registry:
    register(id="FourState-v0", entry_point="sb3_ais.envs.four_state:FourStateEnv")
register_partially_observed_mujoco()

__all__ = ["PARTIALLY_OBSERVED_IDS", "FourStateEnv", "PartialMuJoCoObservation"]

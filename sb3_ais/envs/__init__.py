"""Environments of the paper, registered with gymnasium on import (``import sb3_ais.envs``)."""

from gymnasium.envs.registration import register, registry

from sb3_ais.envs.four_state import FourStateEnv

if "FourState-v0" not in registry:
    register(id="FourState-v0", entry_point="sb3_ais.envs.four_state:FourStateEnv")

__all__ = ["FourStateEnv"]

"""The paper's GRU-PPO baseline: the AISPPO code path with the AIS loss switched off."""

from typing import Any

from stable_baselines3.common.type_aliases import GymEnv

from sb3_ais.ais_ppo.ais_ppo import AISPPO
from sb3_ais.common.policies import AISActorCriticPolicy


class GRUPPO(AISPPO):
    """
    GRU-PPO: the same GRU history compressor and actor-critic as ``AISPPO``, trained by the PPO loss alone
    (PPO gradients flow through the GRU, stepped with ``learning_rate``). Identical to
    ``AISPPO(policy, env, use_ais_loss=False, ...)``; every other parameter is ``AISPPO``'s.

    :param policy: The policy model (same aliases as ``AISPPO``: ``"AISGRUPolicy"``, ``"CnnAISGRUPolicy"``,
        ``"MultiInputAISGRUPolicy"``, or a policy class)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param kwargs: ``AISPPO`` parameters (``use_ais_loss`` defaults to False here)
    """

    def __init__(self, policy: str | type[AISActorCriticPolicy], env: GymEnv | str, **kwargs: Any):
        kwargs.setdefault("use_ais_loss", False)
        super().__init__(policy, env, **kwargs)

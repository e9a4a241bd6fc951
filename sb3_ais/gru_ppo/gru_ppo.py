"""The paper's GRU-PPO baseline: the AISPPO code path with the AIS loss switched off."""

from typing import Any

from sb3_ais.ais_ppo.ais_ppo import AISPPO


class GRUPPO(AISPPO):
    """
    GRU-PPO: the same GRU history compressor and actor-critic as ``AISPPO``, trained by the PPO loss alone
    (PPO gradients flow through the GRU, stepped with ``learning_rate``). Identical to
    ``AISPPO(policy, env, use_ais_loss=False, ...)``; every other parameter is ``AISPPO``'s.

    :param policy: The policy model (same aliases as ``AISPPO``)
    :param env: The environment to learn from
    :param kwargs: ``AISPPO`` parameters
    """

    def __init__(self, policy: Any, env: Any, **kwargs: Any):
        kwargs.setdefault("use_ais_loss", False)
        super().__init__(policy, env, **kwargs)

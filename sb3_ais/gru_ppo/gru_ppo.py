"""The paper's GRU-PPO baseline: the AISPPO code path with the AIS loss switched off."""

from typing import Any, TypeVar

from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback

from sb3_ais.ais_ppo.ais_ppo import AISPPO
from sb3_ais.common.policies import AISActorCriticPolicy

SelfGRUPPO = TypeVar("SelfGRUPPO", bound="GRUPPO")


class GRUPPO(AISPPO):
    """
    GRU-PPO: the same GRU history compressor and actor-critic as ``AISPPO``, trained by the PPO loss alone
    (PPO gradients flow through the GRU, stepped with ``learning_rate``). Identical to
    ``AISPPO(policy, env, use_ais_loss=False, ...)``; every other parameter is ``AISPPO``'s.

    :param policy: The policy model (same aliases as ``AISPPO``: ``"AISGRUPolicy"``, ``"CnnAISGRUPolicy"``,
        ``"MultiInputAISGRUPolicy"``, or a policy class)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param kwargs: ``AISPPO`` parameters but ``use_ais_loss`` and the AIS loss's own (``ais_*``), which it has no use for
    """

    def __init__(self, policy: str | type[AISActorCriticPolicy], env: GymEnv | str, **kwargs: Any):
        if "use_ais_loss" in kwargs:
            raise ValueError("GRUPPO is AISPPO without the AIS loss: for the AIS loss use AISPPO, not use_ais_loss")
        super().__init__(policy, env, use_ais_loss=False, **kwargs)

    def _setup_model(self) -> None:
        # A file saved by AISPPO (use_ais_loss=True) loaded through GRUPPO.load would train with the AIS loss.
        if self.use_ais_loss:
            raise ValueError("this model has the AIS loss (an AISPPO model): load it with AISPPO.load, not GRUPPO.load")
        super()._setup_model()

    def learn(
        self: SelfGRUPPO,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 1,
        tb_log_name: str = "GRUPPO",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfGRUPPO:
        """
        Train the model (as ``AISPPO.learn``; only the default TensorBoard run name differs, as SB3's algorithms do).

        :param total_timesteps: Total number of environment steps to train on
        :param callback: Callback(s) called at every step
        :param log_interval: Log every ``log_interval`` updates
        :param tb_log_name: Name of the TensorBoard run
        :param reset_num_timesteps: Whether or not to reset the current timestep number (used in logging)
        :param progress_bar: Display a progress bar using tqdm and rich
        :return: the trained model
        """
        return super().learn(total_timesteps, callback, log_interval, tb_log_name, reset_num_timesteps, progress_bar)

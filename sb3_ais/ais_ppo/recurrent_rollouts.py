"""
The rollout side of AISPPO: SB3's ``collect_rollouts`` with the GRU's recurrent state carried from step to step and
from rollout to rollout, the AIS's fields in the buffer (h_{t-1}, a_{t-1}, raw rewards, true next observations), and
what acting from the environment needs besides (Tuple observations, the state's set-up and saving).
"""

import io
import pathlib
from typing import Any, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback
from stable_baselines3.common.utils import obs_as_tensor
from stable_baselines3.common.vec_env import VecEnv

from sb3_ais.ais_ppo.load_checks import fitting_optimizer_states
from sb3_ais.common.buffers import AISDictRolloutBuffer, AISRolloutBuffer, next_observations_from_step, select_observations
from sb3_ais.common.history_encoder import reset_at_episode_starts
from sb3_ais.common.policies import AISActorCriticPolicy
from sb3_ais.common.wrappers import VecMultiDiscreteObservation, is_discrete_space, tuple_observations_to_multidiscrete


SelfRecurrentRolloutPPO = TypeVar("SelfRecurrentRolloutPPO", bound="RecurrentRolloutPPO")


class RecurrentRolloutPPO(PPO):
    """
    PPO's rollout collection for a policy with a GRU state (``AISActorCriticPolicy``), and its saving and loading (both
    optimisers' states); ``AISPPO`` adds its set-up and its update. Not meant to be used on its own.

    At every step the state before it (h_{t-1}, encoded a_{t-1}, zero at an episode start) goes into the buffer with
    the reward as the environment gave it and the true next observation (the terminal one at an episode end); time-outs
    are bootstrapped with V of the terminal observation one GRU step past the last state, as SB3's PPO does with its
    own value. The state after the rollout is where the next rollout starts (``_last_gru_state``).
    """

    policy: AISActorCriticPolicy
    rollout_buffer: AISRolloutBuffer | AISDictRolloutBuffer  # type: ignore[assignment]
    # The Tuple space a Tuple-observation env had before _wrap_env made it MultiDiscrete (predict takes both).
    tuple_observation_space: spaces.Space | None
    # (h, encoded previous action) of every env after the last step taken; None before learn() sets it up.
    _last_gru_state: tuple[th.Tensor, th.Tensor] | None

    @classmethod
    def load(  # type: ignore[override]
        cls: type[SelfRecurrentRolloutPPO],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        **kwargs: Any,
    ) -> SelfRecurrentRolloutPPO:
        """
        SB3's ``load``, then ``_check_load_arguments`` of its keyword arguments: ``load`` sets them on the model
        without the constructor that would check them.

        :param path: path to the file (or a file-like) where to load the agent from
        :param env: the new environment to run the loaded model on (None: only predict)
        :param device: device on which the code should run
        :param custom_objects: objects to replace upon loading (as SB3's)
        :param print_system_info: whether to print the system info of the saved model and of this system
        :param force_reset: force a call to ``reset()`` before training
        :param kwargs: attributes to change on the model when loading
        :return: the loaded model
        """
        model = super().load(
            path, env=env, device=device, custom_objects=custom_objects, print_system_info=print_system_info,
            force_reset=force_reset, **kwargs,
        )  # fmt: skip
        model._check_load_arguments(kwargs)
        return model

    def _check_load_arguments(self, arguments: dict[str, Any]) -> None:
        """
        :param arguments: the keyword arguments ``load`` set on this model (a subclass checks them; nothing here)
        """

    def set_parameters(
        self,
        load_path_or_dict: str | dict[str, Any],
        exact_match: bool = True,
        device: th.device | str = "auto",
    ) -> None:
        """
        Load parameters (as SB3's ``set_parameters``). An optimiser state saved by an earlier coupled mode
        (``detach_ais=False``: before PPO's optimiser held the GRU, or by the two-optimiser update before ``ais_coef``)
        does not fit the current optimisers: it is left fresh, with a warning that says what changed, and the rest is
        loaded.

        :param load_path_or_dict: a saved model's path, or the dictionary of its parameters' state dicts
        :param exact_match: whether every parameter object must be given
        :param device: device to load to
        :raises ValueError: if the file holds AIS-optimiser state and this model has no AIS loss
        """
        params = load_path_or_dict
        if not isinstance(params, dict):
            _, params, _ = load_from_zip_file(load_path_or_dict, device=device)
        optimizers = {"policy.optimizer": self.policy.optimizer, "policy.ais_optimizer": self.policy.ais_optimizer}
        params = fitting_optimizer_states(params, optimizers, type(self).__name__)
        super().set_parameters(params, exact_match=exact_match, device=device)

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        # The AIS optimiser's state is saved too, so that learn(reset_num_timesteps=False) continues it.
        names = ["policy", "policy.optimizer"]
        if self.policy.ais_optimizer is not None:
            names.append("policy.ais_optimizer")
        return names, []

    @staticmethod
    def _wrap_env(env: GymEnv, verbose: int = 0, monitor_wrapper: bool = True) -> VecEnv:
        # SB3's wrapping, then a Tuple observation (discrete throughout, as POPGym's) as one MultiDiscrete: SB3's
        # buffers and policies take MultiDiscrete, not Tuple.
        vec_env = PPO._wrap_env(env, verbose, monitor_wrapper)
        if isinstance(vec_env.observation_space, spaces.Tuple) and is_discrete_space(vec_env.observation_space):
            vec_env = VecMultiDiscreteObservation(vec_env)
        return vec_env

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray] | tuple,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """
        The policy's action (and next recurrent state) for an observation, as SB3's ``predict``; an observation of
        the ``Tuple`` space the model was trained on may be given as it is (one, or a batch from a vectorised env).

        :param observation: the input observation
        :param state: the last recurrent state (None at the start)
        :param episode_start: the last episode starts (used to reset the recurrent state)
        :param deterministic: Whether or not to return deterministic actions.
        :return: the model's action and the next recurrent state
        """
        if self.tuple_observation_space is not None and isinstance(observation, tuple):
            observation = tuple_observations_to_multidiscrete(self.tuple_observation_space, observation)
        return super().predict(observation, state, episode_start, deterministic)  # type: ignore[arg-type]

    def _excluded_save_params(self) -> list[str]:
        # The recurrent state belongs to the current episodes of the current env, like _last_obs's history.
        return [*super()._excluded_save_params(), "_last_gru_state"]

    def _setup_learn(
        self,
        total_timesteps: int,
        callback: MaybeCallback = None,
        reset_num_timesteps: bool = True,
        tb_log_name: str = "run",
        progress_bar: bool = False,
    ) -> tuple[int, BaseCallback]:
        # SB3's set-up, and the GRU state to go with its observations: carried on, or fresh with fresh observations.
        previous_obs = getattr(self, "_last_obs", None)
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        state = self._last_gru_state
        if state is None or self._last_obs is not previous_obs or state[0].shape[0] != self.n_envs:
            # Fresh env observations (or a loaded model): the history starts here.
            self._last_gru_state = self.policy.initial_state(self.n_envs)
            self._last_episode_starts = np.ones((self.n_envs,), dtype=bool)
        return result

    def collect_rollouts(
        self,
        env: VecEnv,
        callback: BaseCallback,
        rollout_buffer: RolloutBuffer,
        n_rollout_steps: int,
    ) -> bool:
        """
        Collect experiences with the current policy into the AIS rollout buffer.

        :param env: The training environment
        :param callback: Callback called at each step (and at the beginning and end of the rollout)
        :param rollout_buffer: Buffer to fill with rollouts
        :param n_rollout_steps: Number of experiences to collect per environment
        :return: True if the rollout completed, False if a callback stopped it
        """
        # SB3's loop plus the recurrent state and the AIS fields (terminal observations, raw rewards).
        assert isinstance(rollout_buffer, (AISRolloutBuffer, AISDictRolloutBuffer))
        assert self._last_obs is not None and self._last_gru_state is not None, "call learn() (it sets up the state)"
        self.policy.set_training_mode(False)
        n_steps = 0
        rollout_buffer.reset()
        if self.use_sde:
            self.policy.reset_noise(env.num_envs)
        callback.on_rollout_start()
        hidden, previous_action = self._last_gru_state

        while n_steps < n_rollout_steps:
            if self.use_sde and self.sde_sample_freq > 0 and n_steps % self.sde_sample_freq == 0:
                self.policy.reset_noise(env.num_envs)

            with th.no_grad():
                obs_tensor = obs_as_tensor(self._last_obs, self.device)  # type: ignore[arg-type]
                if self._last_episode_starts.any():  # type: ignore[union-attr]
                    starts = th.as_tensor(self._last_episode_starts, device=self.device)
                    hidden, previous_action = reset_at_episode_starts(hidden, previous_action, starts)
                hidden_before = hidden
                actions, values, log_probs, (hidden, encoded_actions) = self.policy(
                    obs_tensor, (hidden_before, previous_action)
                )
            actions_np = actions.cpu().numpy()
            clipped_actions = self.policy.env_actions(actions_np)

            new_obs, rewards, dones, infos = env.step(clipped_actions)
            self.num_timesteps += env.num_envs
            callback.update_locals(locals())
            if not callback.on_step():
                # SB3 keeps _last_obs at s_t when a callback stops the rollout; keep the state that goes with it.
                self._last_gru_state = (hidden_before, previous_action)
                return False
            self._update_info_buffer(infos, dones)
            n_steps += 1
            if isinstance(self.action_space, spaces.Discrete):
                actions_np = actions_np.reshape(-1, 1)

            next_obs = next_observations_from_step(new_obs, dones, infos)
            ais_rewards = np.array(rewards, dtype=np.float32)
            truncated = [i for i, done in enumerate(dones) if done and infos[i].get("TimeLimit.truncated", False)]
            if truncated:
                # Bootstrap time-outs with V of the terminal observation, one GRU step past the last state.
                with th.no_grad():
                    terminal_obs = obs_as_tensor(select_observations(next_obs, truncated), self.device)
                    terminal_ais, terminal_features = self.policy.gru_step_with_features(
                        terminal_obs, hidden[truncated], encoded_actions[truncated]
                    )
                    terminal_values = self.policy.value(terminal_ais, terminal_features).flatten().cpu().numpy()
                rewards = rewards.astype(np.float32, copy=True)
                rewards[truncated] += self.gamma * terminal_values

            rollout_buffer.add_ais_fields(hidden_before, previous_action, ais_rewards, next_obs, dones)
            rollout_buffer.add(
                self._last_obs,  # type: ignore[arg-type]
                actions_np,
                rewards,
                self._last_episode_starts,  # type: ignore[arg-type]
                values,
                log_probs,
            )
            self._last_obs = new_obs  # type: ignore[assignment]
            self._last_episode_starts = dones
            previous_action = encoded_actions
            self._last_gru_state = (hidden, previous_action)

        with th.no_grad():
            last_ais, last_features = self.policy.gru_step_with_features(
                obs_as_tensor(new_obs, self.device),  # type: ignore[arg-type]
                hidden,
                previous_action,
                th.as_tensor(dones, dtype=th.float32, device=self.device),
            )
            values = self.policy.value(last_ais, last_features)
        rollout_buffer.compute_returns_and_advantage(last_values=values, dones=dones)
        callback.update_locals(locals())
        callback.on_rollout_end()
        return True

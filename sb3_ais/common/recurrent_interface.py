"""
sb3-contrib's recurrent policy interface (``forward``, ``get_distribution``, ``predict_values``, ``evaluate_actions``,
``predict``) on the AIS policy's GRU state, one step at a time as acting runs it.
"""

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.type_aliases import PyTorchObs

from sb3_ais.common.history_encoder import GRUState, state_from_numpy


class RecurrentPolicyInterface(RecurrentActorCriticPolicy):
    """
    The methods of sb3-contrib's ``RecurrentActorCriticPolicy`` for a policy whose recurrent state is a GRU's
    (``AISActorCriticPolicy``), which provides one step of its AIS (``gru_step_with_features``, ``encode_history``,
    ``initial_state``), the actor and critic on it (``action_distribution``, ``value``, ``evaluate_actions_on_ais``)
    and ``action_encoder``, ``gru_hidden_size``. Every method of sb3-contrib's class is overridden here or by the
    policy, but its LSTM pass ``_process_sequence``.

    The methods keep sb3-contrib's names and argument order, with the policy's own state
    ``GRUState(hidden, previous_action)`` (tensors here, arrays in ``predict``) where sb3-contrib passes LSTM states:
    ``forward(obs, state, episode_starts)`` and ``predict`` return the next ``GRUState``; ``predict_values`` and
    ``evaluate_actions(obs, actions, state, episode_starts)`` take the state before s_t (before each sequence);
    ``get_distribution`` returns ``(distribution, z_t)``, not sb3-contrib's ``(distribution, new_states)``, because
    the next state also holds the encoded action, which is not drawn yet. These run the GRU one step at a time, with
    resets at episode starts, as acting does (``AISPPO.collect_rollouts`` calls ``forward``).

    The subclass skips ``RecurrentActorCriticPolicy.__init__`` (it would build LSTMs), so ``set_recurrent_attributes``
    gives it that class's attributes, with what they mean for one GRU shared by actor and critic.
    """

    def set_recurrent_attributes(self, hidden_size: int) -> None:
        """
        The attributes ``RecurrentActorCriticPolicy.__init__`` sets: one recurrent layer of ``hidden_size`` shared by
        actor and critic (``shared_lstm=True``, ``enable_critic_lstm=False``), and no LSTM (``lstm_actor``,
        ``lstm_critic`` and ``critic`` are None; sb3-contrib's ``RecurrentPPO``, which builds LSTM states from
        ``lstm_actor``, cannot train this policy).

        :param hidden_size: the GRU's hidden size
        """
        self.lstm_output_dim = hidden_size
        self.lstm_hidden_state_shape = (1, 1, hidden_size)
        self.shared_lstm, self.enable_critic_lstm, self.lstm_kwargs = True, False, {}
        self.lstm_actor = self.lstm_critic = self.critic = None

    def gru_step(
        self, obs: PyTorchObs, hidden: th.Tensor, previous_action: th.Tensor, episode_starts: th.Tensor | None = None
    ) -> th.Tensor:
        """
        One step of the history compressor for a batch of environments (used while acting).

        :param obs: observations s_t
        :param hidden: h_{t-1}, shape ``(n_envs, gru_hidden_size)``
        :param previous_action: encoded a_{t-1}, shape ``(n_envs, action_dim)``
        :param episode_starts: 1 where s_t starts an episode: state and previous action are reset to zero there
            (None: no env starts an episode)
        :return: the AIS z_t = h_t, shape ``(n_envs, gru_hidden_size)``
        """
        return self.gru_step_with_features(obs, hidden, previous_action, episode_starts)[0]

    def forward(  # type: ignore[override]
        self,
        obs: PyTorchObs,
        state: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor | None = None,
        deterministic: bool = False,
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor, GRUState]:
        """
        Act for one step in n environments (sb3-contrib's ``forward``).

        :param obs: observations s_t
        :param state: ``(hidden, previous_action)``: h_{t-1} and encoded a_{t-1}
        :param episode_starts: 1 where s_t starts an episode (None: none does)
        :param deterministic: take the mode of the action distribution
        :return: ``(actions, values, log_probs, next state)``; the next state is ``GRUState(z_t, encoded a_t)``
        """
        shaped, actions, distribution, features, next_state = self._act(obs, state, episode_starts, deterministic)
        return shaped, self.value(next_state.hidden, features), distribution.log_prob(actions), next_state  # type: ignore[arg-type]

    def _act(
        self, obs: PyTorchObs, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor | None, deterministic: bool
    ) -> tuple[th.Tensor, th.Tensor, Distribution, th.Tensor, GRUState]:
        """One step of ``forward`` and ``_predict``: ``(actions shaped, actions flat, distribution, features, next state)``."""
        ais, features = self.gru_step_with_features(obs, state[0], state[1], episode_starts)
        distribution = self.action_distribution(ais, features)
        actions = distribution.get_actions(deterministic=deterministic)
        # As SB3's ActorCriticPolicy: actions in the shape of the action space (distributions work on flat ones).
        shaped = actions.reshape((-1, *self.action_space.shape))  # type: ignore[misc]
        return shaped, actions, distribution, features, GRUState(ais, self.action_encoder(actions))  # type: ignore[arg-type]

    def get_distribution(  # type: ignore[override]
        self, obs: PyTorchObs, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor | None = None
    ) -> tuple[Distribution, th.Tensor]:
        """
        The action distribution π(· | z_t) for one step of n environments (sb3-contrib's ``get_distribution``, with a
        different second return value: see ``:return:``).

        :param obs: observations s_t
        :param state: ``(hidden, previous_action)`` before s_t
        :param episode_starts: 1 where s_t starts an episode
        :return: ``(distribution, z_t)``: unlike sb3-contrib's ``get_distribution``, which returns
            ``(distribution, new_states)``, the second element is the AIS tensor z_t, not a state tuple; the state for
            the next step is ``GRUState(z_t, policy.action_encoder(action taken))``, since it holds the encoded action
            drawn from the distribution
        """
        ais, features = self.gru_step_with_features(obs, state[0], state[1], episode_starts)
        return self.action_distribution(ais, features), ais

    def predict_values(  # type: ignore[override]
        self, obs: PyTorchObs, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor | None = None
    ) -> th.Tensor:
        """
        V(z_t) for one step of n environments.

        :param obs: observations s_t
        :param state: ``(hidden, previous_action)`` before s_t
        :param episode_starts: 1 where s_t starts an episode
        :return: values, shape ``(n, 1)``
        """
        ais, features = self.gru_step_with_features(obs, state[0], state[1], episode_starts)
        return self.value(ais, features)

    def evaluate_actions(  # type: ignore[override]
        self, obs: PyTorchObs, actions: th.Tensor, state: tuple[th.Tensor, th.Tensor], episode_starts: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        """
        Values, log-likelihoods and entropy of the actions taken along n sequences of L steps (sb3-contrib's
        ``evaluate_actions``: inputs flattened sequence-major, ``state`` the state before each sequence).

        :param obs: observations, n * L
        :param actions: actions taken, n * L (also the GRU's previous actions inside a sequence)
        :param state: ``(hidden, previous_action)`` before each sequence
        :param episode_starts: 1 where an observation starts an episode, shape ``(n * L,)``
        :return: ``(values, log_prob, entropy)``
        """
        ais, features, _ = self.encode_history(obs, state, episode_starts, actions)
        return self.evaluate_actions_on_ais(ais, actions, features)

    def _predict(  # type: ignore[override]
        self,
        observation: PyTorchObs,
        state: tuple[th.Tensor, th.Tensor],
        episode_starts: th.Tensor | None = None,
        deterministic: bool = False,
    ) -> tuple[th.Tensor, GRUState]:
        # forward() without the critic: acting needs no value.
        shaped, _, _, _, next_state = self._act(observation, state, episode_starts, deterministic)
        return shaped, next_state

    # ----------------------------------------------------------------------------------------------------------------
    # Acting from numpy (predict / evaluate_policy)
    # ----------------------------------------------------------------------------------------------------------------
    def env_actions(self, actions: np.ndarray) -> np.ndarray:
        """
        The actions the environment executes, as SB3 does: squashed gSDE actions are rescaled to the bounds, other
        Box actions (Gaussian samples) are clipped to them; other spaces are unchanged.

        :param actions: policy actions in the shape of the action space, with a batch dimension
        :return: environment actions
        """
        if not isinstance(self.action_space, spaces.Box):
            return actions
        if self.squash_output:
            return self.unscale_action(actions)
        return np.clip(actions, self.action_space.low, self.action_space.high)

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: GRUState | tuple[np.ndarray, np.ndarray] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, GRUState]:
        """
        Action and next recurrent state from an observation, like sb3-contrib's recurrent policies.

        :param observation: the input observation (one env, or a batch from a VecEnv)
        :param state: the state returned by the previous call, ``None`` at the start
        :param episode_start: 1 where the observation starts a new episode (state reset)
        :param deterministic: take the mode of the action distribution
        :return: the actions and the next state
        """
        self.set_training_mode(False)
        if isinstance(observation, tuple) and len(observation) == 2 and isinstance(observation[1], dict):
            raise ValueError("predict() got an (obs, info) tuple: pass only the observation (SB3 VecEnv API)")
        obs_tensor, vectorized_env = self.obs_to_tensor(observation)
        n_envs = (next(iter(obs_tensor.values())) if isinstance(obs_tensor, dict) else obs_tensor).shape[0]
        if state is None:
            hidden, previous_action = self.initial_state(n_envs)
        else:
            hidden_size, action_dim = self.gru_hidden_size, self.action_encoder.dim
            hidden, previous_action = state_from_numpy(state, n_envs, hidden_size, action_dim, self.device)
        starts = np.zeros(n_envs) if episode_start is None else np.asarray(episode_start, dtype=np.float32)
        if starts.size != n_envs:
            raise ValueError(f"episode_start has {starts.size} entries for {n_envs} observation(s): one per observation")
        starts = starts.reshape(n_envs)
        with th.no_grad():
            actions, next_state = self._predict(
                obs_tensor, (hidden, previous_action), th.as_tensor(starts, device=self.device), deterministic
            )
            new_state = GRUState(next_state.hidden.cpu().numpy(), next_state.previous_action.cpu().numpy())
        actions_np = self.env_actions(actions.cpu().numpy())  # _predict gives them in the action space's shape
        if not vectorized_env:
            actions_np = actions_np.squeeze(axis=0)
        return actions_np, new_state

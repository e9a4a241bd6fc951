"""
The paper's section-2 example: a 4-state, 3-action MDP where every memoryless policy on the paper's 1-bit history
feature Z visits the bad state 3 (best: -1.9451 at gamma 0.5, K 10), while a history-based controller acts optimally.
The paper states this for every Markovian 1-bit abstraction S -> {0, 1}; that is not so from start state 0:
phi(s) = 1[s = 2] with mu(0) = a0, mu(1) = a1 never reaches state 3 and is optimal there (docs/theory.md).

Transitions (the paper's figure), from state s:
    action 0: stay or move to s+1 (mod 4), 1/2 each
    action 1: stay or move to s-1 (mod 4), 1/2 each
    action 2: move to s+1 or s-1 (mod 4), 1/2 each
Rewards r(0) = r(1) = -1, r(2) = 1, r(3) = -K; start state 0.
The 1-bit feature is Z_t = F_{S_{t-1}, S_t}(A_{t-1}) with the codebooks F(1), F(2), F(3) of the paper (F(a+1) for
action a); Z_0 = 0 by convention (there is no previous step).
"""

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

N_STATES, N_ACTIONS, START_STATE = 4, 3, 0
UNUSED = -1  # the codebooks' "·" entries: (s, s') pairs that have probability 0 under that action


def transition_matrices() -> np.ndarray:
    """
    The transition kernel of the paper's figure.

    :return: P with ``P[a, s, s']`` the probability of s -> s' under action a, shape ``(3, 4, 4)``
    """
    transitions = np.zeros((N_ACTIONS, N_STATES, N_STATES))
    for s in range(N_STATES):
        forward, backward = (s + 1) % N_STATES, (s - 1) % N_STATES
        transitions[0, s, s] += 0.5
        transitions[0, s, forward] += 0.5
        transitions[1, s, s] += 0.5
        transitions[1, s, backward] += 0.5
        transitions[2, s, forward] += 0.5
        transitions[2, s, backward] += 0.5
    return transitions


def rewards(k: float) -> np.ndarray:
    """
    The reward of each state.

    :param k: the penalty K of state 3
    :return: r(s), shape ``(4,)``
    """
    return np.array([-1.0, -1.0, 1.0, -float(k)])


# F[a][s_prev, s]: the 1-bit feature after moving s_prev -> s with action a (the paper's F(a+1)).
FEATURE_CODEBOOKS = np.array(
    [
        [[0, 1, UNUSED, UNUSED], [UNUSED, 0, 1, UNUSED], [UNUSED, UNUSED, 0, 1], [1, UNUSED, UNUSED, 0]],
        [[1, UNUSED, UNUSED, 0], [0, 1, UNUSED, UNUSED], [UNUSED, 0, 1, UNUSED], [UNUSED, UNUSED, 0, 1]],
        [[UNUSED, 0, UNUSED, 1], [0, UNUSED, 1, UNUSED], [UNUSED, 0, UNUSED, 1], [0, UNUSED, 1, UNUSED]],
    ]
)
# D[a][m_prev, z]: the controller's memory update (the paper's D(a)).
MEMORY_CODEBOOKS = np.array(
    [
        [[0, 1], [1, 2], [2, 3], [3, 0]],
        [[3, 0], [0, 1], [1, 2], [2, 3]],
        [[1, 3], [0, 2], [1, 3], [0, 2]],
    ]
)
OPTIMAL_POLICY = np.array([0, 0, 1, 2])  # the paper's π*


def feature(previous_state: int, state: int, action: int) -> int:
    """
    The 1-bit feature Z_t = F_{S_{t-1}, S_t}(A_{t-1}).

    :param previous_state: S_{t-1}
    :param state: S_t
    :param action: A_{t-1}
    :return: Z_t in {0, 1}
    """
    z = int(FEATURE_CODEBOOKS[action, previous_state, state])
    if z == UNUSED:
        raise ValueError(f"transition {previous_state} -> {state} is impossible under action {action}")
    return z


class FourStateEnv(gym.Env):
    """
    Gymnasium env of the section-2 example.

    :param k: penalty K of state 3 (r(3) = -K), > 0
    :param observation_mode: ``"feature"`` (the 1-bit Z_t, Discrete(2)) or ``"state"`` (S_t, Discrete(4))
    :param max_episode_steps: episodes are truncated after this many steps (the MDP itself never terminates)
    :param render_mode: ``"ansi"`` (a line of text) or ``"rgb_array"`` (four cells, the current state lit)
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["ansi", "rgb_array"]}

    def __init__(
        self, k: float = 10.0, observation_mode: str = "feature", max_episode_steps: int = 100, render_mode: str | None = None
    ):
        if not k > 0:
            raise ValueError(f"k must be positive, got {k}")
        if observation_mode not in ("feature", "state"):
            raise ValueError(f"observation_mode must be 'feature' or 'state', got {observation_mode!r}")
        if max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be >= 1, got {max_episode_steps}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.k, self.observation_mode, self.max_episode_steps = k, observation_mode, max_episode_steps
        self.render_mode = render_mode
        self.transitions, self.reward_table = transition_matrices(), rewards(k)
        self.observation_space = spaces.Discrete(2 if observation_mode == "feature" else N_STATES)
        self.action_space = spaces.Discrete(N_ACTIONS)
        self.state, self.steps = START_STATE, 0

    def _observation(self, z: int) -> int:
        return z if self.observation_mode == "feature" else self.state

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[int, dict]:
        """
        Start an episode in state 0.

        :param seed: seed of the env's random generator (None: keep the current one)
        :param options: unused
        :return: the observation Z_0 = 0 (or the state 0) and the info ``{"state": 0}``
        """
        super().reset(seed=seed)
        self.state, self.steps = START_STATE, 0
        return self._observation(0), {"state": self.state}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict]:
        """
        Move with ``action``.

        :param action: the action, in 0..2
        :return: ``(observation, reward, terminated, truncated, info)``: the 1-bit feature of the move (or the new
            state), the reward r of the state left, never terminated, truncated after ``max_episode_steps``, and the
            info ``{"state": new state}``
        """
        action = int(action)
        if not 0 <= action < N_ACTIONS:
            raise ValueError(f"action must be in 0..{N_ACTIONS - 1}, got {action}")
        reward = float(self.reward_table[self.state])
        previous = self.state
        self.state = int(self.np_random.choice(N_STATES, p=self.transitions[action, previous]))
        self.steps += 1
        z = feature(previous, self.state, action)
        return self._observation(z), reward, False, self.steps >= self.max_episode_steps, {"state": self.state}

    def render(self) -> str | np.ndarray | None:
        """
        Draw the current state in the ``render_mode`` given at construction.

        :return: ``"ansi"``: the states in a line, the current one bracketed; ``"rgb_array"``: an image of four cells,
            the current one lit (red for state 3), shape ``(16, 64, 3)``; None without a render mode
        """
        if self.render_mode == "ansi":
            return " ".join(f"[{s}]" if s == self.state else f" {s} " for s in range(N_STATES))
        if self.render_mode == "rgb_array":
            image = np.full((16, 16 * N_STATES, 3), 40, dtype=np.uint8)
            image[:, 16 * self.state : 16 * (self.state + 1)] = (255, 80, 80) if self.state == 3 else (80, 220, 80)
            return image
        return None

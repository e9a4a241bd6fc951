"""Tiny environments for the tests."""

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class CounterEnv(gym.Env):
    """obs = number of steps taken (reset: 0); reward = that number; terminates after ``length`` steps."""

    def __init__(self, length: int = 3):
        self.length = length
        self.observation_space = spaces.Box(-10, 10, (1,), np.float32)
        self.action_space = spaces.Box(-1, 1, (1,), np.float32)
        self.count = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.count = 0
        return np.array([0.0], dtype=np.float32), {}

    def step(self, action):
        self.count += 1
        return np.array([self.count], dtype=np.float32), float(self.count), self.count >= self.length, False, {}


class SpaceEnv(gym.Env):
    """Random observations and rewards for any observation/action space; episodes of 10 to 20 steps."""

    def __init__(self, observation_space: spaces.Space, action_space: spaces.Space):
        self.observation_space = observation_space
        self.action_space = action_space
        self.steps = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.observation_space.seed(seed)
        self.steps = 0
        self.horizon = int(self.np_random.integers(10, 20))
        return self.observation_space.sample(), {}

    def step(self, action):
        assert self.action_space.contains(np.asarray(action, dtype=self.action_space.dtype).reshape(self.action_space.shape))
        self.steps += 1
        return self.observation_space.sample(), float(self.np_random.normal()), self.steps >= self.horizon, False, {}


class NaNRewardEnv(CounterEnv):
    def step(self, action):
        obs, _, terminated, truncated, info = super().step(action)
        return obs, float("nan"), terminated, truncated, info

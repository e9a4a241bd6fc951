"""
Sample estimates of the AIS constants of the paper's Definition (P1)/(P2) on fresh rollouts, and a callback that
logs them during training.

- ε (P1): |r_t − r̂(z_t, a_t)|; reported as its maximum and quantiles over the rollout.
- δ (P2): the distance between P̂(· | z_t, a_t) and the next-state distribution in the chosen IPM. Only one sample
  s_{t+1} of that distribution is seen per step, so the estimate is the distance from P̂ to that sample:
  ``‖m − s_{t+1}‖`` for the energy-distance MMD (whose MMD between two laws is the distance of their means), and the
  square root of the unbiased MMD² estimate against δ_{s_{t+1}} for the Gaussian/Laplace kernels. It includes the
  spread of the true next-state distribution, so it over-estimates δ except in deterministic environments. For the
  KL surrogates no distance is available; the negative log-likelihood is logged instead.
"""

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.utils import obs_as_tensor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from sb3_ais.ais_ppo.ais_ppo import AISPPO
from sb3_ais.common.buffers import next_observations_from_step
from sb3_ais.common.ipm import KERNELS, kernel_bandwidth, transition_loss
from sb3_ais.common.wrappers import VecMultiDiscreteObservation
from sb3_ais.theory.bounds import ais_bound


def diagnostic_env(model: AISPPO, env: Any) -> VecEnv:
    """
    ``env`` as the model sees its observations: a gymnasium env vectorised, a ``Tuple``-observation env encoded as the
    model's training env was (``VecMultiDiscreteObservation``), checked against the model's spaces.

    :param model: the model whose constants are estimated
    :param env: a VecEnv or a gymnasium env of the model's task
    :return: the vectorised env
    :raises ValueError: if its observation or action space is not the model's
    """
    vec_env = env if isinstance(env, VecEnv) else DummyVecEnv([lambda: env])
    if isinstance(vec_env.observation_space, spaces.Tuple) and model.tuple_observation_space is not None:
        vec_env = VecMultiDiscreteObservation(vec_env)
    for name in ("observation_space", "action_space"):
        if getattr(vec_env, name) != getattr(model, name):
            raise ValueError(f"the env's {name} {getattr(vec_env, name)} is not the model's {getattr(model, name)}")
    return vec_env


def estimate_ais_constants(
    model: AISPPO,
    env: Any,
    n_steps: int = 1000,
    deterministic: bool = False,
    quantiles: tuple[float, ...] = (0.5, 0.9, 0.99),
    n_mmd_samples: int = 32,
) -> dict[str, float]:
    """
    Run the policy for ``n_steps`` steps per env of ``env`` and estimate ε and δ (see the module docstring).

    :param model: a model trained with the AIS loss
    :param env: environment to roll out, a VecEnv or a gymnasium env (normalised like the training env, if that was)
    :param n_steps: steps per environment
    :param deterministic: act with the mode of the policy
    :param quantiles: quantiles to report besides the maximum
    :param n_mmd_samples: samples of P̂ per step for the kernel MMD estimates
    :return: ``epsilon``, ``epsilon_q<q>``, and ``delta``, ``delta_q<q>`` (or ``transition_nll``, ``..._q<q>``)
    """
    policy = model.policy
    if not model.use_ais_loss:
        raise ValueError("the model has no AIS predictors (use_ais_loss=False)")
    if n_steps < 1:
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    env = diagnostic_env(model, env)
    obs = env.reset()
    hidden, previous_action = policy.initial_state(env.num_envs)
    starts = np.ones(env.num_envs, dtype=bool)
    reward_errors, distributions, targets = [], [], []
    with th.no_grad():
        for _ in range(n_steps):
            starts_tensor = th.as_tensor(starts, device=policy.device).float()
            actions, (ais, encoded) = policy._predict(
                obs_as_tensor(obs, policy.device), (hidden, previous_action), starts_tensor, deterministic
            )
            predicted_reward = model.predicted_rewards(ais, encoded).cpu().numpy()
            distribution = policy.next_state_distribution(ais, encoded)
            new_obs, rewards, dones, infos = env.step(policy.env_actions(actions.cpu().numpy()))
            next_obs = obs_as_tensor(next_observations_from_step(new_obs, dones, infos), policy.device)
            target = policy.next_state_target(next_obs, ais, encoded)  # z_t and enc(a_t): the latent target's inputs
            reward_errors.append(np.abs(rewards - predicted_reward))
            distributions.append(distribution)
            targets.append(target)
            obs, starts, hidden, previous_action = new_obs, dones, ais, encoded
    result: dict[str, float] = {}
    _summarise(result, "epsilon", np.concatenate(reward_errors), quantiles)
    # Transition errors once over the whole rollout, so that a "median" kernel bandwidth is that of all its targets.
    distribution = {key: th.cat([d[key] for d in distributions]) for key in distributions[0]}
    with th.no_grad():
        transition_errors = _transition_error(distribution, th.cat(targets), model.ais_ipm, model, n_mmd_samples)
    name = "transition_nll" if model.ais_ipm.startswith("kl") else "delta"
    _summarise(result, name, transition_errors, quantiles)
    return result


def _transition_error(distribution: dict, target: th.Tensor, ipm: str, model: AISPPO, n_samples: int) -> np.ndarray:
    if ipm == "mmd_energy":
        return th.linalg.vector_norm(distribution["mean"] - target, dim=1).cpu().numpy()
    if ipm in KERNELS:
        # The training loss's MMD² estimate, with the bandwidth chosen as in training.
        bandwidth = kernel_bandwidth(model.ais_kernel_bandwidth, target)
        squared = transition_loss(distribution, target, ipm, bandwidth, n_samples)
        return squared.clamp(min=0).sqrt().cpu().numpy()
    return transition_loss(distribution, target, ipm).cpu().numpy()


def _summarise(result: dict[str, float], name: str, values: np.ndarray, quantiles: tuple[float, ...]) -> None:
    result[name] = float(values.max())
    for q in quantiles:
        result[f"{name}_q{round(q * 100)}"] = float(np.quantile(values, q))


class AISDiagnosticsCallback(BaseCallback):
    """
    Every ``eval_freq`` rollouts, estimate ε and δ on fresh rollouts of ``eval_env`` and log them as ``ais/epsilon``,
    ``ais/delta`` (maxima) and their quantiles; with ``kappa`` given, also the theorem's bound
    ``2 (ε + γ δ κ) / (1 − γ)`` as ``ais/bound``. The latest estimates are kept in ``self.last_diagnostics``.

    :param eval_env: environment for the diagnostic rollouts (a VecEnv or a gymnasium env)
    :param n_steps: steps per diagnostic rollout (per env)
    :param eval_freq: run every ``eval_freq`` training rollouts
    :param kappa: κ_F(V̂, f̂) for the bound, if known
    :param deterministic: act with the mode of the policy
    :param verbose: 1 prints the estimates
    """

    def __init__(
        self,
        eval_env: Any,
        n_steps: int = 1000,
        eval_freq: int = 1,
        kappa: float | None = None,
        deterministic: bool = False,
        verbose: int = 0,
    ):
        super().__init__(verbose)
        if eval_freq < 1:
            raise ValueError(f"eval_freq must be >= 1, got {eval_freq}")
        if n_steps < 1:
            raise ValueError(f"n_steps must be >= 1, got {n_steps}")
        if kappa is not None and kappa < 0:
            raise ValueError(f"kappa must be >= 0, got {kappa}")
        self.eval_env = eval_env
        self.n_steps, self.eval_freq, self.kappa, self.deterministic = n_steps, eval_freq, kappa, deterministic
        self.n_rollouts = 0
        self.last_diagnostics: dict[str, float] = {}

    def _init_callback(self) -> None:
        if not isinstance(self.model, AISPPO) or not self.model.use_ais_loss:
            raise ValueError("AISDiagnosticsCallback needs an AISPPO model trained with the AIS loss")
        self.eval_env = diagnostic_env(self.model, self.eval_env)  # a wrong env fails here, before the first rollout

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        self.n_rollouts += 1
        if self.n_rollouts % self.eval_freq != 0:
            return
        assert isinstance(self.model, AISPPO)
        diagnostics = estimate_ais_constants(self.model, self.eval_env, self.n_steps, self.deterministic)
        self.model.policy.set_training_mode(False)
        if self.kappa is not None and "delta" in diagnostics:
            diagnostics["bound"] = ais_bound(diagnostics["epsilon"], diagnostics["delta"], self.model.gamma, self.kappa)
        for key, value in diagnostics.items():
            self.logger.record(f"ais/{key}", value)
        self.last_diagnostics = diagnostics
        if self.verbose >= 1:
            print("AIS diagnostics: " + ", ".join(f"{k}={v:.4g}" for k, v in diagnostics.items()))

import copy
import csv
import math

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import configure

from sb3_ais import AISPPO
from tests.conftest import FAST


class _FirstRollout(BaseCallback):
    """Keeps the policy's parameters and the data of the first rollout, as the first update will read them."""

    def __init__(self):
        super().__init__()
        self.captured: dict | None = None

    def _on_rollout_end(self) -> None:
        if self.captured is not None:
            return
        buffer = self.model.rollout_buffer
        self.captured = dict(
            parameters=copy.deepcopy(self.model.policy.state_dict()),
            observations=buffer.observations[:, 0].copy(),
            actions=buffer.actions[:, 0].copy(),
            episode_starts=buffer.episode_starts[:, 0].copy(),
            values=buffer.values[:, 0].copy(),
            returns=buffer.returns[:, 0].copy(),
            advantages=buffer.advantages[:, 0].copy(),
            log_probs=buffer.log_probs[:, 0].copy(),
            last_observation=self.model._last_obs[0].copy(),  # s_{t+1} of the rollout's last step
        )

    def _on_step(self) -> bool:
        return True


def _grad_norm(loss: th.Tensor, parameters: list[th.nn.Parameter]) -> float:
    gradients = th.autograd.grad(loss, parameters, allow_unused=True)
    return math.sqrt(sum(float((g**2).sum()) for g in gradients if g is not None))


def _first_update_statistics(model: AISPPO, data: dict) -> dict[str, float]:
    """
    The first update's logged statistics recomputed from its rollout with the rollout's parameters: with one epoch
    and one minibatch (all 64 steps) for each loss, each is computed once, before its optimiser's step.
    """
    policy = model.policy_class(model.observation_space, model.action_space, model.lr_schedule, **model.policy_kwargs)
    policy.load_state_dict(data["parameters"])
    obs = th.as_tensor(data["observations"])
    actions = th.as_tensor(data["actions"])
    executed = actions.clamp(-2.0, 2.0)  # Pendulum's bounds: what the env executed and the GRU and predictors read
    n_steps = len(obs)
    assert data["episode_starts"][0] and not data["episode_starts"][1:].any()  # one episode: h starts at zero
    # z_t one step at a time with nn.GRU; the AIS loss backpropagates through sequences of sequence_length steps.
    hidden, previous_action, ais = th.zeros(1, 1, policy.gru_hidden_size), th.zeros(1, 1), []
    for t in range(n_steps):
        if t % FAST["sequence_length"] == 0:
            hidden = hidden.detach()
        _, hidden = policy.gru(th.cat([obs[t : t + 1], previous_action], dim=1).unsqueeze(1), hidden)
        ais.append(hidden[0])
        previous_action = executed[t : t + 1]
    ais = th.cat(ais)
    next_obs = th.cat([obs[1:], th.as_tensor(data["last_observation"]).unsqueeze(0)])
    predictor_input = th.cat([ais, executed], dim=1)
    # Pendulum's reward from s_t = (cos θ, sin θ, θ') and the executed torque: -(θ² + 0.1 θ'² + 0.001 u²).
    angle = th.atan2(obs[:, 1], obs[:, 0])
    rewards = -(angle**2 + 0.1 * obs[:, 2] ** 2 + 0.001 * executed[:, 0] ** 2)
    reward_loss = ((policy.ais_predictors.reward_head(predictor_input).squeeze(1) - rewards) ** 2).mean()
    transition_loss = ((policy.ais_predictors.next_state_head(predictor_input) - next_obs) ** 2).sum(dim=1).mean()  # ‖m - s'‖²
    ais_loss = model.ais_lambda * reward_loss + (1 - model.ais_lambda) * transition_loss
    ais_parameters = [*policy.gru.parameters(), *policy.ais_predictors.parameters()]

    # PPO on z_t (detached), with a Gaussian policy written out here.
    latent = ais.detach()
    mean = policy.action_net(policy.mlp_extractor.forward_actor(latent))
    gaussian = th.distributions.Normal(mean, policy.log_std.exp().expand_as(mean))
    log_prob = gaussian.log_prob(actions).sum(dim=1)
    entropy = gaussian.entropy().sum(dim=1)
    values = policy.value_net(policy.mlp_extractor.forward_critic(latent)).flatten()
    advantages = th.as_tensor(data["advantages"])
    advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
    ratio = th.exp(log_prob - th.as_tensor(data["log_probs"]))
    clip = model.clip_range(1.0)
    policy_loss = -th.min(advantages * ratio, advantages * ratio.clamp(1 - clip, 1 + clip)).mean()
    value_loss = ((th.as_tensor(data["returns"]) - values) ** 2).mean()
    ppo_loss = policy_loss - model.ent_coef * entropy.mean() + model.vf_coef * value_loss
    ppo_parameters = [
        *policy.mlp_extractor.parameters(),
        *policy.action_net.parameters(),
        *policy.value_net.parameters(),
        policy.log_std,
    ]
    return {
        "train/ais_loss": ais_loss.item(),
        "train/ais_reward_loss": reward_loss.item(),
        "train/ais_transition_loss": transition_loss.item(),
        "train/ais_grad_norm": _grad_norm(ais_loss, ais_parameters),
        "train/ais_learning_rate": 1.5e-3,
        "train/policy_gradient_loss": policy_loss.item(),
        "train/value_loss": value_loss.item(),
        "train/entropy_loss": -entropy.mean().item(),
        "train/grad_norm": _grad_norm(ppo_loss, ppo_parameters),
        "train/approx_kl": 0.0,
        "train/clip_fraction": 0.0,
    }


def test_ais_losses_logged_to_csv_and_tensorboard(tmp_path):
    model = AISPPO(
        "AISGRUPolicy",
        "Pendulum-v1",
        seed=0,
        tensorboard_log=str(tmp_path / "tb"),
        **{**FAST, "batch_size": 64, "n_epochs": 1},  # one minibatch of each loss per update
    )
    model.set_logger(configure(str(tmp_path / "csv"), ["csv", "tensorboard"]))
    recorder = _FirstRollout()
    model.learn(2 * FAST["n_steps"], callback=recorder)  # the second rollout's dump writes the first update's row
    with open(tmp_path / "csv" / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    assert any(p.name.startswith("events.out.tfevents") for p in (tmp_path / "csv").iterdir())
    assert len(rows) == 2 and rows[0]["train/ais_loss"] == ""  # no update before the first dump
    expected = _first_update_statistics(model, recorder.captured)
    for key, value in expected.items():
        assert float(rows[-1][key]) == pytest.approx(value, rel=1e-4, abs=1e-6), key
    # mmd_energy logs the squared distance ‖m - s'‖², not the paper's surrogate ‖m - s'‖² - ‖s'‖² (which goes negative).
    next_obs = np.concatenate([recorder.captured["observations"][1:], recorder.captured["last_observation"][None]])
    surrogate = expected["train/ais_transition_loss"] - (next_obs**2).sum(axis=1).mean()
    assert float(rows[-1]["train/ais_transition_loss"]) != pytest.approx(surrogate, rel=1e-2)


def test_gradient_norms_logged_before_clipping(tmp_path):
    # Both bounds far below the gradients' norms: a norm logged after clipping would be at most 1e-6.
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, max_grad_norm=1e-6, ais_max_grad_norm=1e-6, **FAST)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(2 * FAST["n_steps"])  # the logger writes an update's statistics at the next rollout's end
    with open(tmp_path / "progress.csv") as f:
        row = list(csv.DictReader(f))[-1]
    assert float(row["train/grad_norm"]) > 1e-3 and float(row["train/ais_grad_norm"]) > 1e-3


def test_logged_losses_and_norms_are_means_over_the_updates_minibatches(monkeypatch):
    # Several minibatches and epochs per update (FAST): each logged value is the mean of its per-minibatch values.
    seen: dict[str, list[float]] = {key: [] for key in ("ais", "reward", "transition", "pg", "value", "ppo_norm", "ais_norm")}
    ais_losses, ppo_losses, clip = AISPPO.ais_losses, AISPPO.ppo_losses, th.nn.utils.clip_grad_norm_

    def recording_ais_losses(self, *args, **kwargs):
        losses = ais_losses(self, *args, **kwargs)
        for key, value in zip(("ais", "reward", "transition"), losses):
            seen[key].append(value.item())
        return losses

    def recording_ppo_losses(self, *args, **kwargs):
        losses = ppo_losses(self, *args, **kwargs)
        seen["pg"].append(losses[1].item())
        seen["value"].append(losses[2].item())
        return losses

    def recording_clip(parameters, *args, **kwargs):
        parameters = list(parameters)
        norm = clip(parameters, *args, **kwargs)
        ais_ids = {id(p) for p in model.policy.ais_parameters()}
        seen["ais_norm" if id(parameters[0]) in ais_ids else "ppo_norm"].append(norm.item())
        return norm

    monkeypatch.setattr(AISPPO, "ais_losses", recording_ais_losses)
    monkeypatch.setattr(AISPPO, "ppo_losses", recording_ppo_losses)
    monkeypatch.setattr(th.nn.utils, "clip_grad_norm_", recording_clip)
    model = AISPPO("AISGRUPolicy", "Pendulum-v1", seed=0, **FAST)
    model.learn(FAST["n_steps"])  # one update, its statistics recorded (not yet dumped)
    logged = model.logger.name_to_value
    assert all(len(values) >= 4 for values in seen.values()), seen  # >= 2 minibatches x 2 epochs
    for key, name in (
        ("ais", "train/ais_loss"),
        ("reward", "train/ais_reward_loss"),
        ("transition", "train/ais_transition_loss"),
        ("pg", "train/policy_gradient_loss"),
        ("value", "train/value_loss"),
        ("ppo_norm", "train/grad_norm"),
        ("ais_norm", "train/ais_grad_norm"),
    ):
        assert logged[name] == pytest.approx(np.mean(seen[key]), rel=1e-5, abs=1e-7), name
        assert seen[key][0] != pytest.approx(seen[key][-1], rel=1e-3, abs=1e-6), key  # the mean is not the last value

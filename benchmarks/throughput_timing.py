"""
How ``benchmarks/throughput.py`` measures: the seconds of rollout collection, of the update and (for the GRU
methods) of the update's parts, on the wall or this process's CPU clock, and the peak resident memory of one
rollout+update.
"""

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch as th
from stable_baselines3.common.env_util import make_vec_env

from sb3_ais import AISPPO
from sb3_ais.ais_ppo import sequence_passes
from sb3_ais.common import optimizer_steps
from throughput_models import make_model

CLOCKS: dict[str, Callable[[], float]] = {"wall": time.perf_counter, "cpu": time.process_time}


def _timed(owner: Any, attribute: str, phases: dict[str, float], key: str, clock: Callable[[], float]) -> None:
    """Replace ``owner.attribute`` (a callable) by a wrapper that adds its run time to ``phases[key]``."""
    function = getattr(owner, attribute)
    phases.setdefault(key, 0.0)

    def timed(*args, **kwargs):
        start = clock()
        result = function(*args, **kwargs)
        phases[key] += clock() - start
        return result

    setattr(owner, attribute, timed)


# Parts of the GRU methods' update, timed inside train(): rollout_encode is AISPPO's no-grad GRU pass over the whole
# rollout at each epoch (z_t for PPO's minibatches, fresh sequence-start states); gru_forward the GRU passes with
# gradient over the training sequences (GRU-PPO: feeding both losses).
UPDATE_PARTS = ("rollout_encode_s", "gru_forward_s", "ais_loss_s", "ppo_loss_s", "backward_s", "ais_step_s", "ppo_step_s")


def time_phases(model, updates: int, clock: Callable[[], float] = time.perf_counter) -> dict[str, float]:
    """
    Train for ``updates`` cycles and return the seconds spent collecting, updating, and in all; for the GRU methods
    also the parts of the update (``UPDATE_PARTS``).

    :param clock: ``time.perf_counter`` (wall seconds) or ``time.process_time`` (this process's CPU seconds, which
        other processes on the machine do not enter; with one torch thread and in-process envs, the same work)
    """
    phases = {"collect_s": 0.0, "train_s": 0.0}
    _timed(model, "collect_rollouts", phases, "collect_s", clock)
    _timed(model, "train", phases, "train_s", clock)
    # The originals, taken before any is wrapped (restoring a wrapper would nest the next model's timers in this one's).
    backward, grad = th.Tensor.backward, th.autograd.grad
    weight_gradients, encode_sequence_batch = optimizer_steps.gru_weight_gradients, sequence_passes.encode_sequence_batch
    if isinstance(model, AISPPO):
        _timed(sequence_passes, "encode_sequence_batch", phases, "gru_forward_s", clock)
        # encode_rollout runs the GRU through the same method: count its time once, as rollout_encode_s.
        encode_rollout, phases["rollout_encode_s"] = model.encode_rollout, 0.0

        def timed_encode_rollout():
            start, inner = clock(), phases["gru_forward_s"]
            result = encode_rollout()
            phases["gru_forward_s"] = inner
            phases["rollout_encode_s"] += clock() - start
            return result

        model.encode_rollout = timed_encode_rollout
        _timed(model, "ais_losses", phases, "ais_loss_s", clock)
        _timed(model, "ppo_losses", phases, "ppo_loss_s", clock)
        _timed(model.policy.optimizer, "step", phases, "ppo_step_s", clock)
        if model.policy.ais_optimizer is not None:
            _timed(model.policy.ais_optimizer, "step", phases, "ais_step_s", clock)
        _timed(th.Tensor, "backward", phases, "backward_s", clock)
        _timed(th.autograd, "grad", phases, "backward_s", clock)  # the coupled path's gradients down to the GRU
        _timed(optimizer_steps, "gru_weight_gradients", phases, "backward_s", clock)  # and its one GRU recurrence
    steps = updates * model.n_steps * model.n_envs
    start = clock()
    try:
        model.learn(steps)
    finally:
        th.Tensor.backward = backward
        th.autograd.grad = grad
        optimizer_steps.gru_weight_gradients = weight_gradients
        sequence_passes.encode_sequence_batch = encode_sequence_batch
    phases["total_s"] = clock() - start
    phases["steps_per_s"] = steps / phases["total_s"]
    return phases


def _status_mib(field: str) -> float:
    """A memory field (``VmRSS``, ``VmHWM``) of this process from /proc/self/status, in MiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f"{field} not in /proc/self/status")


def peak_rss_of_one_update(name: str, env_id: str, threads: int) -> tuple[float, float]:
    """
    Peak resident memory (MiB) of a process that builds the model and runs one rollout+update.

    The high-water mark is reset after the imports (Linux ``clear_refs``), so the peak is that of model building,
    rollout and update, not of importing the libraries.

    :return: ``(peak RSS, peak RSS minus the RSS after the imports)``
    """
    th.set_num_threads(threads)
    Path("/proc/self/clear_refs").write_text("5")  # resets VmHWM to the current RSS
    baseline = _status_mib("VmRSS")
    model = make_model(name, make_vec_env(env_id, n_envs=1), 1, seed=0)
    model.learn(model.n_steps)
    peak = _status_mib("VmHWM")
    return peak, peak - baseline

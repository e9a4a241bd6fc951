"""
Learning-curve figures and the final-performance table from the job files of ``benchmarks/learning.py``
(``benchmarks/results/learning/`` for the 100k-step runs, ``benchmarks/results/learning_300k/`` for the 300k ones).

Writes one PNG per (env, budget) (median over seeds with the interquartile range shaded, like the paper's
figures), an overview figure with every env at its largest budget, and ``benchmarks/RESULTS.md`` with the final
evaluation return per algorithm: median, IQR, and the interquartile mean (IQM) with a 95% bootstrap confidence
interval over runs, as defined by Agarwal et al., "Deep RL at the edge of the statistical precipice" (NeurIPS 2021),
plus the commands that produced them.
(rliable implements the same statistics, but its dependency ``arch`` fails to import with pandas 3.)

    python benchmarks/report.py
"""

import argparse
import itertools
import json
import platform
import re
import shlex
import sys
from collections import defaultdict
from collections.abc import Callable, Iterable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.stats import trim_mean

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from learning import ADOPTED_PROBES, SHIPPED_VARIANTS, frame_stack_size  # noqa: E402

LABELS = {
    "ppo": "PPO (MLP)",
    "ppo_lstm": "RecurrentPPO (LSTM)",
    "gru_ppo": "GRU-PPO",
    "ais_ppo": "AISPPO (shipped defaults)",
    "gru_ppo_paper": "GRU-PPO (paper's configuration)",
    "ais_ppo_paper": "AISPPO (paper's configuration)",
    "ais_ppo_mmd_gaussian": "AISPPO (MMD Gaussian)",
    "ais_ppo_mmd_laplace": "AISPPO (MMD Laplace)",
    "ais_ppo_kl_gaussian": "AISPPO (KL, Gaussian)",
    "ais_ppo_undetached": "AISPPO (PPO gradients into the GRU)",
    "ais_ppo_constant_lr": "AISPPO (constant lr, clip)",
    "gru_ppo_constant_lr": "GRU-PPO (constant lr, clip)",
    "ais_ppo_no_normalize": "AISPPO (no VecNormalize)",
    "gru_ppo_no_normalize": "GRU-PPO (no VecNormalize)",
    "ais_ppo_normalize": "AISPPO (VecNormalize)",
    "gru_ppo_normalize": "GRU-PPO (VecNormalize)",
    "ppo_frame_stack_4": "PPO, 4 frames stacked",
    "ppo_frame_stack_16": "PPO, 16 frames stacked",
    "ppo_ais_settings": "PPO (MLP) with AISPPO's settings",
    "ais_ppo_tuned_discount": "AISPPO with tuned PPO's γ and GAE λ",
    "ais_ppo_tuned_ppo_settings": "AISPPO with tuned PPO's settings",
    "ais_ppo_mujoco_default": "AISPPO, the MuJoCo default entry (the AISPPO row until the task's own entry)",
    "gru_ppo_mujoco_default": "GRU-PPO, the MuJoCo default entry (the GRU-PPO row until the task's own entry)",
    "ais_ppo_tuned_discount_log_std_0": "AISPPO with tuned PPO's γ, GAE λ and initial log-std 0",
    "ais_ppo_undetached_mujoco": "AISPPO with PPO's gradients into the GRU (detach_ais=False)",
    "ais_ppo_tuned_rollout": "AISPPO with tuned PPO's rollout and optimiser values",
    "ais_ppo_log_std_0": "AISPPO with initial log-std 0",
    "ais_ppo_state_target": "AISPPO predicting the next qpos and qvel only (next_state_indices)",
    "ais_ppo_matched_lr": "AISPPO with the AIS optimiser at PPO's learning rate (the GRU stepped as GRU-PPO's)",
}
RESULT_FOLDERS = (HERE / "results" / "learning", HERE / "results" / "learning_300k")
FACTOR_FOLDER = HERE / "results" / "factors_300k"
ABLATION_FOLDER = HERE / "results" / "ablations_100k"
ABLATION_LABELS = {
    "ais_ppo_paper": "MMD, energy distance (the paper's default)",
    "ais_ppo_mmd_gaussian": "MMD, Gaussian kernel, median-heuristic bandwidth",
    "ais_ppo_mmd_laplace": "MMD, Laplace kernel, median-heuristic bandwidth",
    "ais_ppo_kl_gaussian": "KL surrogate, diagonal Gaussian",
    "paper_stored_states": "MMD energy, sequence-start states as stored in the rollout (instead of chained)",
    "paper_ais_clip": "MMD energy, AIS gradients clipped at 0.5 (instead of not clipped)",
}
# The factor study's rows (benchmarks/learning.py FACTORS), in the order of the table; the first two and the last come
# from the 300k study for reference.
FACTOR_LABELS = {
    "ppo": "tuned PPO (MLP; reference, from the 300k study)",
    "ais_ppo_paper@b45cb84": "paper's configuration, code before the fixes (stored states, AIS clipped, PPO on sequences)",
    "ais_ppo_paper": "paper's configuration (this code: chained states, AIS unclipped, PPO on step minibatches)",
    "paper_stored_states": "paper + stored sequence-start states",
    "paper_exact_states": "paper + exact sequence-start states (whole episodes re-encoded every epoch)",
    "paper_ais_clip": "paper + AIS gradients clipped at 0.5",
    "paper_normalize": "paper + VecNormalize (observations and rewards)",
    "paper_normalize_obs": "paper + VecNormalize (observations only)",
    "paper_log_std_m1": "paper + initial log-std −1",
    "paper_log_std_m2": "paper + initial log-std −2",
    "paper_ppo_net": "paper + 256-256 ReLU actor and critic, no orthogonal init",
    "paper_ais_and_features": "paper + actor and critic read (z_t, s_t)",
    "paper_ppo_rollout": "paper + tuned PPO's n_steps, batch, epochs, γ, GAE λ, lr, entropy, vf coef (AIS: 512 × 12)",
    "combo_norm_net": "VecNormalize + tuned PPO's policy settings (log-std −2, 256-256 ReLU, no ortho init)",
    "combo_norm_net_features": "VecNormalize + PPO policy settings + (z_t, s_t) input",
    "combo_norm_net_rollout": "VecNormalize + PPO policy settings + PPO rollout values",
    "combo_norm_net_rollout_features": "VecNormalize + PPO policy settings + PPO rollout values + (z_t, s_t) input",
}
# The rows of the main table. On MuJoCo the GRU methods ran in the paper's configuration (ais_ppo_paper.yml) before the
# factor study chose the shipped defaults (ais_ppo.yml); the memory tasks have one configuration (no _paper rows).
MAIN_ALGOS = ("ppo", "ppo_ais_settings", "ppo_lstm", "gru_ppo", "ais_ppo", "gru_ppo_paper", "ais_ppo_paper")
# A study notes these as "not run" when they are missing.
CORE_ALGOS = ("ppo", "ppo_lstm", "gru_ppo", "ais_ppo")
COLORS = {
    "ppo": "tab:gray",
    "ppo_lstm": "tab:blue",
    "gru_ppo": "tab:orange",
    "ais_ppo": "tab:red",
    "gru_ppo_paper": "navajowhite",
    "ais_ppo_paper": "lightcoral",
    "ais_ppo_mmd_gaussian": "tab:green",
    "ais_ppo_mmd_laplace": "tab:purple",
    "ais_ppo_kl_gaussian": "tab:brown",
    "ais_ppo_undetached": "tab:pink",
    "ais_ppo_constant_lr": "tab:olive",
    "gru_ppo_constant_lr": "tab:cyan",
    "ais_ppo_no_normalize": "darkred",
    "gru_ppo_no_normalize": "darkorange",
    "ais_ppo_normalize": "darkred",
    "gru_ppo_normalize": "darkorange",
    "ppo_frame_stack_4": "tab:olive",
    "ppo_frame_stack_16": "tab:green",
    "ppo_ais_settings": "black",
    "ais_ppo_tuned_discount": "tab:purple",
    "ais_ppo_tuned_ppo_settings": "tab:olive",
    "ais_ppo_mujoco_default": "rosybrown",
    "gru_ppo_mujoco_default": "peru",
    "ais_ppo_tuned_discount_log_std_0": "tab:cyan",
    "ais_ppo_undetached_mujoco": "tab:pink",
    "ais_ppo_tuned_rollout": "tab:brown",
    "ais_ppo_log_std_0": "tab:cyan",
    "ais_ppo_state_target": "darkgoldenrod",
    "ais_ppo_matched_lr": "tab:gray",
}
# The memory study (make benchmark-memory): POPGym at 500k steps, and the rl-zoo NoVel tasks from the 100k study.
MEMORY_FOLDER = HERE / "results" / "memory_500k"
# Memory-study jobs run again on a later day (make benchmark-memory-rerun): the same returns? each row's time that day.
RERUN_FOLDER = HERE / "results" / "memory_500k_rerun"
# Returns of policies that learn nothing on the POPGym tasks (benchmarks/reference_policies.py).
REFERENCE_POLICIES = HERE / "results" / "reference_policies.json"
PILOT_FOLDER = HERE / "results" / "pilot_memory_100k"
NOVEL_ENVS = ("CartPoleNoVel-v1", "PendulumNoVel-v1")
# The POPGym selection study (make benchmark-memory-selection): the POPGym entry as it was against one change at a time.
SELECTION_FOLDER = HERE / "results" / "select_memory_200k"
SELECTION_LABELS = {
    # The jobs ran at commit e351f44, where ais_ppo.yml's POPGym entry had λ 0.3; since the study it has λ 0.7.
    "ais_ppo": "the POPGym entry before the selection (z_t input, λ 0.3, sequences of 32; `ais_ppo` at e351f44)",
    "popgym_ais_and_features": "actor and critic read (z_t, s_t)",
    "popgym_lambda_07": "λ 0.7 (reward loss weighted more; round 1's choice, the shipped entry since)",
    "popgym_sequence_64": "sequences of 64",
    "popgym_undetached": "λ 0.7 and PPO's gradients into the GRU too (`detach_ais=False`; round 2)",
}
# The selection's rounds: the entry as it was and its one-change variants. Round 2 puts the change the CountRecall probe
# pointed at (PPO's gradients into the GRU) against round 1's choice, on round 1's tasks and seeds; its rule, the same
# as round 1's, was fixed before its jobs ran.
SELECTION_ROUNDS = (
    ("ais_ppo", ("popgym_ais_and_features", "popgym_lambda_07", "popgym_sequence_64")),
    ("popgym_lambda_07", ("popgym_undetached",)),
)
# Probes of a memory-study result, one change at a time against the study's own rows (make benchmark-memory-probes).
PROBE_FOLDER = HERE / "results" / "memory_probes_500k"
PROBE_LABELS = {
    "gru_ppo": "GRU-PPO (PPO's gradients train the GRU, no AIS loss; from the memory study)",
    "ais_ppo": "AISPPO, shipped entry (the AIS loss trains the GRU, PPO's gradients stop at z_t; from the memory study)",
    "popgym_undetached": "AISPPO with PPO's gradients into the GRU too (`detach_ais=False`): GRU-PPO plus the AIS loss",
    "popgym_undetached_clipped": "`popgym_undetached` with the AIS optimiser clipped at 0.5 (`ais_max_grad_norm=0.5`)",
    "popgym_sequence_64": "AISPPO with sequences of 64 steps (`sequence_length=64`, whole Battleship, CountRecall episodes)",
    "gru_ppo_sequence_64": "GRU-PPO with sequences of 64 steps (`sequence_length=64`)",
    "popgym_undetached_sequence_64": "`popgym_undetached` with sequences of 64 steps",
}
# Walker2d-v5 on five seeds (make benchmark-walker2d-seeds): the six-task study's AISPPO and GRU-PPO rows (seeds 0-2)
# with seeds 3 and 4 from a folder of their own. AISPPO's Walker2d row is the adopted probe's jobs (ADOPTED_PROBES).
WALKER2D_SEEDS_FOLDER = HERE / "results" / "walker2d_seeds_300k"
WALKER2D_SEEDS_LABELS = {
    "ais_ppo_log_std_0": "AISPPO, the shipped Walker2d-v5 entry (initial log-std 0)",
    "gru_ppo": "GRU-PPO, the same entry without the AIS loss",
}
# The reading's rule, written before the seed-3 and seed-4 jobs ran: over seeds 0-4, AISPPO is ahead of (behind)
# GRU-PPO if both its median final return and its median mean of the last SELECTION_LAST evaluations are above (below)
# GRU-PPO's; if the two disagree, five seeds do not separate them either.
WALKER2D_SEEDS = (0, 1, 2, 3, 4)
# The rule, fixed before the selection jobs ran: a change replaces the shipped value only if its score (the mean over
# tasks and seeds of the mean return of the last SELECTION_LAST evaluations) beats that of the entry as it was by more than
# SELECTION_MARGIN; of several such changes the best one.
SELECTION_LAST = 5
SELECTION_MARGIN = 0.05
# POPGym scales its rewards so that returns lie in about [-1, 1]; a difference of medians within this is a tie.
POPGYM_TIE = 0.05
# The paper's six MuJoCo tasks, compared at this budget (the win/loss line).
MUJOCO_TASKS = ("HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Ant-v5", "Humanoid-v5", "Swimmer-v5")
MUJOCO_BUDGET = 300_000
# RecurrentPPO runs on three of the six (the choice: the LSTM jobs are the slowest, ~1-2 h each here).
RECURRENT_PPO_TASKS = ("HalfCheetah-v5", "Hopper-v5", "Walker2d-v5")
MUJOCO_SEEDS = 3  # the six-task study's seeds (0, 1, 2): a task enters the win/loss line once both rows have them all


Study = tuple[str, int]  # (env, budget): the rows of one table block share both


def load(folders: list[Path], factor_folder: Path = FACTOR_FOLDER) -> tuple[dict[Study, dict[str, list[dict]]], list[str]]:
    """
    Read the job files. Within a study (env, budget) only the seeds that every compared algorithm (baselines and main
    AISPPO) has finished are kept, so that all its rows share budget and seeds; ablation variants are kept on those
    seeds too.

    :param folders: folders of job files
    :param factor_folder: the factor study's job files (the shipped MuJoCo defaults' runs are there)
    :return: ``(runs[(env, budget)][algo] -> records, notes on left-out jobs)``
    """
    runs: dict[Study, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for folder in folders:
        for path in sorted(folder.glob("*.json")):
            record = json.loads(path.read_text())
            runs[(record["env"], record["budget"])][record["algo"]].append(record)
            # A probe that became the env's shipped entry is also AISPPO's row (the same configuration, tested).
            if ADOPTED_PROBES.get(record["env"]) == record["algo"]:
                runs[(record["env"], record["budget"])]["ais_ppo"].append({**record, "algo": "ais_ppo"})
    for (env, budget), by_algo in runs.items():
        seeds = [r["seed"] for r in by_algo.get("ais_ppo", [])]
        if env in ADOPTED_PROBES and len(seeds) != len(set(seeds)):
            raise ValueError(
                f"{env} at {budget} steps: both ais_ppo and {ADOPTED_PROBES[env]} job files for seeds {sorted(seeds)}; "
                f"the adopted probe's jobs are AISPPO's row there, remove the ais_ppo ones"
            )
    # The shipped MuJoCo defaults were run as factor-study variants (the same configuration, tested): show them as
    # AISPPO's row of the 300k study.
    for path in sorted(factor_folder.glob("*.json")):
        record = json.loads(path.read_text())
        if SHIPPED_VARIANTS.get(record["env"]) == record["algo"] and (record["env"], record["budget"]) in runs:
            runs[(record["env"], record["budget"])]["ais_ppo"].append({**record, "algo": "ais_ppo"})
    notes = []
    for (env, budget), by_algo in runs.items():
        main = [algo for algo in by_algo if algo in MAIN_ALGOS]
        notes += [f"{env} at {budget} steps / {LABELS[algo]}: not run" for algo in CORE_ALGOS if algo not in main]
        # A row without every seed of the block's fullest is left out until it is complete, instead of cutting the
        # complete rows down to its seeds (the same rule as the memory comparison's, complete_rows).
        complete = complete_rows({algo: by_algo[algo] for algo in main})
        fullest = sorted(fullest_seeds({algo: by_algo[algo] for algo in main}))
        for algo in [a for a in main if a not in complete]:
            finished = sorted(by_algo.pop(algo), key=lambda r: r["seed"])
            finals = ", ".join(f"{final_return(r):.0f}" for r in finished)
            notes.append(
                f"{env} at {budget} steps / {LABELS[algo]}: only seeds {[r['seed'] for r in finished]} finished "
                f"(final returns {finals}), left out until the row has seeds {fullest}"
            )
            main.remove(algo)
        common = set.intersection(*({r["seed"] for r in by_algo[algo]} for algo in main)) if main else set()
        for algo in list(by_algo):
            kept = [r for r in by_algo[algo] if r["seed"] in common]
            left_out = sorted(r["seed"] for r in by_algo[algo] if r["seed"] not in common)
            if left_out:
                notes.append(
                    f"{env} at {budget} steps / {LABELS.get(algo, algo)}: seeds {left_out} left out "
                    "(not finished by every algorithm)"
                )
            if kept:
                by_algo[algo] = kept
            else:
                del by_algo[algo]
    return runs, notes


def _if_jobs(folder: Path, section: Callable[[], list[str]]) -> list[str]:
    """A report section's lines if ``folder`` holds job files, else none (the section is built only then)."""
    return section() if folder.exists() and any(folder.glob("*.json")) else []


def _name(study: Study) -> str:
    return f"{study[0]}_{study[1] // 1000}k"


def label(algo: str) -> str:
    """The display name of a benchmark algorithm (``ppo_frame_stack_<k>`` for any k)."""
    if algo in LABELS:
        return LABELS[algo]
    size = frame_stack_size(algo)
    return algo if size is None else f"PPO, {size} frames stacked"


def memory_rows(algos: set[str]) -> list[str]:
    """The memory study's rows in table order: PPO, frame-stacked PPO by stack size, RecurrentPPO, GRU-PPO, AISPPO."""
    stacks = {a for a in algos | {"ppo_frame_stack_4", "ppo_frame_stack_16"} if frame_stack_size(a) is not None}
    return ["ppo", *sorted(stacks, key=frame_stack_size), "ppo_lstm", "gru_ppo", "ais_ppo"]


def plot_env(ax: plt.Axes, study: Study, by_algo: dict[str, list[dict]], baselines: dict[str, float] | None = None) -> None:
    """
    One panel of learning curves: the median over seeds of each row's evaluation return, with its IQR band.

    :param ax: the panel
    :param study: (env, budget), for the title
    :param by_algo: algo -> finished runs
    :param baselines: name -> return of a policy that learns nothing, drawn as a horizontal grey line
    """
    order = [*LABELS, *sorted(a for a in by_algo if a not in LABELS)]
    for algo in order:
        if algo not in by_algo:
            continue
        records = by_algo[algo]
        length = min(len(r["timesteps"]) for r in records)
        steps = np.array(records[0]["timesteps"][:length])
        curves = np.array([np.mean(r["returns"][:length], axis=1) for r in records])  # (seeds, evals)
        color = COLORS.get(algo)  # None: matplotlib's next colour
        (line,) = ax.plot(steps, np.median(curves, axis=0), color=color, label=f"{label(algo)} ({len(records)} seeds)")
        ax.fill_between(steps, *np.percentile(curves, [25, 75], axis=0), color=line.get_color(), alpha=0.2)
    # Returns of policies that learn nothing, as grey lines of one style each.
    for (name, value), style in zip((baselines or {}).items(), itertools.cycle(["--", ":", "-."])):
        ax.axhline(value, color="grey", linestyle=style, linewidth=0.9, label=name)
    ax.set_title(f"{study[0]}, {study[1]:,} steps")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("evaluation return")
    ax.legend(fontsize=7)


def iqm_with_ci(scores: np.ndarray, reps: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """
    Interquartile mean of all scores (runs x episodes) and a 95% percentile-bootstrap interval, resampling runs.

    :param scores: final evaluation returns, shape ``(runs, episodes)``
    :param reps: bootstrap resamples
    :param seed: seed of the resampling
    :return: ``(iqm, low, high)``
    """
    rng = np.random.default_rng(seed)
    iqm = float(trim_mean(scores.reshape(-1), 0.25))
    # All resamples in one call: scipy's trim_mean costs milliseconds per call, reps calls per row dominated the report.
    runs = rng.integers(0, len(scores), (reps, len(scores)))
    resampled = trim_mean(scores[runs].reshape(reps, -1), 0.25, axis=1)
    low, high = np.percentile(resampled, [2.5, 97.5])
    return iqm, float(low), float(high)


def _save_single(path: Path, study: Study, by_algo: dict[str, list[dict]]) -> None:
    figure, ax = plt.subplots(figsize=(6, 4))
    plot_env(ax, study, by_algo)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def final_returns(records: list[dict]) -> np.ndarray:
    """
    :param records: the job files of one algorithm in one study
    :return: each run's final return: the mean over the episodes of its last evaluation, shape ``(runs,)``
    """
    return np.array([final_return(r) for r in records])


def final_return(record: dict) -> float:
    """The mean return of a run's last evaluation."""
    return float(np.mean(record["returns"][-1]))


def final_table(env: str, by_algo: dict[str, list[dict]]) -> list[str]:
    """
    Markdown rows of the learning table: per algorithm the final return (median, IQR, IQM) and, less noisy than one
    evaluation, the median over seeds of the mean of the last ``SELECTION_LAST`` evaluations.

    :param env: the task
    :param by_algo: algo -> finished runs on ``env`` at one budget
    :return: one row per algorithm, in LABELS order
    """
    rows = []
    for algo in LABELS:
        if algo not in by_algo:
            continue
        records = by_algo[algo]
        finals = final_returns(records)
        iqm, low, high = iqm_with_ci(np.array([r["returns"][-1] for r in records]))  # (seeds, episodes)
        q1, q3 = np.percentile(finals, [25, 75])
        # Episode lengths at the last evaluation (recorded by the runner since they were added; older files lack them).
        lengths = [np.mean(r["episode_lengths"][-1]) for r in records if "episode_lengths" in r]
        length = f"{np.median(lengths):.0f}" if len(lengths) == len(records) else "not recorded"
        rows.append(
            f"| {env} | {LABELS[algo]} | {len(records)} | {np.median(finals):.1f} | {q1:.1f} – {q3:.1f} | "
            f"{iqm:.1f} [{low:.1f}, {high:.1f}] | {np.median([late_return(r) for r in records]):.1f} | {length} | "
            f"{records[0]['budget']} |"
        )
    return rows


def display_command(record: dict) -> str:
    """
    The job's command as a reader runs it from the repository root (at the job's commit): ``python -m ...``, config
    files relative to the root (older jobs recorded the snapshot directory they ran from), ``-params`` quoted.
    """
    command = re.sub(r"--conf-file \S*?/(sb3_ais|benchmarks)/hyperparams/", r"--conf-file \1/hyperparams/", record["command"])
    if command.startswith("-m "):
        command = "python " + command
    if not record.get("overrides") or " -params " not in command:
        return command
    return command.split(" -params ")[0] + " -params " + " ".join(_shell_word(o) for o in record["overrides"])


def command_lines(records: Iterable[dict]) -> list[str]:
    """
    One Markdown list item per job: its command as a reader runs it, the commit and the wall seconds. A job shown
    under two names (an adopted probe is also AISPPO's row) is listed once.

    :param records: job records, in the order to list them
    :return: Markdown lines
    """
    lines = (f"- `{display_command(r)}` (commit {r.get('commit', '?')}, {r['wall_seconds']:.0f} s)" for r in records)
    return list(dict.fromkeys(lines))


def _shell_word(text: str) -> str:
    # Double quotes read better than shlex's '"'"' around Python strings in single quotes; both are what bash needs.
    if shlex.quote(text) == text or "'" not in text:
        return shlex.quote(text)
    if not any(c in text for c in '"$`\\!'):
        return f'"{text}"'
    return shlex.quote(text)


def _read_by_algo_and_env(folder: Path) -> dict[str, dict[str, list[dict]]]:
    records: dict[str, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for path in sorted(folder.glob("*.json")):
        record = json.loads(path.read_text())
        records[record["algo"]][record["env"]].append(record)
    return records


def configuration_table(
    records: dict[str, dict[str, list[dict]]], labels: dict[str, str], references: tuple[str, ...] = (), digits: int = 0
) -> list[str]:
    """
    One row per configuration (in the order of ``labels``), per env the median (IQR) and each seed's final return,
    then the command of every job (except the ``references``, whose commands are listed with their own study).
    ``digits``: decimals of the returns (2 for POPGym's returns in [-1, 1]).
    """
    envs = sorted({env for by_env in records.values() for env in by_env})
    lines = [
        "| configuration | " + " | ".join(f"{env}: median (IQR) [seeds]" for env in envs) + " |",
        "|---|" + "---|" * len(envs),
    ]
    for name, label in labels.items():
        if name not in records:
            continue
        cells = []
        for env in envs:
            runs = sorted(records[name].get(env, []), key=lambda r: r["seed"])
            if not runs:
                cells.append("not run")
                continue
            finals = final_returns(runs)
            q1, q3 = np.percentile(finals, [25, 75])
            seeds = ", ".join(f"{f:.{digits}f}" for f in finals)
            cells.append(f"{np.median(finals):.{digits}f} ({q1:.{digits}f} – {q3:.{digits}f}) [{seeds}]")
        lines.append(f"| `{name}`: {label} | " + " | ".join(cells) + " |")
    commands = command_lines(
        r
        for name in labels
        if name in records and name not in references
        for env in envs
        for r in sorted(records[name].get(env, []), key=lambda r: r["seed"])
    )
    return [*lines, "", "Commands:", "", *commands, ""]


def factor_section(folder: Path, reference_folder: Path) -> list[str]:
    """
    The factor study's table: one row per configuration, per env the median and IQR of the final return at 300k.

    :param folder: the factor study's job files
    :param reference_folder: the 300k study (tuned PPO and AISPPO before the fixes, for reference)
    :return: Markdown lines (empty if no factor job has finished)
    """
    records = _read_by_algo_and_env(folder)
    if not records:
        return []
    factor_envs = {env for by_env in records.values() for env in by_env}
    for path in sorted(reference_folder.glob("*.json")):
        record = json.loads(path.read_text())
        if record["env"] not in factor_envs:
            continue
        if record["algo"] == "ppo" or (record["algo"] == "ais_ppo_paper" and record.get("commit") == "b45cb84"):
            name = "ppo" if record["algo"] == "ppo" else "ais_ppo_paper@b45cb84"
            records[name][record["env"]].append(record)
    return configuration_table(records, FACTOR_LABELS, references=("ppo", "ais_ppo_paper@b45cb84"))


def ablation_section(folder: Path) -> list[str]:
    """The IPM ablation rerun with this code (median kernel bandwidth): one row per IPM."""
    records = _read_by_algo_and_env(folder)
    return configuration_table(records, ABLATION_LABELS) if records else []


def mujoco_win_loss(runs: dict[Study, dict[str, list[dict]]], score: Callable[[dict], float] = final_return) -> list[str]:
    """
    On how many of the six MuJoCo tasks (RecurrentPPO: of ``RECURRENT_PPO_TASKS``) AISPPO's median score (shipped
    defaults, 300k steps) beats each baseline's, counting only tasks where both rows have all ``MUJOCO_SEEDS`` seeds;
    tasks with fewer are named with their medians so far.

    :param runs: the studies of ``load``
    :param score: a run's score: its final return, or e.g. ``late_return`` (less noisy)
    :return: Markdown lines (one per baseline)
    """
    lines = []
    for baseline in ("ppo", "gru_ppo", "ppo_lstm"):
        tasks = RECURRENT_PPO_TASKS if baseline == "ppo_lstm" else MUJOCO_TASKS
        of_the = "of the six" if tasks == MUJOCO_TASKS else f"of the {len(tasks)} tasks it runs on ({', '.join(tasks)})"
        wins, losses, running = [], [], []
        for env in tasks:
            by_algo = runs.get((env, MUJOCO_BUDGET), {})
            if "ais_ppo" in by_algo and baseline in by_algo:
                ours, theirs = (float(np.median([score(r) for r in by_algo[algo]])) for algo in ("ais_ppo", baseline))
                seeds = min(len(by_algo["ais_ppo"]), len(by_algo[baseline]))
                if seeds < MUJOCO_SEEDS:
                    running.append(f"{env} {ours:.0f} vs {theirs:.0f} on {seeds} seed{'s' if seeds > 1 else ''}")
                    continue
                (wins if ours > theirs else losses).append(f"{env} {ours:.0f} vs {theirs:.0f}")
        not_run = len(tasks) - len(wins) - len(losses) - len(running)
        if not wins and not losses and not running:
            lines.append(f"- AISPPO vs {LABELS[baseline]}: not run on any {of_the} for both yet.")
            continue
        lines.append(
            f"- AISPPO vs {LABELS[baseline]}: ahead on {len(wins)} of {len(wins) + len(losses)} tasks run"
            + (f" ({'; '.join(wins)})" if wins else "")
            + (f", behind on {len(losses)} ({'; '.join(losses)})" if losses else "")
            + (f"; not all seeds yet: {'; '.join(running)}" if running else "")
            + (f"; {not_run} {of_the} without both rows complete yet (Left out, above)" if not_run else "")
            + "."
        )
    return lines


def mmer(record: dict) -> float:
    """POPGym's MMER of one run: the maximum over evaluations of the mean episodic return."""
    return float(max(np.mean(returns) for returns in record["returns"]))


def fullest_seeds(by_algo: dict[str, list[dict]]) -> set[int]:
    """
    :param by_algo: algo -> finished runs on one task
    :return: the seeds of the row with the most finished seeds (empty without runs)
    """
    return max(({r["seed"] for r in runs} for runs in by_algo.values()), key=len, default=set())


def complete_rows(by_algo: dict[str, list[dict]]) -> set[str]:
    """
    The rows of one task that have every seed the task's fullest row has: only they are compared (wins, ties,
    losses, normalised mean), so that a comparison is always over the same seeds.

    :param by_algo: algo -> finished runs on one task
    :return: the algorithms whose seeds include every seed of the fullest row
    """
    fullest = fullest_seeds(by_algo)
    return {algo for algo, runs in by_algo.items() if {r["seed"] for r in runs} >= fullest}


def late_return(record: dict, last: int = SELECTION_LAST) -> float:
    """The mean return of a run's last ``last`` evaluations (less noisy than the final one for choosing)."""
    return float(np.mean([np.mean(returns) for returns in record["returns"][-last:]]))


def choose_configuration(
    scores: dict[str, float], shipped: str = "ais_ppo", margin: float = SELECTION_MARGIN
) -> tuple[str, str]:
    """
    The selection rule: the best-scoring configuration if it beats the shipped one by more than ``margin``, else the
    shipped one.

    :param scores: configuration -> score (higher is better); must contain ``shipped``
    :param shipped: the configuration that is kept unless another one beats it clearly
    :param margin: how much better a change must be
    :return: the chosen configuration and a sentence saying why
    """
    if shipped not in scores:
        raise ValueError(f"the shipped configuration {shipped!r} has no score (scores: {sorted(scores)})")
    best = max(scores, key=scores.__getitem__)
    gain = scores[best] - scores[shipped]
    if best != shipped and gain > margin:
        return best, f"`{best}` beats the entry as it was by {gain:.3f} (> {margin})"
    return shipped, f"no change beats the entry as it was by more than {margin} (best: `{best}`, {gain:+.3f})"


def selection_section(folder: Path) -> list[str]:
    """
    The POPGym selection study: per configuration and task the final return (median, IQR, seeds), the score the
    rule chooses by, and the choice.

    :param folder: job files of the selection study
    :return: Markdown lines (empty if no job has finished)
    """
    records = _read_by_algo_and_env(folder)
    if not records:
        return []
    envs = sorted({env for by_env in records.values() for env in by_env})
    complete = [name for name in SELECTION_LABELS if name in records and all(records[name].get(env) for env in envs)]
    lines = [
        f"Score: mean over tasks and seeds of the mean return of the last {SELECTION_LAST} evaluations.",
        "",
        "| configuration | " + " | ".join(envs) + " | score |",
        "|---|" + "---|" * (len(envs) + 1),
    ]
    scores = {}
    for name in complete:
        per_env = [np.mean([late_return(r) for r in records[name][env]]) for env in envs]
        scores[name] = float(np.mean(per_env))
        lines.append(f"| `{name}` | " + " | ".join(f"{v:.3f}" for v in per_env) + f" | {scores[name]:.3f} |")
    seeds = sorted({r["seed"] for by_env in records.values() for runs in by_env.values() for r in runs})
    for number, (shipped, changes) in enumerate(SELECTION_ROUNDS, start=1):
        entrants = {name: scores[name] for name in (shipped, *changes) if name in scores}
        if shipped in entrants and len(entrants) > 1:
            chosen, why = choose_configuration(entrants, shipped=shipped)
            lines += ["", f"Round {number}, against `{shipped}` ({len(envs)} tasks, seeds {seeds}): **`{chosen}`**: {why}."]
    missing = [name for name in SELECTION_LABELS if name not in complete]
    if missing:
        lines += ["", f"Not on every task yet: {', '.join(f'`{name}`' for name in missing)}."]
    return [*lines, "", *configuration_table(records, SELECTION_LABELS, digits=2)]


def probe_section(folder: Path, memory_folder: Path) -> list[str]:
    """
    The probes of a memory-study result: each probe's runs beside the memory study's AISPPO and GRU-PPO rows on the
    same tasks (final return per seed, median, IQR) and POPGym's MMER.

    :param folder: job files of the probes
    :param memory_folder: job files of the memory study (the reference rows)
    :return: Markdown lines (empty if no probe has finished)
    """
    records = _read_by_algo_and_env(folder)
    if not records:
        return []
    envs = sorted({env for by_env in records.values() for env in by_env})
    study = _read_by_algo_and_env(memory_folder)
    references = ("gru_ppo", "ais_ppo")
    for algo in references:
        records[algo] = {env: study[algo][env] for env in envs if study.get(algo, {}).get(env)}
    lines = ["MMER, median over seeds: " + "; ".join(
        f"`{name}` {env.removeprefix('popgym-')} {np.median([mmer(r) for r in records[name][env]]):.2f}"
        for name in PROBE_LABELS if name in records for env in envs if records[name].get(env)
    ) + ".", ""]  # fmt: skip
    return [*lines, *configuration_table(records, PROBE_LABELS, references=references, digits=2)]


def rerun_section(folder: Path, study_folder: Path) -> list[str]:
    """
    Jobs of a study run again on a later day: whether each gives the same evaluation returns as the committed job and
    how its wall time changed, then every rerun's time against the slowest rerun's (one day's jobs side by side).

    :param folder: job files of the reruns
    :param study_folder: the study's job files (the same algo, env and seed)
    :return: Markdown lines (a table; empty if no rerun has a job to compare with)
    """
    pairs = []
    for path in sorted(folder.glob("*.json")):
        first = study_folder / path.name
        if first.exists():
            pairs.append((json.loads(first.read_text()), json.loads(path.read_text())))
    if not pairs:
        return []
    pairs.sort(key=lambda pair: -pair[1]["wall_seconds"])
    slowest = pairs[0][1]["wall_seconds"]
    lines = [
        "| task | row | seed | same returns | first run: s (commit) | rerun: s (commit, date) | first / rerun "
        "| rerun's time / slowest rerun's |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for first, again in pairs:
        same = "yes" if first["returns"] == again["returns"] else "**no**"
        date = again.get("machine", {}).get("date", "?")
        lines.append(
            f"| {again['env']} | {label(again['algo'])} | {again['seed']} | {same} | {first['wall_seconds']:.0f} "
            f"({first['commit']}) | {again['wall_seconds']:.0f} ({again['commit']}, {date}) | "
            f"{first['wall_seconds'] / again['wall_seconds']:.2f} | {again['wall_seconds'] / slowest:.2f} |"
        )
    return lines


def more_seeds_section(folder: Path, study_folder: Path, env: str = "Walker2d-v5") -> list[str]:
    """
    AISPPO against GRU-PPO on one task with more seeds: the study's seeds 0-2 and the extra seeds, per seed the final
    return and the mean of the last ``SELECTION_LAST`` evaluations, and the reading by the rule above
    (``WALKER2D_SEEDS``): on the seeds both rows have, and only once they have them all.

    :param folder: job files of the extra seeds
    :param study_folder: the six-task study's job files (seeds 0-2)
    :param env: the task
    :return: Markdown lines
    """
    records: dict[str, dict[str, list[dict]]] = defaultdict(dict)
    for source in (study_folder, folder):
        for algo, by_env in _read_by_algo_and_env(source).items():
            if algo in WALKER2D_SEEDS_LABELS and by_env.get(env):
                records[algo][env] = records[algo].get(env, []) + by_env[env]
    if set(records) != set(WALKER2D_SEEDS_LABELS):
        return []
    common = set.intersection(*({r["seed"] for r in records[algo][env]} for algo in WALKER2D_SEEDS_LABELS))
    for algo in WALKER2D_SEEDS_LABELS:
        records[algo][env] = sorted((r for r in records[algo][env] if r["seed"] in common), key=lambda r: r["seed"])
    finals = {algo: float(np.median([final_return(r) for r in records[algo][env]])) for algo in WALKER2D_SEEDS_LABELS}
    lates = {algo: float(np.median([late_return(r) for r in records[algo][env]])) for algo in WALKER2D_SEEDS_LABELS}
    ours, theirs = WALKER2D_SEEDS_LABELS
    lines = [
        f"Mean of the last {SELECTION_LAST} evaluations per seed (seed 0 first): "
        + "; ".join(
            f"`{algo}` " + ", ".join(f"{late_return(r):.0f}" for r in records[algo][env]) + f" (median {lates[algo]:.0f})"
            for algo in WALKER2D_SEEDS_LABELS
        )
        + ".",
        "",
    ]
    if common != set(WALKER2D_SEEDS):
        reading = f"seeds {sorted(common)} so far; the rule reads the rows once both have seeds {list(WALKER2D_SEEDS)}."
    elif finals[ours] > finals[theirs] and lates[ours] > lates[theirs]:
        reading = "AISPPO is ahead of GRU-PPO (median final return and median of the last evaluations both higher)."
    elif finals[ours] < finals[theirs] and lates[ours] < lates[theirs]:
        reading = "AISPPO is behind GRU-PPO (median final return and median of the last evaluations both lower)."
    else:
        reading = "not separated: the median final return and the median of the last evaluations disagree."
    lines += [
        f"Reading (median final return {finals[ours]:.0f} vs {finals[theirs]:.0f}, last {SELECTION_LAST} evaluations "
        f"{lates[ours]:.0f} vs {lates[theirs]:.0f}): {reading}",
        "",
    ]
    return [*lines, *configuration_table(records, WALKER2D_SEEDS_LABELS)]


def normalised_means(medians: dict[str, dict[str, float]], popgym_envs: list[str], rows: list[str]) -> dict[str, float]:
    """
    POPGym's normalised mean of each row: the mean over the POPGym tasks of its median MMER, for the rows compared on
    every task (their returns already lie on POPGym's normalised scale, about [-1, 1]).

    :param medians: env -> algo -> median MMER, compared rows only (``complete_rows``)
    :param popgym_envs: the POPGym tasks
    :param rows: the memory study's rows
    :return: algo -> normalised mean, only for rows with a compared median on every POPGym task
    """
    return {
        algo: float(np.mean([medians[env][algo] for env in popgym_envs]))
        for algo in rows
        if popgym_envs and all(algo in medians.get(env, {}) for env in popgym_envs)
    }


def popgym_summary_table(folder: Path) -> list[str]:
    """
    One row per POPGym task, one column per memory-study row: the median MMER over the seeds run and the median wall
    seconds of a job, and a last row with POPGym's normalised mean (``normalised_means``; a column short of seeds on a
    task has none yet) beside the sum of those wall seconds over the tasks. The README's memory table; a test checks
    that the README shows these lines.

    :param folder: job files of the POPGym runs
    :return: Markdown lines (empty if no POPGym job has finished)
    """
    records = _read_by_algo_and_env(folder)
    if not records:
        return []
    rows = memory_rows(set(records))
    envs = sorted({env for by_env in records.values() for env in by_env if env.startswith("popgym-")})
    lines = [
        "| task | " + " | ".join(label(algo) for algo in rows) + " |",
        "|---|" + "---|" * len(rows),
    ]
    medians: dict[str, dict[str, float]] = defaultdict(dict)  # env -> algo -> median MMER, compared rows only
    walls: dict[str, float] = defaultdict(float)  # algo -> sum over tasks of the median wall seconds of a job
    for env in envs:
        by_algo = {algo: records[algo][env] for algo in rows if records.get(algo, {}).get(env)}
        compared = complete_rows(by_algo)
        cells = []
        for algo in rows:
            runs = by_algo.get(algo, [])
            if not runs:
                cells.append("not run")
                continue
            score = float(np.median([mmer(r) for r in runs]))
            if algo in compared:
                medians[env][algo] = score
            seeds = "" if len(runs) == 3 else f", {len(runs)} seed{'s' if len(runs) > 1 else ''}"
            wall = float(np.median([r["wall_seconds"] for r in runs]))
            walls[algo] += wall
            cells.append(f"{score:.2f} ({wall:.0f} s{seeds})")
        lines.append(f"| {env.removeprefix('popgym-')} | " + " | ".join(cells) + " |")
    overall = normalised_means(medians, envs, rows)
    cells = [f"{overall[algo]:.2f} ({walls[algo]:.0f} s in all)" if algo in overall else "— (seeds missing)" for algo in rows]
    lines.append("| **normalised mean** | " + " | ".join(cells) + " |")
    return lines


def memory_win_tie_loss(medians: dict[str, dict[str, float]], envs: list[str], rows: list[str]) -> list[str]:
    """
    AISPPO's wins, ties and losses against each other row, one line per row.

    :param medians: env -> algo -> median MMER (POPGym) or median final return (NoVel), compared rows only
    :param envs: the tasks in table order
    :param rows: the memory study's rows
    :return: Markdown list lines (none for a row that shares no task with AISPPO)
    """
    lines = []
    for baseline in ("ppo_lstm", *(a for a in rows if frame_stack_size(a) is not None), "gru_ppo", "ppo"):
        outcome: dict[str, list[str]] = {"wins": [], "ties": [], "losses": []}
        for env in envs:
            if "ais_ppo" not in medians[env] or baseline not in medians[env]:
                continue
            ours, theirs = medians[env]["ais_ppo"], medians[env][baseline]
            tie = POPGYM_TIE if env.startswith("popgym-") else 0.05 * abs(theirs)
            key = "ties" if abs(ours - theirs) <= tie else "wins" if ours > theirs else "losses"
            outcome[key].append(f"{env.removeprefix('popgym-')} {ours:.2f} vs {theirs:.2f}")
        if any(outcome.values()):
            lines.append(
                f"- vs {label(baseline)}: "
                + ", ".join(f"{k} {len(v)}" + (f" ({', '.join(v)})" if v else "") for k, v in outcome.items())
            )
    return lines


def reference_policy_lines(path: Path) -> tuple[list[str], dict[str, dict[str, float]]]:
    """
    The returns of policies that learn nothing (``benchmarks/reference_policies.py``), as a Markdown table.

    :param path: the JSON file the script writes
    :return: the table's lines and env -> policy -> mean return (both empty if the file does not exist)
    """
    if not path.exists():
        return [], {}
    data = json.loads(path.read_text())
    means = {env: {name: row["mean"] for name, row in by_policy.items()} for env, by_policy in data["returns"].items()}
    lines = [
        f"What policies that learn nothing score (`{data['command']}`; uniform random is stochastic, the rows above are",
        "evaluated deterministically; Battleship's sweep and one-cell policies need nothing but the previous action,",
        "which every Battleship row is given): a row at the uniform-random return has learnt nothing.",
        "",
        "| task | policy | mean return ± standard error | episodes |",
        "|---|---|---|---|",
    ]
    for env, by_policy in data["returns"].items():
        for name, row in by_policy.items():
            lines.append(f"| {env} | {name} | {row['mean']:.2f} ± {row['standard_error']:.2f} | {row['episodes']} |")
    return lines, means


def memory_section(folder: Path, novel_folder: Path, figure: Path, reference_file: Path = REFERENCE_POLICIES) -> list[str]:
    """
    The memory study: per task and row the final return, POPGym's MMER, steps/s and the time to the final return;
    AISPPO's wins, ties and losses against RecurrentPPO and frame-stacked PPO; POPGym's normalised mean per row. Each row
    is shown over the seeds it has; only rows with all of a task's seeds are compared (``complete_rows``).

    :param folder: job files of the POPGym runs
    :param novel_folder: job files of the 100k study (its NoVel-task runs are the suite's two rl-zoo tasks; the first
        of ``--results``)
    :param figure: where to write the learning curves (one panel per task)
    :param reference_file: returns of policies that learn nothing (``benchmarks/reference_policies.py``), shown as a
        table and as grey lines in the figure where it exists
    :return: Markdown lines (empty if no POPGym job has finished)
    """
    records = _read_by_algo_and_env(folder)
    if not records:
        return []
    reference_lines, reference_means = reference_policy_lines(reference_file)
    rows = memory_rows(set(records))
    by_env: dict[str, dict[str, list[dict]]] = defaultdict(dict)
    for algo, envs in records.items():
        for env, runs in envs.items():
            by_env[env][algo] = runs
    novel = _read_by_algo_and_env(novel_folder)
    for env in NOVEL_ENVS:
        for algo in rows:
            if novel.get(algo, {}).get(env):
                by_env[env][algo] = novel[algo][env]
    envs = sorted(e for e in by_env if e.startswith("popgym-")) + [e for e in NOVEL_ENVS if e in by_env]
    lines = [
        "| task | row | seeds | final return, median (IQR) | MMER, median | steps/s, median | time to result (s), median |",
        "|---|---|---|---|---|---|---|",
    ]
    medians: dict[str, dict[str, float]] = defaultdict(dict)  # env -> algo -> median MMER (POPGym) / final (NoVel)
    n_columns = 4
    n_rows = -(-len(envs) // n_columns)  # ceiling division
    fig, axes = plt.subplots(n_rows, n_columns, figsize=(5 * n_columns, 4 * n_rows), squeeze=False)
    for ax in axes.flat[len(envs) :]:
        ax.set_visible(False)
    partial: list[str] = []  # rows shown with fewer seeds than the task's fullest row, not yet compared
    for index, env in enumerate(envs):
        by_algo = {algo: sorted(by_env[env][algo], key=lambda r: r["seed"]) for algo in rows if algo in by_env[env]}
        compared = complete_rows(by_algo)
        plot_env(axes.flat[index], (env, next(iter(by_algo.values()))[0]["budget"]), by_algo, reference_means.get(env))
        for algo, runs in by_algo.items():
            finals = final_returns(runs)
            q1, q3 = np.percentile(finals, [25, 75])
            popgym = env.startswith("popgym-")
            score = float(np.median([mmer(r) for r in runs]))
            if algo in compared:
                medians[env][algo] = score if popgym else float(np.median(finals))
            else:
                partial.append(f"{env.removeprefix('popgym-')} / {label(algo)} (seeds {[r['seed'] for r in runs]})")
            walls = [r["wall_seconds"] for r in runs]
            speed = np.median([r["budget"] / r["wall_seconds"] for r in runs])
            lines.append(
                f"| {env} | {label(algo)} | {len(runs)} | {np.median(finals):.2f} ({q1:.2f} – {q3:.2f}) | "
                f"{f'{score:.2f}' if popgym else '—'} | {speed:.0f} | {np.median(walls):.0f} |"
            )
    fig.tight_layout()
    fig.savefig(figure, dpi=110)
    plt.close(fig)

    popgym_envs = [e for e in envs if e.startswith("popgym-")]
    overall = normalised_means(medians, popgym_envs, rows)
    if partial:
        lines += ["", "Shown with fewer seeds than the task's other rows, and left out of the comparisons below until "
                  f"they have them: {'; '.join(partial)}."]  # fmt: skip
    if reference_lines:
        lines += ["", *reference_lines]
    lines += ["", "POPGym's normalised mean (mean over the POPGym tasks of each row's median MMER):", ""]
    lines += [f"- {label(algo)}: {mean:.3f}" for algo, mean in overall.items()]
    missing = [label(algo) for algo in rows if algo not in overall]
    if missing:
        lines.append(f"- not on every POPGym task yet: {'; '.join(missing)}")
    lines += ["", f"AISPPO against each row, per task (POPGym: median MMER, a tie within {POPGYM_TIE}; NoVel: median "
              "final return, a tie within 5% of the other row's):", ""]  # fmt: skip
    lines += memory_win_tie_loss(medians, envs, rows)
    commands = command_lines(
        r for env in popgym_envs for algo in rows for r in sorted(by_env[env].get(algo, []), key=lambda r: r["seed"])
    )
    return [*lines, "", f"![memory tasks](figures/{figure.name})", "", "Commands (POPGym jobs):", "", *commands, ""]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", type=Path, nargs="+", default=list(RESULT_FOLDERS))
    parser.add_argument("--figures", type=Path, default=HERE / "figures")
    parser.add_argument("--output", type=Path, default=HERE / "RESULTS.md")
    parser.add_argument("--factors", type=Path, default=FACTOR_FOLDER, help="job files of the factor study")
    parser.add_argument("--memory", type=Path, default=MEMORY_FOLDER, help="job files of the POPGym runs")
    args = parser.parse_args()
    runs, notes = load(args.results, args.factors)
    runs = {study: by_algo for study, by_algo in runs.items() if by_algo}
    if not runs:
        parser.error(f"no results in {args.results}: run benchmarks/learning.py first")
    args.figures.mkdir(parents=True, exist_ok=True)

    studies = sorted(runs)
    # The overview shows each env once, at its largest budget.
    largest = {env: max(b for e, b in studies if e == env) for env, _ in studies}
    overview = [(env, budget) for env, budget in studies if budget == largest[env]]
    header = [
        "| env | algorithm | seeds | final return, median | IQR | IQM [95% bootstrap CI] "
        f"| mean of the last {SELECTION_LAST} evaluations, median | episode length, median | budget (steps) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    table, variant_table, commands = list(header), list(header), []
    n_columns = min(3, len(overview))
    n_rows = -(-len(overview) // n_columns)  # ceiling division
    fig, axes = plt.subplots(n_rows, n_columns, figsize=(5 * n_columns, 4 * n_rows), squeeze=False)
    for ax in axes.flat[len(overview) :]:
        ax.set_visible(False)
    variant_figures = []
    for study in studies:
        main_runs = {algo: records for algo, records in runs[study].items() if algo in MAIN_ALGOS}
        # Variants are shown beside AISPPO's shipped and paper's configurations (a variant changes one of the two).
        references = ("ais_ppo", "ais_ppo_paper")
        variant_runs = {algo: records for algo, records in runs[study].items() if algo not in MAIN_ALGOS or algo in references}
        if study in overview:
            plot_env(axes.flat[overview.index(study)], study, main_runs)
        _save_single(args.figures / f"learning_{_name(study)}.png", study, main_runs)
        table += final_table(study[0], main_runs)
        if any(algo not in MAIN_ALGOS for algo in variant_runs):
            _save_single(args.figures / f"variants_{_name(study)}.png", study, variant_runs)
            variant_table += final_table(study[0], variant_runs)
            variant_figures.append(f"![{study[0]}, {study[1]} steps](figures/variants_{_name(study)}.png)")
        commands += [r for algo in runs[study] for r in runs[study][algo]]
    fig.tight_layout()
    fig.savefig(args.figures / "learning_overview.png", dpi=110)

    text = [
        "# Benchmark results",
        "",
        "Generated by `python benchmarks/report.py` from the per-job files in `benchmarks/results/learning/` (100k",
        "steps) and `benchmarks/results/learning_300k/`, which `benchmarks/learning.py` writes. Every algorithm in a",
        "block of rows (env, budget) has the same budget, the same seeds and the same",
        'evaluation (deterministic policy on a separate env, rl-zoo\'s EvalCallback). "Final return" is the mean over the',
        "evaluation episodes at the last evaluation; median and IQR are over seeds; the IQM pools seeds x episodes.",
        f"Machine: {platform.machine()}, {platform.processor() or 'CPU'}, one torch thread per job, two jobs in parallel.",
        "Wall times (in the command list) are those of the job's process and include any time it was paused or shared",
        "its core (the three RecurrentPPO jobs on HalfCheetah-v5 at 300k ran three at a time on the two cores).",
        "Code: commit(s) "
        + ", ".join(sorted({r.get("commit", "unrecorded") for e in runs.values() for a in e.values() for r in a}))
        + " of this repository (the runner records the commit it ran from).",
        "",
        "![learning curves](figures/learning_overview.png)",
        "",
        *table,
        "",
        *(["Left out:", "", *[f"- {note}" for note in notes], ""] if notes else []),
        f"MuJoCo at {MUJOCO_BUDGET // 1000}k steps, median final return of AISPPO (shipped defaults) against each row:",
        "",
        *mujoco_win_loss(runs),
        "",
        f"The same on the mean of each run's last {SELECTION_LAST} evaluations (less noisy than one evaluation):",
        "",
        *mujoco_win_loss(runs, score=late_return),
        "",
        *_if_jobs(
            WALKER2D_SEEDS_FOLDER,
            lambda: [
                "## Walker2d-v5 on five seeds: AISPPO against GRU-PPO",
                "",
                "On seeds 0-2 GRU-PPO is ahead on the median and AISPPO on two of the three seeds; seeds 3 and 4 of the",
                "same two rows (`make benchmark-walker2d-seeds`), the same budget and evaluation, join them here. The",
                "reading's rule was written before those jobs ran: AISPPO is ahead (behind) if its median final return",
                f"and its median mean of the last {SELECTION_LAST} evaluations over the five seeds are both above (below)",
                "GRU-PPO's; otherwise the rows are not separated. The six-task table above stays on seeds 0-2.",
                "",
                *more_seeds_section(WALKER2D_SEEDS_FOLDER, HERE / "results" / "learning_300k"),
            ],
        ),
        *_if_jobs(
            args.memory,
            lambda: [
                "## Memory tasks: POPGym and the rl-zoo NoVel tasks",
                "",
                "Every row runs with the same rollout, discount and optimiser values (the shared POPGym entry of each",
                "config file; the NoVel tasks from the 100k study above). POPGym: 500k steps, 10 evaluation episodes",
                "every 10k steps; discrete observations one-hot for every row, the previous action in Battleship's.",
                "MMER is POPGym's metric (Morad et al., ICLR 2023): the maximum over evaluations of the mean episodic",
                "return, on POPGym's scale (returns in about [-1, 1]); here over deterministic evaluations, where POPGym's",
                "tables use training episodes at 10M steps. Steps/s and the time to the final return are per job,",
                "training and evaluation together, one job per core; two jobs ran at a time on two cores, so a job's",
                "time also depends on the job beside it, and on the day: the jobs run on 2026-12-16 and early on 12-17",
                "took 2.4-3.5x as long as the same jobs on other days (returns do not change: a rerun gives them to the",
                "last digit; `make benchmark-memory-rerun`, docs/findings.md). Read the seconds as rough; the rerun's",
                "one-day times are the comparison.",
                "",
                "POPGym summary: median MMER over the seeds run (3 unless said), median seconds per job; last row: POPGym's"
                " normalised mean (the mean over the tasks, for columns with every seed) and the seconds summed:",
                "",
                *popgym_summary_table(args.memory),
                "",
                *memory_section(args.memory, args.results[0], args.figures / "memory_overview.png"),
            ],
        ),
        *_if_jobs(
            RERUN_FOLDER,
            lambda: [
                "## Memory study rerun: the same jobs on a later day",
                "",
                "Jobs of the memory study run again from later commits (`make benchmark-memory-rerun`), two at a time",
                "as before: do they give the same evaluation returns, and how did the time of each row change? The last",
                "column compares the rows on the rerun's one day.",
                "",
                *rerun_section(RERUN_FOLDER, MEMORY_FOLDER),
                "",
            ],
        ),
        *_if_jobs(
            PROBE_FOLDER,
            lambda: [
                "## POPGym probes (500k steps): one change to AISPPO at a time",
                "",
                "One change to AISPPO's shipped POPGym entry at a time, first on the tasks where it lost (`detach_ais=False`",
                "then also on the other tasks, to show what the setting does across the suite), the same budget, seeds",
                "and evaluation as the memory study, beside that study's rows (`make benchmark-memory-probes`);",
                "`popgym_undetached_clipped` changes one thing more than `popgym_undetached`: the AIS optimiser's clipping.",
                "`gru_ppo_sequence_64` changes GRU-PPO's entry instead (is the cut at 32 steps what holds the GRU methods",
                "behind RecurrentPPO on CountRecall?).",
                "",
                *probe_section(PROBE_FOLDER, MEMORY_FOLDER),
            ],
        ),
        *_if_jobs(
            SELECTION_FOLDER,
            lambda: [
                "## POPGym selection (200k steps, AISPPO's shared POPGym entry against one change at a time)",
                "",
                "What chose `ais_ppo.yml`'s and `gru_ppo.yml`'s POPGym entry (GRU-PPO takes AISPPO's choice, so that the",
                "two differ by the AIS loss only): three of the six tasks (a discrete recall task, a discrete control",
                "task, a continuous noisy one), two seeds, 10 evaluation episodes every 10k steps. The rule was fixed",
                "before the jobs ran: a change is adopted only if it beats the entry as it was by more than",
                f"{SELECTION_MARGIN} in the score; of several, the best. Changes were not combined. The `ais_ppo` jobs",
                "ran at commit e351f44 (`git checkout e351f44 && make benchmark-memory-selection` reruns the study as it",
                "ran); at later commits `ais_ppo` is the chosen entry. Round 2 puts the change the CountRecall probe",
                "pointed at (PPO's gradients into the GRU as well, `detach_ais=False`) against round 1's choice, under",
                "the same rule, fixed before its jobs ran.",
                "",
                *selection_section(SELECTION_FOLDER),
            ],
        ),
        *_if_jobs(
            PILOT_FOLDER,
            lambda: [
                "## POPGym pilot (100k steps, seed 0, the shared POPGym entries)",
                "",
                "A check that the shared POPGym settings run and learn before the 500k study spends its compute;",
                "10 evaluation episodes every 10k steps. Not a result: one seed, a fifth of the study's budget.",
                "",
                *configuration_table(
                    _read_by_algo_and_env(PILOT_FOLDER), {algo: label(algo) for algo in memory_rows(set())}, digits=2
                ),
            ],
        ),
        *(
            [
                "## Factor study: what limits AISPPO on MuJoCo (300k steps)",
                "",
                "Final return per seed in brackets (seed 0 first). Same evaluation as above (5 episodes every 10k",
                "steps). The rows run here are the configurations the shipped defaults come from; one-factor rows at",
                "300k were not run for compute (a job took 19-31 min per core on this day's machine). The only",
                "one-factor evidence at 300k is the one-seed pilot quoted in the issue that started this study",
                "(HalfCheetah-v5, seed 0, code before the fixes, evaluation every 50k): paper's configuration 1286;",
                "sequence-start states refreshed 1338; AIS unclipped 1444; both 1299; VecNormalize 3530; both +",
                "VecNormalize 1342; + tuned PPO's policy settings 4885 (seed 1: 5116; Hopper-v5 seed 0: 410). The",
                "training-path fixes are measured one at a time at 100k below. The reading is in the README.",
                "",
                *factor_section(args.factors, HERE / "results" / "learning_300k"),
            ]
            if args.factors.exists()
            else []
        ),
        *_if_jobs(
            ABLATION_FOLDER,
            lambda: [
                "## IPM and training-path ablation with this code (Hopper-v5, 100k steps, paper's configuration)",
                "",
                "The kernel rows of the ablation below used a fixed bandwidth of 1, nearly flat on raw MuJoCo",
                "observations; rerun here with the median-heuristic bandwidth (the default now), next to MMD energy,",
                "and with the two training-path fixes undone one at a time (stored sequence-start states; AIS",
                "gradients clipped at 0.5 as before).",
                "",
                *ablation_section(ABLATION_FOLDER),
            ],
        ),
        "## Ablations and variants (AISPPO's shipped and paper's configurations repeated for reference)",
        "",
        *variant_table,
        "",
        *variant_figures,
        "",
        "## Commands (one per job)",
        "",
        *command_lines(commands),
        "",
    ]
    args.output.write_text("\n".join(text))
    print("\n".join(table))
    print(f"wrote {args.output} and {args.figures}/")


if __name__ == "__main__":
    main()

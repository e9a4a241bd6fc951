"""Markdown tables and command lists of job files."""

import re
import shlex
import textwrap
from collections.abc import Iterable

import numpy as np

from .aggregates import LAST, final_returns, late_return
from .field_statistics import iqm
from .records import LABELS


def final_table(env: str, by_algo: dict[str, list[dict]]) -> list[str]:
    """
    Markdown rows of the learning table: per algorithm the final return (median, IQR, IQM over seeds) and, less noisy than one
    evaluation, the median over seeds of the mean of the last ``LAST`` evaluations.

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
        # One score per run (Agarwal et al.); no interval per task: over 3 seeds it says little, and rliable's bootstrap of
        # every block's rows took a minute of each report. The aggregates over tasks carry the intervals.
        row_iqm = iqm(finals.reshape(-1, 1))
        q1, q3 = np.percentile(finals, [25, 75])
        # Episode lengths at the last evaluation (recorded by the runner since they were added; older files lack them).
        lengths = [np.mean(r["episode_lengths"][-1]) for r in records if "episode_lengths" in r]
        length = f"{np.median(lengths):.0f}" if len(lengths) == len(records) else "not recorded"
        rows.append(
            f"| {env} | {LABELS[algo]} | {len(records)} | {np.median(finals):.1f} | {q1:.1f} – {q3:.1f} | "
            f"{row_iqm:.1f} | {np.median([late_return(r) for r in records]):.1f} | {length} | "
            f"{records[0]['budget']} |"
        )
    return rows


def final_table_header() -> list[str]:
    """The header of ``final_table``'s rows."""
    return [
        "| env | algorithm | seeds | final return, median | IQR | IQM over seeds (rliable) "
        f"| mean of the last {LAST} evaluations, median | episode length, median | budget (steps) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]


def display_command(record: dict) -> str:
    """
    The job's command as a reader runs it from the repository root (at the job's commit): ``python -m ...``, config
    files relative to the root (older jobs recorded the snapshot directory they ran from), a fresh log folder,
    ``-params`` quoted.
    """
    command = re.sub(r"--conf-file \S*?/(sb3_ais|benchmarks)/hyperparams/", r"--conf-file \1/hyperparams/", record["command"])
    if command.startswith("-m "):
        command = "python " + command
    # The job's log folder was a temporary one: recorded as a placeholder, shown as a shell that makes one.
    command = command.replace(" -f <tmp> ", ' -f "$(mktemp -d)" ')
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
    lines = (
        f"- `{display_command(r)}` (commit {r.get('commit', '?')}"
        + (" with uncommitted changes" if r.get("uncommitted_changes") else "")
        + f", {r['wall_seconds']:.0f} s)"
        for r in records
    )
    return list(dict.fromkeys(lines))


def _shell_word(text: str) -> str:
    # Double quotes read better than shlex's '"'"' around Python strings in single quotes; both are what bash needs.
    if shlex.quote(text) == text or "'" not in text:
        return shlex.quote(text)
    if not any(c in text for c in '"$`\\!'):
        return f'"{text}"'
    return shlex.quote(text)


def configuration_table(
    records: dict[str, dict[str, list[dict]]],
    labels: dict[str, str],
    references: tuple[str, ...] = (),
    digits: int | None = None,
) -> list[str]:
    """
    One row per configuration (in the order of ``labels``), per env the median (IQR) and each seed's final return,
    then the command of every job (except the ``references``, whose commands are listed with their own study).

    :param records: configuration -> env -> records (in seed order)
    :param labels: configuration -> what the table calls it, in table order
    :param references: configurations whose jobs are another study's
    :param digits: decimals of the returns (None: 2 on POPGym tasks, whose returns lie in [-1, 1], else 0)
    :return: Markdown lines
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
            places = (2 if env.startswith("popgym-") else 0) if digits is None else digits
            seeds = ", ".join(f"{f:.{places}f}" for f in finals)
            cells.append(f"{np.median(finals):.{places}f} ({q1:.{places}f} – {q3:.{places}f}) [{seeds}]")
        lines.append(f"| `{name}`: {label} | " + " | ".join(cells) + " |")
    commands = command_lines(
        r
        for name in labels
        if name in records and name not in references
        for env in envs
        for r in sorted(records[name].get(env, []), key=lambda r: r["seed"])
    )
    return [*lines, "", "Commands:", "", *commands, ""]


def paragraph(text: str) -> list[str]:
    """Prose wrapped at 120 characters (words and inline code kept whole)."""
    return textwrap.wrap(text, width=120, break_long_words=False, break_on_hyphens=False)

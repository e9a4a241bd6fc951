"""
Time to result: evaluation returns against wall-clock seconds instead of environment steps, and what each row has
reached by the time another row's job ended. A job records its total wall time (training and evaluation); the time
of each evaluation is read off it in proportion to the steps done, which holds for jobs whose cost per step is even.
Wall times depend on the day (docs/findings.md), so a study that reads them runs its jobs side by side on one day.
"""

from pathlib import Path

import numpy as np
from matplotlib.ticker import NullFormatter

from .aggregates import Records
from .figures import panels, save
from .records import COLORS, label, legend_label


def elapsed_seconds(record: dict) -> np.ndarray:
    """:return: the wall seconds at each evaluation of a job (its wall time spread evenly over its steps)"""
    return np.asarray(record["timesteps"], dtype=float) * record["wall_seconds"] / record["budget"]


def best_by(record: dict, seconds: float) -> float:
    """:return: the best mean evaluation return a job had reached ``seconds`` after it started (NaN: none yet)"""
    reached = [np.mean(returns) for t, returns in zip(elapsed_seconds(record), record["returns"]) if t <= seconds]
    return float(max(reached)) if reached else float("nan")


def time_lines(
    records: Records, envs: list[str], rows: list[str], at: list[str], labels: dict[str, str] | None = None
) -> list[str]:
    """
    Per task, each row's best mean evaluation return (median over seeds) by the median wall time of each ``at``
    row's jobs, beside its best over its whole budget and its median wall time.

    :param records: row -> env -> finished runs
    :param envs: the tasks
    :param rows: the rows, in table order
    :param at: the rows whose jobs' end times are the moments read
    :param labels: the study's own row labels (``label``)
    """
    lines = [
        "Best mean evaluation return (median over seeds) by the time the jobs of "
        + ", ".join(f"`{name}`" for name in at)
        + " ended (their median wall time), and over the whole budget:",
        "",
        "| task | row | median wall (s) | " + " | ".join(f"by `{name}`'s end" for name in at) + " | whole budget |",
        "|---|---|---|" + "---|" * (len(at) + 1),
    ]
    for env in envs:
        ends = {
            name: float(np.median([r["wall_seconds"] for r in records[name][env]]))
            for name in at
            if records.get(name, {}).get(env)
        }
        for row in rows:
            runs = records.get(row, {}).get(env)
            if not runs:
                continue
            by = [_reached([best_by(r, ends[name]) for r in runs], ends[name]) if name in ends else "—" for name in at]
            whole = np.median([best_by(r, float("inf")) for r in runs])
            wall = np.median([r["wall_seconds"] for r in runs])
            lines.append(f"| {env} | {label(row, labels)} | {wall:.0f} | " + " | ".join(by) + f" | {whole:.2f} |")
    return lines


def job_days_line(records: Records, envs: list[str], rows: list[str]) -> str:
    """
    The days (UTC, from each job's ``machine`` record) on which the figure's jobs ran: seconds compare across rows only
    between jobs run side by side, on one day.

    :param records: row -> env -> finished runs
    :param envs: the figure's tasks
    :param rows: the figure's rows
    :return: one sentence: each day and its number of jobs, and whether they all ran on one day
    """
    days: dict[str, int] = {}
    for row in rows:
        for env in envs:
            for record in records.get(row, {}).get(env, []):
                day = record.get("machine", {}).get("date", "unrecorded")
                days[day] = days.get(day, 0) + 1
    listed = ", ".join(f"{day} ({count} job{'' if count == 1 else 's'})" for day, count in sorted(days.items()))
    if "unrecorded" in days:
        verdict = "not every job recorded its day"
    else:
        verdict = "all on one day" if len(days) == 1 else "not side by side on one day: compare seconds with care"
    return f"The figure's jobs ran on {listed}: {verdict}."


def _reached(values: list[float], seconds: float) -> str:
    # Median over the seeds that had evaluated by then.
    done = [v for v in values if not np.isnan(v)]
    return f"{np.median(done):.2f} ({seconds:.0f} s)" if done else f"no evaluation yet ({seconds:.0f} s)"


def time_figure(records: Records, envs: list[str], rows: list[str], path: Path, labels: dict[str, str] | None = None) -> None:
    """
    One panel per task: each row's median evaluation return over seeds against the median wall seconds of its
    evaluations (the rows' jobs ran side by side).

    :param records: row -> env -> finished runs
    :param envs: the tasks, one panel each
    :param rows: the rows, in legend order
    :param path: the PNG to write
    :param labels: the study's own row labels (``label``)
    """
    figure, axes = panels(len(envs), min(len(envs), 2))
    for ax, env in zip(axes.flat, envs):
        for row in rows:
            runs = records.get(row, {}).get(env)
            if not runs:
                continue
            length = min(len(r["timesteps"]) for r in runs)
            seconds = np.median([elapsed_seconds(r)[:length] for r in runs], axis=0)
            curves = np.median([np.mean(r["returns"][:length], axis=1) for r in runs], axis=0)
            ax.plot(seconds, curves, color=COLORS.get(row), label=legend_label(row, len(runs), labels))
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())  # labelled minor ticks overlap on a span under a decade
        ax.set_title(env)
        ax.set_xlabel("wall-clock seconds (log scale)")
        ax.set_ylabel("evaluation return")
        ax.legend(fontsize=7)
    save(figure, path)

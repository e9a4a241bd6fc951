"""
Learning-curve figures and tables from the job files of ``benchmarks/learning.py``: ``benchmarks/RESULTS.md`` and
``benchmarks/figures/``.

The main table has one block per (env, budget) of the learning studies (``benchmarks/results/learning/`` at 100k
steps, ``benchmarks/results/learning_300k/`` at 300k): the final evaluation return per algorithm (median, IQR and
interquartile mean over seeds: one score per run, as Agarwal et al., "Deep RL at the edge of the statistical
precipice", NeurIPS 2021, take it), one PNG per block (median over seeds with the IQR shaded, like the paper's
figures) and an overview figure with every env at its largest budget. Then one section per study declared in
``benchmarks/studies/`` (its rule and outcome, its rows on its tasks; aggregates over tasks with rliable's
stratified-bootstrap intervals where a study declares them), the variants and the command of every job.
The code is in ``benchmarks/reporting/``, one module per part.

    python benchmarks/report.py
    python benchmarks/report.py --readme README.md   # make report: also the README's parts between their markers
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reporting.assemble import main

if __name__ == "__main__":
    main()

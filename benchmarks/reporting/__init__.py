"""
The pieces of ``benchmarks/report.py``, by what they report: ``aggregates`` (the statistics), ``records`` (reading
job files and the declared studies' rows), ``tables`` and ``figures`` (Markdown and PNG), ``learning`` (the main
table and the MuJoCo win/loss lines), ``memory`` (the POPGym sections), ``sections`` (one section per declared study,
from its declaration) and ``assemble`` (RESULTS.md).
"""

"""
The pieces of ``benchmarks/report.py``, by what they report: ``aggregates`` (the statistics), ``records`` (reading
job files and the declared studies' rows), ``tables`` and ``figures`` (Markdown and PNG), ``main_table`` (the main
table and the MuJoCo win/loss lines), ``memory`` (the POPGym sections), ``rules`` (declared rules computed from the
results), ``time_to_result`` (return against wall-clock time), ``sections`` (one section per declared study, from its
declaration) and ``assemble`` (RESULTS.md).
"""

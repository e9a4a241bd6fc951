"""
The pieces of ``benchmarks/report.py``, by what they report: ``aggregates`` (the scores of one run), ``metrics``
(the memory tables' scores and which MMER a study reports), ``field_statistics`` (rliable's IQM, probability of
improvement, performance profiles), ``records`` (reading job files and the declared studies' rows), ``tables`` and
``figures`` (Markdown and PNG), ``main_table`` (the main table and the MuJoCo win/loss lines), ``study_section`` (one
section per declared study: a renderer per ``report:`` key), whose renderers live in ``rules`` (selection rounds,
pairs, declared rule checks), ``readings`` (per-task readings, stand-still tasks), ``aggregate`` (the normalised
aggregate over tasks), ``popgym`` (the POPGym tables) and ``time_to_result``; ``baselines`` (policies that learn
nothing), ``memory`` (the memory study's own section and reruns), ``readme`` and ``markers`` (the README's generated
parts, written between their markers) and ``assemble`` (RESULTS.md).
"""

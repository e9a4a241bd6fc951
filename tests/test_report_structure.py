"""The report's structure: the writer of the README's marked parts and the renderer registry of ``report:`` keys."""

from dataclasses import replace

import pytest

from tests.helpers import reporting_module


def test_the_marker_writer_replaces_only_what_lies_between_the_markers_and_keeps_their_layout():
    markers = reporting_module("markers")
    text = (
        "Intro. <!-- begin: count -->3 of 9<!-- end: count --> jobs.\n\n"
        "<!-- begin: table -->\n| old |\n|---|\n<!-- end: table -->\n"
        "- a\n  <!-- begin: bullet -->\n- old\n  <!-- end: bullet -->\n- b\n"
    )
    new = markers.write_between_markers(text, {"count": "9 of 9", "table": "| new |\n|---|\n| 1 |", "bullet": "- new"})
    # Inline, between marker lines, or indented inside a list: the whitespace around the content is the file's.
    assert new == (
        "Intro. <!-- begin: count -->9 of 9<!-- end: count --> jobs.\n\n"
        "<!-- begin: table -->\n| new |\n|---|\n| 1 |\n<!-- end: table -->\n"
        "- a\n  <!-- begin: bullet -->\n- new\n  <!-- end: bullet -->\n- b\n"
    )
    assert markers.write_between_markers(new, {"count": "3 of 9", "table": "| old |\n|---|", "bullet": "- old"}) == text
    # Freshly inserted markers with nothing between them take the content inline.
    empty = "a<!-- begin: x --><!-- end: x -->b"
    assert markers.write_between_markers(empty, {"x": "1"}) == "a<!-- begin: x -->1<!-- end: x -->b"


@pytest.mark.parametrize(
    "text, error",
    [
        ("<!-- begin: table -->\n| t |\n", "the marker '<!-- end: table -->' is missing"),
        ("| t |\n<!-- end: table -->", "the marker '<!-- begin: table -->' is missing"),
        ("<!-- begin: table -->a<!-- end: table --><!-- begin: table -->b<!-- end: table -->", "appears 2 times"),
        ("<!-- end: table -->a<!-- begin: table -->", "'<!-- end: table -->' comes before '<!-- begin: table -->'"),
        ("<!-- begin: table -->a<!-- end: table --><!-- begin: tabel -->b<!-- end: tabel -->", r"markers of \['tabel'\]"),
    ],
)
def test_a_missing_doubled_misordered_or_unknown_marker_is_an_error_naming_it(text, error):
    markers = reporting_module("markers")
    with pytest.raises(markers.MarkerError, match=error) as raised:
        markers.write_between_markers(text, {"table": "| new |"}, where="README.md")
    assert str(raised.value).startswith("README.md")


def test_an_unknown_report_key_is_an_error_naming_the_key_the_study_and_the_known_keys():
    records, study_section = reporting_module("records"), reporting_module("study_section")
    study = records.STUDIES["mujoco_fresh"]
    study_section.check_report_keys(study)  # every committed declaration's keys are known
    misspelt = replace(study, report={**study.report, "aggregates": {}})
    error = r"study mujoco_fresh: unknown report key\(s\) 'aggregates' \(known: rounds, "
    with pytest.raises(ValueError, match=error) as raised:
        study_section.study_section(misspelt)
    assert "readings" in str(raised.value) and "readme_table" in str(raised.value)  # renderers and settings alike


def test_every_report_key_the_declarations_may_use_has_a_renderer_or_a_reader():
    # studies.py refuses unknown keys when it loads a declaration; the report's registry must know the same keys.
    records, study_section = reporting_module("records"), reporting_module("study_section")
    from studies import REPORT_KEYS

    assert set(study_section.RENDERERS) | set(study_section.SETTINGS) == set(REPORT_KEYS)
    assert not set(study_section.RENDERERS) & set(study_section.SETTINGS)
    for study in records.STUDIES.values():
        study_section.check_report_keys(study)


def test_each_renderer_is_called_for_its_key_in_the_registrys_order(monkeypatch):
    records, study_section = reporting_module("records"), reporting_module("study_section")
    study = records.STUDIES["mujoco_fresh"]  # aggregate, stand_still, readings, curves (and settings)
    called = []
    for key in study_section.RENDERERS:
        monkeypatch.setitem(study_section.RENDERERS, key, lambda section, key=key: called.append(key) or [f"<{key}>", ""])
    text = "\n".join(study_section.study_section(study))
    assert called == ["aggregate", "stand_still", "readings", "curves"]
    assert text.index("<aggregate>") < text.index("<stand_still>") < text.index("<readings>") < text.index("| configuration |")


def test_every_benchmark_module_is_at_most_400_lines():
    # Issue 51: a module a reader can hold in mind.
    from pathlib import Path

    benchmarks = Path(__file__).resolve().parents[1] / "benchmarks"
    lengths = {str(p.relative_to(benchmarks)): len(p.read_text().splitlines()) for p in benchmarks.rglob("*.py")}
    assert {name: n for name, n in lengths.items() if n > 400} == {}

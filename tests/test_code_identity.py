"""A study row runs one code: the fingerprint of its declared paths, and the runner's refusal to mix codes."""

import json
from pathlib import Path

import pytest

from tests.helpers import benchmark_script, fake_result

ROOT = Path(__file__).resolve().parents[1]


def _study(tmp_path, code: str) -> str:
    return (
        f"kind: study\ndescription: d\nresults: {tmp_path / 'results'}\nseeds: [0]\nbudget: 3000\neval_freq: 1000\n"
        f"eval_episodes: 2\ntasks:\n  Fake-v0:\nrows:\n  ppo: {{config: ppo}}\ncode:\n{code}"
    )


def test_fingerprint_follows_the_row_paths_content_and_the_library_versions():
    code_identity = benchmark_script("code_identity")
    versions = code_identity.library_versions()
    one = code_identity.fingerprint(["benchmarks/hyperparams/ppo.yml"], versions)
    assert one == code_identity.fingerprint(["benchmarks/hyperparams/ppo.yml"], versions)
    assert one != code_identity.fingerprint(["benchmarks/hyperparams/ppo_lstm.yml"], versions)
    assert one != code_identity.fingerprint(["benchmarks/hyperparams/ppo.yml"], {**versions, "torch": "0.0"})
    with pytest.raises(ValueError, match="hold no tracked file"):
        code_identity.fingerprint(["no/such/path"], versions)


def test_the_runner_refuses_a_job_of_a_row_whose_recorded_jobs_ran_other_code(tmp_path, monkeypatch):
    learning = benchmark_script("learning")
    (tmp_path / "s.yml").write_text(_study(tmp_path, "  ppo: [benchmarks/hyperparams/ppo.yml]\n"))
    study = learning.load_study(tmp_path / "s.yml")
    monkeypatch.setattr(learning, "load_studies", lambda: {"s": study})
    args = learning.build_parser().parse_args(["--study", "s", "--seeds", "0", "1"])
    (job,) = learning.study_todo(args, set())
    assert job[-1] == (("benchmarks/hyperparams/ppo.yml",), False)
    # A finished seed-0 job that recorded this code: seed 1 may join it (here: seed 0 is the only declared seed, so
    # the todo list is empty, and the check passes).
    current = learning.fingerprint(["benchmarks/hyperparams/ppo.yml"], learning.library_versions())
    fake_result(tmp_path / "results", "ppo", 0, 1.0)
    path = tmp_path / "results" / "ppo__Fake-v0__0.json"
    record = json.loads(path.read_text())
    path.write_text(json.dumps({**record, "code_fingerprint": current}))
    assert learning.study_todo(args, set()) == []
    # The same file with another code's fingerprint: refused, naming the row and the file, unless allowed.
    path.write_text(json.dumps({**record, "code_fingerprint": "0123456789abcdef"}))
    with pytest.raises(SystemExit, match=r"row ppo: 1 recorded job\(s\) \(ppo__Fake-v0__0.json\) ran other code"):
        learning.study_todo(args, set())
    allowed = learning.build_parser().parse_args(["--study", "s", "--allow-code-change", "ppo"])
    assert learning.study_todo(allowed, set()) == []
    # Only for the rows named: a row the study does not have is refused.
    other = learning.build_parser().parse_args(["--study", "s", "--allow-code-change", "gru_ppo"])
    with pytest.raises(SystemExit, match=r"--allow-code-change names rows study s does not have: \['gru_ppo'\]"):
        learning.study_todo(other, set())
    # A finished job of this code: a new seed of the row joins it, and its job carries the row's paths.
    path.write_text(json.dumps({**record, "code_fingerprint": current}))
    (tmp_path / "s.yml").write_text(
        _study(tmp_path, "  ppo: [benchmarks/hyperparams/ppo.yml]\n").replace("seeds: [0]", "seeds: [0, 1]")
    )
    monkeypatch.setattr(learning, "load_studies", lambda: {"s": learning.load_study(tmp_path / "s.yml")})
    (job,) = learning.study_todo(learning.build_parser().parse_args(["--study", "s"]), set())
    assert job[2] == 1 and job[-1] == (("benchmarks/hyperparams/ppo.yml",), False)


def test_a_study_code_declaration_names_its_rows_and_lists_paths(tmp_path):
    studies = benchmark_script("studies")
    (tmp_path / "s.yml").write_text(_study(tmp_path, "  gru_ppo: [sb3_ais]\n"))
    with pytest.raises(ValueError, match=r"code names rows the study does not have: \['gru_ppo'\]"):
        studies.load_study(tmp_path / "s.yml")
    (tmp_path / "s.yml").write_text(_study(tmp_path, "  ppo: []\n"))
    with pytest.raises(ValueError, match="non-empty list of repository paths"):
        studies.load_study(tmp_path / "s.yml")
    # Once a study declares code, every row has paths (its own or the default): none escapes the rule.
    two_rows = _study(tmp_path, "  ppo: [sb3_ais]\n").replace(
        "  ppo: {config: ppo}\n", "  ppo: {config: ppo}\n  gru_ppo: {config: gru_ppo}\n"
    )
    (tmp_path / "s.yml").write_text(two_rows)
    with pytest.raises(ValueError, match=r"code declares no paths for rows \['gru_ppo'\]"):
        studies.load_study(tmp_path / "s.yml")


def test_the_partially_observed_tables_ant_ppo_rows_are_the_fresh_tables_ppo_on_aisppos_settings():
    # The same words in two tables must be the same configuration: pomdp_test_300k states its overrides inline (its
    # code rule then need not name variants.py), the fresh MuJoCo table's row is the ppo_ais_settings variant.
    variants = benchmark_script("variants")
    study = variants.load_study(ROOT / "benchmarks" / "studies" / "pomdp_test_300k.yml")
    zoo_algo, fresh = variants.VARIANTS["ppo_ais_settings"]
    assert zoo_algo == study.row("ppo_on_ais_settings").config == "ppo"
    assert list(study.row("ppo_on_ais_settings").overrides) == fresh["Ant-v5"]
    assert list(study.row("ppo_on_ais_settings_frame_stack_4").overrides) == ["frame_stack:4", *fresh["Ant-v5"]]

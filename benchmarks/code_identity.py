"""
The code a study row runs, as one fingerprint, so that a table's rows can be shown to have run the same code.

A study declares ``code:`` (docs/benchmarks.md): per row (or ``default``) the repository paths whose content decides
that row's numbers (a PPO row does not depend on the AIS update, so its paths leave it out). A job records the
fingerprint of its row's paths, taken from the commit it ran (git's blob hashes, so a checkout anywhere gives the same
value), with the versions of the libraries it trains with. The runner refuses to add a job to a row whose recorded
jobs have another fingerprint, unless told for that row (``--allow-code-change ROW``, which the job then records).
"""

import hashlib
import importlib.metadata
import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# The libraries whose code a job trains with: another version of any of them is other code.
LIBRARIES = ("torch", "stable_baselines3", "sb3_contrib", "rl_zoo3", "gymnasium", "numpy", "popgym")


def _git(*args: str) -> str:
    result = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True)
    return result.stdout


def library_versions() -> dict[str, str | None]:
    """:return: the installed version of each of ``LIBRARIES`` (None where it is not installed)"""
    versions: dict[str, str | None] = {}
    for package in LIBRARIES:
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            versions[package] = None
    return versions


def tracked_blobs(paths: list[str], commit: str = "HEAD") -> dict[str, str]:
    """
    The git blob hash of every file under ``paths`` at ``commit``.

    :param paths: repository paths (files or folders)
    :param commit: the commit to read
    :return: file path -> blob hash
    """
    missing = [path for path in paths if not _git("ls-tree", "-r", "--name-only", commit, "--", path).strip()]
    if missing:
        raise ValueError(f"code paths {missing} hold no tracked file at {commit}: a row's code paths must exist")
    lines = _git("ls-tree", "-r", commit, "--", *paths).splitlines()
    # "<mode> blob <hash>\t<path>"
    return {line.split("\t", 1)[1]: line.split()[2] for line in lines}


def uncommitted_paths(paths: list[str]) -> list[str]:
    """:return: the tracked files under ``paths`` whose working copy differs from HEAD"""
    return [line for line in _git("diff", "--name-only", "HEAD", "--", *paths).splitlines() if line]


def fingerprint(paths: list[str], versions: dict[str, str | None], commit: str = "HEAD") -> str:
    """
    One hash of a row's code: the blobs under its paths at ``commit`` and the library versions.

    :param paths: the row's declared code paths
    :param versions: library -> version
    :param commit: the commit whose files count
    :return: a 16-character hex digest
    """
    content = json.dumps({"files": tracked_blobs(sorted(paths), commit), "libraries": versions}, sort_keys=True)
    return hashlib.sha256(content.encode()).hexdigest()[:16]


def code_paths(code: dict[str, list[str]], row: str) -> list[str] | None:
    """:return: the row's declared code paths (its own, else ``default``), None where the study declares none"""
    return code.get(row, code.get("default"))


def check_row_code(row: str, paths: list[str], current: str, recorded: dict[str, str], allow_change: bool) -> None:
    """
    Refuse to add a job of ``row`` whose code differs from the code its recorded jobs ran.

    :param row: the row's name
    :param paths: its declared code paths (named in the error)
    :param current: the fingerprint of the code that would run now
    :param recorded: job file name -> the fingerprint it recorded (None: it recorded none)
    :param allow_change: add the job anyway (the job records that it was allowed)
    """
    other = {name: value for name, value in recorded.items() if value != current}
    if other and not allow_change:
        names = ", ".join(sorted(other)[:4]) + (" ..." if len(other) > 4 else "")
        raise SystemExit(
            f"row {row}: {len(other)} recorded job(s) ({names}) ran other code under {paths} (fingerprints "
            f"{sorted({str(v) for v in other.values()})}, now {current}): a table's rows run one code. Run the row at "
            f"the recorded jobs' commit, or pass --allow-code-change {row} once a rerun shows both codes give the same numbers"
        )

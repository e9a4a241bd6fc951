"""The package's declared dependencies cover what ``import sb3_ais`` needs."""

import ast
import re
import sys
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _normalise(name: str) -> str:
    # PEP 503: case, '-', '_' and '.' do not distinguish distribution names.
    return re.sub(r"[-_.]+", "-", name).lower()


def _core_dependencies() -> set[str]:
    tomllib = pytest.importorskip("tomllib")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return {_normalise(re.split(r"[<>=!~;\[ ]", requirement, maxsplit=1)[0]) for requirement in project["dependencies"]}


def _module_level_imports(path: Path) -> set[str]:
    # Imports inside functions or try blocks are optional (extras such as rl_zoo3 or popgym); module-level ones run
    # on import.
    names = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return {name for name in names if name not in sys.stdlib_module_names and name != "sb3_ais"}


def test_module_level_imports_are_core_dependencies():
    dependencies = _core_dependencies()
    distributions = packages_distributions()
    missing = {}
    for path in sorted((ROOT / "sb3_ais").rglob("*.py")):
        for module in _module_level_imports(path):
            providers = {_normalise(name) for name in distributions.get(module, [module])}
            if not providers & dependencies:
                missing.setdefault(module, []).append(str(path.relative_to(ROOT)))
    assert not missing, f"imported at module level but not in pyproject.toml's dependencies: {missing}"

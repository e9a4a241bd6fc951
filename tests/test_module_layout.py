"""The package's layout: no import cycle between its modules, and no module that outgrows one reader's sitting."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "sb3_ais"
LONGEST_MODULE = 500  # lines (issue 51)


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports() -> dict[str, set[str]]:
    """Every sb3_ais module -> the sb3_ais modules it imports anywhere in it (function-level imports too)."""
    modules = {_module_name(path): path for path in PACKAGE.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        imported = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                imported |= {alias.name for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                # "from package import submodule" imports the submodule; "from module import name" the module.
                submodules = {f"{node.module}.{alias.name}" for alias in node.names} & modules.keys()
                imported |= submodules or {node.module}
        graph[name] = {module for module in imported if module in modules and module != name}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, str] = {}
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node], found = "open", None
        path.append(node)
        for child in sorted(graph[node]):
            if state.get(child) == "open":
                return [*path[path.index(child) :], child]
            if child not in state and (found := visit(child)):
                return found
        state[node] = "done"
        path.pop()
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_no_modules_import_each_other():
    graph = _imports()
    assert "sb3_ais.zoo" in graph["sb3_ais.zoo.__main__"] or graph["sb3_ais.zoo"]  # the graph sees imports
    assert "sb3_ais.zoo" not in graph["sb3_ais.hyperparams"]  # the zoo depends on the hyperparameters, not back
    assert _cycle(graph) is None, _cycle(graph)


def test_the_cycle_check_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_no_module_is_longer_than_one_sitting():
    lengths = {path.relative_to(PACKAGE.parent): len(path.read_text().splitlines()) for path in PACKAGE.rglob("*.py")}
    assert max(lengths.values()) <= LONGEST_MODULE, sorted(lengths.items(), key=lambda item: -item[1])[:3]

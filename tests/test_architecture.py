"""The import layers of docs/architecture.md hold: no import from a lower layer to a higher one,
and no import circle, counting the imports inside functions too."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("hexapod_env", "baselines", "eval", "train")


def _layer(module: str) -> int:
    """1 package (hexapod_env, baselines), 2 evaluation, 3 training, 4 studies."""
    if module.startswith("hexapod_env.eval.studies"):
        return 4
    if module.startswith("hexapod_env.train"):
        return 3
    if module.startswith("hexapod_env.eval"):
        return 2
    return 1


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    if parts[0] != "hexapod_env":  # the tool folders install under hexapod_env (package-dir)
        parts = ["hexapod_env", *parts]
    return ".".join(parts)


def _imports() -> dict[str, set[str]]:
    """Project module -> the project modules it imports (anywhere in the file)."""
    modules = {
        _module_name(p): p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))
    }
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        found = set()
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*anchor, base] if base else anchor)
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            else:
                continue
            for target in targets:
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target and target != name:
                    found.add(target)
        graph[name] = found
    return graph


def test_no_import_runs_from_a_lower_layer_to_a_higher_one():
    upward = [
        f"{a} ({_layer(a)}) -> {b} ({_layer(b)})"
        for a, targets in _imports().items()
        for b in sorted(targets)
        if _layer(b) > _layer(a)
    ]
    assert not upward, upward


def test_the_package_never_imports_the_policies_and_the_policies_not_the_evaluation():
    graph = _imports()
    env_to_baselines = [
        f"{a} -> {b}"
        for a, targets in graph.items()
        if _layer(a) == 1 and not a.startswith("hexapod_env.baselines")
        for b in targets
        if b.startswith("hexapod_env.baselines")
    ]
    assert not env_to_baselines


def test_no_import_circle():
    graph = _imports()
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    circles = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                circles.append(" -> ".join([*stack[stack.index(nxt) :], nxt]))
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    assert not circles, circles


def test_the_graph_is_read():
    """The reader finds the imports it should (a broken reader would pass the tests above)."""
    graph = _imports()
    assert "hexapod_env.eval.metrics" in graph["hexapod_env.eval.evaluate"]
    assert "hexapod_env.train.sweep_file" in graph["hexapod_env.train.sweep"]
    assert "hexapod_env.eval.protocol" in graph["hexapod_env.eval.studies.law_study"]
    assert "hexapod_env.scenario" in graph["hexapod_env.envs.base"]

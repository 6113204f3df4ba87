"""The package's layers (docs/architecture.md): each folder imports only the folders below it,
and the module import graph has no cycle."""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "dualrotor_gym"

# What each room may import from the package (besides itself); cli and the package root sit
# on top and may import anything.
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "data": set(),
    "kernels": set(),
    "fe": {"errors"},
    "dynamics": {"errors", "fe", "kernels"},
    "analysis": {"errors", "fe", "kernels", "dynamics"},
    "plots": {"errors", "fe", "dynamics", "analysis"},
    "envs._kernels": {"kernels"},
    "envs": {"errors", "fe", "kernels", "dynamics", "analysis", "envs._kernels"},
    "model": {"fe", "dynamics", "analysis"},
}


def _room(module: str) -> str:
    """The layer of ``dualrotor_gym.<module>`` (``envs._kernels`` is a room of its own)."""
    parts = module.split(".")
    if parts[:2] == ["envs", "_kernels"]:
        return "envs._kernels"
    return parts[0]


@cache
def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = [p for p in rel.parts if p != "__init__"]
        out[".".join(parts)] = path
    return out


def _imports(path: Path, module_level: bool) -> set[str]:
    """The ``dualrotor_gym`` modules ``path`` imports (without the prefix); with
    ``module_level`` only those run at import time (not inside functions or TYPE_CHECKING)."""
    tree = ast.parse(path.read_text())
    nodes: list[ast.AST] = list(tree.body) if module_level else list(ast.walk(tree))
    found: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module.startswith("dualrotor_gym."):
                base = node.module.removeprefix("dualrotor_gym.")
                found.add(base)
                found.update(f"{base}.{a.name}" for a in node.names
                             if f"{base}.{a.name}" in _modules())
        elif isinstance(node, ast.Import):
            found.update(a.name.removeprefix("dualrotor_gym.") for a in node.names
                         if a.name.startswith("dualrotor_gym."))
    return found


@pytest.mark.parametrize("module", sorted(m for m in _modules() if m and _room(m) in ALLOWED))
def test_layer_rule(module: str) -> None:
    room = _room(module)
    bad = {m for m in _imports(_modules()[module], module_level=False)
           if _room(m) != room and _room(m) not in ALLOWED[room]}
    assert not bad, f"{module} ({room}) imports {sorted(bad)}; allowed: {sorted(ALLOWED[room])}"


def test_no_import_cycle() -> None:
    mods = _modules()
    graph = {m: {i for i in _imports(p, module_level=True) if i in mods}
             for m, p in mods.items()}
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*stack, m, n]))
            if n not in state:
                visit(n, [*stack, m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])

"""The package's layers (docs/architecture.md): each folder imports only the folders below it,
and the module import graph has no cycle; the size standards of docs/architecture.md (modules
of ``dualrotor_gym`` and ``agents`` under ~400 lines, functions under ~80 lines of code, numba
kernels longer than that explaining why in a comment above them)."""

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
    "parallel": {"errors"},
    "fe": {"errors"},
    "dynamics": {"errors", "fe", "kernels"},
    "analysis": {"errors", "fe", "kernels", "dynamics", "parallel"},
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


# ---------------------------------------------------------------------- size standards
SIZED = (ROOT, ROOT.parent / "agents")
MAX_MODULE_LINES = 460  # "~400": the documented standard with its tolerance
MAX_FUNCTION_CODE_LINES = 80  # lines of a function without its docstring


def _sized_files() -> list[Path]:
    return sorted(p for root in SIZED for p in root.rglob("*.py"))


def _functions(path: Path) -> list[tuple[ast.FunctionDef | ast.AsyncFunctionDef, int, bool]]:
    """Each function of ``path`` with its lines of code (docstring excluded) and whether it
    is a numba kernel."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        n = (node.end_lineno or node.lineno) - node.lineno + 1
        first = node.body[0]
        if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
                and isinstance(first.value.value, str):
            n -= (first.end_lineno or first.lineno) - first.lineno + 1
        kernel = any("jit" in ast.unparse(d) for d in node.decorator_list)
        out.append((node, n, kernel))
    return out


def test_module_sizes() -> None:
    long = {str(p.relative_to(ROOT.parent)): n for p in _sized_files()
            if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES}
    assert not long, f"modules over {MAX_MODULE_LINES} lines (split them by topic): {long}"


def test_function_sizes() -> None:
    long, silent = [], []
    for path in _sized_files():
        lines = path.read_text().splitlines()
        for node, n, kernel in _functions(path):
            if n <= MAX_FUNCTION_CODE_LINES:
                continue
            where = f"{path.relative_to(ROOT.parent)}:{node.lineno} {node.name} ({n} lines)"
            if not kernel:
                long.append(where)
            else:  # the comment block right above the decorators says why it is whole
                top = min(d.lineno for d in node.decorator_list) - 2
                if top < 0 or not lines[top].lstrip().startswith("#"):
                    silent.append(where)
    assert not long, f"functions over {MAX_FUNCTION_CODE_LINES} lines of code: {long}"
    assert not silent, f"long numba kernels without a comment saying why: {silent}"

"""Load a script of ``experiments/`` as a module (the tests that check a script's functions,
or figures a script prints, import it this way: the scripts are not a package)."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]


def load_script(relpath: str, name: str) -> ModuleType:
    """The script at ``relpath`` (from the repository root) executed as a fresh module
    called ``name`` (not put in ``sys.modules``)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / relpath)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod

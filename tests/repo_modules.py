"""Files of the repository that are not importable packages (benchmarks/load_clients.py, the
malformed-scene corpus), loaded once by path and shared by every test module that needs them."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]


def import_by_path(name: str, path: Path) -> ModuleType:
    """The module in ``path``, registered as ``name`` (so its dataclasses resolve), loaded once."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def load_clients() -> ModuleType:
    """benchmarks/load_clients.py: the websocket client and the served-workbench process."""
    return import_by_path("load_clients", ROOT / "benchmarks" / "load_clients.py")

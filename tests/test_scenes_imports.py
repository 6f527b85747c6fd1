"""The scenes package's modules: no import circle among them; every name its __all__ lists exists."""

from __future__ import annotations

import ast
from pathlib import Path

import scenes
from scenes import io as scene_io


def _scenes_import_graph() -> dict[str, set[str]]:
    """Module → the scenes modules it imports anywhere (top level, in functions, under TYPE_CHECKING)."""
    root = Path(scenes.__file__).resolve().parent.parent
    modules = {}
    for path in (root / "scenes").rglob("*.py"):
        rel = path.relative_to(root).with_suffix("")
        modules[".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)] = path
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    target = sub if sub in modules else node.module
                    if target in modules:
                        graph[module].add(target)
            elif isinstance(node, ast.Import):
                graph[module] |= {a.name for a in node.names if a.name in modules}
    return graph


def test_no_import_circle_inside_scenes():
    """Not one, not dodged by an import inside a function: every scenes module's imports of other
    scenes modules form a graph without cycles."""
    graph = _scenes_import_graph()
    assert {"scenes.scene", "scenes.simulation", "scenes.survey.design", "scenes.showcases.damping"} <= set(graph)
    state: dict[str, int] = {}  # 1 on the path, 2 done

    def visit(module: str, path: list[str]) -> None:
        state[module] = 1
        for target in sorted(graph[module]):
            assert state.get(target) != 1, "import circle: " + " -> ".join(path[path.index(target):] + [target])
            if target not in state:
                visit(target, path + [target])
        state[module] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])


def test_scene_io_module_all_is_exported():
    for name in scene_io.__all__:
        assert hasattr(scene_io, name)
    for name in scenes.__all__:
        assert hasattr(scenes, name)

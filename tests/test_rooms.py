"""The room rules of DESIGN.md §1.

- The floors: ``core`` at the bottom, ``drivers`` and ``sim`` on it (sim may use the drivers' types), then
  ``skills``, ``trees`` and ``executive``; an import only goes down or stays in its room, and no module import
  cycle exists anywhere (imports inside functions count).
- Nothing on the runtime path (runner, trees, skills, drivers.client) imports pybullet or sim,
  neither directly nor through what it imports.
- No skill algorithm module imports py_trees, zenoh or the drivers: only ``behaviour.py``, the leaf base
  (``skills/base/``) and the robot actions (``skills/robot/``) may; no behaviour imports another behaviour.
- The foundation imports numpy-level libraries only.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROOMS = ("core", "drivers", "sim", "skills", "trees", "executive")
ALLOWED = {  # room -> the rooms it may import (besides itself)
    "core": set(),
    "drivers": {"core"},
    "sim": {"core", "drivers"},
    "skills": {"core", "drivers"},
    "trees": {"core", "skills"},
    "executive": {"core", "drivers", "sim", "skills", "trees"},
}
LEAF_SIDE = ("base", "robot")  # skills/ packages below or beside the behaviours that may use py_trees and drivers
RUNTIME_MODULES = ["executive.runner", "executive.config", "skills.base.leaf", "trees.regrasp",
                   "trees.idioms", "drivers.client"]


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{alias.name}" for alias in node.names)  # ``from pkg import module``
    return out


def _top(names: set[str]) -> set[str]:
    return {n.split(".")[0] for n in names}


def _room_files(room: str) -> list[Path]:
    return sorted(p for p in (ROOT / room).rglob("*.py") if ".venv" not in p.parts)


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _project_graph() -> dict[str, set[str]]:
    files = {_module(p): p for room in ROOMS for p in _room_files(room)}
    graph: dict[str, set[str]] = {}
    for name, path in files.items():
        graph[name] = {m for m in _imports(path) if m in files and m != name}
    return graph


def test_imports_only_go_down_the_floors() -> None:
    offenders = {}
    for room in ROOMS:
        for path in _room_files(room):
            bad = (_top(_imports(path)) & set(ROOMS)) - ALLOWED[room] - {room}
            if bad:
                offenders[str(path.relative_to(ROOT))] = sorted(bad)
    assert offenders == {}


def test_no_import_cycle() -> None:
    graph = _project_graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert cycles == []


def test_skill_algorithms_import_neither_py_trees_nor_zenoh_nor_drivers() -> None:
    offenders = {}
    for path in _room_files("skills"):
        rel = path.relative_to(ROOT)
        banned = {"pybullet", "sim", "executive", "trees"}
        if path.name != "behaviour.py" and rel.parts[1] not in LEAF_SIDE:
            banned |= {"py_trees", "zenoh", "drivers"}
        elif path.name == "behaviour.py" or rel.parts[1] == "robot":
            banned |= {"zenoh"}
        bad = _top(_imports(path)) & banned
        if bad:
            offenders[str(rel)] = sorted(bad)
    assert offenders == {}


def test_no_behaviour_imports_another_behaviour() -> None:
    offenders = {}
    for path in _room_files("skills"):
        mine = _module(path)
        others = {m for m in _imports(path) if m.startswith("skills.") and m.endswith(".behaviour") and m != mine}
        if others:
            offenders[str(path.relative_to(ROOT))] = sorted(others)
    assert offenders == {}


def test_foundation_imports_numpy_level_libraries_only() -> None:
    heavy = {"pinocchio", "py_trees", "zenoh", "pybullet", "torch", "open3d", "ompl", "ruckig", "fcl", "rclpy"}
    offenders = {}
    for path in _room_files("core"):
        bad = _top(_imports(path)) & heavy
        if bad:
            offenders[str(path.relative_to(ROOT))] = sorted(bad)
    assert offenders == {}


def test_runtime_path_never_imports_pybullet_directly() -> None:
    offenders = {}
    files = [*_room_files("skills"), *_room_files("trees"), *_room_files("core"), ROOT / "drivers" / "client.py",
             ROOT / "executive" / "runner.py"]
    for path in files:
        if path.is_file():
            bad = _top(_imports(path)) & {"pybullet", "pybullet_data", "sim"}
            if bad:
                offenders[str(path.relative_to(ROOT))] = sorted(bad)
    assert offenders == {}


def test_runtime_path_does_not_pull_in_pybullet_transitively() -> None:
    behaviours = [f"skills.{p.parent.name}.behaviour" for p in (ROOT / "skills").glob("*/behaviour.py")]
    modules = [m for m in RUNTIME_MODULES + behaviours
               if (ROOT / (m.replace(".", "/") + ".py")).is_file()]
    code = (
        "import importlib, sys\n"
        f"for m in {modules!r}: importlib.import_module(m)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('pybullet', 'sim'))\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == ""


def test_the_room_rules_see_the_rooms() -> None:
    """The checks above read real files: every room has modules and the graph has edges between rooms."""
    graph = _project_graph()
    assert all(_room_files(room) for room in ROOMS)
    assert any(m.startswith("skills.") and any(d.startswith("core.") for d in deps) for m, deps in graph.items())

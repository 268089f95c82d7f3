"""The room rules of DESIGN.md §1.

- Nothing on the runtime path (runner, trees, skills, drivers.client) imports pybullet or sim,
  neither directly nor through what it imports.
- No skill algorithm module imports py_trees or zenoh (only ``behaviour.py`` may use py_trees).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNTIME_MODULES = ["executive.runner", "executive.config", "executive.blackboard.skill", "trees.regrasp",
                   "trees.idioms", "drivers.client"]


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


def _top(names: set[str]) -> set[str]:
    return {n.split(".")[0] for n in names}


def _skill_files() -> list[Path]:
    return sorted(p for p in (ROOT / "skills").rglob("*.py") if ".venv" not in p.parts)


def test_skill_algorithms_import_neither_py_trees_nor_zenoh() -> None:
    offenders = {}
    for path in _skill_files():
        if path.name == "behaviour.py":
            continue
        bad = _top(_imports(path)) & {"py_trees", "zenoh", "pybullet", "sim", "executive", "trees", "drivers"}
        if bad:
            offenders[str(path.relative_to(ROOT))] = sorted(bad)
    assert offenders == {}


def test_runtime_path_never_imports_pybullet_directly() -> None:
    offenders = {}
    files = [*_skill_files(), *(ROOT / "trees").rglob("*.py"), ROOT / "drivers" / "client.py",
             ROOT / "executive" / "runner.py", *(ROOT / "executive" / "blackboard").rglob("*.py")]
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

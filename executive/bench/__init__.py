"""Benchmarks of ``regrasp bench <name>``: one module per benchmark, each with ``NAME``-less
``add_arguments(parser)`` and ``run(args) -> int`` (discovered by executive/commands/bench.py)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any


def emit(result: dict[str, Any], path: str | None) -> None:
    """Print a benchmark's JSON result and write it to ``path`` too (folders made) when given."""
    text = json.dumps(result, indent=2)
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(text + "\n")
    sys.stdout.write(text + "\n")

"""The instance splits of a category (DESIGN.md §4) and what each may be used for.

- ``train``: feeds the shape space, the perception network and every fitted prior.
- ``validation``: all tuning, parameter searches and traced debugging.
- ``test``: the held-out set of the paper's benchmark (``bench paper``, ``make demo``) only; nothing
  under ``config/`` is computed from it.

Committed instances live in ``config/categories/<category>/instances/<split>/<name>/``.
"""

from __future__ import annotations

SPLITS = ("train", "validation", "test")
HELD_OUT = "test"

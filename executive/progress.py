"""Progress of a run on the terminal (rich): which stage runs, retries, the result."""

from __future__ import annotations

import time
from typing import Any

import py_trees
from py_trees.common import Status
from rich.console import Console


class Progress:
    """Tick hook printing one line whenever the running leaf changes or a node fails."""

    def __init__(self, quiet: bool = False) -> None:
        self.console = Console(stderr=True, highlight=False)
        self.quiet = quiet
        self._t0 = time.perf_counter()
        self._tip: str | None = None
        self._failed: set[str] = set()

    def on_tick(self, tree: py_trees.trees.BehaviourTree) -> None:
        if self.quiet:
            return
        t = time.perf_counter() - self._t0
        tip = tree.root.tip()
        name = tip.name if tip is not None else None
        if name != self._tip and tip is not None and tip.status == Status.RUNNING:
            self.console.print(f"[dim]{t:7.2f} s[/dim]  [bold cyan]{name}[/bold cyan]")
        self._tip = name
        for node in tree.root.iterate():
            key = f"{node.name}:{id(node)}"
            if node.status == Status.FAILURE and key not in self._failed:
                self._failed.add(key)
                if not node.children:
                    self.console.print(f"[dim]{t:7.2f} s[/dim]  [red]{node.name} failed[/red]: {node.feedback_message}")
            elif node.status != Status.FAILURE:
                self._failed.discard(key)

    def finish(self, result: dict[str, Any]) -> None:
        if self.quiet:
            return
        color = "green" if result["outcome"] == "success" else "red"
        line = f"[bold {color}]{result['outcome']}[/bold {color}]"
        if result.get("functional_success") is not None:
            line += f"  functional={result['functional_success']}  grasp={result['grasp_success']}"
        if result.get("failure"):
            line += f"  cause={result['failure']['cause']} ({result['failure']['message']})"
        line += f"  pipeline {result['components']['complete_pipeline']:.2f} s"
        self.console.print(line)

"""The run record under ``runs/<time>/``: events, failure records and timings as JSONL, the
captured images, the result JSON and a PNG summary of what the pipeline saw and planned."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import py_trees

from core.failures import FailureRecord, jsonable


class RunRecorder:
    """Writes one run's record. Thread-safe: leaves save images from the worker pool.

    Args:
        root_dir: parent folder (``runs``); the record goes into ``root_dir/<time>-s<seed>/``.
        seed: the run's seed (part of the folder name).
    """

    def __init__(self, root_dir: str | Path = "runs", seed: int = 0) -> None:
        stamp = time.strftime("%Y%m%d-%H%M%S")
        self.dir = Path(root_dir) / f"{stamp}-s{seed}"
        n = 1
        while self.dir.exists():
            n += 1
            self.dir = Path(root_dir) / f"{stamp}-s{seed}-{n}"
        (self.dir / "images").mkdir(parents=True)
        self._lock = threading.Lock()
        self._t0 = time.perf_counter()
        self._status: dict[str, str] = {}
        self._events = (self.dir / "events.jsonl").open("a")
        self._seen_failures = 0

    def event(self, kind: str, **data: Any) -> None:
        """Append one event line ``{t, kind, ...}`` (t = seconds since the run started)."""
        line = json.dumps(jsonable({"t": round(time.perf_counter() - self._t0, 4), "kind": kind, **data}))
        with self._lock:
            self._events.write(line + "\n")
            self._events.flush()

    def on_tick(self, tree: py_trees.trees.BehaviourTree) -> None:
        """Tick hook: log status changes of every node and new failure records."""
        for node in tree.root.iterate():
            status = node.status.value
            if self._status.get(node.name) != status:
                self.event("status", node=node.name, status=status, feedback=node.feedback_message)
                self._status[node.name] = status
        try:
            failures = py_trees.blackboard.Blackboard.get("/failures") or []
        except KeyError:
            failures = []
        for record in failures[self._seen_failures:]:
            if isinstance(record, FailureRecord):
                self.event("failure", **record.to_json())
        self._seen_failures = len(failures)

    def save_image(self, name: str, rgb: np.ndarray | None = None, depth: np.ndarray | None = None,
                   K: np.ndarray | None = None, T_world_camera: np.ndarray | None = None) -> None:
        """Save a colour image and/or a depth image (as a false-colour PNG) under images/; a name used
        before (a retried stage) gets a ``_2``, ``_3``, ... suffix instead of replacing the earlier image.

        With ``K`` and ``T_world_camera`` the depth is also kept as measured, for re-running a skill offline:
        ``{name}_depth.npz`` holds ``depth_mm`` (uint16 millimetres, 0 = no reading), ``K`` (3, 3) and
        ``T_world_camera`` (4, 4, optical frame)."""
        from PIL import Image

        base, k = name, 1
        images = self.dir / "images"
        while (images / f"{name}_rgb.png").exists() or (images / f"{name}_depth.png").exists():
            k += 1
            name = f"{base}_{k}"
        if rgb is not None:
            Image.fromarray(np.asarray(rgb, dtype=np.uint8)).save(images / f"{name}_rgb.png")
        if depth is not None:
            d = np.nan_to_num(np.asarray(depth, dtype=float))
            valid = d > 0
            scaled = np.zeros(d.shape, dtype=np.uint8)
            if valid.any():
                lo, hi = float(d[valid].min()), float(d[valid].max())
                scaled[valid] = (255 * (1.0 - (d[valid] - lo) / max(hi - lo, 1e-6))).astype(np.uint8)
            Image.fromarray(scaled).save(images / f"{name}_depth.png")
            if K is not None and T_world_camera is not None:
                mm = np.clip(np.rint(d * 1000.0), 0, np.iinfo(np.uint16).max).astype(np.uint16)
                np.savez_compressed(images / f"{name}_depth.npz", depth_mm=mm, K=np.asarray(K, dtype=float),
                                    T_world_camera=np.asarray(T_world_camera, dtype=float))

    def write_json(self, name: str, data: Any) -> Path:
        path = self.dir / name
        path.write_text(json.dumps(jsonable(data), indent=1))
        return path

    def close(self) -> None:
        with self._lock:
            self._events.close()


WALL_TIME_KEYS = frozenset({"t", "seconds", "wall_s"})  # compute time: differs between runs of one seed


def without_wall_times(value: Any) -> Any:
    """``value`` (JSON data) without its compute times: the keys ``t``, ``seconds`` and ``wall_s`` at any depth."""
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if k not in WALL_TIME_KEYS}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


def run_events(path: str | Path) -> list[dict[str, Any]]:
    """The events of ``events.jsonl`` without their compute times (:func:`without_wall_times`): under the
    lockstep clock two runs of one seed give equal lists (robot times such as ``robot_t`` stay)."""
    return [without_wall_times(json.loads(line)) for line in Path(path).read_text().splitlines() if line.strip()]

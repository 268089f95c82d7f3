"""Ground-truth trace of a stand-in run, for debugging only (``regrasp sim --debug-trace FILE``).

Writes JSON lines: the object's true pose, its pose in the left gripper's and the right palm's
frames, what touches it (and with which robot links), which right-hand links touch left-hand links (fingers
that stop on the other hand instead of the object), every ``period_s`` of simulated time, and an ``event`` line for each
trajectory start and hand command. Optionally a third-person image at each hand command and trajectory start. The
trace only goes to a file: nothing of it reaches the driver's wire or the executive.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import pybullet as pb

from sim import evaluate as ev
from sim.object_loader import quat_from_matrix


def _pose_json(T: np.ndarray) -> dict[str, Any]:
    return {"p": [round(float(v), 4) for v in T[:3, 3]], "q": [round(v, 4) for v in quat_from_matrix(T[:3, :3])]}


class GroundTruthTrace:
    """Writes the stand-in's ground truth to ``path`` while the backend steps.

    Args:
        backend: the sim.backend.SimBackend to watch.
        path: JSONL file (its folder is created).
        period_s: simulated seconds between two pose lines.
        images: also save a third-person RGB image at each hand command and trajectory start (``<path stem>_NNN.png``).
    """

    def __init__(self, backend: Any, path: str | Path, period_s: float = 0.1, images: bool = False) -> None:
        self.backend = backend
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: TextIO = self.path.open("w")
        self.period_s = float(period_s)
        self.images = images
        self._next_s = 0.0
        self._n_images = 0

    def _write(self, line: dict[str, Any]) -> None:
        self._file.write(json.dumps(line) + "\n")
        self._file.flush()

    def _object_line(self) -> dict[str, Any] | None:
        b = self.backend
        if b.object is None:
            return None
        T = b.object.pose(b.world.client)
        cfg = b.config
        out: dict[str, Any] = {"t": round(b.world.time_s, 4), "object": _pose_json(T)}
        for name, frame in (("in_left_ee", "left_ee"), ("in_right_palm", "right_palm_center")):
            if frame in cfg.frames:
                T_link = b.robot.link_pose(cfg.frames[frame])
                out[name] = _pose_json(np.linalg.inv(T_link) @ T)
        rep = b.contacts()
        out["contacts"] = [k for k in ("left_hand", "right_hand", "left_arm", "right_arm", "table", "other") if rep[k]]
        out["links"] = rep["links"]
        out["hands_touch"] = ev.hands_touching(b.world.client, b.robot.body, b.robot.link_names)
        f = T[:3, :3] @ b.object.instance.functional_point + T[:3, 3]
        tip = b.robot.link_pose(cfg.frames["right_index_tip"])[:3, 3]
        palm = b.robot.link_pose(cfg.frames["right_palm_center"])[:3, 3]
        out["tip_mm"] = round(1000 * float(np.linalg.norm(tip - f)), 1)
        out["palm_mm"] = round(1000 * float(np.linalg.norm(palm - f)), 1)
        return out

    def after_substep(self) -> None:
        t = self.backend.world.time_s
        if t + 1e-9 < self._next_s:
            return
        self._next_s = t + self.period_s
        line = self._object_line()
        if line is not None:
            self._write(line)

    def event(self, kind: str, **data: Any) -> None:
        line: dict[str, Any] = {"t": round(self.backend.world.time_s, 4), "event": kind, **data}
        state = self._object_line()
        if state is not None:
            line["state"] = state
        if self.images and kind in ("hand", "trajectory", "evaluate"):
            line["image"] = self._image()
        self._write(line)

    def _image(self) -> str:
        """A third-person view from the robot's front right, above the table."""
        b = self.backend
        table = b.config.table
        target = [float(table.center_xyz[0]), float(table.center_xyz[1]), float(table.top_z) + 0.15]
        if b.object is not None:  # follow the object
            target = [float(v) for v in b.object.pose(b.world.client)[:3, 3]]
        view = pb.computeViewMatrix(cameraEyePosition=[target[0] + 0.45, target[1] - 0.45, target[2] + 0.3],
                                    cameraTargetPosition=target, cameraUpVector=[0, 0, 1])
        proj = pb.computeProjectionMatrixFOV(fov=50, aspect=4 / 3, nearVal=0.05, farVal=5.0)
        w, h, rgb, _, _ = pb.getCameraImage(640, 480, view, proj, renderer=pb.ER_TINY_RENDERER,
                                            physicsClientId=b.world.client)
        from PIL import Image

        self._n_images += 1
        name = f"{self.path.stem}_{self._n_images:03d}.png"
        Image.fromarray(np.asarray(rgb, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]).save(self.path.parent / name)
        return name

    def close(self) -> None:
        if not self._file.closed:
            self._file.close()


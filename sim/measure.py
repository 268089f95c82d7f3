"""Measure the stand-in: head-camera capture time and simulated seconds per wall second.

Run: ``.venv/bin/python -m sim.measure [--frames N] [--sim-seconds S] [--instance DIR]``.
The speed run has the robot tracking a left-arm trajectory with an object on the table
(a generated 0.2 kg cylinder unless ``--instance`` is given); prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from core.objects.instance import load_instance, write_instance
from core.trajectory import TrajectoryData
from sim.backend import SimBackend


def measure(frames: int, sim_seconds: float, instance: Path | None) -> dict[str, float]:
    """Capture ``frames`` frames and run ``sim_seconds`` of physics; returns the timings."""
    with tempfile.TemporaryDirectory() as tmp, SimBackend(seed=0) as b:
        if instance is None:
            mesh = trimesh.creation.cylinder(radius=0.03, height=0.2, sections=32)
            instance = write_instance(Path(tmp) / "cylinder", mesh, "spray_bottle", 0.2, np.zeros(3),
                                      np.array([1.0, 0.0, 0.0]))
        category = load_instance(instance, check_mesh=False).category
        b.reset_scene({"category": category, "instance": str(instance), "yaw_deg": 0.0, "seed": 0})
        b.capture("head")  # warm-up
        capture_s = []
        for _ in range(frames):
            t0 = time.perf_counter()
            b.capture("head")
            capture_s.append(time.perf_counter() - t0)
        names = b.config.groups["left_arm"]
        q0 = np.array([b.config.home[n] for n in names])
        times = np.linspace(0.5, sim_seconds, 10)
        wave = 0.3 * np.sin(np.linspace(0.0, 2 * np.pi, 10))[:, None] * np.ones(len(names))
        b.start_trajectory(TrajectoryData(names, times, q0 + wave))
        t_sim0, t0 = b.time_s(), time.perf_counter()
        while b.time_s() - t_sim0 < sim_seconds - 1e-9:
            b.step(0.02)  # 50 Hz, like the driver's state loop
            b.joint_state()
        wall = time.perf_counter() - t0
        return {"capture_s_median": float(np.median(capture_s)), "capture_s_mean": float(np.mean(capture_s)),
                "frames": frames, "width": b.config.camera.width, "height": b.config.camera.height,
                "sim_seconds": sim_seconds, "wall_seconds": wall, "sim_per_wall": sim_seconds / wall}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--sim-seconds", type=float, default=10.0)
    parser.add_argument("--instance", type=Path, default=None)
    args = parser.parse_args()
    print(json.dumps(measure(args.frames, args.sim_seconds, args.instance)))


if __name__ == "__main__":
    main()

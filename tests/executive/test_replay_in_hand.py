"""``python -m executive.replay_in_hand`` re-runs a recorded Refine on its kept capture and scores it against the
trace: a synthetic record (the canonical bottle rendered in the stand-in's camera, the leaf's expected
pose off by a few degrees) is measured back, and the correction bounds decide what Refine goes on with."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from core.objects.category import load_category
from executive.replay_in_hand import main, replay
from sim.backend import SimBackend
from skills.refine.params import InHandParams


def _pose_json(T: np.ndarray) -> dict[str, list[float]]:
    return {"p": T[:3, 3].tolist(), "q": Rotation.from_matrix(T[:3, :3]).as_quat().tolist()}


@pytest.fixture(scope="module")
def record(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A run record with one register and one refine estimate, its view capture, and a one-line trace."""
    root = tmp_path_factory.mktemp("replay")
    run, trace = root / "run", root / "trace.jsonl"
    (run / "images").mkdir(parents=True)
    cat = load_category("spray_bottle")
    T_true = np.eye(4)  # held in front of the head camera, away from the table and the arms
    T_true[:3, :3] = Rotation.from_euler("xyz", [90.0, 0.0, 20.0], degrees=True).as_matrix()
    T_true[:3, 3] = [0.55, 0.05, 1.15]
    with SimBackend(seed=0) as b:
        b.reset_scene({"category": "spray_bottle", "instance": str(cat.canonical_folder), "yaw_deg": 0.0, "seed": 0})
        b.object.set_pose(b.world.client, T_true)
        frame = b.capture(b.config.camera.name)
    depth_mm = np.rint(np.nan_to_num(frame.depth) * 1000.0).astype(np.uint16)
    np.savez_compressed(run / "images" / "view_00_depth.npz", depth_mm=depth_mm, K=frame.K,
                        T_world_camera=frame.T_world_camera)
    off = np.eye(4)
    off[:3, :3] = Rotation.from_euler("xyz", [4.0, -3.0, 2.0], degrees=True).as_matrix()
    off[:3, 3] = [0.004, -0.003, 0.002]
    expected = T_true @ off
    T_world_ee = np.eye(4)
    T_world_ee[:3, 3] = [0.55, 0.05, 1.5]  # the gripper's cuboid clear of the object's points
    f_world = T_true[:3, :3] @ cat.canonical().functional_point + T_true[:3, 3]
    events = [{"t": 1.0, "kind": "estimate", "stage": "register", "robot_t": 0.5, "scale": [1.0, 1.0, 1.0],
               "T_world_object": T_true.tolist(), "functional_point_world": f_world.tolist()},
              {"t": 2.0, "kind": "estimate", "stage": "refine", "robot_t": 3.0, "T_world_ee": T_world_ee.tolist(),
               "T_world_object_expected": expected.tolist(), "T_world_object_view": T_true.tolist()}]
    (run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events))
    trace.write_text(json.dumps({"t": 3.0, "object": _pose_json(T_true)}) + "\n")
    return run, trace


def test_the_recorded_view_is_measured_back_and_the_bounds_choose_what_goes_on(record: tuple[Path, Path]) -> None:
    run, trace = record
    (row,) = replay(run, trace, "spray_bottle", "train_07", InHandParams(min_correction_deg=0.0, min_correction_m=0.0))
    assert row["found"] and row["view"] == "view_00_depth.npz"
    assert 4.0 < row["expected_mm"] < 20.0  # the start is off by ~5 deg and ~5 mm
    assert row["measured_mm"] < 3.0, row  # the true shape: measured back to a few mm
    assert row["applied_mm"] == row["measured_mm"]  # no bounds: the measurement is applied
    bounds = InHandParams(min_correction_deg=45.0, min_correction_m=0.1)
    (kept,) = replay(run, trace, "spray_bottle", "train_07", bounds)
    assert kept["applied_mm"] == kept["expected_mm"]  # within the bounds: the expected pose stays


def test_bad_paths_exit_2(record: tuple[Path, Path], tmp_path: Path) -> None:
    run, trace = record
    for argv in (["--run", str(tmp_path), "--trace", str(trace)], ["--run", str(run), "--trace", str(tmp_path / "x")],
                 ["--run", str(run), "--trace", str(trace), "--instance", "purple"]):
        args = argv + ["--category", "spray_bottle"] + ([] if "--instance" in argv else ["--instance", "white"])
        with pytest.raises(SystemExit) as exc:
            main(args)
        assert exc.value.code == 2

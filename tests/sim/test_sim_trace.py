"""The stand-in's ground-truth debug trace: pose lines while it steps, event lines for commands."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from core.trajectory import TrajectoryData
from sim.backend import SimBackend
from skills.kinematics.ik import solve_ik


def test_debug_trace_writes_object_poses_and_command_events(tmp_path: Path) -> None:
    path = tmp_path / "trace" / "gt.jsonl"
    with SimBackend(seed=0, debug_trace=str(path)) as b:
        b.reset_scene({"category": "spray_bottle", "instance": "white", "yaw_deg": 0.0, "seed": 0})
        T_true = b.object.pose(b.world.client)  # type: ignore[union-attr]
        names = tuple(b.config.groups["left_arm"])
        q0 = b.robot.targets()[[b.robot.index_of(n) for n in names]]
        b.start_trajectory(TrajectoryData(names, np.array([0.5]), q0[None, :] + 0.05))
        b.command_hand("left", b.config.hand_preset("left", "closed"), b.config.hand_preset("left", "max_effort_nm"))
        b.step(1.0)
    lines = [json.loads(s) for s in path.read_text().splitlines()]
    events = [d for d in lines if "event" in d]
    poses = [d for d in lines if "event" not in d]
    assert [e["event"] for e in events] == ["trajectory", "hand"]
    assert events[1]["side"] == "left" and events[0]["groups"] == ["left"]
    assert len(poses) >= 9  # every 0.1 s of simulated time
    last = poses[-1]
    assert np.allclose(last["object"]["p"], T_true[:3, 3], atol=0.01)  # the object still lies where it was
    assert "table" in last["contacts"] and last["tip_mm"] > 100.0
    assert set(last) >= {"t", "object", "in_left_ee", "in_right_palm", "contacts", "tip_mm", "palm_mm"}


def test_debug_trace_names_hand_links_that_touch_each_other(tmp_path: Path) -> None:
    """The fingers of one hand can stop on the other hand instead of the object: the trace names such pairs."""
    from skills.kinematics.model import RobotModel

    path = tmp_path / "gt.jsonl"
    with SimBackend(seed=0, debug_trace=str(path)) as b:
        b.reset_scene({"category": "spray_bottle", "instance": "white", "yaw_deg": 0.0, "seed": 0})
        model = RobotModel.from_config(b.config)
        q0 = model.full_q(None)
        T_left, T_right = model.fk(q0, "left_ee"), model.fk(q0, "right_palm_center")
        mid = 0.5 * (T_left[:3, 3] + T_right[:3, 3])  # the tool frames 12 cm apart in front of the chest
        T_left[:3, 3], T_right[:3, 3] = mid + [0.0, 0.06, 0.0], mid - [0.0, 0.06, 0.0]
        ik_left = solve_ik(model, "left", T_left, q_full=q0, rng=np.random.default_rng(0))
        ik_right = solve_ik(model, "right", T_right, q_full=q0, rng=np.random.default_rng(0))
        assert ik_left.found and ik_right.found
        b.step(0.2)
        before = path.read_text().splitlines()
        apart = [json.loads(s) for s in before if '"event"' not in s][-1]
        q = dict(zip(model.arm_joint_names("left"), ik_left.q, strict=True))
        q.update(zip(model.arm_joint_names("right"), ik_right.q, strict=True))
        b.robot.reset(q)
        b.step(0.2)
    together = [json.loads(s) for s in path.read_text().splitlines()[len(before):]]
    assert apart["hands_touch"] == [] and apart["links"] == []  # the object lies on the table, hands at home
    pairs = [p.split("/") for line in together for p in line["hands_touch"]]
    assert pairs and all(r.startswith("right_") and lf.startswith("left_") for r, lf in pairs)
    assert ["right_hand_palm", "left_finger_a_distal"] in pairs

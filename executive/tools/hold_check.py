"""How an object held still by the supportive gripper creeps: a scripted grasp in the stand-in, for debugging only.

``.venv/bin/python -m executive.tools.hold_check [--category C] [--instance NAME] [--shift M] [--seconds S]
[--spinning-friction F] [--squeeze-rad R] [--release-lag R] [--side-regrasp M]``

The object lies as in a demo scene (yaw 0: body axis along world x). The left gripper comes from above, 3 cm below
the object's top, closing across the body with fingers B and C spread along it, ``--shift`` from the middle of its
bounding box along the body axis (far enough out, one side finger closes on air), closes with the configured
``closed`` targets and efforts, and lifts it 15 cm. Then, the arm still, one JSON line per second: the fingers on the
object, the summed contact normal force per finger link [N], how far the object has turned in the gripper
(``left_ee``) since the lift [deg] and about which axis (in ``left_ee``), and how far it moved there [mm].
``--spinning-friction``, ``--squeeze-rad`` and ``--release-lag`` override the fingers' torsional friction
(``sim.robot``), the hold's squeeze past the contact and the supportive gripper's release of a finger whose contact
moved away (``sim.hands.HandParams``) for this run. ``--side-regrasp`` applies the SupportiveGrasp
leaf's rule (``skills.grasp.behaviour.SupportiveGraspParams.side_regrasp_m``) to the scripted grasp: where one side
finger closed on nothing (by the fingers' positions, as the leaf judges it), open, shift that far toward the other
one along the body, close again. Nothing of it reaches the executive.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import numpy as np
import pybullet as pb
from scipy.spatial.transform import Rotation

import sim.robot as sim_robot
from core.errors import InvalidInput
from core.robot_config import load_robot_config
from core.trajectory import TrajectoryData
from sim.backend import SimBackend
from sim.evaluate import supportive_fingers
from sim.hands import SUPPORTIVE_RELEASE_LAG_RAD, HandController, HandParams
from sim.scripted_ik import solve_arm_ik
from skills.grasp.inhand import fingers_hold, gripper_side_fingers, missing_side_finger
from skills.kinematics.model import RobotModel

LIFT_M = 0.15  # lift above the grasp [m]
DEPTH_M = 0.03  # the tool frame this far below the object's top [m]


def _pose(p: np.ndarray, R: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _move(b: SimBackend, q: dict[str, float], seconds: float) -> None:
    names = tuple(q)
    q0 = b.robot.targets()[[b.robot.index_of(n) for n in names]]
    s = np.linspace(0.0, 1.0, 21)
    blend = 3 * s ** 2 - 2 * s ** 3
    q1 = np.array([q[n] for n in names])
    b.start_trajectory(TrajectoryData(names, s * seconds + 1e-3, q0 + blend[:, None] * (q1 - q0)))
    while not b.trajectory_done():
        b.step(0.05)
    b.step(0.2)


def _ik(b: SimBackend, T: np.ndarray, seed: dict[str, float]) -> dict[str, float]:
    res = solve_arm_ik(b.robot, "left_arm", b.config.frames["left_ee"], T, q_seed=seed)
    if not res.found:
        raise RuntimeError(f"no IK for the left gripper at {np.round(T[:3, 3], 3).tolist()} ({res.reason})")
    return res.q


def _close(b: SimBackend) -> Any:
    b.command_hand("left", b.config.hand_preset("left", "closed"), b.config.hand_preset("left", "max_effort_nm"))
    for _ in range(200):
        b.step(0.02)
        settled = b.hand_settled("left")
        if settled is not None:
            return settled
    return None


def hold_check(category: str, instance: str, shift_m: float, seconds: int, squeeze_rad: float,
               side_regrasp_m: float = 0.0,
               release_lag_rad: float = SUPPORTIVE_RELEASE_LAG_RAD) -> list[dict[str, Any]]:
    """Grasp, lift and hold (see the module docstring); one record per second of the hold (the first
    with ``side_shift_m``: how far the side re-grasp moved the grasp along the body)."""
    out: list[dict[str, Any]] = []
    with SimBackend(seed=0) as b:
        for side in ("left", "right"):
            release = release_lag_rad if side == "left" else 0.0
            b.hands[side] = HandController(b.robot, side, HandParams(squeeze_rad=squeeze_rad, release_lag_rad=release))
        b.reset_scene({"category": category, "instance": instance, "yaw_deg": 0.0, "seed": 0})
        b.step(1.0)
        assert b.object is not None
        cl = b.world.client
        lo, hi = (np.array(v) for v in pb.getAABB(b.object.body, physicsClientId=cl))
        axis = b.object.pose(cl)[:3, 2].copy()
        axis[2] = 0.0
        axis /= np.linalg.norm(axis)
        R = np.column_stack([np.cross([0.0, 0.0, 1.0], axis), axis, [0.0, 0.0, -1.0]])  # y along the body, z down
        p = 0.5 * (lo + hi) + shift_m * axis
        p[2] = hi[2] - DEPTH_M
        home = {n: b.config.home[n] for n in b.config.groups["left_arm"]}
        pre = _ik(b, _pose(p + [0.0, 0.0, 0.12], R), home)
        grasp = _ik(b, _pose(p, R), pre)
        _move(b, pre, 1.5)
        _move(b, grasp, 1.0)
        settled = _close(b)
        moved, after = 0.0, 0.0
        regrasp: dict[str, float] = {}
        if side_regrasp_m > 0.0 and settled is not None:
            model = RobotModel.from_config(load_robot_config())
            sides = gripper_side_fingers(model, model.full_q(None))
            open_q, closed_q = b.config.hand_preset("left", "open"), b.config.hand_preset("left", "closed")
            hold = fingers_hold(settled.state.as_dict(), open_q, closed_q, settled.stalled)
            y = missing_side_finger(hold, sides)
            if y != 0.0:
                moved = -float(np.sign(y)) * side_regrasp_m
                b.command_hand("left", open_q, b.config.hand_preset("left", "max_effort_nm"))
                b.step(1.0)
                p = p + moved * axis
                _move(b, pre, 1.0)
                pre = _ik(b, _pose(p + [0.0, 0.0, 0.12], R), pre)
                _move(b, pre, 1.0)
                grasp = _ik(b, _pose(p, R), pre)
                _move(b, grasp, 1.0)
                again = _close(b)
                if again is not None:
                    after = missing_side_finger(fingers_hold(again.state.as_dict(), open_q, closed_q, again.stalled),
                                                sides)
            regrasp = {"loose_y_m": y, "shift_m": moved, "loose_y_after_m": after}
        _move(b, _ik(b, _pose(p + [0.0, 0.0, LIFT_M], R), grasp), 1.5)
        ee = b.config.frames["left_ee"]

        def in_gripper() -> np.ndarray:
            return np.linalg.inv(b.robot.link_pose(ee)) @ b.object.pose(cl)  # type: ignore[union-attr]

        T0 = in_gripper()
        for k in range(seconds + 1):
            T = in_gripper()
            turn = Rotation.from_matrix(T0[:3, :3].T @ T[:3, :3]).as_rotvec()
            forces: dict[str, float] = {}
            for c in pb.getContactPoints(bodyA=b.robot.body, bodyB=b.object.body, physicsClientId=cl):
                link = b.robot.link_names[c[3]]
                forces[link] = forces.get(link, 0.0) + float(c[9])
            angle = float(np.linalg.norm(turn))
            out.append({"t_s": k, "fingers": supportive_fingers(forces),
                        "normal_force_n": {n: round(f, 1) for n, f in sorted(forces.items())},
                        "turn_deg": round(float(np.degrees(angle)), 1),
                        "turn_axis_ee": np.round(T0[:3, :3] @ turn / angle, 2).tolist() if angle > 1e-6 else None,
                        "moved_mm": round(1000 * float(np.linalg.norm(T[:3, 3] - T0[:3, 3])), 1),
                        "lifted": not b.contacts()["table"]}
                       | ({"side_regrasp": regrasp} if k == 0 and regrasp else {}))
            b.step(1.0)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--category", default="spray_bottle")
    ap.add_argument("--instance", default="white", help="held-out test instance name or folder")
    ap.add_argument("--shift", type=float, default=0.0, help="grasp offset from the middle along the body [m]")
    ap.add_argument("--seconds", type=int, default=6, help="hold this long after the lift [s]")
    ap.add_argument("--spinning-friction", type=float, default=sim_robot.FINGER_SPINNING_FRICTION)
    ap.add_argument("--squeeze-rad", type=float, default=HandParams().squeeze_rad)
    ap.add_argument("--release-lag", type=float, default=SUPPORTIVE_RELEASE_LAG_RAD,
                    help="the supportive gripper's HandParams.release_lag_rad (0: a finger stays where it stalled)")
    ap.add_argument("--side-regrasp", type=float, default=0.0,
                    help="shift [m] toward the side finger that held when the other closed on nothing (0: off)")
    args = ap.parse_args(argv)
    if not all(v >= 0 for v in (args.seconds, args.spinning_friction, args.squeeze_rad, args.side_regrasp,
                                args.release_lag)):
        print("hold_check: --seconds, --spinning-friction, --squeeze-rad, --side-regrasp and --release-lag "
              "must be >= 0", file=sys.stderr)
        return 2
    sim_robot.FINGER_SPINNING_FRICTION = args.spinning_friction  # read when the robot is loaded
    try:
        records = hold_check(args.category, args.instance, args.shift, args.seconds, args.squeeze_rad,
                             args.side_regrasp, args.release_lag)
    except (RuntimeError, ValueError, OSError, InvalidInput) as e:
        print(f"hold_check: {e}", file=sys.stderr)
        return 2
    for r in records:
        print(json.dumps(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())

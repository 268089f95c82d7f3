"""The canonical functional grasp, executed by a scripted right hand in the stand-in.

No planning: the object is hung in mid-air at a known pose by a temporary fixture (standing in
for the supportive gripper that holds it during a handover); the right arm is moved by the
stand-in's scripted IK (joint-space interpolation between IK solutions) to the pregrasp
T_world_object @ T_object_pregrasp, then to the grasp T_world_object @ T_object_palm, the
fingers close with the category's finger configuration, the fixture is released, and the hand
lifts 10 cm and holds. The fixture never acts on a grasp: the object is held by finger friction
alone from the release on. Judged by DESIGN.md §4 on the simulator's ground truth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as pb
import pytest

from core.objects.category import CategoryConfig, load_category
from sim.backend import SimBackend
from sim.object_loader import SimObject, quat_from_matrix
from sim.robot import SimRobot
from sim.scripted_ik import solve_arm_ik

LIFT_M = 0.10


@dataclass(frozen=True)
class GraspOutcome:
    """Ground-truth judgement of one scripted functional grasp."""

    ik_found: bool
    tip_error_m: float  # right_index_tip to the functional point
    palm_error_m: float  # right_palm_center to the functional point
    held: bool  # off the table and in the hand for the whole hold
    lift_m: float  # object rise during the lift and hold
    tip_error_closed_m: float  # right_index_tip to the functional point once closed, before the release
    evaluated_functional: bool = False  # the stand-in's evaluate() verdict

    def functional_success(self, category: str) -> bool:
        """DESIGN.md §4: index tip within 15 mm (spray) / palm centre within 25 mm (can), and held."""
        close = self.tip_error_m <= 0.015 if category == "spray_bottle" else self.palm_error_m <= 0.025
        return bool(self.held and close and self.evaluated_functional)


def _tip_error(robot: SimRobot, obj: SimObject, client: int, link: str = "right_index_tip") -> float:
    """Distance [m] of ``link`` to the instance's functional point (ground truth)."""
    T = obj.pose(client)
    point_world = T[:3, :3] @ obj.instance.functional_point + T[:3, 3]
    return float(np.linalg.norm(robot.link_pose(link)[:3, 3] - point_world))


def _drive(backend: SimBackend, q_from: dict[str, float], q_to: dict[str, float], duration_s: float) -> None:
    """Move the arm joints from ``q_from`` to ``q_to`` [rad] along a cosine ramp in joint space."""
    h = backend.world.params.timestep_s
    steps = max(1, int(duration_s / h))
    for k in range(1, steps + 1):
        a = 0.5 - 0.5 * np.cos(np.pi * k / steps)
        backend.robot.set_targets({n: q_from[n] + a * (q_to[n] - q_from[n]) for n in q_to})
        backend.step(h)


def run_scripted_grasp(cat: CategoryConfig, T_world_object: np.ndarray, hold_s: float = 2.0) -> GraspOutcome:
    """Execute the canonical functional grasp of ``cat`` on its canonical model at ``T_world_object``.

    The stand-in (``sim.backend.SimBackend``) hosts the scene and judges the end state with its
    ``evaluate()`` (DESIGN.md §4: held by the right hand alone for ``hold_s``, distance of the
    index tip / palm centre to the functional point).
    """
    with SimBackend() as backend:
        robot, client = backend.robot, backend.world.client
        obj = backend.place_object(cat.canonical(), T_world_object)
        T_world_com = T_world_object @ obj.T_object_com
        fixture = pb.createConstraint(obj.body, -1, -1, -1, pb.JOINT_FIXED, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
                                      T_world_com[:3, 3].tolist(),
                                      childFrameOrientation=quat_from_matrix(T_world_com[:3, :3]),
                                      physicsClientId=client)
        pb.changeConstraint(fixture, maxForce=200.0, physicsClientId=client)
        robot.reset({**dict(robot.config.home), **cat.grasp.open_map()})
        backend.step(0.3)
        T_pre = obj.pose(client) @ cat.T_object_pregrasp()
        T_grasp = obj.pose(client) @ cat.T_object_palm()
        T_lift = T_grasp.copy()
        T_lift[2, 3] += LIFT_M
        ik_pre = solve_arm_ik(robot, "right_arm", "right_palm_center", T_pre)
        ik_grasp = solve_arm_ik(robot, "right_arm", "right_palm_center", T_grasp, q_seed=ik_pre.q)
        ik_lift = solve_arm_ik(robot, "right_arm", "right_palm_center", T_lift, q_seed=ik_grasp.q)
        if not (ik_pre.found and ik_grasp.found and ik_lift.found):
            return GraspOutcome(False, np.inf, np.inf, False, 0.0, np.inf)
        q_now = {n: float(robot.targets()[robot.index_of(n)]) for n in ik_pre.q}
        _drive(backend, q_now, ik_pre.q, 2.0)
        _drive(backend, ik_pre.q, ik_grasp.q, 1.5)
        backend.command_hand("right", cat.grasp.closed_map(), cat.grasp.effort_map())
        backend.step(1.5)
        tip_closed = _tip_error(robot, obj, client)
        pb.removeConstraint(fixture, physicsClientId=client)
        backend.step(0.5)
        _drive(backend, ik_grasp.q, ik_lift.q, 1.5)
        z_start = float(obj.pose(client)[2, 3])
        result = backend.evaluate(hold_s=hold_s)  # the stand-in's ground-truth judgement
        T = obj.pose(client)
        return GraspOutcome(True, result["index_tip_distance_m"], result["palm_distance_m"],
                            bool(result["grasp_success"]), float(T[2, 3]) - z_start + LIFT_M, tip_closed,
                            bool(result["functional_success"]))


# known object poses (world frame): upright, in mid-air in front of the right arm, yaw 0 (the spray
# grasp comes from behind the bottle: far enough out that the wrist stays outside the elbow-limited reach)
POSES = {"spray_bottle": (0.75, -0.1, 0.85), "watering_can": (0.60, -0.15, 0.80)}


def _outcome(category: str) -> GraspOutcome:
    T = np.eye(4)
    T[:3, 3] = POSES[category]
    return run_scripted_grasp(load_category(category), T)


@pytest.mark.slow
def test_canonical_can_grasp_is_functional() -> None:
    out = _outcome("watering_can")
    assert out.ik_found
    assert out.held and out.lift_m > 0.09
    assert out.palm_error_m <= 0.025
    assert out.functional_success("watering_can")


@pytest.mark.slow
def test_canonical_spray_grasp_puts_the_index_on_the_trigger() -> None:
    out = _outcome("spray_bottle")
    assert out.ik_found
    assert out.tip_error_closed_m <= 0.015  # index tip on the trigger once the fingers settled


@pytest.mark.slow
def test_canonical_spray_grasp_is_functional() -> None:
    out = _outcome("spray_bottle")
    assert out.held and out.lift_m > 0.09
    assert out.tip_error_m <= 0.015
    assert out.functional_success("spray_bottle")


@pytest.mark.slow
@pytest.mark.parametrize("offset_m", [(0.004, 0.0, 0.0), (0.0, 0.0, -0.004)])
def test_spray_grasp_survives_a_few_millimetres_of_pose_error(offset_m: tuple[float, float, float]) -> None:
    """The palm placed 4 mm off (along the object x / z axes: what registration leaves) still ends functional."""
    import dataclasses

    cat = load_category("spray_bottle")
    T = cat.grasp.T_object_palm.copy()
    T[:3, 3] += offset_m
    cat = dataclasses.replace(cat, grasp=dataclasses.replace(cat.grasp, T_object_palm=T))
    T_world = np.eye(4)
    T_world[:3, 3] = POSES["spray_bottle"]
    out = run_scripted_grasp(cat, T_world)
    assert out.functional_success("spray_bottle"), out


@pytest.mark.parametrize("category", ["spray_bottle", "watering_can"])
def test_open_hand_stays_clear_of_the_object_along_the_approach(category: str) -> None:
    """The right hand must not run into the object on its way to the functional grasp: in a handover the
    compliant supportive gripper would let it push the object away (as a palm placed too deep does)."""
    from sim.objects.functional_search import Bench, current

    cat = load_category(category)
    bench = Bench(cat, clearance_m=0.003, holder_force_n=30.0)
    try:
        gap = bench.clearance(cat.canonical(), current(category))
    finally:
        bench.close()
    assert gap >= 0.003, f"open hand {1000 * gap:.1f} mm from the {category}"


def test_search_refuses_an_unknown_training_instance(capsys: pytest.CaptureFixture[str]) -> None:
    from sim.objects.functional_search import main

    assert main(["--category", "watering_can", "--instances", "train_04", "no_such_can", "--trials", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no_such_can" in err[0] and "train_04" in err[0]

"""One test per injectable fault: the tree recovers (SUCCESS, with the counter of the branch that
recovered) or ends in a clean FAILURE with the typed cause of DESIGN.md §6 — never internal_error.

Driver and skill faults run the real regrasp tree against a driver process serving the kinematic
backend (executive/fault_trial.py says which leaves are cheap); the object-level faults are checked
on the PyBullet stand-in (DIRECT): their physical effect through the driver's trigger path, and the
tree's answer in one end-to-end trial each (slow).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import py_trees
import pytest
import trimesh
from py_trees.common import Status

from core.errors import InvalidInput
from core.tree_config import TreeConfig
from drivers.faults import DRIVER_FAULTS, DriverFaults
from executive.cli import main
from executive.fault_trial import KINEMATIC, STAND_IN, TrialResult, run_trial
from executive.faults import FAULTS, REGISTRY, FaultInjector, FaultSpec
from executive.runner import reset_blackboard
from skills.base import keys
from trees.regrasp import create_regrasp_tree

# fault -> (verdict, cause or None, branch whose counter shows the recovery or None)
EXPECTED: dict[str, tuple[str, str | None, str | None]] = {
    "registration_diverged": ("recovered", None, "Recapture"),
    "no_grasp": ("recovered", None, "MoreCameras"),
    "ik_unreachable": ("recovered", None, "MoreCameras"),
    "handover_missed": ("recovered", None, "RetryHandover"),
    "turned_in_hand": ("recovered", None, "ReplanOnMiss"),
    "motion_blocked": ("clean_failure", "motion_execution_failed", None),
    "driver_crash": ("clean_failure", "driver_lost", None),
    "driver_freeze": ("clean_failure", "driver_lost", None),
    "estop": ("clean_failure", "estop", None),
    "slow_driver": ("recovered", None, None),
}


def _seed_firing_at(fault: str, event: int) -> int:
    """The first seed whose once-spec of ``fault`` fires at ``event`` of its trigger."""
    return next(s for s in range(100) if DriverFaults([fault], s).schedule()[fault] == event)


def _assert_answer(trial: TrialResult, verdict: str, cause: str | None, branch: str | None) -> None:
    failures = trial.result.get("metrics", {}).get("failures", [])
    why = f"{trial.verdict} {trial.cause} {trial.message} {[(f['stage'], f['cause']) for f in failures]}"
    assert trial.fired, f"{trial.fault} never fired: {why}"
    assert trial.verdict == verdict and trial.cause == cause, why
    assert trial.result["outcome"] == ("success" if verdict == "recovered" else "failure")
    assert all(f["cause"] != "internal_error" for f in failures), why
    if branch is not None:
        assert trial.coverage.get(branch, 0) >= 1, trial.coverage


def test_every_fault_parses_and_unknown_names_list_all_fourteen() -> None:
    assert len(FAULTS) == 14 and set(DRIVER_FAULTS) < set(FAULTS)
    for name, info in REGISTRY.items():
        spec = FaultSpec.parse(name)
        assert (spec.stage, spec.once, spec.where) == (info.stages[0], True, info.where)
        assert FaultSpec.parse(spec.text).text == spec.text
    assert FaultSpec.parse("driver_crash@capture:0.5").text == "driver_crash@capture:0.5"
    with pytest.raises(InvalidInput, match="valid faults: " + ", ".join(FAULTS)):
        FaultSpec.parse("meteor")
    with pytest.raises(InvalidInput, match="acts at 'goal' or 'capture' or 'hand'"):
        FaultSpec.parse("driver_crash@register")
    inj = FaultInjector.from_specs(["no_grasp", "estop", "camera_dropout:0.5"], seed=1)
    assert inj.sim_args() == ["--inject", "estop@goal", "camera_dropout@capture:0.5"]


@pytest.mark.parametrize("argv", [["sim", "--inject", "meteor"], ["sim", "--inject", "no_grasp"],
                                  ["demo", "--inject", "meteor"], ["run", "--inject", "estop@register"],
                                  ["run", "--inject", "driver_crash"]])
def test_bad_inject_flags_exit_2_with_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "error" in err
    if "meteor" in argv:
        assert ", ".join(FAULTS) in err


def test_same_seed_fires_driver_faults_at_the_same_trigger_counts() -> None:
    def pattern(seed: int) -> list[tuple[str, int]]:
        faults = DriverFaults(["motion_blocked", "camera_dropout:0.3", "slow_driver"], seed)
        out = []
        for trigger in ["goal", "capture", "reply"] * 20:
            out += [(f.name, f.n) for f in faults.fire(trigger) if f.name != "slow_driver"]
        return out

    assert pattern(7) == pattern(7)
    assert pattern(7) != pattern(8)
    once = [n for name, n in pattern(7) if name == "motion_blocked"]
    assert len(once) == 1 and 1 <= once[0] <= 3  # a once-spec: one firing within its window
    with pytest.raises(InvalidInput, match="valid driver faults"):
        DriverFaults(["no_grasp"])


@pytest.mark.parametrize("fault", list(EXPECTED))
def test_fault_gets_its_answer_from_the_tree(fault: str) -> None:
    trial = run_trial(fault, seed=0, setup=KINEMATIC)
    _assert_answer(trial, *EXPECTED[fault])
    if fault in ("driver_crash", "driver_freeze"):
        # DESIGN.md §5: a killed driver is seen at once, a frozen one after its 1 s lease (<= 1.5 s)
        assert trial.ended_after_fault_s is not None
        assert trial.ended_after_fault_s <= (0.7 if fault == "driver_crash" else 1.7), trial.ended_after_fault_s


@pytest.mark.parametrize(("event", "branch", "cause_seen"), [(1, "Recapture", "perception_no_object"),
                                                             (2, "OtherViewPose", "refinement_failed")])
def test_camera_dropout_recaptures_the_scene_or_takes_the_next_view(event: int, branch: str, cause_seen: str) -> None:
    trial = run_trial("camera_dropout", seed=_seed_firing_at("camera_dropout", event), setup=KINEMATIC)
    _assert_answer(trial, "recovered", None, branch)
    assert [f["cause"] for f in trial.result["metrics"]["failures"] if f["stage"] != "direct_plan"] == [cause_seen]


def test_real_perception_and_refinement_fail_typed_on_an_all_nan_frame() -> None:
    """What the cheap perceive/refine leaves stand for: the real algorithms on a dropped-out frame."""
    from core.objects.category import load_category
    from core.robot_config import load_robot_config
    from skills.perceive.geometric import perceive_geometric
    from skills.perceive.params import params_for_category
    from skills.refine.in_hand import refine_in_hand
    from skills.refine.params import InHandParams

    robot = load_robot_config()
    cat = load_category("spray_bottle")
    K = robot.camera.intrinsics()
    depth = np.full((robot.camera.height, robot.camera.width), np.nan, np.float32)
    T_world_camera = np.eye(4)
    mesh = cat.canonical().load_mesh()
    obs = perceive_geometric(depth, K, T_world_camera, mesh, params_for_category(cat.name, cat.extent_min_m,
                                                                                 cat.extent_max_m, seed=0))
    assert not obs.found and obs.cause == "perception_no_object"
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, 0.6]
    res = refine_in_hand(depth, K, T_world_camera, T, T, mesh, InHandParams())
    assert not res.found


@pytest.mark.parametrize(("spec", "verdict", "cause"), [("malformed_reply", "recovered", None),
                                                        ("malformed_reply@result", "recovered", None),
                                                        ("malformed_reply@goal", "clean_failure",
                                                         "motion_execution_failed")])
def test_malformed_reply_is_asked_again_or_fails_typed(spec: str, verdict: str, cause: str | None) -> None:
    trial = run_trial(spec, seed=1, setup=KINEMATIC)
    _assert_answer(trial, verdict, cause, None)
    if cause:
        assert "malformed reply to the goal" in trial.message and "cancelled" in trial.message


def test_strategy_fallback_counts_into_coverage() -> None:
    from tests.trees.stubs import stub_leaves

    cfg = TreeConfig()
    reset_blackboard(cfg)
    leaves, log, _, _ = stub_leaves({"direct_execute": ["motion_execution_failed"]})
    tree = py_trees.trees.BehaviourTree(create_regrasp_tree(cfg, leaves=leaves, check=lambda c: None))
    tree.setup(context=None)
    for _ in range(100):
        tree.tick()
        if tree.root.status != Status.RUNNING:
            break
    assert tree.root.status == Status.SUCCESS and "handover" in log
    assert py_trees.blackboard.Blackboard.get(f"/{keys.COVERAGE}") == {"Strategy": 1}


def test_demo_passes_stand_in_faults_to_regrasp_sim() -> None:
    """demo's path: FaultInjector.sim_args() -> `regrasp sim --inject` -> the stand-in injects them."""
    from core.robot_config import load_robot_config
    from drivers.client import RobotClient
    from drivers.zconfig import loopback
    from executive.commands.demo import free_port, start_stand_in, stop_stand_in, wait_listening

    injector = FaultInjector.from_specs(["camera_dropout:1", "no_grasp"], seed=0)
    port = free_port()
    proc = start_stand_in("spray_bottle", "white", 0.0, 0, port, gui=False, extra=injector.sim_args())
    try:
        assert wait_listening(proc, port, 120.0) is None
        with RobotClient(load_robot_config(), loopback(port), wait_driver_s=30.0) as client:
            for _ in range(2):  # probability 1: every capture drops out
                assert np.isnan(client.capture().depth).all()
    finally:
        stop_stand_in(proc)


# --- object-level faults on the stand-in ---------------------------------------------------------
RADIUS_M = 0.025


@pytest.fixture(scope="module")
def cylinder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from core.objects.instance import write_instance

    mesh = trimesh.creation.cylinder(radius=RADIUS_M, height=0.24, sections=32)
    return write_instance(tmp_path_factory.mktemp("cyl") / "cylinder", mesh, "spray_bottle", 0.2,
                          np.zeros(3), np.array([1.0, 0.0, 0.0]))


def _pinch(cylinder: Path, faults: list[str]) -> dict[str, float]:
    """A scripted pinch over the wire (pregrasp, grasp, close, lift) on the stand-in serving ``faults``.

    Returns the object's resting height, its height and horizontal travel after the lift [m] (ground
    truth of sim/evaluate, for this test only), and whether the fingers' reply says they hold it, after the
    close and when closed again after the lift.
    """
    from core.trajectory import TrajectoryData
    from drivers.client import RobotClient
    from drivers.server import DriverServer
    from drivers.server_params import ServerParams
    from executive.commands.demo import free_port
    from sim.backend import SimBackend
    from sim.scripted_ik import solve_arm_ik
    from sim.world import TIMESTEP_S
    from skills.grasp.inhand import fingers_hold

    backend = SimBackend(seed=3)
    backend.reset_scene({"category": "spray_bottle", "instance": str(cylinder), "yaw_deg": 0.0, "seed": 3})
    T_obj = backend.object.pose(backend.world.client)  # type: ignore[union-attr]
    a = T_obj[:3, 2].copy()
    a[2] = 0.0
    a = a / np.linalg.norm(a) * np.sign(a[0] or 1.0)
    R = np.column_stack([np.cross([0.0, 0.0, 1.0], a), a, [0.0, 0.0, -1.0]])  # gripper down, pads across
    p = T_obj[:3, 3] - 0.05 * a
    q, arm = backend.joint_state().as_dict(), backend.config.groups["left_arm"]
    poses = {}
    for name, dz in (("pre", 0.132), ("grasp", 0.012), ("lift", 0.112)):  # IK before serving: it moves joints
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, p + [0.0, 0.0, dz]
        ik = solve_arm_ik(backend.robot, "left_arm", "left_ee", T, q_seed={n: q[n] for n in arm})
        assert ik.found, ik.reason
        poses[name], q = ik.q, {**q, **ik.q}
    server = DriverServer(backend, backend.config, free_port(), params=ServerParams(dt_s=TIMESTEP_S),
                          faults=DriverFaults(faults, seed=0) if faults else None)
    try:
        with server, RobotClient(backend.config, server.endpoint) as client:
            T0 = np.array(client.evaluate()["T_world_object"])
            z0, xy0 = float(T0[2, 3]), T0[:2, 3]

            def move(goal: dict[str, float], duration_s: float) -> None:
                q0 = np.array([client.joint_state().as_dict()[n] for n in arm])
                q1 = np.array([goal[n] for n in arm])
                s = np.linspace(0.0, 1.0, 21)
                blend = 3 * s**2 - 2 * s**3
                assert client.execute(TrajectoryData(arm, s * duration_s + 1e-3, q0 + blend[:, None] * (q1 - q0)),
                                      timeout_s=30.0).success

            move(poses["pre"], 1.5)
            move(poses["grasp"], 1.0)
            hand = backend.config.groups["left_hand"]
            closed = {n: (1.0 if n.endswith("joint1") else 0.0) for n in hand}
            reply = client.hand("left", closed, {n: (5.0 if n.endswith("joint1") else 2.0) for n in hand})
            open_q = backend.config.hand_preset("left", "open")
            held = fingers_hold(reply.state.as_dict(), open_q, closed, reply.stalled).held
            move(poses["lift"], 1.5)
            time.sleep(0.5)  # robot time passes (the server steps at real time while idle)
            T_end = np.array(client.evaluate()["T_world_object"])
            # closed again (the grasp leaf does it when the camera sees through where the object should hang)
            again = client.hand("left", closed, {n: (5.0 if n.endswith("joint1") else 2.0) for n in hand})
            held_again = fingers_hold(again.state.as_dict(), open_q, closed, again.stalled).held
    finally:
        backend.close()
    fired = server.faults.log if server.faults is not None else []
    return {"z0": z0, "z_end": float(T_end[2, 3]), "travel_m": float(np.linalg.norm(T_end[:2, 3] - xy0)),
            "held": float(held), "held_again": float(held_again), "fired": float(len(fired))}


def test_grasp_slip_drops_a_lifted_object_and_push_moves_it(cylinder: Path) -> None:
    """The stand-in's effects, through the driver's trigger path: without a fault the pinch lifts the
    cylinder; grasp_slip lets it fall back onto the table during the lift; object_displaced_on_grasp
    moves it a few cm as the gripper closes (the grasp check then judges what the fingers caught). Closed
    again after the lift, the fingers tell a held object from one that fell."""
    clean = _pinch(cylinder, [])
    assert clean["held"] and clean["z_end"] - clean["z0"] >= 0.08, clean
    assert clean["held_again"], clean  # closed again, the fingers stop on the held object
    slip = _pinch(cylinder, ["grasp_slip"])
    assert slip["fired"] == 1 and slip["z_end"] - slip["z0"] < 0.03, slip
    assert slip["held"] and not slip["held_again"], slip  # it fell: closed again, they meet nothing
    push = _pinch(cylinder, ["object_displaced_on_grasp"])
    assert push["fired"] == 1 and push["travel_m"] >= 0.015 + clean["travel_m"], (push, clean)


@pytest.mark.slow
@pytest.mark.parametrize("fault", ["grasp_slip", "object_displaced_on_grasp"])
def test_object_fault_on_the_stand_in_is_answered_by_replanning(fault: str) -> None:
    """The real grasp check finds the gripper empty and ReplanOnMiss re-perceives and grasps again. The
    stand-in's physics runs against wall-clock waits, so the later stages need not end the same way
    every run: the second attempt may succeed or end in a typed cause; a push the fingers still catch
    leaves a held object (the in-hand ICP measures where)."""
    trial = run_trial(fault, seed=0, setup=STAND_IN)
    failures = trial.result["metrics"]["failures"]
    assert trial.fired and trial.verdict in ("recovered", "clean_failure"), (trial.verdict, trial.message, failures)
    assert trial.cause not in ("internal_error", "driver_lost", "driver_timeout", "estop"), trial.message
    grasp = [f["cause"] for f in failures if f["stage"] == "grasp"]
    if fault == "grasp_slip" or grasp:
        assert grasp[:1] == ["grasp_missed"] and trial.coverage.get("ReplanOnMiss", 0) >= 1, (grasp, trial.coverage)
        # re-perceived and planned again; the second attempt may end before its grasp with a typed cause
        assert trial.result["stages"]["perceive"]["attempts"] >= 2, (trial.result["stages"], failures)
    else:  # the fingers caught the pushed object: the view pose looks at it (held, or gone: ReplanOnMiss)
        assert trial.result["stages"]["observe"]["attempts"] >= 1, (trial.result["stages"], failures)
        observed = [f["cause"] for f in failures if f["stage"] == "observe"]
        if observed[:1] == ["object_dropped"]:
            assert trial.coverage.get("ReplanOnMiss", 0) >= 1, trial.coverage
        else:
            assert trial.result["stages"]["refine"]["attempts"] >= 1, (trial.result["stages"], failures)

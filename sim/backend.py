"""``SimBackend``: the PyBullet stand-in behind the :class:`drivers.backend.Backend` protocol.

Physics runs in 1/240 s substeps; ``step(dt)`` advances robot time by ``dt`` (rounded to
whole substeps, the remainder carried over), tracking the active trajectory (cubic Hermite
with velocities, else linear; targets clipped to the joint limits, velocity feed-forward)
and the hand commands. Grasps are friction grasps by the simulated fingers: nothing ever
attaches the object to a hand or moves a held object by hand.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from core.errors import InvalidInput
from core.objects.instance import Instance, load_instance
from core.robot_config import JointLimit, RobotConfig
from core.trajectory import TrajectoryData
from drivers.types import HandResult, JointStateData, RgbdFrame
from sim import evaluate as ev
from sim.camera import HeadCamera
from sim.hands import SUPPORTIVE_RELEASE_LAG_RAD, HandController, HandParams
from sim.object_loader import SimObject, load_object
from sim.scene import lying_pose, parse_spec
from sim.trajectory import sample, with_start
from sim.world import SimWorld, WorldParams

SETTLE_MAX_S = 3.0
SETTLE_SPEED_MPS = 0.005
EVAL_HOLD_S = 2.0


class SimBackend:
    """The simulated dual-arm robot, its head camera and one object on the table.

    Args:
        robot_config: robot description (default ``config/robot.yaml``).
        gui: open a PyBullet window instead of DIRECT.
        seed: seeds the depth noise until a scene spec brings its own seed.
        world_params: physics settings (timestep, solver iterations).
        debug_trace: write the ground-truth trace of sim/trace.py to this JSONL file (debugging only).
        debug_trace_images: with ``debug_trace``, also a third-person image at each hand command and trajectory start.
    """

    def __init__(self, robot_config: RobotConfig | None = None, gui: bool = False, seed: int = 0,
                 world_params: WorldParams | None = None, debug_trace: str | None = None,
                 debug_trace_images: bool = False) -> None:
        params = world_params if world_params is not None else WorldParams(gui=gui)
        self.world = SimWorld(robot_config, params)
        self.config = self.world.config
        self.camera = HeadCamera(self.world.client, self.config.camera)
        self._attach_robot()
        self.rng = np.random.default_rng(seed)
        self.object: SimObject | None = None
        self._traj: TrajectoryData | None = None
        self._traj_cols: list[int] = []
        self._traj_step0 = 0  # the world's substep count when the trajectory began
        self._carry_s = 0.0
        self._disturbance: Any = None  # sim/disturb.py, stepped per substep while active
        self.robot.reset(self.config.home)
        self.trace: Any = None
        if debug_trace:
            from sim.trace import GroundTruthTrace

            self.trace = GroundTruthTrace(self, debug_trace, images=debug_trace_images)

    def _attach_robot(self) -> None:
        """Take the world's (new) robot and give it hand controllers with the parameters the hands had."""
        self.robot = self.world.robot
        hands = getattr(self, "hands", None)
        params = ({side: hand.params for side, hand in hands.items()} if hands else
                  {"left": HandParams(release_lag_rad=SUPPORTIVE_RELEASE_LAG_RAD), "right": HandParams()})
        self.hands = {side: HandController(self.robot, side, params[side]) for side in ("left", "right")}

    # ---- protocol: robot ------------------------------------------------------------------
    def joint_names(self) -> tuple[str, ...]:
        return self.robot.names

    def joint_limits(self) -> dict[str, JointLimit]:
        return dict(self.config.limits)

    def time_s(self) -> float:
        return self.world.time_s

    def step(self, dt_s: float) -> None:
        if not np.isfinite(dt_s) or dt_s < 0:
            raise InvalidInput(f"step dt_s must be a finite number >= 0 s, got {dt_s}")
        h = self.world.params.timestep_s
        n = int((dt_s + self._carry_s) / h + 1e-9)
        self._carry_s = dt_s + self._carry_s - n * h
        for _ in range(n):
            self._substep()

    def _substep(self) -> None:
        h = self.world.params.timestep_s
        if self._traj is not None:
            t = (self.world.steps + 1 - self._traj_step0) * h  # counted in substeps: the same floats at any robot time
            q, dq = sample(self._traj, t)
            names = self._traj.joint_names
            self.robot.set_targets(dict(zip(names, q.tolist(), strict=True)),
                                   velocities=dict(zip(names, dq.tolist(), strict=True)))
            if t >= self._traj.duration_s:
                self._traj = None
        for hand in self.hands.values():
            hand.step(h, self.world.time_s + h)
        self.robot.apply_targets()
        if self._disturbance is not None and not self._disturbance.step(self, h):
            self._disturbance = None
        self.world.step()
        if self.trace is not None:
            self.trace.after_substep()

    def joint_state(self) -> JointStateData:
        q, dq, tau = self.robot.state()
        return JointStateData(self.robot.names, q, dq, tau, self.world.time_s)

    def start_trajectory(self, trajectory: TrajectoryData) -> None:
        names = tuple(trajectory.joint_names)
        unknown = [n for n in names if n not in self.robot.names]
        if unknown:
            raise InvalidInput(f"trajectory has unknown joint(s) {unknown}; valid: {', '.join(self.robot.names)}")
        pos = np.asarray(trajectory.positions, dtype=float)
        times = np.asarray(trajectory.times_s, dtype=float)
        if pos.ndim != 2 or pos.shape != (len(times), len(names)) or len(times) == 0:
            raise InvalidInput(f"trajectory positions must be (N={len(times)}, J={len(names)}), got {pos.shape}")
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(times))) or np.any(np.diff(times) <= 0):
            raise InvalidInput("trajectory times must be finite and strictly increasing, positions finite")
        vel = None
        if trajectory.velocities is not None:
            vel = np.asarray(trajectory.velocities, dtype=float)
            if vel.shape != pos.shape or not np.all(np.isfinite(vel)):
                raise InvalidInput(f"trajectory velocities must be finite and {pos.shape}")
        self._traj_cols = [self.robot.index_of(n) for n in names]
        lower, upper = self.robot.lower[self._traj_cols], self.robot.upper[self._traj_cols]
        traj = TrajectoryData(names, times, np.clip(pos, lower, upper), vel)
        q_now = self.robot.targets()[self._traj_cols]
        self._traj = with_start(traj, q_now)
        self._traj_step0 = self.world.steps
        if self.trace is not None:
            self.trace.event("trajectory", joints=len(names), duration_s=round(float(times[-1]), 3),
                             groups=sorted({n.split("_")[0] for n in names}))

    def trajectory_done(self) -> bool:
        return self._traj is None

    def tracking_error(self) -> dict[str, float]:
        if not self._traj_cols:
            return {}
        q, _, _ = self.robot.state()
        target = self.robot.targets()
        return {self.robot.names[c]: float(abs(target[c] - q[c])) for c in self._traj_cols}

    def hold(self) -> None:
        self._traj = None
        q, _, _ = self.robot.state()
        arm = [n for g in ("left_arm", "right_arm") for n in self.config.groups[g]]
        self.robot.set_targets({n: float(q[self.robot.index_of(n)]) for n in arm})

    def command_hand(self, side: str, positions: dict[str, float], max_efforts: dict[str, float]) -> None:
        if side not in self.hands:
            raise InvalidInput(f"hand side must be 'left' or 'right', got {side!r}")
        try:
            self.hands[side].command(positions, max_efforts, self.world.time_s)
        except ValueError as e:
            raise InvalidInput(str(e)) from e
        if self.trace is not None:
            self.trace.event("hand", side=side, mean_position=round(float(np.mean(list(positions.values()))), 3))

    def hand_settled(self, side: str) -> HandResult | None:
        if side not in self.hands:
            raise InvalidInput(f"hand side must be 'left' or 'right', got {side!r}")
        return self.hands[side].settled()

    def capture(self, camera: str) -> RgbdFrame:
        if camera != self.config.camera.name:
            raise InvalidInput(f"unknown camera {camera!r}; valid cameras: {self.config.camera.name}")
        T_world_camera = self.robot.link_pose(self.config.frames["camera"])
        res = self.camera.render(T_world_camera, self.rng)
        return RgbdFrame(res.rgb, res.depth, res.K, T_world_camera, self.world.time_s, camera)

    # ---- sim only ---------------------------------------------------------------------------
    def place_object(self, instance: Instance | str | Path, T_world_object: np.ndarray) -> SimObject:
        """Replace the scene's object by ``instance`` at ``T_world_object`` (scripted tests)."""
        self._remove_object()
        self.object = load_object(self.world.client, instance, T_world_object)
        return self.object

    def _remove_object(self) -> None:
        import pybullet as pb

        if self.object is not None:
            pb.removeBody(self.object.body, physicsClientId=self.world.client)
            self.object = None

    def object_at_rest(self) -> bool:
        """The object (if any) moves slower than 5 mm/s and 0.05 rad/s (the lockstep clock's settle asks)."""
        import pybullet as pb

        if self.object is None:
            return True
        v, w = pb.getBaseVelocity(self.object.body, physicsClientId=self.world.client)
        return bool(np.linalg.norm(v) < SETTLE_SPEED_MPS and np.linalg.norm(w) < 0.05)

    def settle(self, max_s: float = SETTLE_MAX_S) -> float:
        """Step until the object rests (:meth:`object_at_rest` for 0.2 s) or ``max_s``; returns seconds."""
        still, t = 0.0, 0.0
        h = self.world.params.timestep_s
        while t < max_s and self.object is not None:
            self._substep()
            t += h
            still = still + h if self.object_at_rest() else 0.0
            if still >= 0.2:
                break
        return t

    def reset_scene(self, spec: dict[str, Any]) -> dict[str, Any]:
        scene = parse_spec(spec)
        inst = load_instance(scene.instance_dir)
        if inst.category != scene.category:
            raise InvalidInput(f"instance {scene.instance_dir} is a {inst.category}, not a {scene.category}")
        self._traj = None
        self._disturbance = None
        self._carry_s = 0.0
        self.object = None  # gone with the world's rebuild
        self.world.rebuild()
        self._attach_robot()
        self.robot.reset(self.config.home)
        rng = np.random.default_rng(scene.seed)
        self.rng = np.random.default_rng([scene.seed, 1])
        mesh = inst.load_mesh()
        T = lying_pose(np.asarray(mesh.vertices), scene.yaw_deg, self.config.table.top_z, rng)
        obj = self.place_object(inst, T)
        settle_s = self.settle()
        return {"category": inst.category, "instance": str(inst.folder), "name": inst.name,
                "yaw_deg": scene.yaw_deg, "seed": scene.seed, "T_world_object": obj.pose(self.world.client).tolist(),
                "settle_s": round(settle_s, 4), "collision_parts": obj.collision_parts, "cache_hit": obj.cache_hit}

    def disturb_object(self, kind: str, rng: np.random.Generator) -> dict[str, Any]:
        """Fault injection: ``push`` the free object or make the held one ``slip`` (sim/disturb.py)."""
        from sim import disturb

        self._disturbance = disturb.start(self, kind, rng)
        return self._disturbance.report

    def contacts(self) -> dict[str, Any]:
        """What touches the object now (see :func:`sim.evaluate.contact_report`); sim only."""
        if self.object is None:
            raise InvalidInput("contacts: no object in the scene")
        return ev.contact_report(self.world.client, self.object.body, self.robot.body, self.world.table_id,
                                 self.robot.link_names)

    def evaluate(self, hold_s: float = EVAL_HOLD_S) -> dict[str, Any]:
        """Ground truth of DESIGN.md §4; steps ``hold_s`` of sim time to judge the right-hand hold.

        Returns:
            T_world_object (4x4 list), functional_point_world, index_tip_distance_m,
            palm_distance_m, contacts (now, before the hold), on_table, held_right_alone,
            functional_distance_m / tolerance_m, grasp_success, functional_success.
        """
        if self.object is None:
            raise InvalidInput("evaluate: no object in the scene (call reset_scene first)")
        client = self.world.client
        if self.trace is not None:
            self.trace.event("evaluate")
        before = self.contacts()
        held = ev.held_by_right_alone(before)
        h = self.world.params.timestep_s
        steps = int(round(hold_s / h))
        for k in range(steps):
            self._substep()
            if k % 24 == 23:
                held = held and ev.held_by_right_alone(self.contacts())
        after = self.contacts()
        held = held and ev.held_by_right_alone(after)
        T = self.object.pose(client)
        f_world = T[:3, :3] @ self.object.instance.functional_point + T[:3, 3]
        tip = self.robot.link_pose(self.config.frames["right_index_tip"])[:3, 3]
        palm = self.robot.link_pose(self.config.frames["right_palm_center"])[:3, 3]
        judged_frame, tol = ev.success_rule(self.object.instance.category)
        if judged_frame not in self.config.frames:
            raise InvalidInput(f"category {self.object.instance.category}: success frame {judged_frame!r} is not a "
                               f"robot frame; valid: {', '.join(sorted(self.config.frames))}")
        judged = self.robot.link_pose(self.config.frames[judged_frame])[:3, 3]
        dist = float(np.linalg.norm(judged - f_world))
        return {
            "category": self.object.instance.category, "instance": self.object.instance.name,
            "T_world_object": T.tolist(), "functional_point_world": f_world.tolist(),
            "index_tip_distance_m": float(np.linalg.norm(tip - f_world)),
            "palm_distance_m": float(np.linalg.norm(palm - f_world)),
            "contacts": before, "contacts_after_hold": after, "on_table": bool(after["table"]),
            "hold_s": hold_s, "functional_distance_m": dist, "functional_tolerance_m": tol,
            "grasp_success": bool(held), "functional_success": bool(held and dist <= tol),
        }

    def close(self) -> None:
        """Disconnect PyBullet."""
        if self.trace is not None:
            self.trace.close()
        self.world.close()

    def __enter__(self) -> SimBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""A read-only monitor on a secure router (``regrasp sim --secure``), over real zenoh on loopback.

The driver (kinematic backend) serves in-process on its own port with freshly generated
credentials; the executive and the monitor are clients with their own users. The monitor's
commands must not reach the driver, its subscriptions (joint states, the executive's cached tree
snapshot, liveliness) must work, and the same commands sent by the executive must have effect.
"""

from __future__ import annotations

import json
import queue
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import py_trees
import pytest
import zenoh
import zenoh.ext
from driver_harness import free_port, positions, ramp, toward_middle, wait_for

from core.robot_config import load_robot_config
from drivers import codec
from drivers.access import Credentials, CredentialsError, generate_credentials, load_dictionary, read_password_file
from drivers.client import RobotClient
from drivers.errors import DriverLost, ZenohConfigError
from drivers.keys import Keys
from drivers.kinematic_backend import KinematicBackend
from drivers.server import DriverServer
from drivers.server_params import ServerParams
from drivers.types import JointStateData
from drivers.zconfig import client_config, loopback, open_session
from executive.monitor import TreePublisher

ROOT = Path(__file__).resolve().parents[2]
CFG = load_robot_config()
KEYS = Keys(CFG.name)
LEFT = CFG.groups["left_arm"]
LEFT_HAND = CFG.groups["left_hand"]


def _secure_server(tmp_path: Path) -> tuple[DriverServer, Path, int]:
    dictionary = generate_credentials(tmp_path / "credentials")
    port = free_port()
    server = DriverServer(KinematicBackend(CFG), CFG, port, params=ServerParams(credentials_file=str(dictionary)))
    return server, dictionary.parent, port


def _user(folder: Path, user: str) -> Credentials:
    return Credentials(user, read_password_file(folder / f"{user}.password"))


def _latest(states: queue.Queue[JointStateData]) -> JointStateData:
    """The newest joint state the monitor received after the call (waits for a fresh one)."""
    while not states.empty():
        states.get_nowait()
    return states.get(timeout=2.0)


def _tree(name: str) -> py_trees.trees.BehaviourTree:
    root = py_trees.composites.Sequence(name="Root", memory=True, children=[
        py_trees.behaviours.Success(name="Prepared"), py_trees.behaviours.Running(name=name)])
    return py_trees.trees.BehaviourTree(root)


def test_monitor_watches_but_its_put_and_get_have_no_effect_while_the_executive_commands(tmp_path: Path) -> None:
    server, folder, port = _secure_server(tmp_path)
    where = loopback(port)
    with server, RobotClient(CFG, where, credentials=_user(folder, "executive")) as executive, \
            open_session(client_config(where, credentials=_user(folder, "monitor")), "monitor") as monitor:
        executive.declare_executive_alive()
        # the executive publishes one snapshot before the monitor subscribes: only the cache can deliver it
        publisher = TreePublisher(executive.session, KEYS.bt_snapshot, KEYS.bt_events)
        tree = _tree("Capture")
        tree.tick()
        publisher.on_tick(tree)

        states: queue.Queue[JointStateData] = queue.Queue()
        snapshots: queue.Queue[dict] = queue.Queue()
        tokens: set[str] = set()
        decls = [
            monitor.declare_subscriber(KEYS.joints, lambda s: states.put(codec.decode_joint_state(
                s.payload.to_bytes()))),
            zenoh.ext.declare_advanced_subscriber(
                monitor, KEYS.bt_snapshot, lambda s: snapshots.put(codec.decode_json(s.payload.to_bytes())),
                history=zenoh.ext.HistoryConfig(detect_late_publishers=True, max_samples=1)),
            monitor.liveliness().declare_subscriber(f"{KEYS.prefix}/alive/**", lambda s: tokens.add(str(s.key_expr)),
                                                    history=True),
        ]
        try:
            # subscriptions work: joint states, the cached snapshot (the @adv rules), both liveliness tokens
            before = _latest(states)
            cached = snapshots.get(timeout=3.0)
            assert {n["name"] for n in cached["nodes"]} == {"Root", "Prepared", "Capture"}
            assert wait_for(lambda: tokens == {KEYS.alive_driver, KEYS.alive_executive}, 3.0), tokens

            # the monitor's commands: a put and a get on motion/goal, a get on a hand, an e-stop put
            q0 = positions(before, LEFT)
            goal = codec.encode_trajectory(ramp(LEFT, q0, toward_middle(CFG, LEFT, q0, 0.3), 1.0))
            monitor.put(KEYS.goal, goal)
            assert list(monitor.get(KEYS.goal, payload=goal, timeout=1.0)) == []
            closed = CFG.hand_preset("left", "closed")
            hand_cmd = codec.encode_joint_state(JointStateData(
                LEFT_HAND, np.array([closed[n] for n in LEFT_HAND]), np.zeros(len(LEFT_HAND)),
                np.ones(len(LEFT_HAND)), 0.0))
            assert list(monitor.get(KEYS.hand("left"), payload=hand_cmd, timeout=1.0)) == []
            monitor.put(KEYS.estop, codec.encode_bool(True))
            time.sleep(0.5)
            after = _latest(states)
            assert server.safety_state()["active_goal"] is None and not server.estopped
            assert np.array_equal(positions(after, LEFT), q0)
            assert np.array_equal(positions(after, LEFT_HAND), positions(before, LEFT_HAND))

            # the executive sends the same commands and they take effect
            assert executive.execute(ramp(LEFT, q0, toward_middle(CFG, LEFT, q0, 0.3), 1.0)).success
            assert np.abs(positions(_latest(states), LEFT) - q0).max() > 0.2
            assert executive.hand("left", closed, {n: 2.0 for n in LEFT_HAND}).settled
            assert np.allclose(positions(_latest(states), LEFT_HAND), [closed[n] for n in LEFT_HAND])
            executive.estop()
            assert wait_for(lambda: server.estopped, 2.0)
            executive.reset()

            # a later snapshot still reaches the monitor
            tree.tick()
            tree.root.children[1].feedback_message = "capturing"  # after the tick: Running.update resets it
            publisher.on_tick(tree)
            later = snapshots.get(timeout=3.0)
            assert [n["feedback"] for n in later["nodes"] if n["name"] == "Capture"] == ["capturing"]
        finally:
            for d in decls:
                d.undeclare()
            publisher.close()


def test_wrong_or_missing_credentials_cannot_connect_and_the_driver_user_may_serve(tmp_path: Path) -> None:
    server, folder, port = _secure_server(tmp_path)
    where = loopback(port)
    with server:
        for conf in (client_config(where, credentials=Credentials("monitor", "not-the-password")),
                     client_config(where)):
            with pytest.raises(ZenohConfigError):
                open_session(conf, "intruder").close()
        with pytest.raises(DriverLost, match="wrong password"):
            RobotClient(CFG, where, wait_driver_s=0.5,
                        credentials=Credentials("executive", "not-the-password")).open()
        # a driver-user client (e.g. a bridge process) may serve keys; the executive reaches it, the monitor not
        with open_session(client_config(where, credentials=_user(folder, "driver")), "bridge") as bridge, \
                open_session(client_config(where, credentials=_user(folder, "executive")), "exec") as ex, \
                open_session(client_config(where, credentials=_user(folder, "monitor")), "monitor") as mon:
            key = f"{KEYS.prefix}/bridge/ping"
            q = bridge.declare_queryable(key, lambda query: query.reply(key, b"pong"))
            try:
                time.sleep(0.3)
                assert [r.ok.payload.to_bytes() for r in ex.get(key, timeout=2.0) if r.ok] == [b"pong"]
                assert list(mon.get(key, timeout=1.0)) == []
            finally:
                q.undeclare()


def test_credentials_files_are_checked(tmp_path: Path) -> None:
    dictionary = generate_credentials(tmp_path / "c")
    users = load_dictionary(dictionary)
    assert set(users) == {"driver", "executive", "monitor"} and len(set(users.values())) == 3
    assert read_password_file(tmp_path / "c" / "monitor.password") == users["monitor"]
    assert (dictionary.stat().st_mode & 0o777) == 0o600
    with pytest.raises(CredentialsError):
        generate_credentials(tmp_path / "c")  # never overwrites
    bad = tmp_path / "bad"
    for text, match in (("monitor\n", "user:password"), ("admin:x\n", "valid users"), ("", "names no user"),
                        ("monitor:a\nmonitor:b\n", "twice")):
        bad.write_text(text)
        with pytest.raises(CredentialsError, match=match):
            load_dictionary(bad)
    bad.write_text("one\ntwo\n")
    with pytest.raises(CredentialsError, match="one line"):
        read_password_file(bad)
    with pytest.raises(CredentialsError, match="does not exist"):
        read_password_file(tmp_path / "missing")


@pytest.mark.parametrize("argv", [
    ["watch", "--once", "--user", "monitor", "--password-file", "/nonexistent/monitor.password"],
    ["run", "--user", "executive", "--password-file", "/nonexistent/executive.password"],
    ["watch", "--once", "--user", "monitor"],
    ["sim", "--credentials", "/nonexistent/credentials"],
    ["sim", "--secure", "--credentials", "/nonexistent/credentials"],
])
def test_bad_credentials_flags_exit_2_with_one_line(argv: list[str]) -> None:
    out = subprocess.run([sys.executable, "-m", "executive.cli", *argv, "--port", str(free_port())], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr


@pytest.mark.slow
def test_sim_secure_serves_run_as_executive_and_watch_as_monitor(tmp_path: Path) -> None:
    from executive.commands.demo import start_stand_in, stop_stand_in, wait_listening

    folder = generate_credentials(tmp_path / "lab").parent  # a lab's own dictionary
    port = free_port()
    sim = start_stand_in("spray_bottle", "white", 0.0, 1, port, gui=False,
                         extra=["--secure", "--credentials", str(folder / "credentials")])
    run = None
    try:
        assert wait_listening(sim, port, 120.0) is None
        run = subprocess.Popen([sys.executable, "-m", "executive.cli", "run", "--port", str(port), "--quiet",
                                "--record-dir", "", "--user", "executive", "--password-file",
                                str(folder / "executive.password")], cwd=ROOT, stderr=subprocess.DEVNULL)
        watch = [sys.executable, "-m", "executive.cli", "watch", "--port", str(port), "--once", "--timeout", "20"]
        out = subprocess.run([*watch, "--user", "monitor", "--password-file", str(folder / "monitor.password"),
                              "--json", str(tmp_path / "snap.json")], cwd=ROOT, capture_output=True, text=True,
                             timeout=60)
        assert out.returncode == 0, out.stderr
        snap = json.loads((tmp_path / "snap.json").read_text())
        assert {n["name"] for n in snap["nodes"]} >= {"DriverGuard", "Prepare", "Capture", "Handover"}
        refused = subprocess.run([*watch[:-2], "--timeout", "2"], cwd=ROOT, capture_output=True, text=True,
                                 timeout=60)  # no user: the router does not let it in
        assert refused.returncode == 1 and "no robot router reachable" in refused.stderr
    finally:
        if run is not None:
            run.kill()
            run.wait()
        stop_stand_in(sim)

"""Every committed instance loads into the stand-in and rests stably on its side on the table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as pb
import pytest
from scipy.spatial.transform import Rotation

from sim.object_loader import load_object
from sim.world import SimWorld

ROOT = Path(__file__).resolve().parents[2] / "config" / "categories"
FOLDERS = sorted(ROOT.glob("*/instances/*/*"))
TABLE_TOP_Z_M = 0.75


@pytest.mark.slow
def test_every_instance_rests_on_its_side() -> None:
    assert len(FOLDERS) == 16 + 8 + 6 + 6 + 3 + 3  # train, validation, test
    with SimWorld() as world:
        for folder in FOLDERS:
            # lying on its side (object z horizontal, along world -y), 5 cm above the table
            T = np.eye(4)
            T[:3, :3] = Rotation.from_euler("x", 90.0, degrees=True).as_matrix()
            T[:3, 3] = [0.62, 0.0, TABLE_TOP_Z_M + 0.12]
            obj = load_object(world.client, folder, T)
            for _ in range(int(3.0 / world.params.timestep_s)):  # fall and settle
                world.step()
            T_settled = obj.pose(world.client)
            for _ in range(int(1.0 / world.params.timestep_s)):
                world.step()
            T_end = obj.pose(world.client)
            name = "/".join(folder.parts[-4:])
            # at rest: over the last second it neither slid nor rolled (a round body may still rock
            # by a fraction of a degree about its axis)
            turned = Rotation.from_matrix(T_settled[:3, :3].T @ T_end[:3, :3]).magnitude()
            assert np.linalg.norm(T_end[:3, 3] - T_settled[:3, 3]) < 0.002, f"{name} still moves"
            assert np.degrees(turned) < 2.0, f"{name} still turns ({np.degrees(turned):.1f} deg)"
            assert abs(T_end[2, 2]) < 0.35, f"{name} not on its side (z axis {T_end[:3, 2].round(2)})"
            assert pb.getContactPoints(obj.body, world.table_id, physicsClientId=world.client), f"{name} off the table"
            pb.removeBody(obj.body, physicsClientId=world.client)

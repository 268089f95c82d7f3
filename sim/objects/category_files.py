"""Write ``config/categories/<category>/category.yaml`` from the committed instances.

Run after :mod:`sim.objects.generate`: ``.venv/bin/python -m sim.objects.category_files``.
The functional grasp is placed relative to the canonical instance's functional annotation by
the hand geometry of ``config/robot/dualarm.urdf`` (constants below, in the palm frame:
x = palm normal, z = along the fingers, y = z x x; the index finger sits at palm y = +0.03 m,
the finger roots at palm z = +0.04 m, the palm surface at palm x = 0):

- spray bottle: the palm lies on the bottle's right-back side (its normal turned
  ``SPRAY_PALM_YAW_DEG`` from the object's +y toward +x: the palm faces front-left), the fingers
  point forward past the neck, the index on top at the functional point's height hooks around
  the trigger's front face, middle/ring/little wrap the neck and shoulder, and the thumb (on the
  index side, near the wrist) comes over the back of the sprayer head and presses it forward
  against the index's pull, so the bottle hangs from the head without swinging in the hand.
- watering can: the palm presses the rear handle's outer side with the fingers pointing +y
  (forearm toward the robot's right) and wrapping the bar, the bar 1 cm in front of the palm
  centre (the finger roots are 4.5 cm in front), the palm surface 8 mm off the bar, the palm
  rolled ``CAN_PALM_ROLL_DEG`` about its normal; palm y runs down the handle, so the index is
  lowest and the thumb (on the index side, near the wrist) closes from below.
The offsets, finger targets and efforts were tuned by running tests/objects/test_functional_grasp.py
(the scripted grasp) in the stand-in on the canonical model only; the spray grasp was picked by a
seeded random search over palm yaw/offset and finger targets, then by how many of ten perturbations
of the palm pose (+-4 mm along each axis, 4 deg about each axis) kept it functional (10 of 10; the can's
grasp the same way, 10 of 10); see
ARTIFACTS.md for the measured outcome.
The perception size prior spans every committed instance's sorted extents with a 15 % margin.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from skills.objects.instance import CATEGORIES, load_instance

ROOT = Path(__file__).resolve().parents[2] / "config" / "categories"
RIGHT_HAND = ["right_thumb_joint0", "right_thumb_joint1", "right_thumb_joint2", "right_index_joint1",
              "right_index_joint2", "right_middle_joint1", "right_middle_joint2", "right_ring_joint1",
              "right_ring_joint2", "right_little_joint1", "right_little_joint2"]
# palm centre relative to the functional point, in the palm frame [m]
PALM_FROM_POINT_M = {"spray_bottle": np.array([-0.028, -0.034, -0.061]),
                     "watering_can": np.array([-0.008, -0.012, -0.010])}
# columns: palm x, y, z axes in the object frame
CAN_PALM_ROLL_DEG = 1.7  # rotation of the can palm about its own normal
SPRAY_PALM_YAW_DEG = -17.7  # rotation of the spray palm about the object z axis (toward the back)
R_OBJECT_PALM = {"spray_bottle": Rotation.from_euler("z", SPRAY_PALM_YAW_DEG, degrees=True).as_matrix()
                 @ np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
                 "watering_can": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
                 @ Rotation.from_euler("x", CAN_PALM_ROLL_DEG, degrees=True).as_matrix()}
PREGRASP_OFFSET_M = {"spray_bottle": [-0.06, 0.0, -0.03], "watering_can": [-0.06, 0.0, -0.04]}
FINGERS_OPEN = {"spray_bottle": [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                "watering_can": [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
FINGERS_CLOSED = {"spray_bottle": [1.204, 1.362, 0.665, 0.683, 1.493, 1.269, 1.205, 1.269, 1.205, 1.269, 1.205],
                  "watering_can": [1.018, 0.005, 0.142, 1.58, 1.208, 1.58, 1.208, 1.58, 1.208, 1.58, 1.208]}
EFFORT_NM = {"spray_bottle": [6.0, 6.0, 4.0, 3.0, 2.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0],
             "watering_can": [6.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0]}
GRIPPER_WIDTH_M = {"spray_bottle": (0.015, 0.10), "watering_can": (0.015, 0.14)}
EXTENT_MARGIN = 0.15


def functional_grasp(category: str, point: np.ndarray) -> dict[str, Any]:
    """The functional grasp block of category.yaml for a canonical functional point [m]."""
    R = R_OBJECT_PALM[category]
    xyz = np.asarray(point) + R @ PALM_FROM_POINT_M[category]
    quat = Rotation.from_matrix(R).as_quat()
    return {"frame": "right_palm_center", "xyz": [round(float(v), 6) for v in xyz],
            "quat_xyzw": [round(float(v), 6) for v in quat], "pregrasp_offset_m": PREGRASP_OFFSET_M[category],
            "joints": RIGHT_HAND, "open": FINGERS_OPEN[category], "closed": FINGERS_CLOSED[category],
            "max_effort_nm": EFFORT_NM[category]}


def size_prior(folder: Path) -> dict[str, list[float]]:
    """Sorted (descending) extent ranges of every committed instance, widened by the margin [m]."""
    extents = []
    for split in ("train", "test"):
        for inst_dir in sorted((folder / "instances" / split).iterdir()):
            extents.append(np.sort(load_instance(inst_dir).load_mesh().extents)[::-1])
    e = np.array(extents)
    return {"extent_min_m": [round(float(v), 4) for v in e.min(axis=0) * (1 - EXTENT_MARGIN)],
            "extent_max_m": [round(float(v), 4) for v in e.max(axis=0) * (1 + EXTENT_MARGIN)]}


def write_category(category: str, root: Path = ROOT) -> Path:
    """Write ``<root>/<category>/category.yaml``; returns its path."""
    folder = root / category
    canonical = load_instance(folder / "canonical")
    w_min, w_max = GRIPPER_WIDTH_M[category]
    data = {"category": category, "canonical": "canonical",
            "functional_grasp": functional_grasp(category, canonical.functional_point),
            "supportive_gripper": {"width_min_m": w_min, "width_max_m": w_max},
            "perception": size_prior(folder)}
    header = (f"# {category}: written by `python -m sim.objects.category_files` (see ARTIFACTS.md).\n"
              f"# canonical = instances/train/{canonical.name} (nearest the mean training parameters)\n")
    path = folder / "category.yaml"
    path.write_text(header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120))
    return path


def main() -> int:
    """Command-line entry."""
    for category in CATEGORIES:
        print(f"wrote {write_category(category)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

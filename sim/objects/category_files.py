"""Write ``config/categories/<category>/category.yaml`` from the committed instances.

Run after :mod:`sim.objects.generate`: ``.venv/bin/python -m sim.objects.category_files``.
The functional grasp is placed relative to the canonical instance's functional annotation by
the hand geometry of ``config/robot/dualarm.urdf`` (constants below, in the palm frame:
x = palm normal, z = along the fingers, y = z x x; the index finger sits at palm y = +0.03 m,
the finger roots at palm z = +0.04 m, the palm surface at palm x = 0):

- spray bottle: the palm lies on the bottle's side behind the neck (its normal near the object's +y),
  the fingers point forward past the neck, the index at the functional point's height hooks around the
  trigger's front face, middle/ring/little wrap the neck and shoulder, and the thumb (on the index side)
  closes over the back of the sprayer head.
- watering can: the palm presses the rear handle's outer side with the fingers wrapping the bar; palm
  y runs down the handle, so the index is lowest and the thumb closes from below.
Both grasps (``GRASP``) were found by ``python -m sim.objects.functional_search`` (seeded; the command
lines and the figures are in each ARTIFACTS.md): the open hand keeps its clearance from the object at the
grasp and along the approach (a hand that runs into the object pushes it out of the compliant supportive
gripper), and the scripted grasp is functional with the object in a soft holder, on the canonical model
and three training instances, and under palm-pose perturbations. Held-out instances were never used.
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
# palm frame at yaw 0 / roll 0: columns = palm x (normal), y, z (fingers) in the object frame
R_BASE = {"spray_bottle": np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
          "watering_can": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])}
# the functional grasps found by `python -m sim.objects.functional_search` (see ARTIFACTS.md): palm
# rotation R = Rz(yaw) R_BASE Rx(roll) in the object frame, the palm centre's offset from the functional
# point in the palm frame [m], the closed finger targets [rad] (the fingers stop on contact under their efforts);
# the spray bottle's palm sits 9 mm closer along its normal than the search's pick (-60.9 mm: it ranked by clearance;
# see ARTIFACTS.md, "The palm 9 mm deeper")
GRASP: dict[str, dict[str, Any]] = {
    "spray_bottle": {"yaw_deg": -4.64, "roll_deg": -9.18, "offset_m": (-0.0519, -0.0384, -0.0701),
                     "closed": (1.49, 1.281, 0.415, 0.778, 1.58, 1.192, 1.032, 1.215, 1.168, 1.566, 1.42)},
    "watering_can": {"yaw_deg": 1.14, "roll_deg": -7.2, "offset_m": (-0.0131, -0.0088, -0.0105),
                     "closed": (0.937, 0.581, 0.139, 1.6, 1.735, 1.6, 1.836, 1.483, 1.797, 1.6, 1.584)},
}


def palm_rotation(category: str, yaw_deg: float, roll_deg: float) -> np.ndarray:
    """R_object_palm = Rz(yaw) R_BASE Rx(roll) (yaw about the object z, roll about the palm normal)."""
    return (Rotation.from_euler("z", yaw_deg, degrees=True).as_matrix() @ R_BASE[category]
            @ Rotation.from_euler("x", roll_deg, degrees=True).as_matrix())


R_OBJECT_PALM = {c: palm_rotation(c, g["yaw_deg"], g["roll_deg"]) for c, g in GRASP.items()}
PALM_FROM_POINT_M = {c: np.array(g["offset_m"]) for c, g in GRASP.items()}
FINGERS_CLOSED = {c: list(g["closed"]) for c, g in GRASP.items()}
PREGRASP_OFFSET_M = {"spray_bottle": [-0.06, 0.0, -0.03], "watering_can": [-0.06, 0.0, -0.04]}
FINGERS_OPEN = {"spray_bottle": [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                "watering_can": [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}
EFFORT_NM = {"spray_bottle": [6.0, 6.0, 4.0, 3.0, 2.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0],
             "watering_can": [6.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0, 6.0, 4.0]}
GRIPPER_WIDTH_M = {"spray_bottle": (0.015, 0.10), "watering_can": (0.015, 0.14)}
# joints that must stop short of ``closed`` (on the object) for the grasp to hold: the spray bottle's thumb (over 10
# handovers of traced white-bottle demos, where it closed fully the bottle fell when the left hand let go in 5 of 5;
# where it stopped on the handle the right hand held it in 2 of 5)
HOLD_JOINTS = {"spray_bottle": ["right_thumb_joint0"], "watering_can": []}
EXTENT_MARGIN = 0.15


def functional_grasp(category: str, point: np.ndarray) -> dict[str, Any]:
    """The functional grasp block of category.yaml for a canonical functional point [m]."""
    R = R_OBJECT_PALM[category]
    xyz = np.asarray(point) + R @ PALM_FROM_POINT_M[category]
    quat = Rotation.from_matrix(R).as_quat()
    block = {"frame": "right_palm_center", "xyz": [round(float(v), 6) for v in xyz],
             "quat_xyzw": [round(float(v), 6) for v in quat], "pregrasp_offset_m": PREGRASP_OFFSET_M[category],
             "joints": RIGHT_HAND, "open": FINGERS_OPEN[category], "closed": FINGERS_CLOSED[category],
             "max_effort_nm": EFFORT_NM[category]}
    if HOLD_JOINTS[category]:
        block["hold_joints"] = HOLD_JOINTS[category]
    return block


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

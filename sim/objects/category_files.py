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
and three training instances, and under palm-pose perturbations; the spray bottle's palm offset along
its normal and its hold joints are the ones the validation instances confirm
(``python -m sim.objects.functional_search --check-validation``). Held-out instances are never used.
The perception size prior spans the training instances' sorted extents with a 15 % margin (the
validation instances must fall inside it: ``tests/objects/test_provenance.py``).

Every file written records what it was computed from in a ``provenance:`` block
(:mod:`core.objects.provenance`): the canonical copy's record, the grasp's (``GRASP_PROVENANCE``, the
runs that chose ``GRASP``) and the size prior's (the instance folders it was computed from).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from core.objects.instance import CATEGORIES, load_instance
from core.objects.provenance import Provenance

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



def _names(split: str, prefix: str, numbers: range | tuple[int, ...]) -> tuple[str, ...]:
    return tuple(f"{split}/{prefix}_{k:02d}" for k in numbers)


# the runs that chose ``GRASP`` (and ``HOLD_JOINTS``), with the instances each used; ARTIFACTS.md says how
GRASP_PROVENANCE: dict[str, dict[str, Provenance]] = {
    "spray_bottle": {
        # palm rotation, offset and finger targets: trial 50 on the canonical model (train_07) and three training
        # bottles; the finger efforts tuned by tests/objects/test_functional_grasp.py on the canonical model
        "functional_grasp": Provenance(
            "python -m sim.objects.functional_search --category spray_bottle --trials 400 --seed 0", 0,
            _names("train", "train", (7, 8, 9, 11))),
        # the palm 9 mm deeper along its normal than trial 50 (against -60.9, -57.9 and -54.9 mm) and the thumb as
        # the hold joint: confirmed on the validation bottles
        "functional_grasp.palm_offset": Provenance(
            "python -m sim.objects.functional_search --category spray_bottle --check-validation "
            "--check-perturbations 10 --seed 0 --offset-x-mm -60.9 -57.9 -54.9 -51.9", 0,
            _names("validation", "val", range(6))),
        "functional_grasp.hold_joints": Provenance(
            "python -m sim.objects.functional_search --category spray_bottle --check-validation "
            "--check-perturbations 10 --seed 0 --offset-x-mm -60.9 -57.9 -54.9 -51.9", 0,
            _names("validation", "val", range(6))),
    },
    "watering_can": {
        # trial 48 of the local search around the seed-1 search's trial 70, each chosen over all training cans
        "functional_grasp": Provenance(
            "python -m sim.objects.functional_search --category watering_can --trials 70 --seed 12 --local "
            "--instances train_07 train_05 train_02", 12, _names("train", "train", range(8))),
    },
}
# the splits the perception size prior is computed from (never test; validation checks it)
PRIOR_SPLITS = ("train",)
COMMAND = "python -m sim.objects.category_files"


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
# functional success (DESIGN.md §4): the robot frame judged against the functional point, and its tolerance [m]
SUCCESS = {"spray_bottle": ("right_index_tip", 0.015), "watering_can": ("right_palm_center", 0.025)}
# joints that must stop short of ``closed`` (on the object) for the grasp to hold: the spray bottle's thumb (squeezed
# again after the hold, it mostly closes fully once the bottle has dropped, almost never while the hand holds it; the
# validation figures are in ARTIFACTS.md)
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


def sorted_extents(folder: Path) -> np.ndarray:
    """(3,) extents of an instance's mesh [m], largest first (the order of the size prior)."""
    return np.sort(load_instance(folder).load_mesh().extents)[::-1]


def prior_folders(folder: Path) -> list[Path]:
    """The instance folders the size prior of the category in ``folder`` is computed from (``PRIOR_SPLITS``)."""
    return [p for split in PRIOR_SPLITS for p in sorted((folder / "instances" / split).iterdir()) if p.is_dir()]


def size_prior(folders: list[Path]) -> dict[str, list[float]]:
    """Sorted (descending) extent ranges of the instances in ``folders``, widened by the margin [m]."""
    e = np.array([sorted_extents(f) for f in folders])
    return {"extent_min_m": [round(float(v), 4) for v in e.min(axis=0) * (1 - EXTENT_MARGIN)],
            "extent_max_m": [round(float(v), 4) for v in e.max(axis=0) * (1 + EXTENT_MARGIN)]}


def category_provenance(category: str, folder: Path, prior_from: list[Path]) -> Provenance:
    """What ``category.yaml`` is computed from: the canonical copy, the grasp's runs and the size prior's instances."""
    canonical = load_instance(folder / "canonical")
    if canonical.provenance is None:
        raise ValueError(f"{folder / 'canonical'}: no provenance; run `python -m sim.objects.generate` first")
    parts = {"canonical": canonical.provenance, **GRASP_PROVENANCE[category],
             "perception": Provenance(COMMAND, None, tuple(sorted(f"{f.parent.name}/{f.name}" for f in prior_from)))}
    union = sorted(set().union(*(p.all_instances() for p in parts.values())))
    return Provenance(COMMAND, None, tuple(union), parts)


def write_category(category: str, root: Path = ROOT) -> Path:
    """Write ``<root>/<category>/category.yaml``; returns its path."""
    folder = root / category
    canonical = load_instance(folder / "canonical")
    w_min, w_max = GRIPPER_WIDTH_M[category]
    prior_from = prior_folders(folder)
    data = {"category": category, "canonical": "canonical",
            "functional_grasp": functional_grasp(category, canonical.functional_point),
            "supportive_gripper": {"width_min_m": w_min, "width_max_m": w_max},
            "success": {"frame": SUCCESS[category][0], "tolerance_m": SUCCESS[category][1]},
            "perception": size_prior(prior_from),
            "provenance": category_provenance(category, folder, prior_from).as_dict()}
    header = (f"# {category}: written by `{COMMAND}` (see ARTIFACTS.md).\n"
              f"# canonical = instances/train/{canonical.name} (nearest the mean training parameters); the size prior\n"
              f"# from the {' and '.join(PRIOR_SPLITS)} instances; provenance: what each part was computed from\n")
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

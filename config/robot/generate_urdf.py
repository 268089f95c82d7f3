"""Generate ``dualarm.urdf``: the regrasp robot used by PyBullet and pinocchio alike.

Run: ``python config/robot/generate_urdf.py`` (writes ``config/robot/dualarm.urdf``).

Layout (world = robot base frame, on the floor below the torso; x forward, z up):
- a fixed torso (box) and a head carrying a Kinect-v2-like RGB-D camera that looks
  down at the table in front of the robot;
- two 7-DoF arms in an S-R-S layout (iiwa-like axis sequence z-y-z-y-z-y-z), mounted on
  the shoulders with their base z axis pointing sideways and slightly forward;
- on the left arm a 3-finger gripper (finger A opposes fingers B and C, Robotiq-3F-like),
  each finger a proximal and a distal revolute joint; tool frame ``left_ee`` at the grasp
  centre, z = approach direction, x = closing direction from finger A to fingers B/C;
- on the right arm an anthropomorphic hand: an opposable thumb (opposition, proximal,
  distal), an index finger actuated on its own (proximal, distal), middle/ring/little
  fingers (proximal, distal; coupled by the controller). Frames: ``right_palm_center``
  (z along the fingers, x = palm normal), ``right_index_tip`` (the index fingertip's pad: on the
  distal link's palmar face, ``INDEX_PAD_FROM_END_M`` back from its end, where the finger presses
  a trigger).
All geometry is primitive (boxes, cylinders, spheres) so the file stands alone.
"""

from __future__ import annotations

import math
from pathlib import Path

ARM_LIMITS_DEG = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]
ARM_EFFORT_NM = [176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0]
ARM_VEL = [1.7, 1.7, 1.7, 2.2, 2.4, 3.1, 3.1]
# (offset along parent z to this joint, axis, link radius)
ARM_SEGMENTS = [
    (0.06, "0 0 1", 0.065),  # j1 shoulder yaw
    (0.08, "0 1 0", 0.065),  # j2 shoulder pitch
    (0.20, "0 0 1", 0.060),  # j3 upper-arm roll
    (0.22, "0 1 0", 0.058),  # j4 elbow
    (0.20, "0 0 1", 0.052),  # j5 forearm roll
    (0.20, "0 1 0", 0.050),  # j6 wrist pitch
    (0.06, "0 0 1", 0.045),  # j7 flange roll
]
FLANGE_OFFSET_M = 0.045
PALM_LENGTH_M = 0.115  # right palm, wrist to finger bases
# right fingers' distal joints (as a human finger's two outer joints together, ~126 deg): with 1.6 rad, as the
# proximal joints, the closed fingers' tips stayed ~27 mm from the palm, a loose cage around a 16-22 mm can handle
RIGHT_DISTAL_UPPER_RAD = 2.2
INDEX_PAD_FROM_END_M = 0.008  # right_index_tip: pad centre this far back from the distal's end


def _inertial(mass: float, size: tuple[float, float, float]) -> str:
    x, y, z = size
    ixx = mass * (y * y + z * z) / 12.0
    iyy = mass * (x * x + z * z) / 12.0
    izz = mass * (x * x + y * y) / 12.0
    return (
        f'<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/></inertial>'
    )


def _geom(kind: str, xyz: str = "0 0 0", rpy: str = "0 0 0", color: str = "grey") -> str:
    return (
        f'<visual><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{kind}</geometry>'
        f'<material name="{color}"/></visual>'
        f'<collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry>{kind}</geometry></collision>'
    )


def _link(name: str, body: str = "", mass: float = 0.0, size: tuple[float, float, float] = (0.01, 0.01, 0.01)) -> str:
    inertial = _inertial(mass, size) if mass > 0 else _inertial(0.001, (0.01, 0.01, 0.01))
    return f'<link name="{name}">{inertial}{body}</link>\n'


def _joint(
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: str,
    rpy: str = "0 0 0",
    axis: str = "0 0 1",
    lower: float = 0.0,
    upper: float = 0.0,
    effort: float = 0.0,
    velocity: float = 0.0,
) -> str:
    limit = ""
    if kind == "revolute":
        limit = (
            f'<axis xyz="{axis}"/>'
            f'<limit lower="{lower:.6f}" upper="{upper:.6f}" effort="{effort}" velocity="{velocity}"/>'
        )
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/>{limit}</joint>\n'
    )


def _arm(side: str, sign: float) -> str:
    out = []
    parent = "torso"
    # shoulder mount: base z pointing sideways (+y for left), tilted 20 deg forward and 15 deg down
    roll = -sign * math.radians(90.0 + 15.0)
    yaw = sign * math.radians(-20.0)
    out.append(_link(f"{side}_arm_mount", _geom('<cylinder radius="0.07" length="0.04"/>', "0 0 0.02")))
    out.append(
        _joint(
            f"{side}_arm_mount_joint",
            "fixed",
            parent,
            f"{side}_arm_mount",
            f"0 {sign * 0.17:.3f} 0.60",
            f"{roll:.6f} 0 {yaw:.6f}",
        )
    )
    parent = f"{side}_arm_mount"
    offsets = [seg[0] for seg in ARM_SEGMENTS[1:]] + [FLANGE_OFFSET_M]
    for i, (_, axis, radius) in enumerate(ARM_SEGMENTS):
        link = f"{side}_arm_link{i + 1}"
        length = offsets[i]
        body = _geom(
            f'<cylinder radius="{radius}" length="{length:.3f}"/>',
            f"0 0 {length / 2:.4f}",
            color="orange" if side == "left" else "blue",
        )
        if axis == "0 1 0":
            body += _geom(f'<sphere radius="{radius:.3f}"/>', color="grey")
        out.append(_link(link, body, mass=2.0 if i < 4 else 1.0, size=(2 * radius, 2 * radius, max(length, 0.05))))
        lim = math.radians(ARM_LIMITS_DEG[i])
        z0 = 0.0 if i == 0 else ARM_SEGMENTS[i][0]
        if i == 0:
            z0 = ARM_SEGMENTS[0][0]
        out.append(
            _joint(
                f"{side}_arm_joint{i + 1}",
                "revolute",
                parent,
                link,
                f"0 0 {z0:.4f}",
                axis=axis,
                lower=-lim,
                upper=lim,
                effort=ARM_EFFORT_NM[i],
                velocity=ARM_VEL[i],
            )
        )
        parent = link
    out.append(_link(f"{side}_flange"))
    out.append(_joint(f"{side}_flange_joint", "fixed", parent, f"{side}_flange", f"0 0 {FLANGE_OFFSET_M}"))
    return "".join(out)


def _gripper() -> str:
    """Left 3-finger gripper; closing direction is the flange x axis."""
    out = []
    out.append(
        _link(
            "left_gripper_palm",
            _geom('<box size="0.15 0.11 0.05"/>', "0 0 0.025", color="dark"),
            0.6,
            (0.15, 0.11, 0.05),
        )
    )
    out.append(_joint("left_gripper_palm_joint", "fixed", "left_flange", "left_gripper_palm", "0 0 0"))
    # finger bases at the palm's face (z = 0.05); A on -x (one finger), B and C on +x
    fingers = {"a": (-0.065, 0.0, 1.0), "b": (0.065, 0.032, -1.0), "c": (0.065, -0.032, -1.0)}
    for name, (x, y, s) in fingers.items():
        prox = f"left_finger_{name}_proximal"
        dist = f"left_finger_{name}_distal"
        out.append(
            _link(prox, _geom('<box size="0.02 0.026 0.06"/>', "0 0 0.03", color="dark"), 0.05, (0.02, 0.026, 0.06))
        )
        # proximal joint: positive closes (rotates the finger tip toward the centre)
        out.append(
            _joint(
                f"left_finger_{name}_joint1",
                "revolute",
                "left_gripper_palm",
                prox,
                f"{x} {y} 0.05",
                axis=f"0 {s:.0f} 0",
                lower=-0.35,
                upper=1.2,
                effort=12.0,
                velocity=2.0,
            )
        )
        out.append(
            _link(dist, _geom('<box size="0.018 0.026 0.05"/>', "0 0 0.025", color="pad"), 0.04, (0.018, 0.026, 0.05))
        )
        out.append(
            _joint(
                f"left_finger_{name}_joint2",
                "revolute",
                prox,
                dist,
                "0 0 0.06",
                axis=f"0 {s:.0f} 0",
                lower=-0.6,
                upper=1.2,
                effort=8.0,
                velocity=2.0,
            )
        )
    out.append(_link("left_ee"))
    out.append(_joint("left_ee_joint", "fixed", "left_flange", "left_ee", "0 0 0.13"))
    return "".join(out)


def _hand() -> str:
    """Right anthropomorphic hand; fingers extend along flange z and curl toward +x (palm normal)."""
    out = []
    # palm long enough that thumb and finger bases enclose a 6 cm cylinder (0.07 m clear between them)
    out.append(
        _link(
            "right_hand_palm",
            _geom(f'<box size="0.03 0.085 {PALM_LENGTH_M}"/>', f"0 0 {PALM_LENGTH_M / 2}", color="skin"),
            0.5,
            (0.03, 0.085, PALM_LENGTH_M),
        )
    )
    out.append(_joint("right_hand_palm_joint", "fixed", "right_flange", "right_hand_palm", "0 0 0"))
    fingers = {"index": 0.030, "middle": 0.009, "ring": -0.012, "little": -0.032}
    lengths = {"index": (0.05, 0.040), "middle": (0.055, 0.043), "ring": (0.05, 0.040), "little": (0.042, 0.032)}
    for name, y in fingers.items():
        l1, l2 = lengths[name]
        prox = f"right_{name}_proximal"
        dist = f"right_{name}_distal"
        out.append(
            _link(
                prox, _geom(f'<box size="0.018 0.018 {l1}"/>', f"0 0 {l1 / 2}", color="skin"), 0.03, (0.018, 0.018, l1)
            )
        )
        # axis +y: positive angle curls the finger toward +x (palm side)
        out.append(
            _joint(
                f"right_{name}_joint1",
                "revolute",
                "right_hand_palm",
                prox,
                f"0.0 {y} {PALM_LENGTH_M}",
                axis="0 1 0",
                lower=-0.2,
                upper=1.6,
                effort=6.0,
                velocity=2.5,
            )
        )
        out.append(
            _link(
                dist, _geom(f'<box size="0.016 0.016 {l2}"/>', f"0 0 {l2 / 2}", color="pad"), 0.02, (0.016, 0.016, l2)
            )
        )
        out.append(
            _joint(
                f"right_{name}_joint2",
                "revolute",
                prox,
                dist,
                f"0 0 {l1}",
                axis="0 1 0",
                lower=0.0,
                upper=RIGHT_DISTAL_UPPER_RAD,
                effort=4.0,
                velocity=2.5,
            )
        )
    out.append(_link("right_index_tip"))
    out.append(
        _joint("right_index_tip_joint", "fixed", "right_index_distal", "right_index_tip",
               f"0.008 0 {lengths['index'][1] - INDEX_PAD_FROM_END_M}")  # distal half-thickness 0.008
    )
    # thumb: base on the palm's +y edge (the index side, as on a human right hand) near the wrist;
    # joint0 opposes it about -z (swings it from the palm plane toward the palm normal +x),
    # joints 1 and 2 flex it about +x (curl it toward the fingers)
    out.append(_link("right_thumb_base", _geom('<box size="0.02 0.02 0.02"/>', color="skin"), 0.02, (0.02, 0.02, 0.02)))
    out.append(
        _joint(
            "right_thumb_joint0",
            "revolute",
            "right_hand_palm",
            "right_thumb_base",
            "0.01 0.056 0.025",
            axis="0 0 -1",
            lower=0.0,
            upper=1.6,
            effort=6.0,
            velocity=2.5,
        )
    )
    out.append(
        _link(
            "right_thumb_proximal",
            _geom('<box size="0.02 0.045 0.02"/>', "0 0.0225 0", color="skin"),
            0.03,
            (0.02, 0.045, 0.02),
        )
    )
    out.append(
        _joint(
            "right_thumb_joint1",
            "revolute",
            "right_thumb_base",
            "right_thumb_proximal",
            "0 0 0",
            axis="1 0 0",
            lower=-0.2,
            upper=1.4,
            effort=6.0,
            velocity=2.5,
        )
    )
    out.append(
        _link(
            "right_thumb_distal",
            _geom('<box size="0.018 0.04 0.018"/>', "0 0.02 0", color="pad"),
            0.02,
            (0.018, 0.04, 0.018),
        )
    )
    out.append(
        _joint(
            "right_thumb_joint2",
            "revolute",
            "right_thumb_proximal",
            "right_thumb_distal",
            "0 0.045 0",
            axis="1 0 0",
            lower=0.0,
            upper=1.4,
            effort=4.0,
            velocity=2.5,
        )
    )
    out.append(_link("right_palm_center"))
    out.append(_joint("right_palm_center_joint", "fixed", "right_flange", "right_palm_center", "0.015 0 0.07"))
    return "".join(out)


def _head() -> str:
    out = []
    # the head on a neck that raises the camera 0.35 m above the torso, so the view pose (0.6 m along the
    # optical axis) lies well above the table
    neck = _geom('<cylinder radius="0.04" length="0.33"/>', "-0.10 0 -0.185", color="grey")
    out.append(_link("head", _geom('<box size="0.08 0.26 0.07"/>', color="dark") + neck, 0.5, (0.08, 0.26, 0.07)))
    out.append(_joint("head_joint", "fixed", "torso", "head", "0.10 0 1.00"))
    # optical frame: z forward (looking down ~55 deg toward the table), x right, y down
    pitch = math.radians(55.0)
    # R = Rx(-(90 deg + pitch)) * then yaw so x points to -y_world (right)
    out.append(_link("head_camera_optical"))
    out.append(
        _joint(
            "head_camera_optical_joint",
            "fixed",
            "head",
            "head_camera_optical",
            "0.05 0 0",
            f"{-(math.pi / 2 + pitch):.6f} 0 {-math.pi / 2:.6f}",
        )
    )
    return "".join(out)


def build() -> str:
    materials = (
        '<material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>'
        '<material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>'
        '<material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>'
        '<material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>'
        '<material name="pad"><color rgba="0.1 0.1 0.1 1"/></material>'
        '<material name="skin"><color rgba="0.85 0.75 0.65 1"/></material>\n'
    )
    parts = [
        '<?xml version="1.0"?>\n<!-- generated by config/robot/generate_urdf.py; do not edit by hand -->\n',
        '<robot name="dualarm">\n',
        materials,
    ]
    parts.append(
        _link("base_link", _geom('<box size="0.30 0.40 0.05"/>', "0 0 0.025", color="dark"), 20.0, (0.3, 0.4, 0.05))
    )
    parts.append(
        _link("torso", _geom('<box size="0.22 0.30 0.70"/>', "-0.02 0 0.30", color="grey"), 15.0, (0.22, 0.3, 0.7))
    )
    parts.append(_joint("torso_joint", "fixed", "base_link", "torso", "-0.05 0 0.55"))
    parts.append(_head())
    parts.append(_arm("left", 1.0))
    parts.append(_arm("right", -1.0))
    parts.append(_gripper())
    parts.append(_hand())
    parts.append("</robot>\n")
    return "".join(parts)


if __name__ == "__main__":
    out = Path(__file__).with_name("dualarm.urdf")
    out.write_text(build())
    print(f"wrote {out}")

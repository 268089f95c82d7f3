"""Ground-truth evaluation of DESIGN.md §4 (simulator only; never fed to the pipeline).

Contacts are classified by the robot link they touch: the left hand (``left_finger*``,
``left_gripper*``), the right hand (``right_hand*``, ``right_thumb*``, ``right_index*``,
``right_middle*``, ``right_ring*``, ``right_little*``), either arm (``*_arm_*``, flanges),
and the table.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from typing import Any

import pybullet as pb

from core.objects.category import load_category

LEFT_HAND_PREFIXES = ("left_finger", "left_gripper", "left_ee")
RIGHT_HAND_PREFIXES = ("right_hand", "right_thumb", "right_index", "right_middle", "right_ring",
                       "right_little", "right_palm")


def contact_report(client: int, object_body: int, robot_body: int, table_body: int,
                   link_names: dict[int, str]) -> dict[str, Any]:
    """Which parts touch the object now: {left_hand, right_hand, left_arm, right_arm, table, links}."""
    points = pb.getContactPoints(bodyA=object_body, physicsClientId=client)
    links: set[str] = set()
    table = False
    other = False
    for p in points:
        if p[2] == robot_body:
            links.add(link_names.get(p[4], str(p[4])))
        elif p[2] == table_body:
            table = True
        else:
            other = True
    left_hand = any(n.startswith(LEFT_HAND_PREFIXES) for n in links)
    right_hand = any(n.startswith(RIGHT_HAND_PREFIXES) for n in links)
    left_arm = any(n.startswith(("left_arm", "left_flange")) for n in links)
    right_arm = any(n.startswith(("right_arm", "right_flange")) for n in links)
    return {"left_hand": left_hand, "right_hand": right_hand, "left_arm": left_arm, "right_arm": right_arm,
            "table": table, "other": other, "links": sorted(links)}


def hands_touching(client: int, robot_body: int, link_names: dict[int, str]) -> list[str]:
    """Right-hand links touching left-hand links now, as ``right_link/left_link`` (sorted): fingers of one hand
    that stopped on the other hand instead of the object."""
    pairs = set()
    for p in pb.getContactPoints(bodyA=robot_body, bodyB=robot_body, physicsClientId=client):
        a, b = link_names.get(p[3], ""), link_names.get(p[4], "")
        if a.startswith(LEFT_HAND_PREFIXES):
            a, b = b, a
        if a.startswith(RIGHT_HAND_PREFIXES) and b.startswith(LEFT_HAND_PREFIXES):
            pairs.add(f"{a}/{b}")
    return sorted(pairs)


def supportive_fingers(links: Iterable[str]) -> str:
    """The supportive gripper's fingers (``A``, ``B``, ``C``) among ``links`` (robot links touching the object),
    in that order, e.g. ``AC``."""
    names = list(links)
    return "".join(f.upper() for f in "abc" if any(n.startswith(f"left_finger_{f}_") for n in names))


def held_by_right_alone(report: dict[str, Any]) -> bool:
    """The right hand touches the object and nothing else does (arm, left hand, table)."""
    return bool(report["right_hand"] and not (report["left_hand"] or report["left_arm"] or report["table"]
                                              or report["other"]))


@functools.cache
def success_rule(category: str) -> tuple[str, float]:
    """The category's functional success rule (``success`` in its ``category.yaml``): the robot frame judged against
    the functional point (a key of robot.yaml's ``frames``) and its tolerance [m]."""
    config = load_category(category)
    return config.success_frame, config.success_tolerance_m

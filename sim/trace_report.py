"""Handover report from the stand-in's ground-truth traces (``--debug-trace``), for debugging only.

``.venv/bin/python -m sim.trace_report TRACE.jsonl [TRACE.jsonl ...]``

For every right-hand close on the object while the left hand holds it (the first close after the right
hand opened), one JSON line: when, which right-hand links touch left-hand links once the fingers settled
(``hands_touch``: fingers that stopped on the other hand instead of the object), which right-hand links touch
the object, and what followed — ``backed_off`` (the right hand opened before the left did), ``held`` (the
right hand alone touches the object ``hold_s`` after the left hand opened), ``fell`` (on the table, or touched
by nothing), ``unclear`` (the left hand still touches it) or ``unknown`` (the trace ends first). Then one
summary line: how many closes, how many with the hands touching, the outcomes split by that, and the touching
link pairs.

For every supportive hold (a left-hand close that ends with the object in the left hand) one ``{"hold": ...}``
line too: which of the gripper's fingers A, B, C touch the object once the fingers settled, the share of the
hold with all three on it, and how far the object turned in the gripper (``left_ee``) from there until the left
hand opened (or the trace ended); the summary splits them by whether all three stayed on. It reads only the trace
files; nothing of it reaches the executive.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from sim.evaluate import supportive_fingers

SETTLE_S = 1.0  # the fingers have settled this long after a close command [s]
STEP_RAD = 0.2  # a command closes (opens) a hand when its mean target lies this much above (below) the previous
HOLD_S = 3.0  # the outcome is judged this long after the left hand opened [s]
ALL_THREE_SHARE = 0.95  # a hold with all three fingers on the object in this share of its lines counts as three-finger


def read_trace(path: str | Path) -> list[dict[str, Any]]:
    """The trace's lines in order.

    Raises:
        ValueError: the file is missing or a line is not a JSON object.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: no such trace file")
    lines: list[dict[str, Any]] = []
    for k, text in enumerate(p.read_text().splitlines(), start=1):
        if not text.strip():
            continue
        try:
            line = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"{p}:{k}: not JSON ({e.msg})") from e
        if not isinstance(line, dict) or "t" not in line:
            raise ValueError(f"{p}:{k}: not a trace line (a JSON object with 't')")
        lines.append(line)
    return lines


def _pose_at(poses: list[dict[str, Any]], t: float) -> dict[str, Any] | None:
    """The last pose line at or before ``t`` (None before the first)."""
    before = [p for p in poses if p["t"] <= t + 1e-9]
    return before[-1] if before else None


def _after_release(pose: dict[str, Any] | None) -> str:
    """``held`` (the right hand alone touches it), ``fell`` (on the table, or touched by nothing), else
    ``unclear`` (the left hand still touches it)."""
    contacts = set(pose["contacts"]) if pose is not None else set()
    if "table" in contacts or not contacts:
        return "fell"
    if "left_hand" in contacts or "right_hand" not in contacts:
        return "unclear"
    return "held"


def _previous_means(hands: list[dict[str, Any]]) -> list[float | None]:
    """For each hand command, the mean commanded position of the same hand's command before it (None: first)."""
    last: dict[str, float] = {}
    out: list[float | None] = []
    for h in hands:
        side = str(h.get("side"))
        out.append(last.get(side))
        last[side] = float(h.get("mean_position", 0.0))
    return out


def handover_closes(lines: list[dict[str, Any]], hold_s: float = HOLD_S) -> list[dict[str, Any]]:
    """One record per right-hand close on the object held in the left hand (see the module docstring).

    A command closes a hand when its mean commanded position lies ``STEP_RAD`` above that of the hand's command
    before it (the first one: above ``STEP_RAD``), and opens it when it lies ``STEP_RAD`` below.
    """
    poses = [x for x in lines if "event" not in x and "contacts" in x]
    hands = [x for x in lines if x.get("event") == "hand"]
    prev = _previous_means(hands)
    mean = [float(h.get("mean_position", 0.0)) for h in hands]
    end_t = lines[-1]["t"] if lines else 0.0
    out: list[dict[str, Any]] = []
    right_open = True
    for k, h in enumerate(hands):
        if h.get("side") != "right":
            continue
        p = prev[k]
        if not mean[k] > (p if p is not None else 0.0) + STEP_RAD:
            right_open = right_open or (p is not None and mean[k] < p - STEP_RAD)
            continue
        first, right_open = right_open, False
        state = h.get("state", {})
        if not first or "left_hand" not in state.get("contacts", []):
            continue
        settled = _pose_at(poses, h["t"] + SETTLE_S) or state
        record: dict[str, Any] = {"t": h["t"], "hands_touch": settled.get("hands_touch"),  # None: not in the trace
                                  "right_links": [n for n in settled.get("links", []) if n.startswith("right_")],
                                  "tip_mm": settled.get("tip_mm"), "outcome": "unknown"}
        for j in range(k + 1, len(hands)):
            before = prev[j]
            opens = before is not None and mean[j] < before - STEP_RAD
            if hands[j].get("side") == "right" and opens:
                record["outcome"] = "backed_off"
                break
            if hands[j].get("side") == "left" and opens:
                t_judge = hands[j]["t"] + hold_s
                if t_judge <= end_t:
                    record["outcome"] = _after_release(_pose_at(poses, t_judge))
                break
        out.append(record)
    return out


def _left_fingers(pose: dict[str, Any]) -> str:
    """The supportive gripper's fingers on the object in a pose line, e.g. ``AC``."""
    return supportive_fingers(pose.get("links", []))


def supportive_holds(lines: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One record per left-hand close that leaves the object in the left hand (see the module docstring):
    ``t``, ``fingers`` once settled, ``all_three_share`` of the pose lines until the left hand opens,
    ``max_turn_deg`` / ``end_turn_deg`` of the object in ``left_ee`` from the settled pose, ``hold_s``."""
    poses = [x for x in lines if "event" not in x and "in_left_ee" in x and "links" in x]
    hands = [x for x in lines if x.get("event") == "hand"]
    prev = _previous_means(hands)
    out: list[dict[str, Any]] = []
    for k, h in enumerate(hands):
        p = prev[k]
        mean = float(h.get("mean_position", 0.0))
        if h.get("side") != "left" or not mean > (p if p is not None else 0.0) + STEP_RAD:
            continue
        t0 = h["t"] + SETTLE_S
        start = next((x for x in poses if x["t"] >= t0), None)
        if start is None or not _left_fingers(start):
            continue  # the trace ends first, or the gripper closed on nothing
        t1 = next((g["t"] for g, before in zip(hands[k + 1:], prev[k + 1:], strict=True) if g.get("side") == "left"
                   and before is not None and float(g.get("mean_position", 0.0)) < before - STEP_RAD), lines[-1]["t"])
        held = [x for x in poses if start["t"] <= x["t"] <= t1 and _left_fingers(x)]
        if not held:
            continue  # the hand opened again before the fingers settled (e.g. the leaf's side re-grasp)
        r0 = Rotation.from_quat(start["in_left_ee"]["q"])
        turns = [float(np.degrees((r0.inv() * Rotation.from_quat(x["in_left_ee"]["q"])).magnitude())) for x in held]
        out.append({"t": h["t"], "fingers": _left_fingers(start),
                    "all_three_share": round(sum(_left_fingers(x) == "ABC" for x in held) / len(held), 2),
                    "max_turn_deg": round(max(turns), 1), "end_turn_deg": round(turns[-1], 1),
                    "hold_s": round(held[-1]["t"] - start["t"], 1)})
    return out


def hold_summary(holds: list[dict[str, Any]]) -> dict[str, Any]:
    """Holds with all three fingers on the object throughout (``all_three``, ``ALL_THREE_SHARE`` of the lines) and
    the others (``fewer``): how many, the median and largest of their largest turns [deg]."""
    by: dict[str, list[float]] = {}
    for h in holds:
        by.setdefault("all_three" if h["all_three_share"] >= ALL_THREE_SHARE else "fewer", []).append(
            h["max_turn_deg"])
    return {f: {"holds": len(v), "max_turn_deg_median": round(float(np.median(v)), 1),
                "max_turn_deg_max": max(v)} for f, v in sorted(by.items())}


def summary(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Closes, how many with the hands touching, outcomes split by that (``not_traced``: a trace without the
    hand contacts), the touching link pairs."""
    split: dict[str, Counter[str]] = {"touching": Counter(), "clear": Counter(), "not_traced": Counter()}
    pairs: Counter[str] = Counter()
    for r in records:
        touch = r["hands_touch"]
        split["not_traced" if touch is None else "touching" if touch else "clear"][r["outcome"]] += 1
        pairs.update(touch or [])
    return {"closes": len(records), "touching": sum(bool(r["hands_touch"]) for r in records),
            "outcomes": {k: dict(v) for k, v in split.items()}, "pairs": dict(pairs.most_common())}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("traces", nargs="+", help="--debug-trace files")
    ap.add_argument("--hold-s", type=float, default=HOLD_S, help="judge the hold this long after the left opens")
    args = ap.parse_args(argv)
    if not args.hold_s > 0:
        print(f"trace_report: --hold-s must be > 0, got {args.hold_s}", file=sys.stderr)
        return 2
    records: list[dict[str, Any]] = []
    holds: list[dict[str, Any]] = []
    for path in args.traces:
        try:
            lines = read_trace(path)
            closes, supportive = handover_closes(lines, args.hold_s), supportive_holds(lines)
        except ValueError as e:
            print(f"trace_report: {e}", file=sys.stderr)
            return 2
        except (KeyError, TypeError, IndexError) as e:
            print(f"trace_report: {path}: a trace line lacks a field or has the wrong type ({e!r})", file=sys.stderr)
            return 2
        for r in closes:
            r = {"trace": str(path), **r}
            records.append(r)
            print(json.dumps(r))
        for h in supportive:
            holds.append(h)
            print(json.dumps({"trace": str(path), "hold": h}))
    print(json.dumps({"summary": {**summary(records), "holds": hold_summary(holds)}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Handover report from the stand-in's ground-truth traces (``--debug-trace``), for debugging only.

``.venv/bin/python -m sim.trace_report TRACE.jsonl [TRACE.jsonl ...]``

For every right-hand close on the object while the left hand holds it (the first close after the right
hand opened), one JSON line: when, which right-hand links touch left-hand links once the fingers settled
(``hands_touch``: fingers that stopped on the other hand instead of the object), which right-hand links touch
the object, and what followed — ``backed_off`` (the right hand opened before the left did), ``held`` (the
right hand alone touches the object ``hold_s`` after the left hand opened), ``fell`` (on the table, or touched
by nothing), ``unclear`` (the left hand still touches it) or ``unknown`` (the trace ends first). Then one
summary line: how many closes, how many with the hands touching, the outcomes split by that, and the touching
link pairs. It reads only the trace files; nothing of it reaches the executive.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

SETTLE_S = 1.0  # the fingers have settled this long after a close command [s]
STEP_RAD = 0.2  # a command closes (opens) a hand when its mean target lies this much above (below) the previous
HOLD_S = 3.0  # the outcome is judged this long after the left hand opened [s]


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
        record: dict[str, Any] = {"t": h["t"], "hands_touch": settled.get("hands_touch"),  # None: an older trace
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


def summary(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Closes, how many with the hands touching, outcomes split by that (``not_traced``: a trace written before
    the hand contacts were), the touching link pairs."""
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
    for path in args.traces:
        try:
            lines = read_trace(path)
        except ValueError as e:
            print(f"trace_report: {e}", file=sys.stderr)
            return 2
        for r in handover_closes(lines, args.hold_s):
            r = {"trace": str(path), **r}
            records.append(r)
            print(json.dumps(r))
    print(json.dumps({"summary": summary(records)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())

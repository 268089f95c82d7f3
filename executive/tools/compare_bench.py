"""Compare two ``regrasp bench paper`` results trial by trial, timings aside.

``python -m executive.tools.compare_bench A.json B.json [--trial0]`` prints how many trials the two share and which
differ in outcome, verdicts, failure stage, cause, message, functional distance or seed; exit 0 when none differ,
1 when some do, 2 on unreadable input. Trials are keyed by category, instance, yaw and trial index; ``--trial0``
compares the trial-0 runs only (those of ``--trials 1``). Under the lockstep clock two runs of the same code and
seed must agree whatever the number of workers.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

KEYS = ("outcome", "functional", "grasp", "cause", "stage", "message", "functional_distance_m", "seed")
Key = tuple[str, str, float, int]


def trials(result: dict[str, Any], trial0: bool = False) -> dict[Key, dict[str, Any]]:
    """The runs of a bench paper result by (category, instance, yaw [deg], trial), their compared fields only."""
    out: dict[Key, dict[str, Any]] = {}
    for category, c in result["categories"].items():
        for instance, i in c["instances"].items():
            for r in i["runs"]:
                if not trial0 or r["trial"] == 0:
                    out[(category, instance, float(r["yaw_deg"]), int(r["trial"]))] = {k: r.get(k) for k in KEYS}
    return out


def compare(a: dict[str, Any], b: dict[str, Any], trial0: bool = False) -> dict[str, Any]:
    """``{common, differ: [key...], only_a, only_b}`` of two bench paper results."""
    ta, tb = trials(a, trial0), trials(b, trial0)
    common = sorted(set(ta) & set(tb))
    return {"common": len(common), "differ": [k for k in common if ta[k] != tb[k]],
            "only_a": sorted(set(ta) - set(tb)), "only_b": sorted(set(tb) - set(ta))}


def _load(path: str) -> dict[str, Any]:
    try:
        data = json.loads(Path(path).read_text())
        data["categories"]  # noqa: B018 - the shape of a bench paper result
        return data
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise SystemExit(f"compare_bench: {path} is not a bench paper result ({type(e).__name__}: {e})") from None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m executive.tools.compare_bench",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--trial0", action="store_true", help="compare the trial-0 runs only")
    args = parser.parse_args(argv)
    try:
        a, b = _load(args.a), _load(args.b)
    except SystemExit as e:
        print(e, file=sys.stderr)
        return 2
    out = compare(a, b, args.trial0)
    print(f"{out['common']} trials in common, {len(out['differ'])} differ; only in A: {len(out['only_a'])}, "
          f"only in B: {len(out['only_b'])}")
    ta, tb = trials(a, args.trial0), trials(b, args.trial0)
    for key in out["differ"]:
        print(f"{key}:\n  A {ta[key]}\n  B {tb[key]}")
    return 1 if out["differ"] or out["only_a"] or out["only_b"] else 0


if __name__ == "__main__":
    sys.exit(main())

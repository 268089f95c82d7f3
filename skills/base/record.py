"""What a skill believes, written to the run record (the leaves' side of ``executive.record``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skills.base.context import SkillContext


def record_estimate(ctx: SkillContext, stage: str, **poses: Any) -> None:
    """Write what a skill believes (poses as 4x4 lists, points) to the run record as an ``estimate`` event,
    stamped with the robot time: comparing a run with the stand-in's ground truth starts from these."""
    if ctx.recorder is None:
        return
    try:
        robot_t = float(ctx.client.joint_state().stamp_s)
    except Exception:  # noqa: BLE001 - a record line never fails a skill
        robot_t = None
    ctx.recorder.event("estimate", stage=stage, robot_t=robot_t,
                       **{k: np.round(np.asarray(v, dtype=float), 5).tolist() for k, v in poses.items()})

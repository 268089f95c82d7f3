"""Hold verdicts: squeeze the hand again and ask the camera whether the object is still held.

Every function runs in a leaf's worker thread over the context's ``RobotClient``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from skills.base.context import SkillContext
from skills.base.leaf import Failed
from skills.grasp.evidence import ObjectEvidence, object_evidence
from skills.grasp.inhand import MIN_SEEN, HoldCheck
from skills.robot.models import kinematics
from skills.robot.motion import command_hand, measured_q, wait_robot_time

HOLD_CONFIRM_S = 1.5  # robot time before the second look that confirms the right hand's hold [s]


def squeeze_left(ctx: SkillContext) -> Any:
    """Close the left gripper again (its closed preset, its preset efforts) and judge the fingers anew: after a
    stall they keep their last targets, so where they stand cannot tell whether the object has slipped out;
    closed again, they stop short only on something between them. Returns the ``HoldCheck``."""
    from skills.grasp.inhand import fingers_hold

    robot = ctx.robot
    open_q, closed_q = robot.hand_preset("left", "open"), robot.hand_preset("left", "closed")
    reply = command_hand(ctx, "left", closed_q, robot.hand_preset("left", "max_effort_nm"))
    return fingers_hold(reply.state.as_dict(), open_q, closed_q, reply.stalled)


def verify_right_hold(ctx: SkillContext, registration: Any, T_palm_object: np.ndarray, tol_m: float,
                      image: str = "handover_done") -> tuple[Failed | None, str]:
    """Is the object in the right hand (the other hand is away)? ``object_dropped`` unless it is.

    The fingers keep their stall positions when what stopped them goes (the object slipped out, or they
    had closed on the other hand), so the hand squeezes again: fingers that stop short now hold the object,
    the only thing left between them, unless the camera sees through where ``T_palm_object`` (the object in
    the palm frame) puts it (fingers can also stop on each other). Fingers that close fully may still wrap a
    thin handle: then the camera must see the object there. The grasp's hold joints (the spray bottle's
    thumb) closing fully mean the hand holds nothing, whatever else the camera sees there.

    Returns:
        (failure or None, feedback for a hold).
    """
    from skills.grasp.inhand import fingers_hold

    grasp, robot = ctx.category.grasp, ctx.robot
    regrip = command_hand(ctx, "right", grasp.closed_map(), grasp.effort_map())
    after = fingers_hold(regrip.state.as_dict(), grasp.open_map(), grasp.closed_map(), regrip.stalled)
    q = measured_q(ctx)
    T_world_palm = kinematics(ctx).model.fk(q, robot.frames["right_palm_center"])
    frame = ctx.client.capture(robot.camera.name)
    if ctx.recorder is not None:
        ctx.recorder.save_image(image, frame.rgb, frame.depth)
    T_world_expected, above_z = T_world_palm @ T_palm_object, robot.table.top_z + 0.01
    seen = object_evidence(ctx, q, "right", frame, registration, T_world_expected, tol_m, above_z)

    def look_again() -> ObjectEvidence:
        wait_robot_time(ctx, HOLD_CONFIRM_S)
        again = ctx.client.capture(robot.camera.name)
        if ctx.recorder is not None:
            ctx.recorder.save_image(f"{image}_again", again.rgb, again.depth)
        return object_evidence(ctx, measured_q(ctx), "right", again, registration, T_world_expected, tol_m, above_z)

    return right_hold_verdict(after, grasp.hold_joints, seen, look_again)


def right_hold_verdict(after: Any, hold_joints: tuple[str, ...], seen: ObjectEvidence,
                       look_again: Callable[[], ObjectEvidence]) -> tuple[Failed | None, str]:
    """The decision of :func:`verify_right_hold` from the re-squeezed fingers (a ``HoldCheck``), the grasp's
    hold joints and the camera's evidence; ``look_again`` waits ``HOLD_CONFIRM_S`` of robot time and looks once
    more. Every hold is confirmed by that second look: an object that was in the hand at the first look can be
    sliding out of it (seen in the hand, with the fingers stopped short on it or closed fully around a handle, it
    can still end on the floor)."""
    view = f"{seen.seen} points seen" if seen.present else "not seen where expected"
    loose = after.loose(hold_joints)
    if loose:  # the thumb closed fully: nothing is between it and the fingers, whatever the camera sees there (a
        # bottle fallen upright right below the hand, or the right wrist, can fill the view where it should be)
        return Failed("object_dropped", f"the right hand lost the object: {', '.join(loose)} closed on nothing "
                      f"({after.reason}; {seen.describe()})", {"closure": after.closure, "points": seen.seen,
                                                              "seen_through": seen.seen_through}), ""
    if after.held and not seen.gone:
        again = look_again()
        if not again.gone:
            return None, (f"functional grasp held ({after.reason}; {view}; "
                          f"{again.seen} points seen {HOLD_CONFIRM_S:g} s later)")
        return Failed("object_dropped", f"the right hand lost the object: {after.reason}, {view} at first, "
                      f"{HOLD_CONFIRM_S:g} s later gone ({again.describe()})",
                      {"closure": after.closure, "points": again.seen, "seen_through": again.seen_through}), ""
    if seen.present:  # fingers that closed fully may wrap a thin handle (a category without hold joints): the weaker
        # evidence, so it must be seen there again (not merely not gone)
        again = look_again()
        if again.present:
            return None, (f"functional grasp held (the fingers wrap it fully; {view}, {again.seen} "
                          f"{HOLD_CONFIRM_S:g} s later)")
        return Failed("object_dropped", f"the right hand lost the object: {after.reason}; the camera saw it in the "
                      f"hand ({seen.seen} points), {HOLD_CONFIRM_S:g} s later no longer ({again.describe()})",
                      {"closure": after.closure, "points": again.seen, "seen_through": again.seen_through}), ""
    return Failed("object_dropped", f"the right hand lost the object: {after.reason}, and the camera does "
                  f"not see it in the hand ({seen.describe()})",
                  {"closure": after.closure, "points": seen.seen, "seen_through": seen.seen_through}), ""


def lift_verdict(seen: Any, on_table: Callable[[], int], squeeze: Callable[[], HoldCheck]
                 ) -> tuple[Failed | None, HoldCheck | None]:
    """The camera's word on the lifted object, after the fingers said they hold something.

    The gripper may hide the object from the head camera. It missed if the object is still seen where it lay
    (``on_table``: points seen there), or if the camera sees through where it should hang and nothing else is next
    to the gripper (``seen.gone``); but an object turned in the grasp can hang hidden under the gripper while the
    camera sees the table past where it should be. So then the fingers close again (``squeeze``): their last
    targets stay where they stalled when the object slips out, so their positions alone cannot tell, closed again
    they stop short only on something held. Hidden or held, the fingers' verdict stands (the view pose measures
    where the object sits).

    Args:
        seen: ``ObjectEvidence`` at the pose the grasp expects the object in.
        on_table: counts points seen where the object lay before the grasp (called only when it is not seen).
        squeeze: closes the fingers again and judges them (called only when the camera says gone).

    Returns:
        (``grasp_missed`` or None, the squeeze's ``HoldCheck`` when the fingers were closed again).
    """
    if seen.present:
        return None, None
    n_left = on_table()
    if n_left >= MIN_SEEN:
        return Failed("grasp_missed", f"the object is still where it lay ({n_left} points seen there, {seen.seen} in "
                      f"the gripper)", {"points": seen.seen, "points_on_table": n_left}), None
    if not seen.gone:
        return None, None
    again = squeeze()
    if again.held:
        return None, again
    return Failed("grasp_missed", f"the camera sees through where the object should hang ({seen.describe()}) and the "
                  f"fingers close on nothing when closed again: {again.reason}",
                  {"points": seen.seen, "seen_through": seen.seen_through, "closure": again.closure}), again

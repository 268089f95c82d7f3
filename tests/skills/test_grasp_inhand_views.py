"""The camera's evidence that an object is, or is not, where a hand should hold it (pure numpy)."""

from __future__ import annotations

import numpy as np

from skills.grasp.inhand import outside_regions, surface_points_seen, surface_points_seen_through

K = np.array([[500.0, 0.0, 80.0], [0.0, 500.0, 60.0], [0.0, 0.0, 1.0]])
T_CAM = np.eye(4)  # the optical frame at the world origin, looking along +z
SURFACE = np.array([[x, y, 1.0] for x in np.linspace(-0.05, 0.05, 11) for y in np.linspace(-0.04, 0.04, 9)])


def _depth(value: float) -> np.ndarray:
    return np.full((120, 160), value, dtype=np.float32)


def test_a_clear_view_past_the_expected_surface_is_evidence_of_absence() -> None:
    assert surface_points_seen_through(_depth(1.5), K, T_CAM, SURFACE, 0.03) == len(SURFACE)  # a wall behind it
    assert surface_points_seen_through(_depth(1.0), K, T_CAM, SURFACE, 0.03) == 0  # the surface is there
    assert surface_points_seen_through(_depth(0.6), K, T_CAM, SURFACE, 0.03) == 0  # hidden behind something
    missing = _depth(1.5)
    missing[:, :] = np.nan
    assert surface_points_seen_through(missing, K, T_CAM, SURFACE, 0.03) == 0  # no reading says nothing
    behind_camera = SURFACE * np.array([1.0, 1.0, -1.0])
    assert surface_points_seen_through(_depth(1.5), K, T_CAM, behind_camera, 0.03) == 0


def test_points_on_the_hand_do_not_count_as_the_object() -> None:
    observed = SURFACE + np.array([0.0, 0.0, 0.004])
    assert surface_points_seen(observed, SURFACE, 0.01) == len(SURFACE)
    hand = np.array([[0.05, 0.04, 1.0]])  # a hand sphere over one corner of the surface
    kept = surface_points_seen(observed, SURFACE, 0.01, hand, 0.03)
    inside = ~outside_regions(observed, hand, 0.03)
    assert 0 < inside.sum() < len(SURFACE) and kept == len(SURFACE) - inside.sum()
    # per-sphere radii
    assert outside_regions(observed, np.vstack([hand, [[0.0, 0.0, 1.0]]]), np.array([0.0, 1.0])).sum() == 0
    assert outside_regions(observed, np.zeros((0, 3)), 0.1).all()


def test_evidence_tells_present_absent_and_gone_apart() -> None:
    from skills.grasp.evidence import ObjectEvidence

    assert ObjectEvidence(500, 0).present and not ObjectEvidence(500, 900).absent
    hidden = ObjectEvidence(5, 10)  # neither seen nor seen through: the robot hides it
    assert not hidden.present and not hidden.absent and not hidden.gone
    turned = ObjectEvidence(5, 900, near_hand=400)  # not where expected, but something is in the hand
    assert turned.absent and not turned.gone
    assert ObjectEvidence(5, 900, near_hand=3).gone

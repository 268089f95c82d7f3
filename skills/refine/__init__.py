"""Refine: in-hand object pose correction by ICP at the view pose (T_view of the paper)."""

"""The run record keeps measured depth for offline re-runs: millimetres, intrinsics and camera pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from executive.record import RunRecorder


def test_a_capture_is_kept_as_measured_beside_its_picture(tmp_path: Path) -> None:
    rec = RunRecorder(tmp_path, seed=3)
    depth = np.full((4, 6), 0.6123)
    depth[0, 0] = 0.0  # no reading
    depth[1, 1] = np.nan
    K, T = np.array([[500.0, 0, 3], [0, 500.0, 2], [0, 0, 1]]), np.eye(4)
    T[:3, 3] = [0.1, 0.2, 1.5]
    rec.save_image("view_00", np.zeros((4, 6, 3)), depth, K, T)
    rec.save_image("view_00", None, depth, K, T)  # a retried stage: a second file, the first kept
    rec.save_image("scene_01", None, depth)  # no camera model given: the picture only
    images = rec.dir / "images"
    z = np.load(images / "view_00_depth.npz")
    assert z["depth_mm"].dtype == np.uint16 and z["depth_mm"][2, 3] == 612
    assert z["depth_mm"][0, 0] == 0 and z["depth_mm"][1, 1] == 0
    np.testing.assert_allclose(z["K"], K)
    np.testing.assert_allclose(z["T_world_camera"], T)
    assert (images / "view_00_2_depth.npz").exists() and (images / "view_00_depth.png").exists()
    assert (images / "scene_01_depth.png").exists() and not (images / "scene_01_depth.npz").exists()
    rec.close()

"""One camera convention: the ray-cast renderer's views turn the way ``garmentkit.camera`` does."""

import numpy as np
import torch

from garmentkit.camera import Camera, project
from garmentkit.render.raycast import Mesh, frame_pixels, render


def test_render_views_agree_with_the_training_camera():
    points = np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32) * [0.3, 0.2, 0.5]
    box = Mesh(points[:3] * 0 + np.eye(3, dtype=np.float32), np.array([[0, 1, 2]]))
    for yaw in (0.0, 35.0, -90.0, 150.0):
        frame = render([box], yaw_deg=yaw, size=64)
        pixels = frame_pixels(points, frame, yaw)
        camera = Camera(torch.tensor([[np.radians(yaw), 0.0, 0.0]]), torch.zeros(1, 2), torch.ones(1))
        uv = project(torch.from_numpy(points)[None], camera)[0].numpy()
        # same view up to a positive scale and a shift (no mirror, no turn the other way)
        design = np.concatenate([uv, np.ones((len(uv), 1))], axis=1)
        for axis in range(2):
            coef, residual, *_ = np.linalg.lstsq(design, pixels[:, axis], rcond=None)
            assert coef[axis] > 0 and abs(coef[1 - axis]) < 1e-3 * abs(coef[axis])
            assert np.allclose(design @ coef, pixels[:, axis], atol=1e-3)


def test_a_camera_moved_to_another_crop_sees_the_same_pixels():
    """``camera_on_crop``: the benchmark's oracle row puts the true camera (on the photo) on the detection's crop."""
    from garmentkit.frontend.crop import CropTransform
    from garmentkit.retargeting.photo_camera import PhotoCamera, camera_on_crop

    points = np.random.default_rng(0).normal(size=(50, 3)) * 0.4
    camera = np.array([0.7, 0.1, -0.05, 0.12, -0.3, 1.4], np.float32)
    photo, detection = CropTransform(0, 0, 512, 512), CropTransform(130, -40, 300, 256)
    moved = camera_on_crop(camera, photo, detection)
    seen = PhotoCamera.of(camera, photo, (512, 512)).project(points)
    np.testing.assert_allclose(PhotoCamera.of(moved, detection, (512, 512)).project(points), seen, atol=1e-3)

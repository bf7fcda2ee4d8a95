"""The training camera in a photo's pixels, and the frame the exported mesh is written in.

CRNet's camera (``garmentkit.camera``) maps canonical points to normalised coordinates of the
front end's square crop; the crop (``frontend.crop.CropTransform``) maps those to photo pixels. Both
are similarities, so together they are an orthographic camera of the photo:
``pixel = focal * (R @ X)[:2] + principal`` with ``R`` the camera's rotation (x right, y down,
depth away from the viewer) and ``focal`` in pixels per metre.

Exported meshes are in the photo's camera frame with OpenGL / glTF axes (x right, y up, z towards
the viewer), metres: ``mesh = diag(1, -1, -1) @ R @ X``, so ``pixel = (cx + f·x, cy - f·y)``.
"""

from dataclasses import dataclass

import numpy as np
import torch

from garmentkit.camera import Camera, rotation_matrix
from garmentkit.frontend.crop import CropTransform

#: Camera axes (x right, y down, depth away) to OpenGL axes (x right, y up, z towards the viewer).
TO_OPENGL = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class PhotoCamera:
    """An orthographic camera of a photo: ``pixel = focal * (rotation @ X)[:2] + principal``."""

    rotation: np.ndarray  # (3, 3) canonical -> camera axes
    focal: float  # pixels per metre
    principal: np.ndarray  # (2,) pixel of the canonical origin
    image_size: tuple[int, int]  # (width, height)

    @classmethod
    def of(cls, camera: np.ndarray, crop: CropTransform, image_size: tuple[int, int]) -> "PhotoCamera":
        """The photo camera of a CRNet camera vector (6,) on ``crop`` (pixel corners convention)."""
        vector = torch.as_tensor(np.asarray(camera, np.float32))[None]
        cam = Camera.from_vector(vector)
        half = crop.side / 2.0
        principal = np.array([crop.x0, crop.y0]) + half * (1.0 + cam.translation[0].numpy().astype(np.float64))
        return cls(rotation_matrix(cam.euler)[0].numpy().astype(np.float64), half * float(cam.scale[0]), principal, image_size)

    def project(self, points: np.ndarray) -> np.ndarray:
        """(N, 2) photo pixel coordinates (pixel corners: the first pixel's centre is 0.5) of canonical points (N, 3)."""
        return self.focal * (np.asarray(points, np.float64) @ self.rotation.T)[:, :2] + self.principal

    def to_mesh_frame(self, points: np.ndarray) -> np.ndarray:
        """Canonical points (N, 3) in the exported mesh frame (OpenGL axes of the photo camera, metres)."""
        return np.asarray(points, np.float64) @ (TO_OPENGL @ self.rotation).T

    def rays(self, width: int, height: int, window: tuple[int, int, int, int] | None = None,
             distance: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
        """Ray origins, row-major from the top-left pixel, through the pixel centres of a ``width`` x
        ``height`` rendering of the photo (scaled from its size), or only of its pixel ``window``
        (x0, y0, x1, y1; exclusive ends), and the view direction (3,), in the canonical frame."""
        x0, y0, x1, y1 = window or (0, 0, width, height)
        sx, sy = width / self.image_size[0], height / self.image_size[1]
        u = ((np.arange(x0, x1) + 0.5) / sx - self.principal[0]) / self.focal
        v = ((np.arange(y0, y1) + 0.5) / sy - self.principal[1]) / self.focal
        gx, gy = np.meshgrid(u.astype(np.float32), v.astype(np.float32))
        rotation = self.rotation.astype(np.float32)
        origins = gx.reshape(-1, 1) * rotation[0] + gy.reshape(-1, 1) * rotation[1] - distance * rotation[2]
        return origins.astype(np.float32), rotation[2]

    def as_json(self) -> dict:
        """The camera for other tools: intrinsics of the photo's pixels and the mesh frame."""
        f, (cx, cy) = self.focal, self.principal
        return {
            "model": "orthographic (weak perspective): pixel = K @ [x, -y, 1] for mesh points (x, y, z)",
            "image_size": {"width": self.image_size[0], "height": self.image_size[1]},
            "pixel_convention": "pixel corners: the centre of the top-left pixel is (0.5, 0.5)",
            "mesh_frame": "OpenGL axes of the photo camera: x right, y up, z towards the viewer; metres",
            "K": [[f, 0.0, float(cx)], [0.0, f, float(cy)]],
            "focal_px_per_m": f,
            "principal_px": [float(cx), float(cy)],
            "canonical_to_mesh": (TO_OPENGL @ self.rotation).tolist(),
            "canonical_frame": "garmentkit canonical: metres, Z up, body faces -Y, pelvis at the origin",
        }


def camera_on_crop(camera: np.ndarray, source: CropTransform, target: CropTransform) -> np.ndarray:
    """A camera vector (6,) on crop ``source`` of a photo, as the same camera on crop ``target``."""
    moved = np.asarray(camera, np.float64).copy()
    half_source, half_target = source.side / 2.0, target.side / 2.0
    principal = np.array([source.x0, source.y0]) + half_source * (1.0 + moved[3:5])
    moved[3:5] = (principal - np.array([target.x0, target.y0])) / half_target - 1.0
    moved[5] *= half_source / half_target
    return moved.astype(np.float32)


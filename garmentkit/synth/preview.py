"""A PNG grid of synthetic samples: the input ``s``, the garment projected on it, and 3D views.

One row per sample: (1) ``s`` as ``body2d.preview`` draws it; (2) the same with the visible
garment silhouette in blue, its visible vertices, and the contact anchors (red crosses: keypoint
anchors, green circles: projected region centroids); (3) body and garment seen by the sample's
camera, the view ``s`` was made from; (4) the same a quarter turn round.
"""

import math

import cv2
import numpy as np
import torch

from garmentkit import body2d
from garmentkit.camera import Camera, rotation_matrix, to_pixels
from garmentkit.garment.preview import BODY_COLOR, GARMENT_COLOR
from garmentkit.render.raycast import Mesh, Scene, mesh_colours, render, shade, weak_perspective_rays
from garmentkit.synth.sample import Sample

PANEL = 256


def _label(image: np.ndarray, text: str, color: tuple[int, int, int] = (255, 255, 255)) -> np.ndarray:
    cv2.putText(image, text, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.42, color, 1, cv2.LINE_AA)
    return image


def _pixels(uv: np.ndarray) -> np.ndarray:
    """Integer panel pixels of normalised crop coordinates."""
    return np.round(to_pixels(torch.from_numpy(np.asarray(uv, np.float32)), PANEL).numpy()).astype(int)


def sample_row(sample: Sample, body_faces: np.ndarray, garment_faces: np.ndarray) -> np.ndarray:
    """(PANEL, 4 * PANEL, 3) BGR row for one sample."""
    a = sample.arrays
    size = a["person_mask"].shape[-1]
    s = body2d.encode(body2d.Body2D(a["keypoints"], a["visibility"], size, a["person_mask"]), PANEL)
    first = body2d.preview(s)
    second = first.copy()
    mask = cv2.resize(a["garment_mask"].astype(np.uint8), (PANEL, PANEL), interpolation=cv2.INTER_NEAREST).astype(bool)
    second[mask] = (0.45 * second[mask] + 0.55 * np.array([200, 110, 40])).astype(np.uint8)
    visible = _pixels(a["garment_uv"][a["garment_visible"]])
    for x, y in visible[:: max(1, len(visible) // 250)]:
        cv2.circle(second, (int(x), int(y)), 1, (255, 230, 120), -1)
    for (ax, ay), (rx, ry) in zip(_pixels(a["anchor_uv"]), _pixels(a["region_uv"])):
        cv2.drawMarker(second, (int(ax), int(ay)), (40, 40, 255), cv2.MARKER_CROSS, 10, 2)
        cv2.circle(second, (int(rx), int(ry)), 5, (60, 220, 60), 2)
    meshes = [Mesh(sample.body_vertices, body_faces, BODY_COLOR), Mesh(sample.garment_vertices, garment_faces, GARMENT_COLOR)]
    camera = Camera.from_vector(torch.from_numpy(a["camera"])[None])
    origins, forward = weak_perspective_rays(rotation_matrix(camera.euler)[0].numpy(), float(camera.scale[0]),
                                             camera.translation[0].numpy(), PANEL)
    hits = Scene(meshes).cast(origins, forward)
    seen = shade(hits, forward, mesh_colours(hits, [m.color for m in meshes]), PANEL, (255, 255, 255))
    side = render(meshes, yaw_deg=math.degrees(float(a["camera"][0])) - 90, size=PANEL).image
    dark = (60, 60, 60)
    panels = [_label(first, "input s"), _label(second, "garment on s"),
              _label(cv2.cvtColor(seen, cv2.COLOR_RGB2BGR), "3D, the sample's camera", dark),
              _label(cv2.cvtColor(side, cv2.COLOR_RGB2BGR), "3D, a quarter turn", dark)]
    return np.concatenate(panels, axis=1)


def preview_grid(samples: list[Sample], body_faces: np.ndarray, garment_faces: np.ndarray, title: str) -> np.ndarray:
    """BGR image: a title strip and one row per sample."""
    rows = [sample_row(s, body_faces, garment_faces) for s in samples]
    strip = np.full((28, rows[0].shape[1], 3), 255, np.uint8)
    cv2.putText(strip, title, (8, 19), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    return np.concatenate([strip, *rows], axis=0)

"""Preview picture of a garment on the canonical body: front and side, textured when it has UVs
and a texture, contacts marked."""

import cv2
import numpy as np

from garmentkit.body.model import BodyModel
from garmentkit.garment.binding import GarmentBinding
from garmentkit.garment.uv import UVMap, read_texture
from garmentkit.render.raycast import Mesh, Render, frame_pixels, render
from garmentkit.garment.texturing import screen_texture, texture_colors

BODY_COLOR = (0.78, 0.72, 0.66)
GARMENT_COLOR = (0.20, 0.45, 0.85)
#: Distinct BGR colours for contact regions.
REGION_COLORS = [(0, 0, 230), (0, 160, 0), (0, 140, 255), (200, 0, 200), (200, 200, 0), (0, 200, 200),
                 (120, 60, 0), (60, 0, 120), (0, 90, 90), (90, 90, 0)]


def _texture_garment(panel: np.ndarray, frame: Render, uv: UVMap, texture: np.ndarray) -> None:
    """Colour the garment's pixels of ``panel`` (BGR; the garment drawn white, so its value is the
    shading) with ``texture``."""
    ys, xs = np.nonzero(frame.mesh_id == 1)
    color = texture_colors(texture, uv, frame.triangle_id[ys, xs], frame.barycentric[ys, xs])
    panel[ys, xs] = (color * (panel[ys, xs] / 255.0)).astype(np.uint8)


def preview_image(vertices: np.ndarray, faces: np.ndarray, binding: GarmentBinding, body: BodyModel,
                  title: str, size: int = 512, uv: UVMap | None = None) -> np.ndarray:
    """BGR image: front and side views of garment on body (textured when ``uv`` has a texture),
    contact vertices dotted by region."""
    textured = uv is not None and uv.texture is not None
    garment_color = (1.0, 1.0, 1.0) if textured else GARMENT_COLOR
    meshes = [Mesh(body.rest_vertices, body.faces, BODY_COLOR), Mesh(vertices, faces, garment_color)]
    panels = []
    for yaw in (0.0, -90.0):  # the front, the body's left side
        frame = render(meshes, yaw_deg=yaw, size=size)
        panel = cv2.cvtColor(frame.image, cv2.COLOR_RGB2BGR)
        if textured:
            texture = screen_texture(read_texture(uv.texture), vertices, faces, uv, frame.pixels_per_metre)
            _texture_garment(panel, frame, uv, texture)
        pixels = frame_pixels(vertices[binding.contact_vertices], frame, yaw)
        for (x, y), region in zip(pixels, binding.contact_region):
            xi, yi = int(round(x)), int(round(y))
            if 0 <= xi < size and 0 <= yi < size and frame.mesh_id[yi, xi] == 1:  # visible contacts only
                cv2.circle(panel, (xi, yi), 2, REGION_COLORS[region % len(REGION_COLORS)], -1, cv2.LINE_AA)
        cv2.putText(panel, "front" if yaw == 0 else "side", (10, size - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (60, 60, 60), 1, cv2.LINE_AA)
        panels.append(panel)
    image = np.concatenate(panels, axis=1)
    legend = np.full((26 + 20 * ((len(binding.region_names) + 3) // 4), image.shape[1], 3), 255, np.uint8)
    cv2.putText(legend, title, (10, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    for i, name in enumerate(binding.region_names):
        x, y = 10 + (i % 4) * (image.shape[1] // 4), 42 + (i // 4) * 20
        cv2.circle(legend, (x + 5, y - 5), 5, REGION_COLORS[i % len(REGION_COLORS)], -1)
        cv2.putText(legend, f"contact: {name}", (x + 16, y), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    return np.concatenate([legend, image], axis=0)

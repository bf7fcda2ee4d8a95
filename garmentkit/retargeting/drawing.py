"""Pictures of a retargeted garment: rendered into the photo, seen from other angles, diagnosed.

Everything is drawn with the ray caster (``render.raycast``) through ``PhotoCamera``, the same
camera the export writes, so what the pictures show is what another tool re-projecting the
exported mesh gets.
"""

import math

import cv2
import numpy as np

from garmentkit.garment.bundle import GarmentBundle
from garmentkit.garment.preview import GARMENT_COLOR
from garmentkit.render.raycast import Hits, Light, Mesh, Scene, render
from garmentkit.garment.texturing import screen_texture, texture_colors
from garmentkit.retargeting.photo_camera import PhotoCamera

#: Longest side of the pictures drawn over a photo (larger photos are drawn smaller, masks upscaled).
MAX_DRAWN_SIDE = 1280


def drawn_size(image_size: tuple[int, int]) -> tuple[int, int]:
    """(width, height) at which pictures of a photo of ``image_size`` are drawn."""
    width, height = image_size
    scale = min(1.0, MAX_DRAWN_SIDE / max(width, height))
    return max(1, round(width * scale)), max(1, round(height * scale))


def _shade(hits: Hits, forward: np.ndarray, vertices: np.ndarray, bundle: GarmentBundle, texture: np.ndarray | None,
           pixels_per_metre: float) -> np.ndarray:
    """(N, 3) uint8 RGB of the hits: Lambert shading, times the texture where there is one."""
    hit = hits.mesh_id == 0
    if texture is not None and bundle.uv is not None:
        texture = screen_texture(texture, vertices, bundle.faces, bundle.uv, pixels_per_metre)
        base = np.zeros((len(hits.depth), 3), np.float32)
        base[hit] = texture_colors(texture, bundle.uv, hits.triangle_id[hit], hits.barycentric[hit])[:, ::-1] / 255.0
    else:
        base = np.broadcast_to(np.asarray(GARMENT_COLOR, np.float32), (len(hits.depth), 3))
    return (Light().apply(base, hits.normals, forward) * 255).clip(0, 255).astype(np.uint8)


def _window(vertices: np.ndarray, camera: PhotoCamera, size: tuple[int, int]) -> tuple[int, int, int, int]:
    """The pixel box (x0, y0, x1, y1) of a ``size`` rendering that the garment can cover."""
    width, height = size
    pixels = camera.project(vertices) * (width / camera.image_size[0], height / camera.image_size[1])
    x0, y0 = np.floor(pixels.min(axis=0)).astype(int) - 2
    x1, y1 = np.ceil(pixels.max(axis=0)).astype(int) + 2
    return max(0, x0), max(0, y0), max(max(0, x0), min(width, x1)), max(max(0, y0), min(height, y1))


def render_in_photo(vertices: np.ndarray, bundle: GarmentBundle, camera: PhotoCamera, size: tuple[int, int],
                    texture: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The garment seen by the photo's camera at ``size`` (width, height): RGB (H, W, 3) uint8 and
    its mask (H, W) bool. ``texture`` (BGR) colours it through the bundle's UVs. Rays are cast only
    in the box the garment projects to."""
    width, height = size
    x0, y0, x1, y1 = _window(vertices, camera, size)
    rgb, mask = np.zeros((height, width, 3), np.uint8), np.zeros((height, width), bool)
    if x1 <= x0 or y1 <= y0:
        return rgb, mask
    origins, forward = camera.rays(width, height, (x0, y0, x1, y1))
    hits = Scene([Mesh(vertices, bundle.faces)]).cast(origins, forward)
    shaded = _shade(hits, forward, vertices, bundle, texture, camera.focal * width / camera.image_size[0])
    rgb[y0:y1, x0:x1] = shaded.reshape(y1 - y0, x1 - x0, 3)
    mask[y0:y1, x0:x1] = (hits.mesh_id == 0).reshape(y1 - y0, x1 - x0)
    return rgb, mask


def overlay(photo: np.ndarray, garment: np.ndarray, mask: np.ndarray, alpha: float) -> np.ndarray:
    """RGB: the rendered garment over ``photo`` (both at the garment's size) with opacity ``alpha``."""
    base = cv2.resize(photo, (mask.shape[1], mask.shape[0]), interpolation=cv2.INTER_AREA)
    out = base.copy()
    out[mask] = (alpha * garment[mask] + (1 - alpha) * base[mask]).astype(np.uint8)
    return out


def view_strip(vertices: np.ndarray, bundle: GarmentBundle, yaw: float, offsets: list[float], size: int,
               texture: np.ndarray | None = None) -> np.ndarray:
    """RGB strip of the garment turned by each offset (degrees) from the photo's view, about the vertical."""
    panels = []
    for offset in [0.0, *offsets]:
        yaw_deg = math.degrees(yaw) + offset
        frame = render([Mesh(vertices, bundle.faces, (1.0, 1.0, 1.0))], yaw_deg=yaw_deg, size=size, background=(245, 245, 245))
        panel = frame.image.copy()
        garment = frame.mesh_id == 0
        if texture is not None and bundle.uv is not None:
            scaled = screen_texture(texture, vertices, bundle.faces, bundle.uv, frame.pixels_per_metre)
            color = texture_colors(scaled, bundle.uv, frame.triangle_id[garment], frame.barycentric[garment])[:, ::-1]
            panel[garment] = (color * (panel[garment] / 255.0)).astype(np.uint8)
        else:
            panel[garment] = (panel[garment] * np.asarray(GARMENT_COLOR)).astype(np.uint8)
        label = "photo view" if offset == 0 else f"{offset:+.0f} deg"
        cv2.putText(panel, label, (8, size - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (60, 60, 60), 1, cv2.LINE_AA)
        panels.append(panel)
    return np.concatenate(panels, axis=1)

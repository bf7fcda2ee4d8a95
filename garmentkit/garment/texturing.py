"""Texture colours at ray hits: the hit triangle's corner UVs interpolated at the hit."""

import cv2
import numpy as np

from garmentkit.garment.uv import UVMap

#: ``cv2.remap`` takes maps under 32767 pixels a side: texel look-ups are laid out this wide.
_ROW = 1024


def texture_colors(texture: np.ndarray, uv: UVMap, triangles: np.ndarray, barycentric: np.ndarray) -> np.ndarray:
    """(N, C) colours of ``texture`` (H, W, C) at hits on ``triangles`` (N,) with ``barycentric``
    (N, 2) weights of corners 1 and 2 (``render.raycast.Hits``); bilinear, wrapping."""
    weights = np.concatenate([1 - barycentric.sum(axis=1, keepdims=True), barycentric], axis=1).clip(0, 1)
    texel = np.einsum("nc,ncd->nd", weights / weights.sum(axis=1, keepdims=True).clip(min=1e-9), uv.corners()[triangles])
    height, width = texture.shape[:2]
    rows = max(1, -(-len(texel) // _ROW))
    grid = np.zeros((rows * _ROW, 2), np.float32)
    grid[: len(texel)] = np.stack([texel[:, 0] * width, (1 - texel[:, 1]) * height], axis=1) - 0.5  # v up
    grid = grid.reshape(rows, _ROW, 2)
    color = cv2.remap(texture, grid[..., 0], grid[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
    return color.reshape(rows * _ROW, -1)[: len(texel)]


def screen_texture(texture: np.ndarray, vertices: np.ndarray, faces: np.ndarray, uv: UVMap,
                   pixels_per_metre: float) -> np.ndarray:
    """``texture`` scaled down to about one texel per screen pixel (area-averaged), so a fine weave
    does not alias into noise."""
    p = vertices[faces].astype(np.float64)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    t = uv.corners().astype(np.float64)
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    uv_area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum()
    texels_per_pixel = np.sqrt(uv_area * texture.shape[0] * texture.shape[1] / max(area, 1e-12)) / pixels_per_metre
    if texels_per_pixel <= 1:
        return texture
    return cv2.resize(texture, None, fx=1 / texels_per_pixel, fy=1 / texels_per_pixel, interpolation=cv2.INTER_AREA)

"""Square crops of a photo and the transform that maps every result back to the original pixels."""

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class CropTransform:
    """A square box (``x0``, ``y0``, ``side``: integer original pixels, may reach past the image
    edges) resized to ``size`` x ``size`` crop pixels. Crop pixel (u, v) covers original pixel
    ``(x0 + u / scale, y0 + v / scale)`` (pixel corners; a pixel centre is at +0.5)."""

    x0: int
    y0: int
    side: int
    size: int

    @property
    def scale(self) -> float:
        """Crop pixels per original pixel."""
        return self.size / self.side

    @property
    def box(self) -> tuple[int, int, int, int]:
        """(x0, y0, x1, y1) in original pixels."""
        return self.x0, self.y0, self.x0 + self.side, self.y0 + self.side

    def resized(self, size: int) -> "CropTransform":
        """The same box at another crop resolution."""
        return CropTransform(self.x0, self.y0, self.side, size)

    def to_crop(self, xy: np.ndarray) -> np.ndarray:
        """Original pixel coordinates (..., 2) to crop pixel coordinates."""
        return ((np.asarray(xy, np.float64) - (self.x0, self.y0)) * self.scale).astype(np.float32)

    def to_image(self, uv: np.ndarray) -> np.ndarray:
        """Crop pixel coordinates (..., 2) to original pixel coordinates."""
        return (np.asarray(uv, np.float64) / self.scale + (self.x0, self.y0)).astype(np.float32)

    def extract(self, image: np.ndarray) -> np.ndarray:
        """The crop of ``image`` (H, W[, C]); parts outside the image are zero, bool stays bool."""
        source = image.astype(np.uint8) * 255 if image.dtype == bool else image
        height, width = image.shape[:2]
        sx = sy = 1.0
        if self.scale < 0.5:  # antialias: shrink to about twice the crop resolution first
            small = (max(1, round(width * 2 * self.scale)), max(1, round(height * 2 * self.scale)))
            source = cv2.resize(source, small, interpolation=cv2.INTER_AREA)
            sx, sy = small[0] / width, small[1] / height
        s = self.scale
        matrix = _index_affine(s / sx, s / sy, -self.x0 * s, -self.y0 * s)
        crop = cv2.warpAffine(source, matrix, (self.size, self.size), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        return crop > 127 if image.dtype == bool else crop

    def paste(self, crop_values: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
        """(H, W) float32 map of image ``shape`` holding ``crop_values`` (size x size) mapped back."""
        s = self.scale
        matrix = _index_affine(s, s, -self.x0 * s, -self.y0 * s)
        return cv2.warpAffine(crop_values.astype(np.float32), matrix, (shape[1], shape[0]),
                              flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderValue=0.0)


def _index_affine(ax: float, ay: float, bx: float, by: float) -> np.ndarray:
    """2x3 ``cv2`` matrix (pixel indices) of the corner-based map u = a * x + b."""
    return np.array([[ax, 0.0, bx + 0.5 * ax - 0.5], [0.0, ay, by + 0.5 * ay - 0.5]])


def transfer(values: np.ndarray, source: CropTransform, target: CropTransform) -> np.ndarray:
    """Resample a (size, size) float map from the ``source`` crop into the ``target`` crop."""
    r = target.scale / source.scale
    matrix = _index_affine(r, r, (source.x0 - target.x0) * target.scale, (source.y0 - target.y0) * target.scale)
    return cv2.warpAffine(values.astype(np.float32), matrix, (target.size, target.size),
                          flags=cv2.INTER_LINEAR, borderValue=0.0)


def square_around(extent: tuple[float, float, float, float], padding: float, size: int) -> CropTransform:
    """The square crop centred on ``extent`` (x0, y0, x1, y1), its longer side times ``padding``."""
    x0, y0, x1, y1 = extent
    side = max(int(round(max(x1 - x0, y1 - y0) * padding)), 8)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return CropTransform(int(round(cx - side / 2)), int(round(cy - side / 2)), side, size)


def whole_image(width: int, height: int, size: int) -> CropTransform:
    """The square crop holding the whole image, centred (the shorter side padded)."""
    side = max(width, height)
    return CropTransform((width - side) // 2, (height - side) // 2, side, size)

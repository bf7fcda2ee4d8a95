"""Procedural fabric prints for rendered photos (the benchmark's set): stripes, checks, dots,
blotches and a chest graphic.

A print is a function of a point on the garment's rest surface (the template, body frame: x to
the person's left, -y to the front, z up), so it moves and folds with the cloth as a printed
fabric does and is seamless (it needs no UVs, so every garment gets one).
"""

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.ndimage import map_coordinates

PATTERNS = ("stripes", "checks", "dots", "blotches", "graphic")
#: A chest graphic is centred this far below the garment's top (metres, the body's rest frame).
GRAPHIC_DROP = 0.2
#: Cells of the blotch noise grid along the garment's longest side.
BLOTCH_CELLS = 7


@dataclass(frozen=True)
class Print:
    """A two-colour pattern: where it is ``mix`` 1 the fabric has ``colour`` (RGB in [0, 1])."""

    kind: str
    colour: tuple[float, float, float]
    period: float  # metres: stripe / check / dot spacing, graphic radius, blotch size
    angle: float  # radians in the x-z plane (stripes, checks, dots)
    phase: float  # [0, 1): where the pattern starts
    noise: np.ndarray | None = None  # (n, n, n) blotch noise on the template's box

    @classmethod
    def draw(cls, rng: np.random.Generator, colour: tuple[float, float, float]) -> "Print":
        """A random print in ``colour`` (usually contrasting with the garment's own)."""
        kind = PATTERNS[rng.integers(len(PATTERNS))]
        period = {"stripes": (0.02, 0.09), "checks": (0.03, 0.1), "dots": (0.025, 0.06),
                  "blotches": (0.0, 0.0), "graphic": (0.06, 0.12)}[kind]
        angle = float(rng.choice([np.pi / 2, np.pi / 2, 0.0, rng.uniform(0, np.pi)]))  # mostly horizontal
        noise = rng.uniform(-1, 1, size=(BLOTCH_CELLS,) * 3).astype(np.float32) if kind == "blotches" else None
        return cls(kind, colour, float(rng.uniform(*period)), angle, float(rng.uniform()), noise)

    def mix(self, points: np.ndarray, template: np.ndarray) -> np.ndarray:
        """(N,) in [0, 1]: the share of the print's colour at rest-surface ``points`` (N, 3) of a
        garment whose template vertices are ``template`` (M, 3)."""
        lo, hi = template.min(axis=0), template.max(axis=0)
        u = points[:, 0] * np.cos(self.angle) + points[:, 2] * np.sin(self.angle)
        v = -points[:, 0] * np.sin(self.angle) + points[:, 2] * np.cos(self.angle)
        if self.kind == "stripes":
            return _band(u / self.period + self.phase)
        if self.kind == "checks":
            return 0.5 * _band(u / self.period + self.phase) + 0.5 * _band(v / self.period + self.phase)
        if self.kind == "dots":
            du = (u / self.period + self.phase) % 1 - 0.5
            dv = (v / self.period + self.phase) % 1 - 0.5
            return _soft(0.3 - np.hypot(du, dv), 0.05)
        if self.kind == "blotches":
            grid = (points - lo) / (hi - lo).max() * (BLOTCH_CELLS - 1)
            value = map_coordinates(self.noise, grid.T, order=1, mode="nearest")
            return _soft(value - 0.2, 0.05)
        front = points[:, 1] < (lo[1] + hi[1]) / 2  # graphic: a disc and a ring on the chest
        radius = np.hypot(points[:, 0], points[:, 2] - (hi[2] - GRAPHIC_DROP)) / self.period
        shape = np.maximum(_soft(0.55 - radius, 0.04), _soft(0.12 - np.abs(radius - 0.85), 0.04))
        return np.where(front, shape, 0.0)

    def colours(self, base: tuple[float, float, float], points: np.ndarray, template: np.ndarray) -> np.ndarray:
        """(N, 3) the fabric's colour at ``points`` (see ``mix``) on a garment of colour ``base``."""
        weight = self.mix(points, template)[:, None].astype(np.float32)
        return (1 - weight) * np.asarray(base, np.float32) + weight * np.asarray(self.colour, np.float32)


def _band(x: np.ndarray) -> np.ndarray:
    """Stripes of equal width along ``x`` (period 1), with anti-aliased edges."""
    return _soft(0.25 - np.abs(x % 1 - 0.5), 0.03)


def _soft(x: np.ndarray, width: float) -> np.ndarray:
    """0 below -width, 1 above width, linear between (an anti-aliased step)."""
    return np.clip(0.5 + x / (2 * width), 0.0, 1.0)


def contrasting(rng: np.random.Generator, colour: tuple[float, float, float]) -> tuple[float, float, float]:
    """A colour that stands out from ``colour``: its hue turned by a third to a half turn, or white / near black."""
    if rng.uniform() < 0.35:
        return (0.95, 0.95, 0.93) if sum(colour) < 1.5 else (0.08, 0.08, 0.1)
    hsv = cv2.cvtColor(np.float32([[colour]]), cv2.COLOR_RGB2HSV)[0, 0]
    hsv[0] = (hsv[0] + rng.uniform(120, 180)) % 360
    hsv[1], hsv[2] = rng.uniform(0.4, 1.0), rng.uniform(0.3, 1.0)
    return tuple(float(c) for c in cv2.cvtColor(np.float32([[hsv]]), cv2.COLOR_HSV2RGB)[0, 0])

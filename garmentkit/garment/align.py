"""Put a garment mesh from any modelling tool onto the canonical body by geometry alone.

1. **Frame**: each plausible (up axis, unit) reading of the file — Y-up files (MakeHuman, glTF,
   Maya, Marvelous Designer) are turned to garmentkit's Z-up frame, Z-up files (Blender) kept —
   is tried with the file's origin at the pelvis and at the floor.
2. **Similarity fit**: a trimmed ICP (rotation, uniform scale, translation; the scale kept within
   ``SCALE_SLACK`` of the unit's) pulls the garment's closest points onto the body surface offset
   by the ease. The reading that ends nearest the body, relative to its size, wins.
3. **Smooth fit**: the parts that were tight on the file's body (near ours after step 2, or inside
   it) are moved onto the body at the ease with a smooth (membrane-regularised) displacement
   field, so the garment follows this body's shape without kinks; a last per-vertex push
   guarantees the ease.
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import laplacian as graph_laplacian
from scipy.sparse.linalg import spsolve

from garmentkit.body.model import BodyModel
from garmentkit.garment.cutting import face_edges
from garmentkit.geometry import MeshQuery
from garmentkit.rotations import best_rotation

#: File axes -> canonical axes (Z up, facing -Y): Y-up files face +Z.
UP_AXES = {
    "z": np.eye(3),
    "y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
}
UNITS = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001}
#: Extent (largest bounding-box side, metres) a garment may have under a unit reading.
GARMENT_EXTENT_M = (0.1, 2.5)
#: The similarity fit may scale by this factor either way from the unit: the file's body may be
#: smaller or larger than the canonical one.
SCALE_SLACK = 1.25
#: Fraction of the garment (nearest to the body) that drives the similarity fit: tight parts
#: (collar, shoulders, waistband) touch the body, loose parts (hems, skirts) do not.
TRIM = 0.6
MAX_FIT_POINTS = 3000
COARSE_POINTS = 500
#: Before the fit, the garment slides vertically this far (in steps) to its best height; the
#: fit may then move it at most ``MAX_SHIFT_M`` from where the file's origin put it.
SLIDE_M = 0.3
SLIDE_STEP_M = 0.025
MAX_SHIFT_M = 0.45
#: Largest ``one_sidedness`` of a garment that goes around the body.
MAX_ONE_SIDEDNESS = 0.6
#: Smooth fit: garment parts this close to the body after alignment are fitted onto it; the
#: others keep their place with this weight; membrane smoothness of the displacement field.
#: Measured against the MakeHuman garments' own placement (their .mhclo binding, test-only):
#: contact sets agree with IoU 0.90-0.94 (0.73 for the skirt), against 0.51-0.66 without it.
FIT_BAND_M = 0.02
KEEP_WEIGHT = 0.25
SMOOTHNESS = 8.0
FIT_ROUNDS = 5


@dataclass
class Similarity:
    """x_canonical = scale * rotation @ x_file + translation."""

    rotation: np.ndarray
    scale: float
    translation: np.ndarray

    def apply(self, points: np.ndarray) -> np.ndarray:
        return self.scale * points @ self.rotation.T + self.translation


@dataclass
class Placement:
    """How a file's mesh was put on the body, and how well it fits (median distance, metres)."""

    units: str
    up_axis: str
    transform: Similarity
    residual_m: float
    one_sidedness: float  # see ``one_sidedness``

    @property
    def wraps(self) -> bool:
        return self.one_sidedness <= MAX_ONE_SIDEDNESS


def _umeyama(source: np.ndarray, target: np.ndarray, scale_range: tuple[float, float]) -> Similarity:
    """Least-squares similarity taking ``source`` to ``target``, scale clamped to ``scale_range``."""
    mu_s, mu_t = source.mean(axis=0), target.mean(axis=0)
    x, y = source - mu_s, target - mu_t
    rotation = best_rotation(source, target)
    scale = float(np.trace(rotation.T @ (y.T @ x / len(x))) / (x ** 2).sum(axis=1).mean())
    scale = float(np.clip(scale, *scale_range))
    return Similarity(rotation, scale, mu_t - scale * rotation @ mu_s)


def fit_similarity(points: np.ndarray, query: MeshQuery, start: Similarity, scale_range: tuple[float, float],
                   gap: float, iterations: int) -> Similarity:
    """Trimmed ICP of ``points`` (file frame) onto the body surface offset outward by ``gap``."""
    transform = start
    keep = max(3, int(TRIM * len(points)))
    for _ in range(iterations):
        near = query.closest(transform.apply(points).astype(np.float32))
        nearest = np.argsort(near.distance)[:keep]
        target = near.points[nearest] + gap * near.normals[nearest]
        transform = _umeyama(points[nearest], target.astype(np.float64), scale_range)
    return transform


def one_sidedness(points: np.ndarray, query: MeshQuery) -> float:
    """Length of the mean body normal under ``points``: about 0 for a garment that goes around the
    body (measured: at most 0.13 for the MakeHuman test garments), near 1 for a patch lying on
    one side of it (e.g. a garment read in the wrong unit)."""
    return float(np.linalg.norm(query.closest(points.astype(np.float32)).normals.mean(axis=0)))


def median_distance(points: np.ndarray, query: MeshQuery) -> float:
    """Median distance of ``points`` (canonical frame) to the body surface."""
    return float(np.median(query.closest(points.astype(np.float32)).distance))


def _subsample(points: np.ndarray, count: int) -> np.ndarray:
    if len(points) <= count:
        return points
    return points[np.random.default_rng(0).choice(len(points), count, replace=False)]


def _readings(points: np.ndarray, units: str | None) -> list[tuple[str, str]]:
    """(unit, up axis) pairs under which the mesh has a garment's size."""
    extent = float(np.ptp(points, axis=0).max())
    chosen = [units] if units else [u for u, f in UNITS.items() if GARMENT_EXTENT_M[0] <= extent * f <= GARMENT_EXTENT_M[1]]
    return [(unit, up) for unit in chosen for up in UP_AXES]


def _trimmed_distance(points: np.ndarray, query: MeshQuery) -> float:
    distance = np.sort(query.closest(points.astype(np.float32)).distance)
    return float(distance[: max(1, int(TRIM * len(distance)))].mean())


def _slide(points: np.ndarray, query: MeshQuery, start: Similarity) -> Similarity:
    """``start`` moved up or down (within ``SLIDE_M``) to where the garment is nearest the body:
    the file's body may be taller or shorter than the canonical one."""
    placed = start.apply(points)
    offsets = np.arange(-SLIDE_M, SLIDE_M + 1e-9, SLIDE_STEP_M)
    scores = [_trimmed_distance(placed + [0.0, 0.0, dz], query) for dz in offsets]
    best = offsets[int(np.argmin(scores))]
    return Similarity(start.rotation, start.scale, start.translation + [0.0, 0.0, best])


def place(points: np.ndarray, body: BodyModel, query: MeshQuery, units: str | None, gap: float,
          iterations: int) -> Placement | None:
    """Best placement of ``points`` (file frame) on ``body`` over unit/up-axis/origin readings, or
    None when no unit makes it garment-sized. ``units`` forces one unit. A reading whose fit moves
    the garment more than ``MAX_SHIFT_M`` is not trusted: it keeps its starting placement (and so
    a garment modelled away from the body ends far from it)."""
    sample = _subsample(points, MAX_FIT_POINTS)
    coarse = _subsample(points, COARSE_POINTS)
    extent = float(np.ptp(points, axis=0).max())
    floor = float(body.rest_vertices[:, 2].min())
    centre = sample.mean(axis=0)
    readings = []
    for unit, up in _readings(points, units):
        factor = UNITS[unit]
        for origin_z in (0.0, floor):  # the file's origin at the pelvis, or at the floor
            start = Similarity(UP_AXES[up], factor, np.array([0.0, 0.0, origin_z]))
            scale_range = (factor / SCALE_SLACK, factor * SCALE_SLACK)
            transform = fit_similarity(sample, query, _slide(coarse, query, start), scale_range, gap, iterations)
            if np.linalg.norm(transform.apply(centre) - start.apply(centre)) > MAX_SHIFT_M:
                transform = start
            placed = transform.apply(sample)
            readings.append(Placement(unit, up, transform, median_distance(placed, query), one_sidedness(placed, query)))
    # a garment that goes around the body first, then the one nearest it relative to its size
    return min(readings, key=lambda r: (not r.wraps, r.residual_m / (extent * r.transform.scale)), default=None)


def _edge_laplacian(faces: np.ndarray, count: int) -> sp.csr_matrix:
    """Graph Laplacian (degree - adjacency) of the mesh edges."""
    edges = np.unique(np.sort(face_edges(faces), axis=1), axis=0)
    adjacency = sp.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(count, count))
    return graph_laplacian((adjacency + adjacency.T).tocsr())


def fit_to_body(vertices: np.ndarray, faces: np.ndarray, query: MeshQuery, ease: float) -> np.ndarray:
    """Fit the aligned garment onto the body with a smooth displacement field, then guarantee the ease.

    The parts closer than ``FIT_BAND_M`` to the body (or inside it) were tight on the file's body:
    they move to ``ease`` outside along the body normal; the others keep their place (with a lower
    weight). Each round solves (W + smoothness * L) D = W D_wanted on the mesh graph Laplacian L.
    """
    current = np.asarray(vertices, dtype=np.float64)
    laplacian = SMOOTHNESS * _edge_laplacian(faces, len(current))
    for _ in range(FIT_ROUNDS):
        tight = query.signed_distance(current.astype(np.float32)) < FIT_BAND_M
        near = query.closest(current[tight].astype(np.float32))
        wanted = np.zeros_like(current)
        wanted[tight] = near.points + ease * near.normals - current[tight]
        weights = sp.diags(np.where(tight, 1.0, KEEP_WEIGHT))
        current = current + spsolve((weights + laplacian).tocsc(), weights @ wanted)
    return query.push_outside(current, ease).astype(np.float64)

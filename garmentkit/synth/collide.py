"""Keeping garment vertices outside a posed body: nearest-vertex tangent planes and projections.

Distances come from the nearest posed body vertex and its normal (a KD-tree; 10x cheaper than exact
point-to-triangle queries and within about a millimetre of them on a dense body), over the vertices
of a lighter body surface (``body_surface.BodySurfaces.collision``).
"""

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

#: Body vertices farther than this from a garment vertex cannot be colliding with it, metres.
COLLISION_RADIUS = 0.05

Planes = tuple[np.ndarray, np.ndarray]


class BodyCollider:
    """Per body surface: its vertices and vertex-face incidence; ``posed`` gives a ``PosedBody``."""

    def __init__(self, faces: np.ndarray) -> None:
        self.vertex_ids, local = np.unique(faces, return_inverse=True)
        self._faces = local.reshape(faces.shape)
        face_ids = np.repeat(np.arange(len(faces)), 3)
        self._vertex_faces = sp.csr_matrix((np.ones(face_ids.size), (local.ravel(), face_ids)), shape=(len(self.vertex_ids), len(faces)))

    def posed(self, body_vertices: np.ndarray, margin: float) -> "PosedBody":
        """The collision surface of one posed body (V, 3), keeping garments ``margin`` outside it."""
        points = body_vertices[self.vertex_ids]
        face_normals = np.cross(*(points[self._faces[:, k]] - points[self._faces[:, 0]] for k in (1, 2)))
        normals = self._vertex_faces @ face_normals
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        return PosedBody(points, normals, margin)


class PosedBody:
    """A posed collision surface: its vertices, their normals and a KD-tree over them."""

    def __init__(self, points: np.ndarray, normals: np.ndarray, margin: float) -> None:
        self.points, self.normals, self.margin = points, normals, margin
        self._tree = cKDTree(points, leafsize=32, balanced_tree=False, compact_nodes=False)  # unbalanced: builds 2x faster, queries as fast

    def planes(self, x: np.ndarray) -> Planes:
        """Tangent plane (point, normal) of the nearest body vertex of each of ``x``; a zero normal
        where no body vertex is within ``COLLISION_RADIUS``."""
        distance, nearest = self._tree.query(x, distance_upper_bound=COLLISION_RADIUS)
        near = np.isfinite(distance)
        nearest = np.where(near, nearest, 0)
        return self.points[nearest], self.normals[nearest] * near[:, None]

    def project(self, x: np.ndarray, planes: Planes) -> np.ndarray:
        """``x`` with vertices closer than the margin to (or behind) their plane moved out along it."""
        points, normals = planes
        signed = ((x - points) * normals).sum(axis=1)
        return x + np.maximum(self.margin - signed, 0.0)[:, None] * normals

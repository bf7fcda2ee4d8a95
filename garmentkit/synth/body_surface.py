"""Lighter body surfaces: the same vertices, fewer triangles (for ray casting and collisions).

Head, hands and feet hold most of the body's triangles (71 % on anny) but little of its silhouette.
Triangles are decimated once (open3d quadric decimation) and the decimated corners snapped to the
nearest original vertex, so the faces index the body's own vertices: every posed body gets its
reduced surface as ``Mesh(posed_vertices, faces)``, with no per-sample remeshing.
"""

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.geometry import nondegenerate
from garmentkit.o3d import open3d

#: Parts whose triangles are decimated hardest.
DETAIL_PARTS = ("head", "hand_l", "hand_r", "foot_l", "foot_r")
#: Share of those parts' triangles kept.
DETAIL_SHARE = 0.12
#: Share of the other parts' triangles kept on the ray-casting surface (person-mask IoU against the
#: full body >= 0.99 at 128 px).
RAYCAST_SHARE = 0.4


def face_parts(body: BodyModel, faces: np.ndarray) -> np.ndarray:
    """(F,) part index of each face (that of its first corner)."""
    return body.vertex_parts[faces[:, 0]]


def _decimate(body: BodyModel, faces: np.ndarray, share: float) -> np.ndarray:
    """About ``share`` of ``faces``, as faces over the canonical body's vertices (corners snapped)."""
    o3d = open3d()
    ids, local = np.unique(faces, return_inverse=True)
    points = np.asarray(body.rest_vertices, np.float64)[ids]
    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(points), o3d.utility.Vector3iVector(local.reshape(-1, 3)))
    small = mesh.simplify_quadric_decimation(target_number_of_triangles=int(len(faces) * share), boundary_weight=1e3)
    snapped = ids[cKDTree(points).query(np.asarray(small.vertices))[1]][np.asarray(small.triangles)]
    return nondegenerate(body.rest_vertices, snapped)  # snapping can merge corners


def reduced_faces(body: BodyModel, share: float = 1.0) -> np.ndarray:
    """(F', 3) faces over the body's vertices: ``DETAIL_PARTS`` decimated to ``DETAIL_SHARE`` of
    their triangles, the others to ``share`` (1: kept as they are; the seams stay in place)."""
    faces = np.asarray(body.faces, np.int64)
    detail = np.isin(face_parts(body, faces), [PART_NAMES.index(p) for p in DETAIL_PARTS])
    rest = faces[~detail] if share >= 1 else _decimate(body, faces[~detail], share)
    return np.concatenate([rest, _decimate(body, faces[detail], DETAIL_SHARE)])


@dataclass(frozen=True)
class BodySurfaces:
    """The two lighter surfaces of one body model, made once by whoever renders or collides."""

    collision: np.ndarray  # (F, 3) torso and limbs whole, head, hands and feet thinned
    raycast: np.ndarray  # (F, 3) everything thinned to ``RAYCAST_SHARE``

    @classmethod
    def of(cls, body: BodyModel) -> "BodySurfaces":
        return cls(reduced_faces(body), reduced_faces(body, RAYCAST_SHARE))

"""A lighter body surface for ray casting: the same vertices, fewer triangles on the detailed parts.

Head, hands and feet hold most of the body's triangles (71 % on anny) but little of its silhouette.
Their triangles are decimated once (open3d quadric decimation) and the decimated corners snapped to
the nearest original vertex, so the faces index the body's own vertices: every posed body gets its
reduced surface as ``Mesh(posed_vertices, faces)``, with no per-sample remeshing.
"""

from functools import cache

import numpy as np
from scipy.spatial import cKDTree

from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.o3d import open3d

#: Parts whose triangles are decimated.
COARSE_PARTS = ("head", "hand_l", "hand_r", "foot_l", "foot_r")
#: Share of those parts' triangles kept.
KEPT_SHARE = 0.12


def face_parts(body: BodyModel, faces: np.ndarray) -> np.ndarray:
    """(F,) part index of each face (that of its first corner)."""
    return body.vertex_parts[faces[:, 0]]


@cache
def reduced_faces(body: BodyModel, share: float = KEPT_SHARE) -> np.ndarray:
    """(F', 3) faces over the canonical body's vertices: ``COARSE_PARTS`` decimated to ``share``
    of their triangles, the rest kept as they are (the seams between them stay in place). Cached per body; do not modify."""
    o3d = open3d()
    faces = np.asarray(body.faces, np.int64)
    coarse = np.isin(face_parts(body, faces), [PART_NAMES.index(p) for p in COARSE_PARTS])
    ids, local = np.unique(faces[coarse], return_inverse=True)
    points = np.asarray(body.rest_vertices, np.float64)[ids]
    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(points), o3d.utility.Vector3iVector(local.reshape(-1, 3)))
    small = mesh.simplify_quadric_decimation(target_number_of_triangles=int(coarse.sum() * share), boundary_weight=1e3)
    snapped = ids[cKDTree(points).query(np.asarray(small.vertices))[1]][np.asarray(small.triangles)]
    distinct = (snapped[:, 0] != snapped[:, 1]) & (snapped[:, 1] != snapped[:, 2]) & (snapped[:, 0] != snapped[:, 2])
    return np.concatenate([faces[~coarse], snapped[distinct]])

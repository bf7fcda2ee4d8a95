"""Point-to-mesh queries on triangle meshes (open3d ray casting): closest points, signed distance,
and pushing points out of a closed surface."""

from dataclasses import dataclass

import numpy as np
import trimesh

from garmentkit.o3d import open3d


def nondegenerate_mask(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(F,) bool: the triangles that are not degenerate (repeated corners, or no area)."""
    mesh = trimesh.Trimesh(np.asarray(vertices, np.float64), np.asarray(faces, np.int64), process=False, validate=False)
    return mesh.nondegenerate_faces()


def nondegenerate(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``faces`` without degenerate triangles (repeated corners, or no area), in their order."""
    return np.asarray(faces, np.int64)[nondegenerate_mask(vertices, faces)]


@dataclass
class ClosestPoints:
    """For each query point: distance, closest point, its triangle and barycentric coordinates."""

    distance: np.ndarray  # (N,)
    points: np.ndarray  # (N, 3)
    faces: np.ndarray  # (N,) triangle ids
    barycentric: np.ndarray  # (N, 3) weights of the triangle's three vertices
    normals: np.ndarray  # (N, 3) unit normals of those triangles


class MeshQuery:
    """Closest-point and inside/outside queries against one triangle mesh."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        o3d = open3d()
        self.vertices = np.asarray(vertices, dtype=np.float32)
        self.faces = np.asarray(faces, dtype=np.int64)
        self._scene = o3d.t.geometry.RaycastingScene()
        self._scene.add_triangles(
            o3d.core.Tensor(self.vertices), o3d.core.Tensor(self.faces.astype(np.uint32))
        )

    def closest(self, points: np.ndarray) -> ClosestPoints:
        o3d = open3d()
        query = o3d.core.Tensor(np.asarray(points, dtype=np.float32))
        result = self._scene.compute_closest_points(query)
        closest = result["points"].numpy()
        uv = result["primitive_uvs"].numpy()
        bary = np.stack([1.0 - uv[:, 0] - uv[:, 1], uv[:, 0], uv[:, 1]], axis=1).astype(np.float32)
        return ClosestPoints(
            distance=np.linalg.norm(closest - points, axis=1).astype(np.float32),
            points=closest,
            faces=result["primitive_ids"].numpy().astype(np.int64),
            barycentric=bary,
            normals=result["primitive_normals"].numpy(),
        )

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """(N,) distance to the surface, negative inside (the mesh must be closed)."""
        o3d = open3d()
        query = o3d.core.Tensor(np.asarray(points, dtype=np.float32))
        return self._scene.compute_signed_distance(query).numpy()

    def push_outside(self, points: np.ndarray, margin: float) -> np.ndarray:
        """Move points that are inside, or closer than ``margin`` outside, to ``margin`` outside
        along the surface normal at their closest point; others stay."""
        out = np.array(points, dtype=np.float32)
        for _ in range(4):  # a push can land near another part of a concave surface: repeat
            move = self.signed_distance(out) < margin * 0.98
            if not move.any():
                break
            near = self.closest(out[move])
            out[move] = near.points + near.normals * margin
        return out

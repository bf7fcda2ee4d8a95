"""Silhouette points of a predicted garment for ``L_d``: its occluding contour and open hems.

A vertex is on the contour when its normal is nearly perpendicular to the viewing direction; the
selection is made without gradients and ``L_d`` then pulls those vertices' projections onto the
clothing boundary in the image.
"""

import numpy as np
import torch

from garmentkit.camera import rotation_matrix
from garmentkit.garment.cutting import undirected_edges

#: |normal · view| below this counts as the contour.
CONTOUR_COSINE = 0.25


def hem_vertices(faces: np.ndarray, vertex_count: int) -> torch.Tensor:
    """(M,) bool: vertices on an open boundary of the mesh (hems, cuffs, collar)."""
    edges, count = undirected_edges(faces)
    hem = np.zeros(vertex_count, bool)
    hem[edges[count == 1].ravel()] = True
    return torch.from_numpy(hem)


@torch.no_grad()
def contour_vertices(vertices: torch.Tensor, faces: torch.Tensor, camera: torch.Tensor, hem: torch.Tensor) -> torch.Tensor:
    """(B, M) bool silhouette vertices of garments (B, M, 3) with faces (F, 3) seen by cameras (B, 6)."""
    corners = vertices[:, faces]  # (B, F, 3, 3)
    face_normals = torch.cross(corners[:, :, 1] - corners[:, :, 0], corners[:, :, 2] - corners[:, :, 0], dim=-1)
    normals = torch.zeros_like(vertices)
    for k in range(3):
        normals.index_add_(1, faces[:, k], face_normals)
    normals = torch.nn.functional.normalize(normals, dim=-1)
    view = rotation_matrix(camera[:, :3])[:, 2]  # (B, 3): the camera's depth axis in the canonical frame
    facing = (normals * view[:, None]).sum(dim=-1).abs()
    return (facing < CONTOUR_COSINE) | hem[None].to(vertices.device)

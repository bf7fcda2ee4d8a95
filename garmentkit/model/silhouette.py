"""Silhouette points of a predicted garment for ``L_d``: its occluding contour and open hems.

A vertex is on the contour when its normal is nearly perpendicular to the viewing direction; the
selection is made without gradients and ``L_d`` then pulls those vertices' projections onto the
clothing boundary in the image.
"""

import warnings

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


def vertex_face_incidence(faces: np.ndarray, vertex_count: int) -> torch.Tensor:
    """(M, F) sparse CSR matrix of ones, row m marking the faces around vertex m: the vertex normals
    of ``contour_vertices`` in one sparse product (5x faster than three ``index_add_`` on CPU)."""
    faces = torch.from_numpy(np.asarray(faces, dtype=np.int64))
    rows, cols = faces.T.reshape(-1), torch.arange(len(faces)).repeat(3)
    incidence = torch.sparse_coo_tensor(torch.stack([rows, cols]), torch.ones(len(rows)), (vertex_count, len(faces)),
                                        check_invariants=True)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Sparse CSR tensor support is in beta")
        return incidence.coalesce().to_sparse_csr()


@torch.no_grad()
def contour_vertices(vertices: torch.Tensor, faces: torch.Tensor, incidence: torch.Tensor, camera: torch.Tensor,
                     hem: torch.Tensor) -> torch.Tensor:
    """(B, M) bool silhouette vertices of garments (B, M, 3) with faces (F, 3) and their
    ``vertex_face_incidence`` seen by cameras (B, 6)."""
    corners = vertices[:, faces]  # (B, F, 3, 3)
    face_normals = torch.cross(corners[:, :, 1] - corners[:, :, 0], corners[:, :, 2] - corners[:, :, 0], dim=-1)
    batch, count = vertices.shape[:2]
    summed = incidence @ face_normals.transpose(0, 1).reshape(len(faces), batch * 3)  # (M, B*3)
    normals = torch.nn.functional.normalize(summed.reshape(count, batch, 3).transpose(0, 1), dim=-1)
    view = rotation_matrix(camera[:, :3])[:, 2]  # (B, 3): the camera's depth axis in the canonical frame
    facing = (normals * view[:, None]).sum(dim=-1).abs()
    return (facing < CONTOUR_COSINE) | hem[None].to(vertices.device)

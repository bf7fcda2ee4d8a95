"""The rigidity energies of a garment template: ARAP (``E_r``) and rotated Laplacian coordinates (``E_s``).

For template vertices ``x̄`` and per-vertex rotations ``R_i``:

- ``E_r = Σ_(i,j) w_ij |(x_i - x_j) - R_i (x̄_i - x̄_j)|²`` over directed edges with cotangent
  weights (as-rigid-as-possible);
- ``E_s = |L x - R δ|²`` with ``L`` the cotangent Laplacian normalised by vertex degree and
  ``δ = L x̄`` the template's Laplacian coordinates, rotated per vertex (with identity rotations it
  is the paper's ``|L(M̄) - L(M)|²``).

``RigidityEnergy`` holds the constant quadratic part (``quadratic``, added to a solver's normal
equations) and the rotation-dependent linear part (``rotation_rhs``), and ``fit_rotations`` is the
ARAP local step. The synthesize solver uses them; so can refinement and the body-fit baseline.
"""

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import laplacian as graph_laplacian
from scipy.spatial.transform import Rotation

#: Rotation-extraction steps per ARAP local step (warm-started from the previous rotations).
ROTATION_STEPS = 1


def cotangent_edges(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Undirected edges (E, 2) and their cotangent weights (E,), clamped to stay positive."""
    corners = vertices[faces]
    pairs, cots = [], []
    for k in range(3):  # the angle at corner k faces the edge between the other two corners
        u, v = corners[:, (k + 1) % 3] - corners[:, k], corners[:, (k + 2) % 3] - corners[:, k]
        cots.append((u * v).sum(1) / np.maximum(np.linalg.norm(np.cross(u, v), axis=1), 1e-12))
        pairs.append(np.sort(faces[:, [(k + 1) % 3, (k + 2) % 3]], axis=1))
    edges, inverse = np.unique(np.concatenate(pairs), axis=0, return_inverse=True)
    weights = np.bincount(inverse.ravel(), weights=0.5 * np.concatenate(cots), minlength=len(edges))
    return edges.astype(np.int64), np.clip(weights, 0.05 * np.median(weights), None)


class RigidityEnergy:
    """``rigidity · E_r + laplacian · E_s`` of a template, as sparse operators over its vertices.

    Rotations enter stacked as (3M, 3), row ``3i + b`` holding column ``b`` of ``R_i``.
    """

    def __init__(self, template: np.ndarray, faces: np.ndarray, rigidity: float, laplacian: float) -> None:
        count = len(template)
        edges, cot = cotangent_edges(template, faces)
        source, target = np.concatenate([edges[:, 0], edges[:, 1]]), np.concatenate([edges[:, 1], edges[:, 0]])
        weight = np.concatenate([cot, cot])
        rest_edges = template[source] - template[target]
        rows, sqrt_w = np.arange(len(source)), np.sqrt(weight)
        # edge_difference @ x = √w (x_src - x_tgt): E_r = |edge_difference x - √w R_src ē|²
        edge_difference = sp.csr_matrix((np.concatenate([sqrt_w, -sqrt_w]), (np.concatenate([rows, rows]), np.concatenate([source, target]))),
                                        shape=(len(rows), count))
        adjacency = sp.csr_matrix((weight, (source, target)), shape=(count, count))
        cot_laplacian = (sp.diags(1.0 / np.asarray(adjacency.sum(axis=1)).ravel()) @ graph_laplacian(adjacency)).tocsr()
        deltas = cot_laplacian @ template
        #: The constant quadratic form of both energies.
        self.quadratic = (rigidity * edge_difference.T @ edge_difference + laplacian * cot_laplacian.T @ cot_laplacian).tocsr()

        corner = np.arange(3)
        d = edge_difference.tocoo()
        arap_rhs = sp.csr_matrix((np.repeat(d.data * sqrt_w[d.row], 3) * rest_edges[d.row].ravel(),
                                  (np.repeat(d.col, 3), (3 * source[d.row][:, None] + corner).ravel())), shape=(count, 3 * count))
        lt = cot_laplacian.T.tocoo()
        laplacian_rhs = sp.csr_matrix((np.repeat(lt.data, 3) * deltas[lt.col].ravel(),
                                       (np.repeat(lt.row, 3), (3 * lt.col[:, None] + corner).ravel())), shape=(count, 3 * count))
        #: (M, 3M): the linear term λ_r Dᵀ(√w R_src ē) + λ_s Lᵀ(R δ) of the normal equations.
        self.rotation_rhs = (rigidity * arap_rhs + laplacian * laplacian_rhs).tocsr()
        weighted = (weight[:, None] * rest_edges).ravel()
        stacked_rows = (3 * source[:, None] + corner).ravel()
        # covariance @ x: Σ_j w_ij (x_i - x_j) ē_ijᵀ of each vertex, stacked like the rotations
        self._covariance = sp.csr_matrix((np.concatenate([weighted, -weighted]),
                                          (np.concatenate([stacked_rows, stacked_rows]), np.concatenate([np.repeat(source, 3), np.repeat(target, 3)]))),
                                         shape=(3 * count, count))

    def rhs(self, rotations: np.ndarray) -> np.ndarray:
        """(M, 3) linear term of the normal equations for per-vertex ``rotations`` (M, 3, 3)."""
        return self.rotation_rhs @ rotations.transpose(0, 2, 1).reshape(-1, 3)

    def fit_rotations(self, x: np.ndarray, rotations: np.ndarray) -> np.ndarray:
        """ARAP local step: (M, 3, 3) best rotations of each vertex's rest edges onto ``x``'s,
        refined from ``rotations`` (Mueller et al. 2016, "A robust method to extract the rotational
        part of deformations"; warm-started it needs a step or two, several times cheaper than SVDs)."""
        target = (self._covariance @ x).reshape(-1, 3, 3).transpose(0, 2, 1)  # its rotational part is wanted
        for _ in range(ROTATION_STEPS):
            # ω = Σ_i r_i × a_i over the rows (cross terms of r aᵀ), over |tr(r aᵀ)|
            products = (rotations @ target.transpose(0, 2, 1)).reshape(-1, 9)
            omega = products[:, [5, 6, 1]] - products[:, [7, 2, 3]]
            omega /= (np.abs(products[:, 0] + products[:, 4] + products[:, 8]) + 1e-12)[:, None]
            rotations = Rotation.from_rotvec(omega).as_matrix() @ rotations
        return rotations

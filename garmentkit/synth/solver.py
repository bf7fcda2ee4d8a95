"""Deform a garment template onto a posed, shaped body (paper Sec. 3.5).

Minimises ``E = E_c + λ_r E_r + λ_s E_s`` plus a collision term, by local/global iterations:

- start: the template is carried to the new body shape (each vertex moves with its closest point
  on the canonical body, that point taken to the body's shape-only frame by inverting the body's
  skinning), then skinned with the body's bone transforms (``skirt.GarmentSkinning``);
- ``E_c``: contact vertices sit at their body point (barycentric on the posed body) plus their
  canonical offset, carried in the body triangle's frame (contacts on a skirt's lower part are
  weighted down as its skinning moves onto the legs);
- ``E_r`` and ``E_s``: ARAP and rotated Laplacian coordinates (``arap.RigidityEnergy``);
- collisions as projective constraints (``collide``): each iteration pulls every vertex towards its
  own projection outside the body (itself when outside), so the term vanishes on collision-free
  vertices; the result is finally projected outside the body with ``collision_margin_m``.

The normal equations with their fixed contact rows do not change between samples: they are
factorised once per garment, and a sample costs a few back-substitutions.
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from garmentkit.body.model import BodyModel
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.geometry import MeshQuery
from garmentkit.synth.arap import RigidityEnergy
from garmentkit.synth.collide import BodyCollider
from garmentkit.synth.skirt import GarmentSkinning, skirt_blend

#: Collision projections after the last iteration, each with fresh nearest body vertices.
FINAL_PROJECTIONS = 1


@dataclass
class Deformation:
    """One solved garment: posed vertices and the contact targets they were pulled to."""

    vertices: np.ndarray  # (M, 3) float32
    contact_targets: np.ndarray  # (C, 3) float32


def _triangle_frames(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """(N, 3, 3) orthonormal frames (columns: edge, in-plane normal, triangle normal)."""
    e1 = b - a
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return np.stack([e1, np.cross(n, e1), n], axis=2)


class GarmentSolver:
    """Per-garment precomputation (operators, factorisation, bindings); ``solve`` per sample.

    ``collision_faces`` are the body triangles collisions are checked against
    (``body_surface.BodySurfaces.collision``).
    """

    def __init__(self, bundle: GarmentBundle, body: BodyModel, cfg, collision_faces: np.ndarray) -> None:
        self.cfg = cfg
        template = bundle.vertices.astype(np.float64)
        self.template = template
        binding = bundle.binding

        # Shape transfer: each garment vertex rides on its closest canonical body point.
        near = MeshQuery(body.rest_vertices, body.faces).closest(bundle.vertices)
        tris = body.faces[near.faces]
        contact_tris = body.faces[binding.contact_body_faces]
        self._body_ids, inverse = np.unique(np.concatenate([tris.ravel(), contact_tris.ravel()]), return_inverse=True)
        self._near_tris = inverse[: tris.size].reshape(tris.shape)
        self._near_bary = near.barycentric.astype(np.float64)
        self._body_rest = body.rest_vertices[self._body_ids].astype(np.float64)
        self._body_skin = body.skinning_weights[self._body_ids].astype(np.float64)

        # Contacts: body triangle, barycentric weights, offset in the triangle's frame.
        rest = body.rest_vertices.astype(np.float64)
        self.contacts = binding.contact_vertices
        self._contact_tris = contact_tris
        self._contact_bary = binding.contact_body_barycentric.astype(np.float64)
        anchor = np.einsum("cv,cvd->cd", self._contact_bary, rest[contact_tris])
        frames = _triangle_frames(*(rest[contact_tris[:, k]] for k in range(3)))
        self._contact_offset = np.einsum("cji,cj->ci", frames, template[self.contacts] - anchor)

        blend = skirt_blend(bundle, body, cfg.skirt_blend_m)
        self.skinning = GarmentSkinning(bundle, body, blend)
        self.rigidity = RigidityEnergy(template, bundle.faces, cfg.rigidity, cfg.laplacian)
        contact_weight = cfg.contact_weight * (1.0 - blend[self.contacts])
        count = len(template)
        select = sp.csr_matrix((np.ones(len(self.contacts)), (np.arange(len(self.contacts)), self.contacts)), shape=(len(self.contacts), count))
        self._contact_t = (select.T @ sp.diags(contact_weight)).tocsr()
        system = self._contact_t @ select + self.rigidity.quadratic + cfg.collision_weight * sp.identity(count)
        # SPD: a symmetric ordering with diagonal pivots keeps the factors small (solves 30 % faster
        # than the default column ordering)
        self._factor = splu(system.tocsc(), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
        self.collider = BodyCollider(collision_faces)

    def start(self, body_vertices: np.ndarray, transforms: np.ndarray) -> np.ndarray:
        """(M, 3) template carried to the body's shape, then skinned to its pose."""
        flat = transforms[:, :3, :].reshape(len(transforms), 12)
        blended = (self._body_skin @ flat).reshape(-1, 3, 4)
        posed = body_vertices[self._body_ids]
        shaped = np.linalg.solve(blended[:, :, :3], (posed - blended[:, :, 3])[..., None])[..., 0]
        shift = (self._near_bary[:, :, None] * (shaped - self._body_rest)[self._near_tris]).sum(axis=1)
        skin = self.skinning.transforms(transforms)
        return (skin[:, :, :3] @ (self.template + shift)[..., None])[..., 0] + skin[:, :, 3]

    def contact_targets(self, body_vertices: np.ndarray) -> np.ndarray:
        """(C, 3) where each contact vertex belongs on the posed body."""
        corners = body_vertices[self._contact_tris]
        anchor = np.einsum("cv,cvd->cd", self._contact_bary, corners)
        frames = _triangle_frames(corners[:, 0], corners[:, 1], corners[:, 2])
        return anchor + np.einsum("cij,cj->ci", frames, self._contact_offset)

    def solve(self, body_vertices: np.ndarray, transforms: np.ndarray) -> Deformation:
        """Deform the garment onto one posed body (V, 3) with bone transforms (J, 4, 4)."""
        cfg = self.cfg
        body_vertices = np.asarray(body_vertices, np.float64)
        transforms = np.asarray(transforms, np.float64)
        posed = self.collider.posed(body_vertices, cfg.collision_margin_m)
        targets = self.contact_targets(body_vertices)
        contact_rhs = self._contact_t @ targets
        x = self.start(body_vertices, transforms)
        planes = posed.planes(x)
        rotations = transforms[self.skinning.main_bone, :3, :3]  # each vertex starts from its main bone's rotation
        for _ in range(cfg.iterations):
            rotations = self.rigidity.fit_rotations(x, rotations)
            rhs = contact_rhs + self.rigidity.rhs(rotations) + cfg.collision_weight * posed.project(x, planes)
            x = self._factor.solve(rhs)
        for _ in range(FINAL_PROJECTIONS):  # nearest body points may have changed: look again
            x = posed.project(x, posed.planes(x))
        return Deformation(vertices=x.astype(np.float32), contact_targets=targets.astype(np.float32))

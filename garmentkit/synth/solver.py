"""Deform a garment template onto a posed, shaped body (paper Sec. 3.5).

Minimises ``E = E_c + λ_r E_r + λ_s E_s`` plus a collision term, by local/global iterations:

- start: the template is carried to the new body shape (each vertex moves with its closest point
  on the canonical body, that point taken to the body's shape-only frame by inverting the body's
  skinning), then skinned with the body's bone transforms;
- ``E_c``: contact vertices sit at their body point (barycentric on the posed body) plus their
  canonical offset, carried in the body triangle's frame;
- ``E_r`` (ARAP, cotangent weights) and ``E_s`` (Laplacian coordinates, rotated by the same
  per-vertex rotations so a raised sleeve is not pulled back to the template's orientation; with
  identity rotations it is the paper's ``||L(M̄) - L(M)||²``);
- collisions as projective constraints: each iteration pulls every vertex towards its own
  projection outside the body (itself when outside), so the term vanishes on collision-free
  vertices; the result is finally projected outside the body with ``collision_margin_m``.
  Distances come from the nearest posed body vertex and its normal (a KD-tree; 10x cheaper than
  exact point-to-triangle queries and within about a millimetre of them on this dense body), over
  the vertices of ``body_surface.reduced_faces`` (a third of the body's; head, hands and feet thinned).

Skirts and dresses: from just above the hips down (over ``skirt_blend_m``) their skinning weights
move onto one leg per sample, the front of the skirt onto the leg further forward and the back onto
the other (the sides mixed), so a skirt hangs as one tube that the legs push out, instead of being
torn apart between them; contacts there are weighted down the same way.

All matrices that do not change between samples (the normal equations with their fixed contact
rows) are factorised once per garment; a sample costs a few back-substitutions.
"""

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu
from scipy.spatial import cKDTree

from garmentkit.body.model import BodyModel, part_of_bone
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.geometry import MeshQuery
from garmentkit.synth.body_surface import reduced_faces

#: Garment kinds whose lower part hangs from the hips as one tube.
SKIRT_KINDS = ("dress", "skirt", "top")
#: Rotation-extraction steps per ARAP local step (warm-started from the previous rotations).
ROTATION_STEPS = 1
#: Canonical depth (Y) over which a skirt's weights go from its front leg's to its back leg's, metres.
SKIRT_FRONT_DEPTH = 0.2
#: Height above the hip joints where a skirt's weights start to move onto the legs, metres.
SKIRT_TOP = 0.05
#: Body vertices farther than this from a garment vertex cannot be colliding with it, metres.
COLLISION_RADIUS = 0.05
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


class GarmentSolver:
    """Per-garment precomputation (operators, factorisation, bindings); ``solve`` per sample."""

    def __init__(self, bundle: GarmentBundle, body: BodyModel, cfg) -> None:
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
        blend = self._init_skinning(bundle, body)
        self._init_operators(bundle.faces, cfg.contact_weight * (1.0 - blend[self.contacts]))

        # Collisions: the vertices of the lighter ray-casting surface, normals from its faces.
        surface = reduced_faces(body)
        self._collision_ids, local = np.unique(surface, return_inverse=True)
        self._collision_faces = local.reshape(surface.shape)
        face_ids = np.repeat(np.arange(len(surface)), 3)
        self._vertex_faces = sp.csr_matrix((np.ones(face_ids.size), (local.ravel(), face_ids)), shape=(len(self._collision_ids), len(surface)))

    def _init_skinning(self, bundle: GarmentBundle, body: BodyModel) -> np.ndarray:
        """Skinning matrices; returns each vertex's skirt ``blend`` (0 where the binding's weights hold).

        A skirt's lower part (``blend`` 0 just above the hips to 1 ``skirt_blend_m`` lower) follows
        one leg at a time: its front the leg further forward, its back the other one, the sides a
        mix (``front``), so legs push it out as one tube instead of tearing it.
        """
        cfg, template, binding = self.cfg, self.template, bundle.binding
        weights = binding.dense_skin_weights().astype(np.float64)
        blend = np.zeros(len(template))
        if bundle.spec.kind in SKIRT_KINDS and cfg.skirt_blend_m > 0:
            names = list(body.keypoint_names)
            hip_z = (body.rest_keypoints[names.index("left_hip"), 2] + body.rest_keypoints[names.index("right_hip"), 2]) / 2
            ramp = np.clip((hip_z + SKIRT_TOP - template[:, 2]) / cfg.skirt_blend_m, 0.0, 1.0)
            blend = ramp * ramp * (3 - 2 * ramp)  # smoothstep: no crease where the blend starts
        labels = list(binding.bone_labels)
        legs = {side: [i for i, b in enumerate(labels) if part_of_bone(b) in (f"thigh_{side}", f"calf_{side}", f"foot_{side}")] for side in "lr"}
        mirror = np.array([labels.index(_mirror_label(b)) if _mirror_label(b) in labels else i for i, b in enumerate(labels)])
        front = np.clip(0.5 - template[:, 1] / SKIRT_FRONT_DEPTH, 0.0, 1.0)  # 1 at the front (-Y)
        self._skin_base = sp.csr_matrix((1 - blend[:, None]) * weights)
        self._skin_front, self._skin_back = {}, {}  # the skirt's share, both legs' weight moved onto one
        for side, other in (("l", "r"), ("r", "l")):
            moved = weights.copy()
            moved[:, mirror[legs[other]]] += weights[:, legs[other]]
            moved[:, legs[other]] = 0.0
            self._skin_front[side] = sp.csr_matrix((blend * front)[:, None] * moved)
            self._skin_back[side] = sp.csr_matrix((blend * (1 - front))[:, None] * moved)
        self._knees = [labels.index("lowerleg01.L"), labels.index("lowerleg01.R")]
        self._knee_heads = body.rest_joints[self._knees].astype(np.float64)
        self._main_bone = weights.argmax(axis=1)
        return blend

    def _init_operators(self, faces: np.ndarray, contact_weight: np.ndarray) -> None:
        """The constant normal-equation matrix, factorised, and the rotation-dependent operators
        (over directed edges, both ways round)."""
        cfg, template, count = self.cfg, self.template, len(self.template)
        edges, cot = cotangent_edges(template, faces)
        source, target = np.concatenate([edges[:, 0], edges[:, 1]]), np.concatenate([edges[:, 1], edges[:, 0]])
        w = np.concatenate([cot, cot])
        rest_edges = template[source] - template[target]
        rows, sqrt_w = np.arange(len(source)), np.sqrt(w)
        difference = sp.csr_matrix((np.concatenate([sqrt_w, -sqrt_w]), (np.concatenate([rows, rows]), np.concatenate([source, target]))),
                                   shape=(len(rows), count))
        adjacency = sp.csr_matrix((w, (source, target)), shape=(count, count))
        laplacian = (sp.identity(count) - sp.diags(1.0 / np.asarray(adjacency.sum(axis=1)).ravel()) @ adjacency).tocsr()
        deltas = laplacian @ template
        select = sp.csr_matrix((np.ones(len(self.contacts)), (np.arange(len(self.contacts)), self.contacts)), shape=(len(self.contacts), count))
        self._contact_t = (select.T @ sp.diags(contact_weight)).tocsr()
        system = (self._contact_t @ select + cfg.rigidity * difference.T @ difference
                  + cfg.laplacian * laplacian.T @ laplacian + cfg.collision_weight * sp.identity(count))
        # SPD: a symmetric ordering with diagonal pivots keeps the factors small (solves 30 % faster
        # than the default column ordering)
        self._factor = splu(system.tocsc(), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})

        # Rotation-dependent parts as sparse matrices over the rotations stacked (3M, 3), row 3i + b
        # holding column b of R_i: right-hand side λ_r Dᵀ(√w R_src ē) + λ_s Lᵀ(R δ), and the ARAP
        # covariance Σ_j w_ij (x_i - x_j) ē_ijᵀ of each vertex from the positions.
        corner = np.arange(3)
        d = difference.tocoo()
        arap = sp.csr_matrix((np.repeat(d.data * sqrt_w[d.row], 3) * rest_edges[d.row].ravel(),
                              (np.repeat(d.col, 3), (3 * source[d.row][:, None] + corner).ravel())), shape=(count, 3 * count))
        lt = laplacian.T.tocoo()
        lap = sp.csr_matrix((np.repeat(lt.data, 3) * deltas[lt.col].ravel(),
                             (np.repeat(lt.row, 3), (3 * lt.col[:, None] + corner).ravel())), shape=(count, 3 * count))
        self._rotation_rhs = (cfg.rigidity * arap + cfg.laplacian * lap).tocsr()
        weighted = (w[:, None] * rest_edges).ravel()
        stacked_rows = (3 * source[:, None] + corner).ravel()
        self._covariance = sp.csr_matrix((np.concatenate([weighted, -weighted]),
                                          (np.concatenate([stacked_rows, stacked_rows]), np.concatenate([np.repeat(source, 3), np.repeat(target, 3)]))),
                                         shape=(3 * count, count))

    def _rotations(self, x: np.ndarray, rotations: np.ndarray) -> np.ndarray:
        """ARAP local step: (M, 3, 3) best rotations of each vertex's rest edges onto ``x``'s,
        refined from ``rotations`` (Mueller et al. 2016, "A robust method to extract the rotational
        part of deformations"; warm-started it needs a step or two, several times cheaper than SVDs)."""
        target = (self._covariance @ x).reshape(-1, 3, 3).transpose(0, 2, 1)  # its rotational part is wanted
        for _ in range(ROTATION_STEPS):
            # ω = Σ_i r_i × a_i over the rows (cross terms of r aᵀ), over |tr(r aᵀ)|
            products = (rotations @ target.transpose(0, 2, 1)).reshape(-1, 9)
            omega = products[:, [5, 6, 1]] - products[:, [7, 2, 3]]
            omega /= (np.abs(products[:, 0] + products[:, 4] + products[:, 8]) + 1e-12)[:, None]
            rotations = _rodrigues(omega) @ rotations
        return rotations

    def _collision_planes(self, x: np.ndarray, tree: cKDTree, points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tangent plane (point, normal) of the nearest body vertex of each of ``x``; a zero normal
        where no body vertex is within ``COLLISION_RADIUS``."""
        distance, nearest = tree.query(x, distance_upper_bound=COLLISION_RADIUS)
        near = np.isfinite(distance)
        nearest = np.where(near, nearest, 0)
        return points[nearest], normals[nearest] * near[:, None]

    def _project(self, x: np.ndarray, planes: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """``x`` with vertices closer than the margin to (or behind) their plane moved out along it."""
        points, normals = planes
        signed = ((x - points) * normals).sum(axis=1)
        return x + np.maximum(self.cfg.collision_margin_m - signed, 0.0)[:, None] * normals

    def start(self, body_vertices: np.ndarray, transforms: np.ndarray) -> np.ndarray:
        """(M, 3) template carried to the body's shape, then skinned to its pose."""
        flat = transforms[:, :3, :].reshape(len(transforms), 12)
        blended = (self._body_skin @ flat).reshape(-1, 3, 4)
        posed = body_vertices[self._body_ids]
        shaped = np.linalg.solve(blended[:, :, :3], (posed - blended[:, :, 3])[..., None])[..., 0]
        shift = (self._near_bary[:, :, None] * (shaped - self._body_rest)[self._near_tris]).sum(axis=1)
        skin = self.skinning(transforms)
        return (skin[:, :, :3] @ (self.template + shift)[..., None])[..., 0] + skin[:, :, 3]

    def skinning(self, transforms: np.ndarray) -> np.ndarray:
        """(M, 3, 4) blended bone transform of each garment vertex: a skirt's front follows the leg
        whose knee is further forward, its back the other leg (the binding's weights elsewhere)."""
        knees = np.einsum("kab,kb->ka", transforms[self._knees, :3, :3], self._knee_heads) + transforms[self._knees, :3, 3]
        ahead, behind = ("l", "r") if knees[0, 1] <= knees[1, 1] else ("r", "l")  # the body faces -Y
        flat = transforms[:, :3, :].reshape(len(transforms), 12)
        blended = self._skin_base @ flat + self._skin_front[ahead] @ flat + self._skin_back[behind] @ flat
        return blended.reshape(-1, 3, 4)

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
        near = body_vertices[self._collision_ids]
        face_normals = np.cross(*(near[self._collision_faces[:, k]] - near[self._collision_faces[:, 0]] for k in (1, 2)))
        normals = self._vertex_faces @ face_normals
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        tree = cKDTree(near, leafsize=32, balanced_tree=False, compact_nodes=False)  # unbalanced: builds 2x faster, queries as fast
        targets = self.contact_targets(body_vertices)
        contact_rhs = self._contact_t @ targets
        x = self.start(body_vertices, transforms)
        planes = self._collision_planes(x, tree, near, normals)
        rotations = transforms[self._main_bone, :3, :3]  # each vertex starts from its main bone's rotation
        for _ in range(cfg.iterations):
            rotations = self._rotations(x, rotations)
            stacked = rotations.transpose(0, 2, 1).reshape(-1, 3)
            rhs = contact_rhs + self._rotation_rhs @ stacked + cfg.collision_weight * self._project(x, planes)
            x = self._factor.solve(rhs)
        for _ in range(FINAL_PROJECTIONS):  # nearest body points may have changed: look again
            x = self._project(x, self._collision_planes(x, tree, near, normals))
        return Deformation(vertices=x.astype(np.float32), contact_targets=targets.astype(np.float32))


def _rodrigues(omega: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations by the rotation vectors ``omega`` (N, 3):
    ``cos θ I + sin θ [k]x + (1 - cos θ) k kᵀ`` written out entry by entry."""
    angle = np.linalg.norm(omega, axis=1)
    k = omega / np.maximum(angle, 1e-12)[:, None]
    sin, cos = np.sin(angle), np.cos(angle)
    out = (1 - cos)[:, None, None] * (k[:, :, None] * k[:, None, :])
    out[:, [0, 1, 2], [0, 1, 2]] += cos[:, None]
    sk = sin[:, None] * k
    out[:, 0, 1] -= sk[:, 2]
    out[:, 0, 2] += sk[:, 1]
    out[:, 1, 0] += sk[:, 2]
    out[:, 1, 2] -= sk[:, 0]
    out[:, 2, 0] -= sk[:, 1]
    out[:, 2, 1] += sk[:, 0]
    return out


def _mirror_label(label: str) -> str:
    """The bone on the other side (``upperleg01.L`` <-> ``upperleg01.R``); central bones map to themselves."""
    if label.endswith(".L"):
        return label[:-2] + ".R"
    if label.endswith(".R"):
        return label[:-2] + ".L"
    return label

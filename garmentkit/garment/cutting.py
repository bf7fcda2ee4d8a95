"""Mesh surgery for garment templates: cut a triangle mesh along a level set, find boundary loops,
and smooth while keeping open boundaries on their curves.

A cut is given by a scalar ``field`` over space (positive on the side to cut away) and a seed point:
the part of the surface where the field is positive *and* connected to the seed is removed, so a
plane through the upper arm takes off the forearm without touching the torso it also crosses. The
new boundary lies exactly on the field's zero set: faces crossing it are split, and vertices that
would leave thin slivers are first snapped onto it.
"""

from collections.abc import Callable

import numpy as np
import trimesh
from scipy import sparse

#: Maps (N, 3) points to (N,) values; the zero set is the cut, positive values the side cut away.
Field = Callable[[np.ndarray], np.ndarray]


def plane_field(origin: np.ndarray, normal: np.ndarray) -> Field:
    """Signed distance to the plane through ``origin``, positive along ``normal``."""
    origin = np.asarray(origin, np.float64)
    normal = np.asarray(normal, np.float64) / np.linalg.norm(normal)
    return lambda points: (np.asarray(points, np.float64) - origin) @ normal


def neck_field(centre: np.ndarray, half_width: float, front: float, back: float, back_exponent: float = 4.0) -> Field:
    """Positive inside a vertical tube through ``centre``: a half-ellipse in front (-Y) reaching
    ``front``, a flatter half-superellipse behind reaching ``back``, ``half_width`` to the sides.
    About a distance in metres near its wall."""
    centre = np.asarray(centre, np.float64)
    scale = (half_width + front + back) / 3

    def field(points: np.ndarray) -> np.ndarray:
        dx, dy = (np.asarray(points, np.float64)[:, :2] - centre[:2]).T
        behind = dy > 0
        exponent = np.where(behind, back_exponent, 2.0)
        norm = (np.abs(dx / half_width) ** exponent + np.abs(dy / np.where(behind, back, front)) ** exponent) ** (1 / exponent)
        return scale * (1.0 - norm)

    return field


def face_edges(faces: np.ndarray) -> np.ndarray:
    """(3F, 2) directed edges of the triangles, as they run in each face."""
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def undirected_edges(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unique undirected edges (E, 2), each row sorted, and how many triangles use each."""
    return np.unique(np.sort(face_edges(faces), axis=1), axis=0, return_counts=True)


def face_components(faces: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Component label of each face among the faces in ``mask`` (-1 outside), joined by shared edges
    (trimesh's face adjacency: an edge of exactly two faces, as every edge of the cut meshes is).
    Labels number the components in the order of their first face."""
    ids = np.flatnonzero(mask)
    labels = np.full(len(faces), -1, dtype=np.int64)
    if len(ids):
        adjacency = trimesh.graph.face_adjacency(faces[ids])
        labels[ids] = trimesh.graph.connected_component_labels(adjacency, node_count=len(ids))
    return labels


def _split(vertices: np.ndarray, faces: np.ndarray, values: np.ndarray, field: Field
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Split faces crossing the zero set. Returns vertices, faces, each face's side (+1/-1) and parent."""
    sign = np.sign(values)
    new_points: list[np.ndarray] = []
    edge_point: dict[tuple[int, int], int] = {}

    def crossing(a: int, b: int) -> int:
        key = (min(a, b), max(a, b))
        if key not in edge_point:
            lo, hi = (vertices[a], vertices[b]) if values[a] < 0 else (vertices[b], vertices[a])
            for _ in range(30):  # bisection: exact on any field, not only planes
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if field(mid[None])[0] < 0 else (lo, mid)
            edge_point[key] = len(vertices) + len(new_points)
            new_points.append((lo + hi) / 2)
        return edge_point[key]

    out_faces, out_side, out_parent = [], [], []
    mixed = (sign[faces] > 0).any(axis=1) & (sign[faces] < 0).any(axis=1)
    for f in np.flatnonzero(~mixed):
        out_faces.append(faces[f])
        out_side.append(1 if sign[faces[f]].sum() > 0 else -1)
        out_parent.append(f)
    for f in np.flatnonzero(mixed):
        loop: list[tuple[int, float]] = []
        for i in range(3):
            a, b = faces[f, i], faces[f, (i + 1) % 3]
            loop.append((a, sign[a]))
            if sign[a] * sign[b] < 0:
                loop.append((crossing(a, b), 0.0))
        for side in (1, -1):
            poly = [v for v, s in loop if s * side >= 0]
            for k in range(1, len(poly) - 1):
                out_faces.append([poly[0], poly[k], poly[k + 1]])
                out_side.append(side)
                out_parent.append(f)
    all_vertices = np.concatenate([vertices, np.reshape(new_points, (-1, 3))])
    return all_vertices, np.asarray(out_faces, np.int64), np.asarray(out_side), np.asarray(out_parent)


def _mean_edge_length(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    edges = face_edges(faces)
    length = np.linalg.norm(vertices[edges[:, 0]] - vertices[edges[:, 1]], axis=1)
    total = np.bincount(edges.ravel(), np.repeat(length, 2), minlength=len(vertices))
    count = np.bincount(edges.ravel(), minlength=len(vertices))
    return total / np.maximum(count, 1)


def _snap(points: np.ndarray, field: Field) -> np.ndarray:
    """Move points onto the zero set along the field gradient (Newton steps)."""
    out = points.copy()
    for _ in range(3):
        grad = np.stack([(field(out + h) - field(out - h)) / 2e-5 for h in np.eye(3) * 1e-5], axis=1)
        out -= (field(out) / np.maximum((grad**2).sum(axis=1), 1e-12))[:, None] * grad
    return out


def _removed_faces(vertices: np.ndarray, faces: np.ndarray, side: np.ndarray, seed: np.ndarray) -> np.ndarray:
    labels = face_components(faces, side > 0)
    candidates = np.flatnonzero(labels >= 0)
    if len(candidates) == 0:
        raise ValueError("the cut field is positive nowhere on the mesh")
    centres = vertices[faces[candidates]].mean(axis=1)
    nearest = candidates[np.argmin(np.linalg.norm(centres - seed, axis=1))]
    return labels == labels[nearest]


def cut_away(vertices: np.ndarray, faces: np.ndarray, field: Field, seed: np.ndarray,
             snap: float = 0.35) -> tuple[np.ndarray, np.ndarray]:
    """Remove the surface where ``field > 0`` connected to the face nearest ``seed``.

    ``field`` should be about a distance in metres near its zero set. Vertices of the faces the cut
    splits that lie closer to it than ``snap`` times their mean edge length are first moved onto
    it, so the new boundary has no sliver triangles.
    """
    vertices = np.asarray(vertices, np.float64)
    seed = np.asarray(seed, np.float64)
    split_v, split_f, side, parent = _split(vertices, faces, field(vertices), field)
    touched = np.unique(faces[np.unique(parent[_removed_faces(split_v, split_f, side, seed)])])
    near = touched[np.abs(field(vertices[touched])) < snap * _mean_edge_length(vertices, faces)[touched]]
    vertices = vertices.copy()
    vertices[near] = _snap(vertices[near], field)
    values = field(vertices)
    values[near] = 0.0
    split_v, split_f, side, _ = _split(vertices, faces, values, field)
    kept = split_f[~_removed_faces(split_v, split_f, side, seed)]
    return compact(split_v, kept)


def compact(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Keep the largest edge-connected piece (the first of equal ones) and drop the vertices it does
    not use; vertices and faces keep their order."""
    labels = face_components(faces, np.ones(len(faces), bool))
    mesh = trimesh.Trimesh(vertices, faces[labels == np.bincount(labels).argmax()], process=False)
    mesh.remove_unreferenced_vertices()
    return np.array(mesh.vertices, np.float64), np.array(mesh.faces, np.int64)


def boundary_loops(faces: np.ndarray) -> list[np.ndarray]:
    """Open boundaries as vertex loops, each ordered the way its edges run in the faces and starting
    at its lowest vertex, the loops in the order of those (boundary edges: used by one face).
    trimesh's depth-first traversal walks each loop from its lowest vertex; one whose first step
    runs against its face edge is turned round."""
    edges = face_edges(faces)
    boundary = edges[trimesh.grouping.group_rows(np.sort(edges, axis=1), require_count=1)]
    forward = set(map(tuple, boundary.tolist()))
    loops = []
    for loop in trimesh.graph.traversals(boundary, mode="dfs"):
        if (int(loop[0]), int(loop[1])) not in forward:
            loop = np.concatenate([loop[:1], loop[:0:-1]])
        loops.append(loop.astype(np.int64))
    return loops


def connected_side(vertices: np.ndarray, faces: np.ndarray, field: Field, seed: np.ndarray) -> np.ndarray:
    """(V,) bool: vertices of the faces wholly on the positive side that are connected to ``seed``."""
    values = field(vertices)
    side = np.where((values[faces] > 0).all(axis=1), 1, -1)
    mask = np.zeros(len(vertices), bool)
    if (side > 0).any():
        mask[faces[_removed_faces(vertices, faces, side, np.asarray(seed, np.float64))].ravel()] = True
    return mask


def smooth(vertices: np.ndarray, faces: np.ndarray, iterations: int, lamb: float = 0.5, mu: float = -0.53) -> np.ndarray:
    """Taubin smoothing (little shrinkage); boundary vertices move only along their boundary, so a
    boundary lying in a plane stays in it. ``trimesh.smoothing.filter_taubin`` runs the passes (one
    shrink and one inflate pass per iteration) over this module's own umbrella operator: trimesh's
    ``laplacian_calculation`` has a boundary vertex average over its interior neighbours and one of
    its two boundary neighbours, which pulls hems off their planes and along the loop."""
    unique, count = undirected_edges(faces)
    on_boundary = np.zeros(len(vertices), bool)
    on_boundary[unique[count == 1].ravel()] = True
    directed = np.concatenate([unique, unique[:, ::-1]])  # row (a, b): a averages over b
    use = np.where(on_boundary[directed[:, 0]], np.tile(count == 1, 2), True)
    a, b = directed[use, 0], directed[use, 1]
    weights = sparse.coo_matrix((np.ones(len(a)), (a, b)), shape=(len(vertices),) * 2).tocsr()
    weights = sparse.diags(1.0 / np.maximum(np.asarray(weights.sum(axis=1)).ravel(), 1)) @ weights
    mesh = trimesh.Trimesh(np.asarray(vertices, np.float64), faces, process=False)
    trimesh.smoothing.filter_taubin(mesh, lamb=lamb, nu=-mu, iterations=2 * iterations, laplacian_operator=weights)
    return np.array(mesh.vertices, np.float64)

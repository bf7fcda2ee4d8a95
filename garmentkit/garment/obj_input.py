"""Read a user's Wavefront OBJ into a clean triangle mesh, refusing bad input with one clear line.

Only positions (``v``) and faces (``f``) are read: texture and normal indices, groups and materials
are ignored, and vertices that share a position are welded (exporters split them at UV seams).
Quads and n-gons are fan-triangulated. The face count is checked before any face is parsed, so a
huge file is refused in about the time it takes to read it.
"""

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from garmentkit.errors import InputError
from garmentkit.o3d import open3d

_INDEX_SUFFIX = re.compile(rb"/\S*")  # "12/5/7" -> "12": keep the position index only


@dataclass
class ObjMesh:
    """A triangle mesh as read from an OBJ, in the file's own units and axes."""

    vertices: np.ndarray  # (N, 3) float64
    faces: np.ndarray  # (F, 3) int64


def _fan(polygons: list[np.ndarray]) -> np.ndarray:
    """Fan-triangulate polygons (each an index array of length >= 3)."""
    by_size: dict[int, list[np.ndarray]] = {}
    for poly in polygons:
        by_size.setdefault(len(poly), []).append(poly)
    triangles = []
    for size, group in by_size.items():
        block = np.stack(group)
        for k in range(1, size - 1):
            triangles.append(block[:, [0, k, k + 1]])
    return np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)


def _parse_faces(lines: list[bytes], seen_vertices: list[int], vertex_count: int, path: Path) -> np.ndarray:
    polygons = []
    for line, seen in zip(lines, seen_vertices):
        tokens = _INDEX_SUFFIX.sub(b"", line).split()[1:]
        if len(tokens) < 3:
            continue  # a face of fewer than three corners has no area
        try:
            index = np.array([int(t) for t in tokens], dtype=np.int64)
        except ValueError:
            raise InputError(f"{path}: bad face line '{line.decode(errors='replace')[:60]}'") from None
        index = np.where(index < 0, seen + index, index - 1)  # OBJ: 1-based, negative = relative
        if (index < 0).any() or (index >= vertex_count).any():
            raise InputError(f"{path}: a face refers to vertex {int(index.max()) + 1} but the file has {vertex_count} vertices")
        polygons.append(index)
    return _fan(polygons)


def read_obj(path: Path, max_faces: int) -> ObjMesh:
    """Read ``path``; raise ``InputError`` if it is missing, not an OBJ, empty, has NaN vertices, or
    has more than ``max_faces`` faces (checked before parsing them)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    data = path.read_bytes()
    if b"\x00" in data[:65536]:
        raise InputError(f"{path}: not a Wavefront OBJ (binary data; export the mesh as .obj)")
    face_lines = data.count(b"\nf ") + data.startswith(b"f ")
    if face_lines > max_faces:
        raise InputError(f"{path}: {face_lines} faces is more than add_garment.max_faces={max_faces}; "
                         "decimate the mesh first (or raise the limit)")
    vertex_lines, faces, seen = [], [], []
    for line in data.splitlines():
        if line.startswith(b"v "):
            vertex_lines.append(line)
        elif line.startswith(b"f "):
            faces.append(line)
            seen.append(len(vertex_lines))
    if not vertex_lines and not faces:
        raise InputError(f"{path}: not a Wavefront OBJ (no 'v' or 'f' lines)")
    try:
        vertices = np.array([line.split()[1:4] for line in vertex_lines], dtype=np.float64).reshape(-1, 3)
    except ValueError:
        raise InputError(f"{path}: a vertex line does not hold three numbers") from None
    triangles = _parse_faces(faces, seen, len(vertices), path)
    if len(triangles) > max_faces:
        raise InputError(f"{path}: {len(triangles)} triangles is more than add_garment.max_faces={max_faces}; "
                         "decimate the mesh first (or raise the limit)")
    return clean_mesh(ObjMesh(vertices, triangles), path)


def clean_mesh(mesh: ObjMesh, path: Path) -> ObjMesh:
    """Weld coincident vertices, drop degenerate and repeated triangles and unused vertices."""
    if len(mesh.faces) == 0:
        raise InputError(f"{path}: the mesh has no faces")
    used = np.unique(mesh.faces)
    if not np.isfinite(mesh.vertices[used]).all():
        raise InputError(f"{path}: the mesh has NaN or infinite vertex coordinates")
    _, first, inverse = np.unique(mesh.vertices, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # keep the file's vertex order
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    positions = mesh.vertices[first[order]]
    faces = rank[inverse.reshape(-1)][mesh.faces]
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    _, first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
    faces = faces[np.sort(first)]
    area = np.linalg.norm(np.cross(positions[faces[:, 1]] - positions[faces[:, 0]],
                                   positions[faces[:, 2]] - positions[faces[:, 0]]), axis=1)
    faces = faces[area > 0]
    if len(faces) == 0:
        raise InputError(f"{path}: the mesh has no faces with area")
    return compact(positions, faces)


def compact(vertices: np.ndarray, faces: np.ndarray) -> ObjMesh:
    """Keep only the vertices ``faces`` use, in their original order, and re-index."""
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return ObjMesh(vertices[used], remap[faces])


def components(mesh: ObjMesh) -> list[np.ndarray]:
    """Vertex ids of each edge-connected component, ordered by their first vertex in the file."""
    edges = np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]])
    n = len(mesh.vertices)
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    return [np.flatnonzero(labels == label) for label in dict.fromkeys(labels)]


def decimate(mesh: ObjMesh, target_faces: int) -> ObjMesh:
    """Quadric-error decimation to about ``target_faces`` triangles (open3d), then cleaned."""
    o3d = open3d()
    legacy = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(mesh.vertices), o3d.utility.Vector3iVector(mesh.faces))
    simple = legacy.simplify_quadric_decimation(target_number_of_triangles=target_faces)
    faces = np.asarray(simple.triangles, dtype=np.int64)
    return clean_mesh(ObjMesh(np.asarray(simple.vertices, dtype=np.float64), faces), Path("decimated mesh"))

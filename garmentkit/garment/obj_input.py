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
from garmentkit.garment.cutting import face_edges
from garmentkit.geometry import nondegenerate
from garmentkit.o3d import open3d

_INDEX_SUFFIX = re.compile(rb"/\S*")  # "12/5/7" -> "12": keep the position index only
_VERTEX_START = re.compile(rb"^v[ \t]", re.MULTILINE)
_VERTEX = re.compile(rb"^v[ \t]+(\S+)[ \t]+(\S+)[ \t]+(\S+)", re.MULTILINE)
_FACE = re.compile(rb"^f[ \t]+([^\r\n]*)", re.MULTILINE)


@dataclass
class ObjMesh:
    """A triangle mesh as read from an OBJ, in the file's own units and axes."""

    vertices: np.ndarray  # (N, 3) float64
    faces: np.ndarray  # (F, 3) int64


def _parse_faces(text: list[bytes], seen: np.ndarray, vertex_count: int, path: Path) -> np.ndarray:
    """Fan-triangulated (F, 3) 0-based position indices from the bodies of the ``f`` lines;
    ``seen[i]`` is the number of vertices defined before face line ``i`` (for negative indices)."""
    joined = _INDEX_SUFFIX.sub(b"", b"\n".join(text))
    chars = np.frombuffer(joined, dtype=np.uint8)
    blank = np.isin(chars, np.frombuffer(b" \t\n\r\v\f", dtype=np.uint8))
    token_start = ~blank & np.concatenate([[True], blank[:-1]])
    line = np.cumsum(chars == ord("\n")) if len(chars) else chars.astype(np.int64)
    counts = np.bincount(line[token_start], minlength=len(text)).astype(np.int64)
    try:
        flat = np.array(joined.split(), dtype=np.bytes_).astype(np.int64)
    except ValueError:
        raise InputError(f"{path}: a face line holds something other than vertex indices") from None
    flat = np.where(flat < 0, np.repeat(seen, counts) + flat, flat - 1)  # 1-based; negative: relative
    if len(flat) and (flat.min() < 0 or flat.max() >= vertex_count):
        bad = int(flat.max() + 1 if flat.max() >= vertex_count else flat.min() + 1)
        raise InputError(f"{path}: a face refers to vertex {bad} but the file has {vertex_count} vertices")
    starts = np.cumsum(counts) - counts
    triangles = []
    for size in np.unique(counts[counts >= 3]):  # faces of fewer than three corners have no area
        first = starts[counts == size]
        for k in range(1, size - 1):
            triangles.append(flat[np.stack([first, first + k, first + k + 1], axis=1)])
    return np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)


def _too_many(path: Path, count: int, what: str, max_faces: int) -> InputError:
    return InputError(f"{path}: {count} {what} is more than add_garment.max_faces={max_faces}; "
                      "decimate the mesh first (or raise the limit)")


def read_obj(path: Path, max_faces: int) -> ObjMesh:
    """Read ``path``; raise ``InputError`` if it is missing, not an OBJ, empty, has NaN vertices, or
    has more than ``max_faces`` faces (counted before any face is parsed)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    data = path.read_bytes()
    if b"\x00" in data[:65536]:
        raise InputError(f"{path}: not a Wavefront OBJ (binary data; export the mesh as .obj)")
    face_lines = data.count(b"\nf ") + data.count(b"\nf\t") + data.startswith((b"f ", b"f\t"))
    if face_lines > max_faces:
        raise _too_many(path, face_lines, "faces", max_faces)
    vertex_lines = len(_VERTEX_START.findall(data))
    if not vertex_lines and not face_lines:
        raise InputError(f"{path}: not a Wavefront OBJ (no 'v' or 'f' lines)")
    numbers = _VERTEX.findall(data)
    if len(numbers) != vertex_lines:
        raise InputError(f"{path}: a vertex line does not hold three numbers")
    try:
        vertices = np.array(numbers, dtype=np.bytes_).astype(np.float64).reshape(-1, 3)
    except ValueError:
        raise InputError(f"{path}: a vertex line does not hold three numbers") from None
    faces = _FACE.findall(data)
    seen = np.full(len(faces), len(vertices), dtype=np.int64)
    if any(b"-" in face for face in faces):  # relative indices: count the vertices before each face
        vertex_at = np.array([m.start() for m in _VERTEX_START.finditer(data)], dtype=np.int64)
        seen = np.searchsorted(vertex_at, [m.start() for m in _FACE.finditer(data)])
    triangles = _parse_faces(faces, seen, len(vertices), path)
    if len(triangles) > max_faces:
        raise _too_many(path, len(triangles), "triangles", max_faces)
    return clean_mesh(ObjMesh(vertices, triangles), path)


def _unique_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(index of the first occurrence of each distinct row, in file order; row -> distinct id)."""
    rows = np.ascontiguousarray(rows)
    keys = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return first[order], rank[inverse.ravel()]


def clean_mesh(mesh: ObjMesh, path: Path) -> ObjMesh:
    """Weld coincident vertices, drop degenerate and repeated triangles and unused vertices."""
    if len(mesh.faces) == 0:
        raise InputError(f"{path}: the mesh has no faces")
    if not np.isfinite(mesh.vertices[np.unique(mesh.faces)]).all():
        raise InputError(f"{path}: the mesh has NaN or infinite vertex coordinates")
    first, weld = _unique_rows(mesh.vertices + 0.0)  # + 0.0: -0.0 and 0.0 weld together
    positions, faces = mesh.vertices[first], weld[mesh.faces]
    faces = nondegenerate(positions, faces)
    faces = faces[np.sort(_unique_rows(np.sort(faces, axis=1))[0])]
    if len(faces) == 0:
        raise InputError(f"{path}: the mesh has no faces with area")
    return submesh(positions, faces)


def submesh(vertices: np.ndarray, faces: np.ndarray) -> ObjMesh:
    """Keep only the vertices ``faces`` use, in their original order, and re-index."""
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return ObjMesh(vertices[used], remap[faces])


def components(mesh: ObjMesh) -> list[np.ndarray]:
    """Vertex ids of each edge-connected component, ordered by their first vertex in the file."""
    edges = face_edges(mesh.faces)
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

"""Read a user's Wavefront OBJ into a clean triangle mesh, refusing bad input with one clear line.

Positions (``v``), texture coordinates (``vt``) and faces (``f``) are read: normal indices, groups
and materials are ignored (``obj_material`` finds the texture), and vertices that share a position
are welded (exporters split them at UV seams; UVs stay per face corner, so welding loses none).
Quads and n-gons are fan-triangulated, their UV corners alike. The face count is checked before any
face is parsed, so a huge file is refused in about the time it takes to read it.

A reader of its own rather than ``trimesh.load`` because the guard needs it: ``f`` lines are counted
in the raw bytes, and the triangles n-gons fan into from their corner counts, before any triangle
array exists (trimesh.load builds them all first: 4.4 s and 450 MB for 2 million faces, against 0.04 s
to count them on the 2-core CPU), and a bad index or number is named in one line (trimesh: IndexError).
"""

import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from garmentkit.errors import InputError
from garmentkit.garment.cutting import face_edges
from garmentkit.geometry import nondegenerate_mask
from garmentkit.o3d import open3d

_INDEX_SUFFIX = re.compile(rb"/\S*")  # "12/5/7" -> "12": keep the position index only
_TEXTURE_INDEX = re.compile(rb"[^\s/]+(?:/([^\s/]*))?\S*")  # "12/5/7" -> "5"; "12" and "12//7" -> ""
_UV_START = re.compile(rb"^vt[ \t]", re.MULTILINE)
_UV = re.compile(rb"^vt[ \t]+(\S+)[ \t]+(\S+)", re.MULTILINE)
_VERTEX_START = re.compile(rb"^v[ \t]", re.MULTILINE)
_VERTEX = re.compile(rb"^v[ \t]+(\S+)[ \t]+(\S+)[ \t]+(\S+)", re.MULTILINE)
_FACE = re.compile(rb"^f[ \t]+([^\r\n]*)", re.MULTILINE)


@dataclass
class ObjMesh:
    """A triangle mesh as read from an OBJ, in the file's own units and axes."""

    vertices: np.ndarray  # (N, 3) float64
    faces: np.ndarray  # (F, 3) int64
    uv: np.ndarray | None = None  # (T, 2) float64 texture coordinates (v up), when every face corner has one
    uv_faces: np.ndarray | None = None  # (F, 3) int64 row of ``uv`` at each face corner


def _corner_indices(joined: bytes, seen: np.ndarray, count: int, names: tuple[str, str],
                    path: Path) -> tuple[np.ndarray, np.ndarray]:
    """0-based indices in ``joined`` (the ``f`` lines' bodies, one index per corner) and the number
    of corners of each line; ``seen[i]`` is the number of ``names[1]`` defined before face line
    ``i`` (for negative indices), ``count`` the number in the file."""
    chars = np.frombuffer(joined, dtype=np.uint8)
    blank = np.isin(chars, np.frombuffer(b" \t\n\r\v\f", dtype=np.uint8))
    token_start = ~blank & np.concatenate([[True], blank[:-1]])
    line = np.cumsum(chars == ord("\n")) if len(chars) else chars.astype(np.int64)
    counts = np.bincount(line[token_start], minlength=len(seen)).astype(np.int64)
    try:
        flat = np.array(joined.split(), dtype=np.bytes_).astype(np.int64)
    except ValueError:
        raise InputError(f"{path}: a face line holds something other than vertex indices") from None
    flat = np.where(flat < 0, np.repeat(seen, counts) + flat, flat - 1)  # 1-based; negative: relative
    if len(flat) and (flat.min() < 0 or flat.max() >= count):
        bad = int(flat.max() + 1 if flat.max() >= count else flat.min() + 1)
        raise InputError(f"{path}: a face refers to {names[0]} {bad} but the file has {count} {names[1]}")
    return flat, counts


def _fan(flat: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """(F, 3) fan triangles of polygons given as ``counts`` consecutive corners of ``flat``."""
    starts = np.cumsum(counts) - counts
    triangles = []
    for size in np.unique(counts[counts >= 3]):  # faces of fewer than three corners have no area
        first = starts[counts == size]
        for k in range(1, size - 1):
            triangles.append(flat[np.stack([first, first + k, first + k + 1], axis=1)])
    return np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=np.int64)


def _texture_corners(data: bytes, face_text: bytes, counts: np.ndarray, seen: np.ndarray, count: int,
                     path: Path) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The ``count`` ``vt`` coordinates and the fan-triangulated ``vt`` index of each face corner
    (``counts``, ``seen``: as for positions); (None, None) unless every corner has one and every
    ``vt`` line holds two finite numbers."""
    if count == 0:
        return None, None
    names = ("texture coordinate", "texture coordinates (vt)")
    corners, uv_counts = _corner_indices(_TEXTURE_INDEX.sub(rb"\1", face_text), seen, count, names, path)
    numbers = _UV.findall(data)
    if not np.array_equal(uv_counts, counts) or len(numbers) != count:
        return None, None
    try:
        uv = np.array(numbers, dtype=np.bytes_).astype(np.float64).reshape(-1, 2)
    except ValueError:
        return None, None
    return (uv, _fan(corners, counts)) if np.isfinite(uv).all() else (None, None)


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
    face_text = b"\n".join(faces)
    face_at = np.array([m.start() for m in _FACE.finditer(data)]) if b"-" in face_text else None

    def seen(line_start: re.Pattern, count: int) -> np.ndarray:
        """How many ``line_start`` lines come before each face line (needed for relative indices only)."""
        if face_at is None:
            return np.full(len(faces), count, dtype=np.int64)
        return np.searchsorted([m.start() for m in line_start.finditer(data)], face_at)

    corners, counts = _corner_indices(_INDEX_SUFFIX.sub(b"", face_text), seen(_VERTEX_START, len(vertices)),
                                      len(vertices), ("vertex", "vertices"), path)
    triangles = _fan(corners, counts)
    if len(triangles) > max_faces:
        raise _too_many(path, len(triangles), "triangles", max_faces)
    uv_count = len(_UV_START.findall(data))
    uv, uv_faces = _texture_corners(data, face_text, counts, seen(_UV_START, uv_count), uv_count, path)
    return clean_mesh(ObjMesh(vertices, triangles, uv, uv_faces), path)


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
    """Weld coincident vertices, drop degenerate and repeated triangles and unused vertices and UVs
    (each kept triangle keeps its corners' UVs)."""
    if len(mesh.faces) == 0:
        raise InputError(f"{path}: the mesh has no faces")
    if not np.isfinite(mesh.vertices[np.unique(mesh.faces)]).all():
        raise InputError(f"{path}: the mesh has NaN or infinite vertex coordinates")
    first, weld = _unique_rows(mesh.vertices + 0.0)  # + 0.0: -0.0 and 0.0 weld together
    welded = replace(mesh, vertices=mesh.vertices[first], faces=weld[mesh.faces])
    keep = np.flatnonzero(nondegenerate_mask(welded.vertices, welded.faces))
    keep = keep[np.sort(_unique_rows(np.sort(welded.faces[keep], axis=1))[0])]
    if len(keep) == 0:
        raise InputError(f"{path}: the mesh has no faces with area")
    return select_faces(welded, keep)


def _compact(rows: np.ndarray, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ``rows`` that ``index`` uses, in their order, and ``index`` into them."""
    used, inverse = np.unique(index, return_inverse=True)
    return rows[used], inverse.reshape(index.shape)


def select_faces(mesh: ObjMesh, keep: np.ndarray) -> ObjMesh:
    """The faces ``keep`` selects (a mask, or indices in the order wanted) with their UV corners,
    and only the vertices and UVs they use, in their original order."""
    vertices, faces = _compact(mesh.vertices, mesh.faces[keep])
    if mesh.uv is None:
        return ObjMesh(vertices, faces)
    return ObjMesh(vertices, faces, *_compact(mesh.uv, mesh.uv_faces[keep]))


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

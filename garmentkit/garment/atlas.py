"""A UV atlas for a template without UVs (xatlas), cut like cloth: charts flattened with nearly
uniform texel density, each turned so the garment's up direction runs along the texture's v axis
(on the grain, so a check or stripe runs straight), packed into the unit square. Deterministic."""

import numpy as np
import xatlas
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from garmentkit.garment.uv import UVMap

#: xatlas's chart growth cost limit (its default is 2): on the built-in garments 4 gives 20-120
#: charts instead of 160-300 (fewer seams across a pattern), with stretch under 2 % (95th percentile).
CHART_MAX_COST = 4.0


def _generate(vertices: np.ndarray, faces: np.ndarray, charts: xatlas.ChartOptions, pack: xatlas.PackOptions,
              uv: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """xatlas's (input vertex of each split vertex, faces over split vertices, their UVs), both atlas
    axes scaled alike (a square texture is not stretched). xatlas keeps the faces in input order,
    which the per-corner UVs rely on: checked."""
    atlas = xatlas.Atlas()
    atlas.add_mesh(np.asarray(vertices, np.float32), faces.astype(np.uint32), uvs=uv)
    atlas.generate(charts, pack)
    vertex_of, split_faces, split_uv = atlas[0]
    if not np.array_equal(vertex_of[split_faces], faces):
        raise RuntimeError("xatlas changed the faces or their order")
    size = np.array([atlas.width, atlas.height], np.float64)
    return vertex_of, split_faces.astype(np.int64), split_uv * size / size.max()


def _on_grain(height: np.ndarray, faces: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """``uv`` (one row per vertex of ``faces``) with each chart (UV-connected piece) rotated so
    that ``height`` grows along +v (least-squares gradient over the chart)."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(uv), len(uv)))
    _, chart = connected_components(graph, directed=False)
    out = uv.astype(np.float64)
    for ids in (np.flatnonzero(chart == c) for c in range(chart.max() + 1)):
        (du, dv, _), *_ = np.linalg.lstsq(np.column_stack([uv[ids], np.ones(len(ids))]), height[ids], rcond=None)
        angle = np.arctan2(du, dv)
        rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
        out[ids] = uv[ids] @ rotation.T
    return out.astype(np.float32)


def make_atlas(vertices: np.ndarray, faces: np.ndarray) -> UVMap:
    """Per-corner UVs of ``faces`` (canonical frame, Z up): xatlas cuts and flattens the charts,
    they are turned on the grain, and xatlas packs them again as they are."""
    vertices, faces = np.asarray(vertices, np.float32), np.asarray(faces, np.int64)
    charts = xatlas.ChartOptions()
    charts.max_cost = CHART_MAX_COST
    vertex_of, split_faces, uv = _generate(vertices, faces, charts, xatlas.PackOptions())
    given = xatlas.ChartOptions()
    given.use_input_mesh_uvs = True
    upright = xatlas.PackOptions()
    upright.rotate_charts = upright.rotate_charts_to_axis = False
    grain = _on_grain(vertices[vertex_of, 2], split_faces, uv)
    _, packed_faces, packed = _generate(vertices[vertex_of], split_faces, given, upright, uv=grain)
    return UVMap(packed.astype(np.float32), packed_faces)

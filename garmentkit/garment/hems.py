"""Boundary loops of a garment mesh (collar, cuffs, hems) and which of them hang free of the body."""

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from garmentkit.garment.cutting import undirected_edges


def boundary_vertex_sets(faces: np.ndarray, vertex_count: int) -> list[np.ndarray]:
    """Vertex ids (unordered) of each boundary loop (edges used by one triangle only), joined by
    shared vertices.

    Unlike ``cutting.boundary_loops`` (ordered loops of a generated, consistently wound mesh) this
    takes any user mesh: mixed winding and boundaries that touch at a vertex.
    """
    unique, count = undirected_edges(faces)
    border = unique[count == 1]
    if len(border) == 0:
        return []
    graph = coo_matrix((np.ones(len(border)), (border[:, 0], border[:, 1])), shape=(vertex_count, vertex_count))
    _, labels = connected_components(graph, directed=False)
    on_border = np.unique(border)
    return [on_border[labels[on_border] == label] for label in np.unique(labels[on_border])]


def free_hems(faces: np.ndarray, body_distance: np.ndarray, threshold: float) -> np.ndarray:
    """(M,) bool: vertices of boundary loops that are mostly off the body (median distance over
    ``threshold``), e.g. a skirt's hem, whose few vertices near the legs must not be contacts."""
    free = np.zeros(len(body_distance), dtype=bool)
    for loop in boundary_vertex_sets(faces, len(body_distance)):
        if np.median(body_distance[loop]) > threshold:
            free[loop] = True
    return free

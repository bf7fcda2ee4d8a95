"""The benchmark's physics cloth (Newton Style3D through Warp, on CPU): flat rest panels, and a
short drape of a synthetic T-shirt sample that moves under gravity, stays out of the body and keeps
its edge lengths."""

import numpy as np
import pytest
import trimesh

from garmentkit.benchmark.cloth import restore_collapsed, drape, flat_panels
from garmentkit.benchmark.config import ClothConfig
from garmentkit.components import sample_generator
from garmentkit.config import load_config
from garmentkit.errors import ConfigError
from garmentkit.garment.cutting import undirected_edges


def _lengths(vertices: np.ndarray, edges: np.ndarray) -> np.ndarray:
    return np.linalg.norm(vertices[edges[:, 0]] - vertices[edges[:, 1]], axis=1)


def test_flat_panels_keep_every_triangles_edge_lengths():
    mesh = trimesh.creation.icosphere(subdivisions=2)
    panels, panel_faces = flat_panels(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    assert panels.shape == (3 * len(mesh.faces), 2) and panel_faces.shape == mesh.faces.shape
    for k, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):
        flat = np.linalg.norm(panels[panel_faces[:, i]] - panels[panel_faces[:, j]], axis=1)
        solid = np.linalg.norm(mesh.vertices[mesh.faces[:, i]] - mesh.vertices[mesh.faces[:, j]], axis=1)
        assert np.allclose(flat, solid, atol=1e-9), k


def test_bad_cloth_settings_are_refused_by_name():
    with pytest.raises(ConfigError, match="cloth.seconds"):
        ClothConfig(seconds=0)
    with pytest.raises(ConfigError, match="cloth.stretch_stiffness"):
        ClothConfig(stretch_stiffness=[1.0, 2.0])


@pytest.mark.slow
def test_a_synthetic_tshirt_drapes_under_gravity_without_entering_the_body():
    generator = sample_generator(load_config(["garment=tshirt"]))
    sample = generator.generate([np.random.default_rng(4)])[0]
    bundle = generator.bundle
    result = drape(bundle.vertices, sample.garment_vertices, bundle.faces, sample.body_vertices, generator.body.faces,
                   ClothConfig(seconds=0.3))
    moved = np.linalg.norm(result.vertices - sample.garment_vertices, axis=1)
    assert np.isfinite(result.vertices).all() and 0.002 < moved.mean() < 0.1  # it moved, and did not explode
    assert result.inside_after <= max(result.inside_before, 0.01)
    edges, _ = undirected_edges(bundle.faces)
    stretch = _lengths(result.vertices, edges) / _lengths(bundle.vertices, edges)
    assert 0.7 < np.percentile(stretch, 1) and np.percentile(stretch, 99) < 1.4


def test_a_triangle_the_push_out_collapses_is_put_back_so_newton_keeps_it():
    # a body pushed two vertices of a sample onto one surface point (benchmark photo 34 did): Newton
    # would silently drop that triangle and then fail on its edge count
    mesh = trimesh.creation.icosphere(subdivisions=1)
    rest = np.asarray(mesh.vertices)
    faces = np.asarray(mesh.faces)
    pushed = rest.copy()
    i, j, _ = faces[0]
    pushed[j] = pushed[i]
    fixed = restore_collapsed(pushed, rest, faces, rest)
    assert np.array_equal(fixed[faces[0]], rest[faces[0]])
    untouched = np.setdiff1d(np.arange(len(rest)), faces[(faces == i).any(axis=1) | (faces == j).any(axis=1)].ravel())
    assert np.array_equal(fixed[untouched], pushed[untouched])

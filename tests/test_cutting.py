"""Mesh cuts for garment templates: exact boundaries, seed-connected removal, boundary-keeping smoothing."""

import numpy as np
import trimesh

from garmentkit.garment.cutting import boundary_loops, cut_away, neck_field, plane_field, smooth


def torus() -> tuple[np.ndarray, np.ndarray]:
    mesh = trimesh.creation.torus(major_radius=1.0, minor_radius=0.25, major_sections=64, minor_sections=16)
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def test_plane_cut_boundary_lies_on_the_plane_without_slivers():
    vertices, faces = torus()
    field = plane_field(np.array([0.6, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    kept_v, kept_f = cut_away(vertices, faces, field, seed=np.array([1.0, 0.0, 0.0]))
    assert field(kept_v).max() < 1e-9  # nothing left beyond the plane
    (loop_a, loop_b) = boundary_loops(kept_f)  # the plane crosses the ring twice: two open ends
    for loop in (loop_a, loop_b):
        assert np.abs(field(kept_v[loop])).max() < 1e-9
    tri = kept_v[kept_f]
    area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1) / 2
    longest = np.max([np.linalg.norm(tri[:, i] - tri[:, (i + 1) % 3], axis=1) for i in range(3)], axis=0)
    assert (area / longest**2).min() > 0.05  # snapping leaves no needle triangles at the cut


def test_only_the_part_connected_to_the_seed_is_removed():
    vertices, faces = torus()
    both_ends = lambda points: np.abs(points[:, 0]) - 0.7  # noqa: E731  positive at x > 0.7 and x < -0.7
    kept_v, _ = cut_away(vertices, faces, both_ends, seed=np.array([1.0, 0.0, 0.0]))
    assert kept_v[:, 0].max() < 0.7 + 1e-9 and kept_v[:, 0].min() < -1.2  # the far side is untouched


def test_smoothing_keeps_a_planar_boundary_in_its_plane():
    vertices, faces = torus()
    field = plane_field(np.array([0.0, 0.0, 0.1]), np.array([0.0, 0.0, 1.0]))
    kept_v, kept_f = cut_away(vertices, faces, field, seed=np.array([1.0, 0.0, 0.25]))
    rng = np.random.default_rng(0)
    noisy = kept_v + rng.normal(scale=0.01, size=kept_v.shape) * [1, 1, 0]  # in-plane noise only
    smoothed = smooth(noisy, kept_f, iterations=10)
    rim = np.concatenate(boundary_loops(kept_f))
    assert np.abs(field(smoothed[rim])).max() < 1e-9
    assert np.abs(smoothed - kept_v).mean() < np.abs(noisy - kept_v).mean()


def test_neck_field_reaches_further_in_front_than_behind():
    field = neck_field(np.zeros(3), half_width=0.07, front=0.10, back=0.06)
    points = np.array([[0, -0.099, 0], [0, -0.101, 0], [0, 0.059, 0], [0, 0.061, 0], [0.069, 0, 0], [0.071, 0, 0]])
    assert list(field(points) > 0) == [True, False, True, False, True, False]

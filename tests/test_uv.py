"""UV maps: the xatlas atlas (per-corner, even texel density), seam splitting for export, the
textured OBJ writer, and the default fabric texture."""

import re

import numpy as np
import pytest
import trimesh

from garmentkit.garment.atlas import make_atlas
from garmentkit.garment.fabric import fabric_texture, write_fabric_texture
from garmentkit.garment.uv import UVMap, read_texture, split_for_export, write_textured_obj


@pytest.fixture(scope="module")
def atlas(tights_top_mesh) -> UVMap:
    return make_atlas(*tights_top_mesh)


def stretch(vertices: np.ndarray, faces: np.ndarray, corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per face: texture units per metre (geometric mean of the two directions) and anisotropy
    (longer over shorter singular value of the 3D -> UV map)."""
    p = vertices[faces].astype(np.float64)
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    x = e1 / np.linalg.norm(e1, axis=1, keepdims=True)
    y = np.cross(np.cross(e1, e2), x)
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    local = np.stack([np.stack([(e1 * x).sum(1), (e1 * y).sum(1)], 1), np.stack([(e2 * x).sum(1), (e2 * y).sum(1)], 1)], 2)
    t = corners.astype(np.float64)
    jacobian = np.stack([t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]], 2) @ np.linalg.inv(local)
    s = np.linalg.svd(jacobian, compute_uv=False)
    return np.sqrt(s[:, 0] * s[:, 1]), s[:, 0] / s[:, 1]


def test_atlas_is_per_corner_in_the_unit_square_and_deterministic(tights_top_mesh, atlas):
    vertices, faces = tights_top_mesh
    atlas.validate(len(faces))
    assert atlas.uv.dtype == np.float32 and atlas.uv_faces.dtype == np.int64
    assert len(vertices) < len(atlas.uv) < 1.5 * len(vertices)  # some seams, not a chart per face
    again = make_atlas(vertices, faces)
    assert np.array_equal(again.uv, atlas.uv) and np.array_equal(again.uv_faces, atlas.uv_faces)


def test_atlas_has_even_texel_density_and_little_stretch(tights_top_mesh, atlas):
    density, anisotropy = stretch(*tights_top_mesh, atlas.corners())
    median = np.median(density)
    assert 0.8 * median < np.percentile(density, 5) and np.percentile(density, 95) < 1.2 * median
    assert np.percentile(anisotropy, 95) < 1.1
    uv_area = trimesh.triangles.area(np.pad(atlas.corners(), ((0, 0), (0, 0), (0, 1)))).sum()
    assert uv_area > 0.4  # the charts fill a good part of the square


def test_split_for_export_gives_one_uv_per_vertex(tights_top_mesh, atlas):
    vertices, faces = tights_top_mesh
    split_vertices, split_faces, uv, source = split_for_export(vertices, faces, atlas)
    assert split_faces.shape == faces.shape and len(split_vertices) == len(uv) == len(source)
    assert np.array_equal(source[split_faces], faces)  # the same triangles
    assert np.array_equal(split_vertices, vertices[source])
    np.testing.assert_array_equal(uv[split_faces], atlas.corners())  # each corner keeps its UV
    assert np.array_equal(source[: len(vertices)], np.arange(len(vertices)))  # the template's vertices first
    pairs = np.unique(np.stack([faces.ravel(), atlas.uv_faces.ravel()], 1), axis=0)
    assert len(split_vertices) == len(pairs)  # split only where a vertex has several UVs


def test_textured_obj_round_trips(tmp_path, tights_top_mesh, atlas):
    vertices, faces = tights_top_mesh
    texture = write_fabric_texture(tmp_path / "fabric.png")
    written = write_textured_obj(tmp_path / "out" / "top.obj", vertices, faces, UVMap(atlas.uv, atlas.uv_faces, texture))
    assert sorted(p.name for p in written) == ["top.mtl", "top.obj", "top.png"]
    text = (tmp_path / "out" / "top.obj").read_text()
    assert text.startswith("mtllib top.mtl") and "\nvt " in text and re.search(r"^f \d+/\d+ \d+/\d+ \d+/\d+$", text, re.M)
    assert "map_Kd top.png" in (tmp_path / "out" / "top.mtl").read_text()
    assert (tmp_path / "out" / "top.png").read_bytes() == texture.read_bytes()
    mesh = trimesh.load(tmp_path / "out" / "top.obj", process=False)
    np.testing.assert_allclose(mesh.visual.uv[mesh.faces], atlas.corners(), atol=1e-6)
    np.testing.assert_allclose(mesh.vertices[mesh.faces], vertices[faces], atol=1e-6)
    assert mesh.visual.material.image.size == (512, 512)
    plain = write_textured_obj(tmp_path / "plain.obj", vertices, faces, atlas)  # no texture: no map_Kd
    assert sorted(p.name for p in plain) == ["plain.mtl", "plain.obj"] and "map_Kd" not in plain[-1].read_text()


def test_fabric_texture_is_deterministic_and_tiles():
    texture = fabric_texture()
    assert texture.shape == (512, 512, 3) and texture.dtype == np.uint8
    assert np.array_equal(texture, fabric_texture())
    assert np.array_equal(np.roll(texture, 64, axis=0), texture) and np.array_equal(np.roll(texture, 64, axis=1), texture)
    assert len(np.unique(texture.reshape(-1, 3), axis=0)) > 50  # a woven pattern, not a flat colour


def test_read_texture_refuses_a_non_image(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"not a png")
    with pytest.raises(ValueError, match="bad.png is not an image OpenCV can read"):
        read_texture(tmp_path / "bad.png")

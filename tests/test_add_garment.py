"""``garmentkit add-garment``: third-party OBJs (MakeHuman outfits, decimetres, Y up) land on the
canonical body where they belong, and every kind of bad input is one clear line."""

import hashlib
import os
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from garmentkit.cli.app import _register_commands, app
from garmentkit.errors import BundleError, InputError
from garmentkit.garment.align import UP_AXES
from garmentkit.garment.bundle import load_bundle
from garmentkit.garment.fabric import fabric_texture
from garmentkit.garment import obj_input
from garmentkit.garment.hems import boundary_vertex_sets
from garmentkit.garment.obj_input import components, read_obj
from garmentkit.garment.obj_material import material_texture
from garmentkit.garment.uv import read_texture
from garmentkit.geometry import MeshQuery

from conftest import SHARED

EXTERNAL = SHARED / "garments-external"
OUTFITS = ["female_casualsuit01", "female_elegantsuit01", "female_sportsuit01"]
#: (outfit, part) -> what it is: kind, classes, and which body parts its contacts may touch.
UPPER = {"neck", "torso", "shoulder_l", "shoulder_r", "upperarm_l", "upperarm_r", "pelvis", "thigh_l", "thigh_r"}
PARTS = {
    ("female_casualsuit01", 0): ("ext-tee", "top", ["upper_clothes"], UPPER),
    ("female_casualsuit01", 1): ("ext-trousers", "pants", ["pants"], {"torso", "pelvis", "thigh_l", "thigh_r", "calf_l", "calf_r"}),
    ("female_elegantsuit01", 0): ("ext-skirt", "skirt", ["skirt"], {"torso", "pelvis", "thigh_l", "thigh_r"}),
    ("female_elegantsuit01", 1): ("ext-blouse", "top", ["upper_clothes"], UPPER | {"forearm_l", "forearm_r", "hand_l", "hand_r"}),
    ("female_sportsuit01", 0): ("ext-croptop", "top", ["upper_clothes"], UPPER),
    ("female_sportsuit01", 1): ("ext-leggings", "pants", ["pants"], {"torso", "pelvis", "thigh_l", "thigh_r", "calf_l", "calf_r"}),
}
#: Measured on the six parts: fit residual 5.7-9.4 mm; median distance to the MakeHuman placement
#: (from the .mhclo binding, read by this test only) 11.6-20.8 mm, 95th percentile <= 67 mm.
MAX_RESIDUAL_M = 0.012
MAX_MEDIAN_ERROR_M = 0.03

pytestmark = pytest.mark.skipif(not EXTERNAL.is_dir(), reason="../shared/garments-external is not present")


def outfit(name: str) -> Path:
    return EXTERNAL / name / f"{name}.obj"


@pytest.fixture(scope="module")
def cli():
    _register_commands()
    runner = CliRunner()

    def invoke(*args: str):
        return runner.invoke(app, [str(a) for a in args])

    return invoke


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    path = tmp_path_factory.mktemp("garmentkit-home")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GARMENTKIT_HOME", str(path))
        yield path


@pytest.fixture(scope="module")
def imported(cli, home, body):
    """All six garments added once: (outfit, part) -> (bundle, CLI output, seconds)."""
    results = {}
    for (name, part), (short, *_) in PARTS.items():
        start = time.perf_counter()
        result = cli("add-garment", outfit(name), "--part", str(part), "--name", short)
        assert result.exit_code == 0, result.output + repr(result.exception)
        results[name, part] = (load_bundle(home / "garments" / short), result.output, time.perf_counter() - start)
    return results


def write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray) -> Path:
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")
    return path


def single_part(tmp_path: Path, name: str, part: int, transform=lambda v: v) -> Path:
    """One part of an outfit as its own OBJ (triangles), its vertices passed through ``transform``."""
    mesh = read_obj(outfit(name), 10**6)
    ids = components(mesh)[part]
    keep = np.isin(mesh.faces, ids).all(axis=1)
    remap = np.full(len(mesh.vertices), -1)
    remap[ids] = np.arange(len(ids))
    return write_obj(tmp_path / f"{name}_{part}.obj", transform(mesh.vertices[ids]), remap[mesh.faces[keep]])


def mhclo_placement(body, name: str) -> np.ndarray:
    """Where MakeHuman itself puts the garment on this body: each vertex from its .mhclo binding to
    three anny-full helper vertices (barycentric weights + offset scaled by the reference extents)."""
    full = body._full_rest.astype(np.float64)  # test-only: anny-full rest vertices, helpers included
    scales, rows, reading = {}, [], False
    for line in (EXTERNAL / name / f"{name}.mhclo").read_text().splitlines():
        fields = line.split()
        if reading and not fields:
            break
        if fields and fields[0] in ("x_scale", "y_scale", "z_scale"):
            scales[fields[0][0]] = (int(fields[1]), int(fields[2]), float(fields[3]))
        elif fields and fields[0] == "verts":
            reading = True
        elif reading:
            rows.append([float(f) for f in fields])
    axis = {"x": 0, "y": 2, "z": 1}  # MakeHuman axis -> canonical axis
    scale = np.zeros(3)
    for key, (a, b, reference) in scales.items():
        scale["xyz".index(key)] = abs(full[a, axis[key]] - full[b, axis[key]]) / reference
    out = []
    for row in rows:
        i, j, k = (int(v) for v in row[:3])
        out.append(np.array(row[3:6]) @ full[[i, j, k]] + UP_AXES["y"] @ (np.array(row[6:9]) * scale))
    return np.array(out)


def heights(body) -> dict[str, float]:
    keypoints = dict(zip(body.keypoint_names, body.rest_keypoints))
    return {name: float((keypoints[f"left_{name}"][2] + keypoints[f"right_{name}"][2]) / 2)
            for name in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")} | {
            f"{name}_x": float(keypoints[f"left_{name}"][0]) for name in ("shoulder", "elbow", "wrist")}


# --- the shared MakeHuman garments -----------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("key", list(PARTS), ids=[v[0] for v in PARTS.values()])
def test_garment_is_placed_classified_and_bound(imported, body, key):
    bundle, output, _ = imported[key]
    short, kind, classes, allowed_regions = PARTS[key]
    assert (bundle.spec.kind, bundle.spec.segmentation_classes) == (kind, classes)
    source = bundle.spec.source
    assert (source["units"], source["up_axis"], source["part"]) == ("dm", "y", key[1])
    assert source["sha256"] == hashlib.sha256(outfit(key[0]).read_bytes()).hexdigest()
    assert 0 < source["fit_residual_m"] < MAX_RESIDUAL_M
    assert "fit         residual" in output and str(bundle.file("preview.png")) in output
    reach = bundle.spec.torso_reach  # how far down the torso: the crop top ends above the waist, a tee at the hips
    assert reach < 0.6 if short == "ext-croptop" else reach > 0.85, reach

    # where it belongs: close to MakeHuman's own placement on this body, and outside the body
    truth = mhclo_placement(body, key[0])[components(read_obj(outfit(key[0]), 10**6))[key[1]]]
    assert np.median(np.linalg.norm(bundle.vertices - truth, axis=1)) < MAX_MEDIAN_ERROR_M
    query = MeshQuery(body.rest_vertices, body.faces)
    assert query.signed_distance(bundle.vertices).min() > 0.005

    z, x, h = bundle.vertices[:, 2], np.abs(bundle.vertices[:, 0]), heights(body)
    contacts = bundle.binding.contact_vertices
    assert set(map(str, bundle.binding.region_names)) <= allowed_regions
    loops = sorted(boundary_vertex_sets(bundle.faces, len(bundle.vertices)), key=lambda loop: bundle.vertices[loop, 2].mean())
    is_contact = np.isin(np.arange(len(bundle.vertices)), contacts)
    if kind == "top":
        assert h["hip"] - 0.05 < z.min() and z.max() < h["shoulder"] + 0.15
        assert is_contact[z > z.max() - 0.03].mean() > 0.8  # the collar sits on the neck and shoulders
        assert z[contacts].max() > h["shoulder"] and {"neck", "torso", "shoulder_l", "shoulder_r"} <= set(map(str, bundle.binding.region_names))
        assert x.max() > h["shoulder_x"] + 0.08  # it has sleeves
        long_sleeves = short == "ext-blouse"
        assert (x.max() > h["elbow_x"] + 0.05) == long_sleeves
        assert ({"forearm_l", "forearm_r"} <= set(map(str, bundle.binding.region_names))) == long_sleeves
    else:
        assert h["hip"] < z.max() < h["shoulder"] - 0.2
        assert is_contact[z > z.max() - 0.03].mean() > 0.9  # the waistband sits on the waist
        assert z[contacts].max() > h["hip"]
        if kind == "pants":
            assert z.min() < h["knee"] - 0.25 and z.min() > h["ankle"] - 0.03
            assert {"calf_l", "calf_r"} <= set(map(str, bundle.binding.region_names))
        else:
            assert h["knee"] - 0.05 < z.min() < h["hip"] - 0.15
            assert not is_contact[loops[0]].any()  # the hem hangs free: no contacts on it


def obj_corner_uvs(path: Path) -> dict[frozenset, dict[tuple, tuple]]:
    """The OBJ's own UVs, read independently of garmentkit: for each fan triangle of each ``f``
    line, keyed by its corner positions, the ``vt`` at each corner position."""
    positions, uvs, table = [], [], {}
    for line in path.read_text().splitlines():
        fields = line.split()
        if fields[:1] == ["v"]:
            positions.append(tuple(float(x) for x in fields[1:4]))
        elif fields[:1] == ["vt"]:
            uvs.append(tuple(float(x) for x in fields[1:3]))
        elif fields[:1] == ["f"]:
            corners = [[int(i) - 1 for i in corner.split("/")[:2]] for corner in fields[1:]]
            for k in range(1, len(corners) - 1):
                triangle = [corners[0], corners[k], corners[k + 1]]
                table[frozenset(positions[p] for p, _ in triangle)] = {positions[p]: uvs[t] for p, t in triangle}
    return table


@pytest.mark.slow
def test_an_added_garment_is_retargeted_at_once_by_the_universal_model(imported, cli, tmp_path):
    """add-garment, then retarget: no training; the universal model serves, and says so."""
    import json

    import garmentkit

    photo = Path(garmentkit.__file__).parent / "assets" / "astronaut.jpg"
    started = time.perf_counter()
    result = cli("retarget", photo, "garment=ext-tee", "--out", tmp_path / "fit")
    assert result.exit_code == 0, result.output + repr(result.exception)
    assert "universal model, no garment training" in result.output
    measures = json.loads((tmp_path / "fit" / "result.json").read_text())["measures"]
    assert measures["model"] == "universal" and measures["after"]["Lc_pct"] < measures["before"]["Lc_pct"]
    assert (tmp_path / "fit" / "garment.glb").stat().st_size > 0
    print(f"first retarget of an added garment: {time.perf_counter() - started:.1f} s in-process (CLI runner)")


@pytest.mark.slow
@pytest.mark.parametrize("key", list(PARTS), ids=[v[0] for v in PARTS.values()])
def test_obj_uvs_are_kept_per_face_corner(imported, key):
    bundle, output, _ = imported[key]
    assert "kept the OBJ's UVs; no texture in its material: the default fabric texture" in output
    assert bundle.spec.uv == "uv.npz" and read_texture(bundle.uv.texture).tobytes() == fabric_texture().tobytes()
    mesh = read_obj(outfit(key[0]), 10**6)
    positions = mesh.vertices[components(mesh)[key[1]]]  # the file's position of each bundle vertex
    table = obj_corner_uvs(outfit(key[0]))
    for face, corner_uvs in zip(bundle.faces, bundle.uv.corners()):
        expected = table[frozenset(map(tuple, positions[face]))]
        np.testing.assert_allclose(corner_uvs, [expected[tuple(positions[v])] for v in face], atol=1e-6)


@pytest.mark.slow
def test_obj_without_uvs_gets_an_atlas(cli, home, tmp_path):
    path = single_part(tmp_path, "female_sportsuit01", 0)  # positions and faces only
    result = cli("add-garment", path, "--name", "no-uvs")
    assert result.exit_code == 0, repr(result.exception)
    assert "the OBJ has no UVs (a vt on every face corner): made a UV atlas with the default fabric texture" in result.output
    bundle = load_bundle(home / "garments" / "no-uvs")
    assert bundle.uv.uv_faces.shape == bundle.faces.shape and bundle.output_size == 911
    assert len(bundle.vertices) < len(bundle.uv.uv) < 1.5 * len(bundle.vertices)  # charts, not a chart per face
    assert read_texture(bundle.uv.texture).tobytes() == fabric_texture().tobytes()


@pytest.mark.slow
def test_material_texture_goes_into_the_bundle(cli, home, tmp_path):
    folder = tmp_path / "textured"
    (folder / "maps").mkdir(parents=True)
    cv2.imwrite(str(folder / "maps" / "cloth.jpg"), np.tile(np.arange(0, 256, 4, dtype=np.uint8)[:, None, None], (1, 64, 3)))
    (folder / "outfit.mtl").write_text("newmtl cloth\nKd 1 1 1\nmap_Kd -s 1 1 1 maps/cloth.jpg\n")
    obj = folder / "outfit.obj"
    obj.write_text("mtllib outfit.mtl\nusemtl cloth\n" + outfit("female_sportsuit01").read_text())
    assert material_texture(obj) == folder / "maps" / "cloth.jpg"
    result = cli("add-garment", obj, "--part", "0", "--name", "textured")
    assert result.exit_code == 0, repr(result.exception)
    assert "kept the OBJ's UVs; texture cloth.jpg from its material" in result.output
    bundle = load_bundle(home / "garments" / "textured")
    assert bundle.spec.texture == "texture.jpg"
    assert bundle.uv.texture.read_bytes() == (folder / "maps" / "cloth.jpg").read_bytes()


def test_material_texture_needs_an_existing_image(tmp_path):
    obj = write_text(tmp_path / "a.obj", "mtllib missing.mtl a.mtl\nv 0 0 0\n")
    assert material_texture(obj) is None  # a.mtl does not exist yet
    write_text(tmp_path / "a.mtl", "newmtl a\nmap_Kd gone.png\n")
    assert material_texture(obj) is None
    write_text(tmp_path / "gone.png", "not an image")
    assert material_texture(obj) is None


@pytest.mark.slow
def test_added_garments_are_listed_and_shown(imported, cli, tmp_path):
    listed = cli("list-garments")
    assert listed.exit_code == 0
    for short, kind, *_ in PARTS.values():
        assert any(line.split()[:2] == [short, kind] for line in listed.output.splitlines()), listed.output
    shown = cli("show-garment", "ext-skirt", "--out", tmp_path / "skirt.png")
    assert shown.exit_code == 0 and "ext-skirt (skirt)" in shown.output and (tmp_path / "skirt.png").stat().st_size > 10_000
    spec = yaml.safe_load((imported["female_elegantsuit01", 0][0].path / "garment.yaml").read_text())
    assert Path(spec["source"]["obj"]) == outfit("female_elegantsuit01").resolve()


def test_outfit_without_part_lists_its_parts(cli, home):
    result = cli("add-garment", outfit("female_casualsuit01"))
    assert isinstance(result.exception, InputError)
    message = str(result.exception)
    assert "0: 1311 vertices, upper body; 1: 886 vertices, legs" in message and "--part" in message
    assert "(0: 395 vertices, hips and legs; 1: 1810 vertices, upper body)" in str(cli("add-garment", outfit("female_elegantsuit01")).exception)


@pytest.mark.slow
def test_part_by_name_and_default_name(cli, home):
    result = cli("add-garment", outfit("female_sportsuit01"), "--part", "bottom")
    assert result.exit_code == 0, repr(result.exception)
    bundle = load_bundle(home / "garments" / "female_sportsuit01_part1")
    assert bundle.spec.kind == "pants" and bundle.output_size == 886


# --- other units, axes and origins; mesh handling --------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("units, up, transform", [
    ("m", "z", lambda v: v @ UP_AXES["y"].T * 0.1 + [0.0, 0.0, 0.82]),  # Blender-like: metres, Z up, feet at 0
    ("cm", "y", lambda v: v * 10.0),
    ("mm", "z", lambda v: v @ UP_AXES["y"].T * 100.0),
])
def test_units_and_up_axis_are_detected(imported, cli, home, tmp_path, units, up, transform):
    path = single_part(tmp_path, "female_sportsuit01", 0, transform)
    result = cli("add-garment", path, "--name", f"top-{units}")
    assert result.exit_code == 0, repr(result.exception)
    bundle = load_bundle(home / "garments" / f"top-{units}")
    assert (bundle.spec.source["units"], bundle.spec.source["up_axis"], bundle.spec.source["part"]) == (units, up, None)
    reference = imported["female_sportsuit01", 0][0]
    assert np.median(np.linalg.norm(bundle.vertices - reference.vertices, axis=1)) < 0.01


@pytest.mark.slow
def test_large_mesh_is_decimated_and_vertex_limit_holds(cli, home, tmp_path):
    path = single_part(tmp_path, "female_sportsuit01", 0)
    result = cli("add-garment", path, "--name", "coarse", "add_garment.target_faces=600")
    assert result.exit_code == 0, repr(result.exception)
    assert "decimated 1724 triangles to 600 (add_garment.target_faces=600)" in result.output
    assert len(load_bundle(home / "garments" / "coarse").faces) <= 620
    refused = cli("add-garment", path, "--name", "toobig", "add_garment.max_vertices=500")
    assert isinstance(refused.exception, InputError) and "max_vertices=500" in str(refused.exception)
    assert not (home / "garments" / "toobig").exists()


@pytest.mark.slow
def test_tiny_pieces_are_dropped_with_a_note(cli, home, tmp_path):
    path = single_part(tmp_path, "female_sportsuit01", 0)
    button = "v 0.1 5.0 1.2\nv 0.2 5.0 1.2\nv 0.1 5.1 1.2\nv 0.1 5.0 1.3\nf -4 -3 -2\nf -4 -3 -1\nf -4 -2 -1\nf -3 -2 -1\n"
    path.write_text(path.read_text() + button)
    result = cli("add-garment", path, "--name", "buttoned")
    assert result.exit_code == 0, repr(result.exception)
    assert "dropped 1 tiny piece(s) (4 vertices" in result.output
    assert load_bundle(home / "garments" / "buttoned").output_size == 911


@pytest.mark.slow
def test_small_pieces_join_the_nearest_part(cli, home, tmp_path):
    path = single_part(tmp_path, "female_sportsuit01", 0)
    u, v = np.meshgrid(np.linspace(0.0, 0.5, 6), np.linspace(0.0, 0.5, 6))
    patch = np.stack([0.6 + u.ravel(), 4.0 + v.ravel(), np.full(36, 1.3)], axis=1)  # a pocket on the chest (dm, Y up)
    cells = (np.arange(5)[:, None] * 6 + np.arange(5)).ravel()
    faces = np.concatenate([np.stack([cells, cells + 1, cells + 7], 1), np.stack([cells, cells + 7, cells + 6], 1)])
    with path.open("a") as handle:
        handle.write("".join(f"v {x} {y} {z}\n" for x, y, z in patch))
        handle.write("".join(f"f {a - 36} {b - 36} {c - 36}\n" for a, b, c in faces))
    result = cli("add-garment", path, "--name", "pocketed", "--part", "top")
    assert result.exit_code == 0, repr(result.exception)
    assert "joined 1 small piece(s) to the nearest garment part" in result.output
    bundle = load_bundle(home / "garments" / "pocketed")
    assert bundle.output_size == 911 + 36 and bundle.spec.source["part"] is None


def test_obj_reader_triangulates_and_cleans(tmp_path):
    text = """# quad, pentagon with v/vt/vn, a triangle with negative indices, a repeated and a degenerate face
v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 1 0 0\nvt 0 0\nvn 0 0 1
f 1 2 3 4\nf 2/1/1 5/1/1 6/1/1 3/1/1 7/1/1\nf -7 -6 -5\nf 1//1 2//1 3//1\nf 1 1 2
"""
    mesh = read_obj(write_text(tmp_path / "mixed.obj", text), max_faces=100)
    assert len(mesh.vertices) == 6  # vertex 7 duplicates vertex 2 and is welded to it
    assert sorted(map(tuple, np.sort(mesh.faces, axis=1))) == [(0, 1, 2), (0, 2, 3), (1, 2, 5), (1, 4, 5)]
    assert mesh.uv is None  # some corners have no vt


def test_obj_reader_keeps_uvs_per_face_corner(tmp_path):
    """Two quads sharing an edge that is a UV seam (split vertices, welded by position), one given
    with relative indices, and a degenerate face: the UVs follow each corner through it all."""
    text = """v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0
vt 0 0\nvt 0.5 0\nvt 0.5 1\nvt 0 1\nvt 0.6 0\nvt 1 0\nvt 1 1\nvt 0.6 1
f 1/1 2/2 3/3 4/4\nf -4/-4 -3/-3 -2/-2 -1/-1\nf 1/1 1/1 2/2
"""
    mesh = read_obj(write_text(tmp_path / "seam.obj", text), max_faces=100)
    assert len(mesh.vertices) == 6 and len(mesh.uv) == 8
    corner = {(tuple(mesh.vertices[v]), tuple(mesh.uv[t])) for f, tf in zip(mesh.faces, mesh.uv_faces) for v, t in zip(f, tf)}
    assert ((1.0, 0.0, 0.0), (0.5, 0.0)) in corner and ((1.0, 0.0, 0.0), (0.6, 0.0)) in corner  # one vertex, two UVs
    for face, uv_face in zip(mesh.faces, mesh.uv_faces):
        x, y = mesh.vertices[face, :2].T
        u = x / 2 if x.mean() < 1 else 0.6 + 0.4 * (x - 1)  # left quad: u 0-0.5; right quad: u 0.6-1
        np.testing.assert_allclose(mesh.uv[uv_face], np.stack([u, y], axis=1))


def write_text(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# --- bad input: one clear line ---------------------------------------------------------------

@pytest.mark.parametrize("content, message", [
    ("# only a comment\n", "not a Wavefront OBJ"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "has no faces"),
    ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "NaN"),
    ("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "refers to vertex 3"),
    ("v 0 0 zero\nf 1 1 1\n", "three numbers"),
])
def test_malformed_obj_is_refused(cli, home, tmp_path, content, message):
    result = cli("add-garment", write_text(tmp_path / "bad.obj", content))
    assert isinstance(result.exception, InputError) and message in str(result.exception), repr(result.exception)


class _Spy:
    """Stands in for one of ``obj_input``'s parsers and records its name in ``used`` when touched."""

    def __init__(self, name: str, real, used: list[str]) -> None:
        self.name, self.real, self.used = name, real, used

    def __getattr__(self, attribute):  # a regular expression's findall, finditer, sub
        self.used.append(self.name)
        return getattr(self.real, attribute)

    def __call__(self, *args, **kwargs):
        self.used.append(self.name)
        return self.real(*args, **kwargs)


def test_two_million_faces_are_refused_before_any_is_parsed(cli, home, tmp_path, monkeypatch):
    """The face count is taken from the raw bytes: a huge file is refused without parsing a vertex
    or a face (what makes it quick; how quick is a benchmark's business, not a test's)."""
    path = tmp_path / "huge.obj"
    path.write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" + b"f 1 2 3\n" * 2_000_000)
    used: list[str] = []
    for name in ("_VERTEX", "_FACE", "_corner_indices", "_fan"):
        monkeypatch.setattr(obj_input, name, _Spy(name, getattr(obj_input, name), used))
    result = cli("add-garment", path)
    assert isinstance(result.exception, InputError) and "2000000 faces" in str(result.exception)
    assert used == []


@pytest.mark.slow
def test_garment_far_from_the_body_is_refused(cli, home, tmp_path):
    path = single_part(tmp_path, "female_sportsuit01", 0, lambda v: v + [30.0, 0.0, 0.0])  # 3 m to the side
    result = cli("add-garment", path)
    assert isinstance(result.exception, InputError) and "not on the body" in str(result.exception)


@pytest.mark.parametrize("args, message", [
    (["--name", "../escape"], "garment name '../escape' is not allowed"),
    (["--name", "a/b"], "is not allowed"),
    (["--name", ".hidden"], "is not allowed"),
    (["--name", "tshirt"], "is already used by"),
    (["--kind", "hat"], "--kind 'hat'"),
    (["--units", "inch"], "--units 'inch'"),
    (["--part", "7"], "--part '7' does not name a part"),
])
def test_bad_options_are_refused(cli, home, args, message):
    result = cli("add-garment", outfit("female_casualsuit01"), *args)
    assert isinstance(result.exception, InputError) and message in str(result.exception), repr(result.exception)
    assert not (home / "garments" / "escape").exists() and not (home.parent / "escape").exists()


@pytest.mark.slow
def test_existing_name_needs_force_and_kind_can_be_given(cli, home):
    args = ["add-garment", outfit("female_sportsuit01"), "--part", "1", "--name", "again"]
    assert cli(*args).exit_code == 0
    second = cli(*args)
    assert isinstance(second.exception, InputError) and "already exists" in str(second.exception)
    forced = cli(*args, "--force", "--kind", "other")
    assert forced.exit_code == 0 and "kind other (given) instead of pants (inferred)" in forced.output
    bundle = load_bundle(home / "garments" / "again")
    assert (bundle.spec.kind, bundle.spec.segmentation_classes) == ("other", ["pants"])


@pytest.mark.slow
def test_bundle_with_a_missing_file_is_one_line(imported, cli, home):
    (home / "garments" / "ext-croptop" / "template.obj").unlink()
    result = cli("show-garment", "ext-croptop")
    assert isinstance(result.exception, BundleError) and "missing template mesh" in str(result.exception)


def run_cli(*args, home: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, GARMENTKIT_HOME=str(home))
    return subprocess.run([sys.executable, "-m", "garmentkit", *map(str, args)], capture_output=True, text=True, env=env, timeout=300)


@pytest.mark.slow
@pytest.mark.parametrize("make, message", [
    (lambda tmp: tmp / "missing.obj", "no such file"),
    (lambda tmp: write_bytes(tmp / "picture.obj", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(64)), "not a Wavefront OBJ"),
    (lambda tmp: outfit("female_elegantsuit01"), "holds 2 garments (0: 395 vertices"),
])
def test_errors_are_one_line_without_traceback(tmp_path, make, message):
    result = run_cli("add-garment", make(tmp_path), home=tmp_path / "home")
    assert result.returncode == 1 and "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip() and "Warp" not in line]
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], result.stderr


def write_bytes(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path

"""Export agrees with the training camera, and bad input is one line: a synthetic sample's true
garment and camera, exported, land on the sample's own image points and silhouette; the GLB
re-loads and validates; refused inputs say what is wrong."""

import json
from dataclasses import replace
from pathlib import Path
import subprocess
import sys

import cv2
import numpy as np
import pytest
import torch
import trimesh

from garmentkit.camera import to_pixels
from garmentkit.components import load_garment, sample_generator
from garmentkit.config import load_config
from garmentkit.errors import InputError
from garmentkit.frontend.crop import CropTransform
from garmentkit.model.config import LossConfig
from garmentkit.retargeting import retargeter
from garmentkit.retargeting.config import ExportConfig
from garmentkit.retargeting.diagnostic import PANEL, drawn_contacts
from garmentkit.retargeting.export import export
from garmentkit.retargeting.result import RetargetState

SIZE = 256


@pytest.fixture(scope="module")
def sample_state():
    """A synthetic T-shirt sample as a retarget result whose 'photo' is its own crop."""
    cfg = load_config(["garment=tshirt"])
    sample = sample_generator(cfg).generate([np.random.default_rng(11)])[0]
    a = sample.arrays
    scale = SIZE / a["person_mask"].shape[0]
    up = lambda m: cv2.resize(m.astype(np.uint8), (SIZE, SIZE), interpolation=cv2.INTER_NEAREST).astype(bool)
    measures = {"before": {"Lc_pct": 1.0, "Ld_pct": 1.0}, "after": {"Lc_pct": 0.5, "Ld_pct": 0.5}, "refined": True}
    state = RetargetState(garment="tshirt", image=np.full((SIZE, SIZE, 3), 90, np.uint8), vertices=sample.garment_vertices,
                          camera=a["camera"], feed_forward_vertices=sample.garment_vertices, feed_forward_camera=a["camera"],
                          crop=CropTransform(0, 0, SIZE, SIZE), keypoints=a["keypoints"] * scale, visibility=a["visibility"],
                          person_mask=up(a["person_mask"]), clothing_mask=up(a["garment_mask"]), measures=measures)
    return state, a


def test_exported_mesh_and_camera_land_on_the_samples_image_points(sample_state, tmp_path):
    state, a = sample_state
    done = export(state, load_garment("tshirt"), ExportConfig(), LossConfig(), tmp_path / "out")
    camera = json.loads((done.folder / "camera.json").read_text())
    mesh = trimesh.load(done.folder / "garment.obj", process=False, force="mesh")
    points = np.asarray(mesh.vertices)[: len(a["garment_uv"])]  # the first vertices are the template's, in order
    K = np.array(camera["K"])
    pixels = np.stack([points[:, 0], -points[:, 1], np.ones(len(points))], axis=1) @ K.T
    expected = to_pixels(torch.from_numpy(a["garment_uv"]), SIZE).numpy()
    assert np.abs(pixels - expected).max() < 1e-3
    mask = cv2.imread(str(done.folder / "mask.png"), cv2.IMREAD_GRAYSCALE) > 127
    visible = state.clothing_mask
    assert (mask & visible).sum() / visible.sum() > 0.97  # the visible garment lies inside the full silhouette
    sil = done.summary["measures"]["silhouette"]
    assert sil["silhouette_iou"] > 0.7 and sil["inside_person"] > 0.95


def test_glb_reloads_and_validates(sample_state, tmp_path):
    pygltflib = pytest.importorskip("pygltflib")
    state, a = sample_state
    done = export(state, load_garment("tshirt"), ExportConfig(), LossConfig(), tmp_path / "out")
    scene = trimesh.load(done.folder / "garment.glb")
    loaded = trimesh.util.concatenate(list(scene.geometry.values())) if isinstance(scene, trimesh.Scene) else scene
    assert len(loaded.faces) == len(load_garment("tshirt").faces)
    gltf = pygltflib.GLTF2().load(str(done.folder / "garment.glb"))
    assert gltf.asset.version == "2.0" and len(gltf.meshes) == 1 and len(gltf.images) == 1 and len(gltf.textures) == 1
    primitive = gltf.meshes[0].primitives[0]
    assert primitive.attributes.TEXCOORD_0 is not None and primitive.attributes.POSITION is not None
    for accessor in gltf.accessors:  # every accessor stays inside its buffer view
        view = gltf.bufferViews[accessor.bufferView]
        assert view.byteLength <= gltf.buffers[view.buffer].byteLength


def test_diagnostic_draws_the_contacts_the_configured_contact_loss_counts(sample_state):
    state, a = sample_state
    bundle = load_garment("tshirt")
    drawn = drawn_contacts(state, bundle, state.vertices, state.camera, LossConfig())
    assert drawn  # the true garment and camera: each region's centroid lands near its anchor
    assert max(float(np.linalg.norm(anchor - centroid)) for anchor, centroid in drawn) < 0.1 * PANEL
    dimmer = replace(state, visibility=np.where(state.visibility > 0, 0.7, 0.0).astype(np.float32))
    assert len(drawn_contacts(dimmer, bundle, state.vertices, state.camera, LossConfig(visibility_threshold=0.6))) == len(drawn)
    assert drawn_contacts(dimmer, bundle, state.vertices, state.camera, LossConfig(visibility_threshold=0.8)) == []


def test_export_can_be_redone_from_the_saved_result(sample_state, tmp_path):
    state, _ = sample_state
    first = export(state, load_garment("tshirt"), ExportConfig(), LossConfig(), tmp_path / "out")
    again = RetargetState.load(first.folder)
    assert np.allclose(again.vertices, state.vertices) and again.crop == state.crop
    texture = tmp_path / "checker.png"
    cv2.imwrite(str(texture), (np.indices((64, 64)).sum(axis=0) // 8 % 2 * 255).astype(np.uint8))
    redone = export(again, load_garment("tshirt"), ExportConfig(), LossConfig(), tmp_path / "out", texture)
    assert redone.summary["texture"] == str(texture) and (redone.folder / "overlay.png").is_file()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging folder left


def test_refused_outputs_and_textures(sample_state, tmp_path):
    state, _ = sample_state
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="holds other files"):
        export(state, load_garment("tshirt"), ExportConfig(), LossConfig(), other)
    assert sorted(p.name for p in other.iterdir()) == ["notes.txt"]
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image")
    with pytest.raises(InputError, match="not an image"):
        export(state, load_garment("tshirt"), ExportConfig(), LossConfig(), tmp_path / "out", bad)
    assert not (tmp_path / "out").exists()


DRESS_CHECKPOINT = str(Path(__file__).resolve().parents[1] / "garments" / "dress" / "checkpoint")


@pytest.mark.parametrize("args, message", [
    (["retarget", "missing.jpg"], "image not found: missing.jpg"),
    (["retarget", "empty.jpg"], "not an image file"),
    (["retarget", "blank.png"], "no person found in the image"),
    (["retarget", "garment=nosuch"], "unknown garment 'nosuch'"),
    (["retarget", "--checkpoint", DRESS_CHECKPOINT], "belongs to garment 'dress', not 'tshirt'"),
    (["export", "."], "is not a retarget result"),
])
def test_cli_bad_input_is_one_line(args, message, tmp_path):
    (tmp_path / "empty.jpg").write_bytes(b"")
    cv2.imwrite(str(tmp_path / "blank.png"), np.full((240, 320, 3), 200, np.uint8))
    out = ["--out", str(tmp_path / "o")] if args[0] == "retarget" else []
    result = subprocess.run([sys.executable, "-m", "garmentkit", *args, *out], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    lines = result.stderr.strip().splitlines()
    assert result.returncode != 0 and len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], result.stderr
    assert not (tmp_path / "o").exists()


def test_a_garment_without_a_checkpoint_names_the_pipeline_command_when_crnet_is_asked_for(monkeypatch):
    monkeypatch.setattr(retargeter, "find_checkpoint", lambda bundle: None)
    with pytest.raises(InputError, match=r"no trained checkpoint; make one with `garmentkit pipeline garment=sleeveless`"):
        retargeter.Retargeter(load_config(["garment=sleeveless", "universal.use=crnet"]), load_garment("sleeveless"), frontend=None)


def test_result_json_warns_when_refinement_leaves_the_contacts_far_from_their_keypoints(sample_state, tmp_path):
    """A refined L_c above ``export.doubt_contact_pct`` (on the dev sets: wrong detections) is named in
    ``result.json``'s warnings; a good fit, or an unrefined one, has none."""
    state, _ = sample_state
    bundle, cfg = load_garment("tshirt"), ExportConfig()
    far = {**state.measures, "after": {"Lc_pct": 4.2, "Ld_pct": 1.0}}
    done = export(replace(state, measures=far), bundle, cfg, LossConfig(), tmp_path / "far")
    (warning,) = json.loads((done.folder / "result.json").read_text())["warnings"]
    assert "4.2 %" in warning and "export.doubt_contact_pct=3" in warning and "--person" in warning
    assert export(state, bundle, cfg, LossConfig(), tmp_path / "good").summary["warnings"] == []
    unrefined = {**far, "refined": False}
    assert export(replace(state, measures=unrefined), bundle, cfg, LossConfig(), tmp_path / "ff").summary["warnings"] == []

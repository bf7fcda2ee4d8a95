"""Garment bundles: derive, write, load, and clear failures on broken bundles."""

import shutil

import numpy as np
import pytest
import torch
import yaml

from garmentkit import body2d
from garmentkit.errors import BundleError, InputError
from garmentkit.garment.atlas import make_atlas
from garmentkit.garment.bundle import GarmentSpec, load_bundle, write_bundle
from garmentkit.garment.fabric import write_fabric_texture
from garmentkit.garment.uv import UVMap
from garmentkit.body.poses import PoseSampler
from garmentkit.garment.derive import anchor_weights, bind_garment


@pytest.fixture(scope="module")
def top_binding(body, tights_top_mesh, default_cfg):
    vertices, _ = tights_top_mesh
    return bind_garment(vertices, body, contact_threshold=0.012, skin_k=8, pose_cfg=default_cfg.synth.pose)


@pytest.fixture()
def bundle_dir(tmp_path, tights_top_mesh, top_binding):
    vertices, faces = tights_top_mesh
    spec = GarmentSpec(name="testtop", kind="top", output_size=len(vertices), segmentation_classes=["upper_clothes"])
    return write_bundle(tmp_path / "testtop", spec, vertices, faces, top_binding)


@pytest.fixture()
def uv_bundle_dir(tmp_path, tights_top_mesh, top_binding):
    """A bundle with an atlas and the fabric texture."""
    vertices, faces = tights_top_mesh
    atlas = make_atlas(vertices, faces)
    uv = UVMap(atlas.uv, atlas.uv_faces, write_fabric_texture(tmp_path / "fabric.png"))
    spec = GarmentSpec(name="uvtop", kind="top", output_size=len(vertices), segmentation_classes=["upper_clothes"],
                       uv="uv.npz", texture="texture.png")
    return write_bundle(tmp_path / "uvtop", spec, vertices, faces, top_binding, uv=uv)


def test_binding_contacts_touch_the_body_and_skinning_is_normalised(body, tights_top_mesh, top_binding):
    vertices, _ = tights_top_mesh
    binding = top_binding
    assert (binding.body_distance[binding.contact_vertices] <= 0.012).all()
    np.testing.assert_allclose(binding.skin_weights.sum(axis=1), 1.0, atol=1e-5)
    assert {"torso", "upperarm_l", "upperarm_r"} <= set(binding.regions())
    # skinning of a vertex on the left upper arm is dominated by left-arm bones
    left_arm = np.flatnonzero(binding.vertex_parts == list(binding.part_names).index("upperarm_l"))[0]
    top_bone = binding.bone_labels[binding.skin_bones[left_arm, 0]]
    assert top_bone.endswith(".L")


def test_region_anchors_follow_the_contact_centroid_in_new_poses(body, top_binding, default_cfg):
    """The affine keypoint weights track each region's body-contact centroid in held-out poses
    drawn from the configured synth distribution (raised arms, crouching...), not the fitted ones."""
    binding = top_binding
    sampler = PoseSampler(body, default_cfg.synth.pose)
    rng = np.random.default_rng(123)
    angles = np.stack([sampler.sample(rng) for _ in range(64)])
    modes = angles[:, [sampler.angle_names.index(n) for n in ("left_arm_mode", "right_arm_mode", "leg_mode")]]
    assert (modes[:, :2] == 2).any() and (modes[:, 2] == 2).any()  # raised arms and crouching are in it
    with torch.no_grad():
        state = body.forward(sampler.transforms(angles))
    keypoints = body2d.body_keypoints_3d(state.keypoints.numpy(), body.keypoint_names)
    corners = state.vertices.numpy()[:, body.faces[binding.contact_body_faces]]
    points = np.einsum("cv,pcvd->pcd", binding.contact_body_barycentric, corners)
    for region, name in enumerate(binding.region_names):
        centroid = points[:, binding.contact_region == region].mean(axis=1)
        anchor = np.einsum("k,pkd->pd", binding.region_keypoint_weights[region], keypoints)
        error = np.linalg.norm(anchor - centroid, axis=1)
        assert np.median(error) < 0.03 and error.max() < 0.08, (name, error)
        assert binding.region_keypoint_weights[region].sum() == pytest.approx(1.0, abs=1e-5)


def test_anchor_weights_are_affine_and_exact_for_four_points():
    rng = np.random.default_rng(1)
    keypoints = rng.normal(size=(1, 5, 3))
    target = rng.normal(size=(1, 3))
    w = anchor_weights(target, keypoints, ["a", "b", "c", "d", "e"], ["a", "b", "c", "d"])
    assert w[4] == 0 and w.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(w @ keypoints[0], target[0], atol=1e-4)


def test_garment_far_from_the_body_is_refused(body, tights_top_mesh, default_cfg):
    vertices, _ = tights_top_mesh
    with pytest.raises(InputError, match="not on the body"):
        bind_garment(vertices + np.array([2.0, 0, 0], np.float32), body, 0.012, 8, default_cfg.synth.pose)


def test_written_bundle_loads_back(bundle_dir, tights_top_mesh):
    bundle = load_bundle(bundle_dir)
    assert bundle.name == "testtop" and bundle.output_size == len(tights_top_mesh[0])
    np.testing.assert_allclose(bundle.vertices, tights_top_mesh[0], atol=1e-6)
    assert np.array_equal(bundle.faces, tights_top_mesh[1])
    assert bundle.uv is None and bundle.spec.uv is None  # bundles without UVs load as before


def test_uv_and_texture_load_back(uv_bundle_dir, tights_top_mesh, tmp_path):
    bundle = load_bundle(uv_bundle_dir)
    atlas = make_atlas(*tights_top_mesh)
    assert np.array_equal(bundle.uv.uv, atlas.uv) and np.array_equal(bundle.uv.uv_faces, atlas.uv_faces)
    assert bundle.uv.corners().shape == (len(bundle.faces), 3, 2)
    assert bundle.uv.texture == uv_bundle_dir / "texture.png"
    assert bundle.uv.texture.read_bytes() == (tmp_path / "fabric.png").read_bytes()
    assert len(bundle.vertices) == bundle.output_size  # per-corner UVs: no vertex is split
    _edit_spec(uv_bundle_dir, texture=None)
    assert load_bundle(uv_bundle_dir).uv.texture is None  # UVs without a texture are allowed


def _edit_spec(bundle_dir, **changes):
    spec_file = bundle_dir / "garment.yaml"
    spec = yaml.safe_load(spec_file.read_text())
    spec.update(changes)
    spec_file.write_text(yaml.safe_dump(spec))


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda d: (d / "template.obj").unlink(), "missing template mesh"),
        (lambda d: (d / "derived.npz").unlink(), "missing derived data"),
        (lambda d: (d / "garment.yaml").unlink(), "missing garment.yaml"),
        (lambda d: (d / "garment.yaml").write_text("name: [unclosed"), "not readable YAML"),
        (lambda d: (d / "derived.npz").write_bytes(b"garbage"), "derived data derived.npz is invalid"),
        (lambda d: (d / "template.obj").write_text("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "NaN"),
        (lambda d: _edit_spec(d, output_size=5), "output_size 5"),
        (lambda d: _edit_spec(d, kind="hat"), "kind 'hat'"),
        (lambda d: _edit_spec(d, template="../../etc/passwd"), "must be a path inside the bundle"),
        (lambda d: _edit_spec(d, checkpoint="model.safetensors"), "missing checkpoint"),
        (lambda d: _edit_spec(d, colour="red"), "unknown keys"),
        (lambda d: _edit_spec(d, segmentation_classes=["hats"]), "segmentation_classes"),
        (lambda d: _edit_spec(d, torso_reach="low"), "torso_reach 'low'"),
        (lambda d: _edit_spec(d, torso_reach=-1), "torso_reach -1"),
    ],
)
def test_broken_bundles_fail_in_one_line(bundle_dir, damage, message):
    damage(bundle_dir)
    _assert_refused_in_one_line(bundle_dir, message)


def _assert_refused_in_one_line(bundle_dir, message):
    with pytest.raises(BundleError) as info:
        load_bundle(bundle_dir)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def _edit_uv(bundle_dir, **arrays):
    with np.load(bundle_dir / "uv.npz") as data:
        saved = dict(data)
    saved.update(arrays)
    np.savez(bundle_dir / "uv.npz", **saved)


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda d: (d / "uv.npz").unlink(), "missing UV map uv.npz"),
        (lambda d: (d / "texture.png").unlink(), "missing texture texture.png"),
        (lambda d: (d / "texture.png").write_bytes(b"not an image"), "texture texture.png is not an image OpenCV can read"),
        (lambda d: (d / "uv.npz").write_bytes(b"garbage"), "UV map uv.npz is invalid"),
        (lambda d: _edit_uv(d, uv_faces=np.zeros((3, 3), np.int64)), "uv_faces must be ("),
        (lambda d: _edit_uv(d, uv=np.full((5, 2), 0.5, np.float32)), "uv_faces index out of range"),
        (lambda d: _edit_uv(d, uv=np.load(d / "uv.npz")["uv"] * 2), "outside [0, 1]"),
        (lambda d: _edit_uv(d, uv=np.load(d / "uv.npz")["uv"] * np.nan), "NaN or infinite"),
        (lambda d: _edit_uv(d, uv=None), "UV map uv.npz is invalid"),
        (lambda d: _edit_spec(d, uv=None), "needs texture coordinates"),
        (lambda d: _edit_spec(d, texture="../../secret.png"), "must be a path inside the bundle"),
    ],
)
def test_broken_uv_maps_fail_in_one_line(uv_bundle_dir, damage, message):
    damage(uv_bundle_dir)
    _assert_refused_in_one_line(uv_bundle_dir, message)


def test_name_must_match_folder(bundle_dir, tmp_path):
    moved = tmp_path / "renamed"
    shutil.move(bundle_dir, moved)
    with pytest.raises(BundleError, match="differs from the folder name"):
        load_bundle(moved)


def test_rewriting_a_bundle_replaces_it_whole(bundle_dir, tights_top_mesh, top_binding):
    vertices, faces = tights_top_mesh
    spec = GarmentSpec(name="testtop", kind="top", output_size=len(vertices), segmentation_classes=["upper_clothes"],
                       description="second version")
    write_bundle(bundle_dir, spec, vertices, faces, top_binding)
    assert load_bundle(bundle_dir).spec.description == "second version"
    assert sorted(p.name for p in bundle_dir.parent.iterdir()) == ["testtop"]  # no staging leftovers

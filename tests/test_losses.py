"""The losses L_s, L_c, L_d and the clothing-boundary sampler, on small hand-built cases."""

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from garmentkit.camera import Camera, project, rotation_matrix
from garmentkit.garment.binding import GarmentBinding
from garmentkit.model.config import LossConfig
from garmentkit.model.crnet import CRNetOutput
from garmentkit.model.losses import (ContactRegions, boundary_points, contact_loss, silhouette_loss, supervised_loss,
                                     to_crop_pixels)

CFG = LossConfig()
TSHIRT = Path(__file__).resolve().parents[1] / "garments" / "tshirt" / "derived.npz"


def output(delta: torch.Tensor, camera: torch.Tensor, coefficients: torch.Tensor | None = None) -> CRNetOutput:
    """A prediction as CRNet returns it, from a camera vector."""
    yaw = camera[:, 0]
    return CRNetOutput(delta=delta, camera=camera, yaw_sincos=torch.stack([yaw.sin(), yaw.cos()], dim=1),
                       coefficients=coefficients)


def cameras(batch: int, seed: int = 0) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    return torch.cat([torch.rand(batch, 1, generator=g) * 2 * math.pi - math.pi, torch.randn(batch, 4, generator=g) * 0.1,
                      1.0 + torch.rand(batch, 1, generator=g) * 0.2], dim=1)


# --- L_s -------------------------------------------------------------------------------------------

def test_supervised_loss_is_zero_for_a_perfect_prediction():
    delta, camera = torch.randn(4, 50, 3) * 0.05, cameras(4)
    coefficients = torch.randn(4, 8)
    terms = supervised_loss(output(delta, camera, coefficients), delta, camera, CFG, coefficients)
    assert set(terms) == {"delta", "coefficients", "yaw", "angles", "translation", "scale", "total"}
    for name, value in terms.items():
        assert value.item() == pytest.approx(0.0, abs=1e-10), name


def test_supervised_terms_are_normalised_by_their_scales():
    delta, camera = torch.zeros(2, 30, 3), cameras(2)
    shifted = camera.clone()
    shifted[:, 1:3] += CFG.angle_scale_rad
    shifted[:, 3:5] += CFG.translation_scale
    shifted[:, 5] *= math.exp(CFG.log_scale_scale)
    pred_delta = delta + torch.tensor([CFG.delta_scale_m, 0.0, 0.0])
    terms = supervised_loss(output(pred_delta, shifted), delta, camera, CFG)
    for name in ("delta", "angles", "translation", "scale"):
        assert terms[name].item() == pytest.approx(1.0, rel=1e-4), name
    assert "coefficients" not in terms  # no coefficient targets given
    weights = LossConfig(delta_weight=2.0, angle_weight=0.5, translation_weight=0.0, scale_weight=3.0)
    assert supervised_loss(output(pred_delta, shifted), delta, camera, weights)["total"].item() == pytest.approx(5.5, rel=1e-4)


def test_projection_term_measures_visible_image_error_and_lets_errors_cancel():
    template, delta, camera = torch.randn(40, 3) * 0.3, torch.randn(3, 40, 3) * 0.05, cameras(3)
    uv = project(template + delta, Camera.from_vector(camera))
    visible = torch.rand(3, 40, generator=torch.Generator().manual_seed(1)) > 0.3
    exact = supervised_loss(output(delta, camera), delta, camera, CFG, projection=(template, uv, visible))
    assert exact["projection"].item() == pytest.approx(0.0, abs=1e-10)
    moved = camera.clone()
    moved[:, 3] += CFG.projection_scale  # the image shifts by one projection scale: the term is 1
    assert supervised_loss(output(delta, moved), delta, camera, CFG, projection=(template, uv, visible))["projection"].item() \
        == pytest.approx(1.0, rel=1e-4)
    hidden = uv.clone()
    hidden[~visible] += 5.0  # hidden vertices do not count
    assert supervised_loss(output(delta, camera), delta, camera, CFG, projection=(template, hidden, visible))["projection"].item() \
        == pytest.approx(0.0, abs=1e-10)
    # a camera shift undone by a ΔM shift along the camera's x axis: the camera term sees an error, the projection none
    right = rotation_matrix(camera[:, :3])[:, 0]  # (B, 3) the image's x axis in the canonical frame
    undone = delta - (CFG.projection_scale / camera[:, 5])[:, None, None] * right[:, None]
    terms = supervised_loss(output(undone, moved), delta, camera, CFG, projection=(template, uv, visible))
    assert terms["projection"].item() == pytest.approx(0.0, abs=1e-8) and terms["translation"].item() > 0.1


def test_yaw_term_wraps_around_the_circle():
    delta = torch.zeros(1, 10, 3)
    target = torch.tensor([[math.radians(179.0), 0.0, 0.0, 0.0, 0.0, 1.0]])
    near = target.clone()
    near[0, 0] = math.radians(-179.0)
    far = target.clone()
    far[0, 0] = math.radians(-1.0)
    near_yaw = supervised_loss(output(delta, near), delta, target, CFG)["yaw"].item()
    far_yaw = supervised_loss(output(delta, far), delta, target, CFG)["yaw"].item()
    assert near_yaw == pytest.approx(2 - 2 * math.cos(math.radians(2.0)), rel=1e-3)
    assert near_yaw < 0.002 and far_yaw == pytest.approx(4.0, abs=1e-3)


def test_supervised_loss_gradients_reach_the_prediction():
    delta, camera = torch.zeros(2, 20, 3), cameras(2)
    pred_delta = torch.full((2, 20, 3), 0.01, requires_grad=True)
    pred_camera = (camera + 0.05).requires_grad_()
    pred = CRNetOutput(delta=pred_delta, camera=pred_camera, yaw_sincos=torch.nn.functional.normalize(
        torch.stack([pred_camera[:, 0].sin(), pred_camera[:, 0].cos()], dim=1), dim=1), coefficients=None)
    supervised_loss(pred, delta, camera, CFG)["total"].backward()
    assert (pred_delta.grad > 0).all()
    assert (pred_camera.grad[:, :6] > 0).all()


# --- L_c -------------------------------------------------------------------------------------------

def toy_garment(seed: int = 0):
    """40 vertices in 3 contact regions whose centroids are exactly the affine combination of 5
    3D keypoints with each region's weights (some negative); returns garment, regions, keypoints."""
    g = torch.Generator().manual_seed(seed)
    keypoints = torch.randn(5, 3, generator=g) * 0.3
    weights = torch.tensor([[0.6, 0.5, -0.1, 0.0, 0.0], [0.0, 0.2, 0.8, 0.0, 0.0], [0.0, 0.0, 0.01, 0.49, 0.5]])
    vertices = torch.randn(40, 3, generator=g) * 0.2
    contact_vertices = torch.tensor([0, 1, 2, 3, 10, 11, 12, 20, 21, 22, 23, 24])
    contact_region = torch.tensor([0, 0, 0, 0, 1, 1, 1, 2, 2, 2, 2, 2])
    regions = ContactRegions(names=("a", "b", "c"), vertex_index=contact_vertices, region_index=contact_region,
                             keypoint_weights=weights)
    offset = weights @ keypoints - regions.centroids(vertices[None])[0]
    vertices[contact_vertices] += offset[contact_region]
    return vertices, regions, keypoints


def test_contact_loss_is_zero_on_ground_truth():
    vertices, regions, keypoints = toy_garment()
    camera = cameras(3)
    keypoints_uv = project(keypoints.expand(3, -1, -1), Camera.from_vector(camera))
    terms = contact_loss(vertices.expand(3, -1, -1), camera, keypoints_uv, torch.ones(3, 5), regions,
                         min_weight=CFG.contact_min_weight, visibility_threshold=CFG.visibility_threshold)
    assert terms["loss"].item() < 1e-5
    assert terms["count"].item() == 9 and terms["distance"].shape == (3, 3)


def test_contact_loss_grows_with_a_camera_shift():
    vertices, regions, keypoints = toy_garment()
    camera = cameras(2)
    keypoints_uv = project(keypoints.expand(2, -1, -1), Camera.from_vector(camera))
    shifted = camera.clone()
    shifted[:, 3:5] += torch.tensor([0.06, -0.08])  # 0.1 normalised crop units
    terms = contact_loss(vertices.expand(2, -1, -1), shifted, keypoints_uv, torch.ones(2, 5), regions,
                         min_weight=0.05, visibility_threshold=0.5)
    assert terms["loss"].item() == pytest.approx(0.1, rel=1e-4)
    assert to_crop_pixels(terms["loss"].item(), 256) == pytest.approx(12.8, rel=1e-4)


def test_contact_loss_drops_regions_with_hidden_keypoints():
    vertices, regions, keypoints = toy_garment()
    camera = cameras(2)
    keypoints_uv = project(keypoints.expand(2, -1, -1), Camera.from_vector(camera))
    keypoints_uv[0, 2] = torch.tensor([5.0, 5.0])  # a bad detection of keypoint 2 in sample 0 ...
    visibility = torch.ones(2, 5)
    visibility[0, 2] = 0.2  # ... that the detector marks as hidden
    visibility[1, 4] = float("nan") * 0  # NaN visibility: not visible
    terms = contact_loss(vertices.expand(2, -1, -1), camera, keypoints_uv, visibility, regions,
                         min_weight=0.05, visibility_threshold=0.5)
    # keypoint 2 weighs -0.1 in region a and 0.8 in b (dropped), 0.01 in c (negligible: kept)
    assert terms["valid"].tolist() == [[False, False, True], [True, True, False]]
    assert terms["count"].item() == 3
    assert terms["distance"][0, 2].item() > 0.01  # region c does see the bad keypoint, slightly
    assert terms["loss"].item() == pytest.approx(terms["distance"][0, 2].item() / 3, rel=1e-4, abs=1e-6)


def test_contact_loss_without_visible_regions_is_zero_and_finite():
    vertices, regions, keypoints = toy_garment()
    garment = vertices.expand(2, -1, -1).clone().requires_grad_()
    keypoints_uv = torch.full((2, 5, 2), float("nan"))
    terms = contact_loss(garment, cameras(2), keypoints_uv, torch.zeros(2, 5), regions, min_weight=0.05, visibility_threshold=0.5)
    assert terms["loss"].item() == 0.0 and terms["count"].item() == 0
    terms["loss"].backward()
    assert torch.isfinite(garment.grad).all()


def test_contact_regions_from_the_tshirt_binding():
    binding = GarmentBinding.load(TSHIRT, vertex_count=5038)
    regions = ContactRegions.from_binding(binding)
    assert regions.names == tuple(binding.region_names)
    vertices = torch.randn(2, 5038, 3)
    centroids = regions.centroids(vertices)
    for r, ids in enumerate(binding.regions().values()):
        torch.testing.assert_close(centroids[:, r], vertices[:, ids].mean(dim=1))
    assert torch.allclose(regions.keypoint_weights.sum(dim=1), torch.ones(len(regions.names)), atol=1e-4)


# --- L_d -------------------------------------------------------------------------------------------

def ring(count: int, radius: float = 0.5) -> torch.Tensor:
    angles = torch.arange(count) * (2 * math.pi / count)
    return torch.stack([angles.cos(), angles.sin()], dim=1) * radius


def test_silhouette_loss_of_identical_sets_is_zero():
    points = ring(40)[None].repeat(2, 1, 1)
    terms = silhouette_loss(points, torch.ones(2, 40, dtype=torch.bool), points, torch.ones(2, 40, dtype=torch.bool),
                            threshold=CFG.silhouette_threshold)
    assert terms["loss"].item() < 1e-5 and terms["count"].item() == 160


def test_silhouette_loss_of_a_translated_set_is_the_translation():
    target = ring(12)[None]  # points 0.26 apart, so each one's nearest is its translated copy
    shift = torch.tensor([0.03, 0.04])
    terms = silhouette_loss(target + shift, torch.ones(1, 12, dtype=torch.bool), target, torch.ones(1, 12, dtype=torch.bool),
                            threshold=0.1)
    assert terms["loss"].item() == pytest.approx(0.05, rel=1e-4)


def test_silhouette_loss_ignores_outliers_and_masked_points():
    target = ring(12)[None]
    shift = torch.tensor([0.03, 0.04])
    garment = torch.cat([target + shift, torch.tensor([[[0.9, 0.9]]]), target[:, 3:4]], dim=1)  # 2 extra vertices
    mask = torch.ones(1, 14, dtype=torch.bool)
    mask[0, 13] = False  # the vertex right on the boundary is no silhouette point (e.g. hidden)
    target_with_outlier = torch.cat([target, torch.tensor([[[-0.9, 0.9]]])], dim=1)  # e.g. an arm not in the template
    terms = silhouette_loss(garment, mask, target_with_outlier, torch.ones(1, 13, dtype=torch.bool), threshold=0.1)
    assert terms["loss"].item() == pytest.approx(0.05, rel=1e-4)
    assert terms["count"].item() == 24
    padded = silhouette_loss(garment, mask, torch.cat([target, torch.zeros(1, 3, 2)], dim=1),
                             torch.arange(15)[None] < 12, threshold=0.1)  # padding points do not count
    assert padded["loss"].item() == pytest.approx(0.05, rel=1e-4) and padded["count"].item() == 24


def test_silhouette_loss_pairs_each_point_with_its_nearest_valid_point():
    """Against a brute-force reference: random sets of two photos with invalid points (padding, a photo
    without any valid target) give the mean distance over the pairs within the threshold."""
    generator = torch.Generator().manual_seed(0)
    garment, target = torch.rand(2, 300, 2, generator=generator) * 2 - 1, torch.rand(2, 80, 2, generator=generator) * 2 - 1
    garment_valid, target_valid = torch.rand(2, 300, generator=generator) < 0.7, torch.rand(2, 80, generator=generator) < 0.6
    target_valid[1] = False
    threshold, total, count = 0.3, 0.0, 0
    terms = silhouette_loss(garment, garment_valid, target, target_valid, threshold=threshold)
    for row in range(2):
        a, b = garment[row][garment_valid[row]], target[row][target_valid[row]]
        if len(b):
            pairwise = torch.cdist(a.double(), b.double())
            for nearest in (pairwise.min(dim=1).values, pairwise.min(dim=0).values):
                total, count = total + float(nearest[nearest <= threshold].sum()), count + int((nearest <= threshold).sum())
            # every target point's distance, none dropped: the refinement's clothing coverage
            assert torch.allclose(terms["target_distances"][row][target_valid[row]].double(), pairwise.min(dim=0).values, atol=1e-5)
    assert terms["count"].item() == count and terms["loss"].item() == pytest.approx(total / count, rel=1e-5)


def test_silhouette_gradient_pulls_the_garment_onto_the_boundary():
    target = ring(12)[None]
    shift = torch.tensor([0.03, -0.04])
    garment = (target + shift).requires_grad_()
    mask = torch.ones(1, 12, dtype=torch.bool)
    mask[0, 0] = False
    silhouette_loss(garment, mask, target, torch.ones(1, 12, dtype=torch.bool), threshold=0.1)["loss"].backward()
    grad = garment.grad[0]
    assert grad[0].abs().max() == 0  # not a silhouette point
    cosine = torch.nn.functional.cosine_similarity(grad[1:], shift.expand(11, -1), dim=1)
    assert (cosine > 0.999).all()  # descent moves each vertex by -shift, onto the target


def test_silhouette_loss_of_empty_sets_is_zero_and_finite():
    garment = ring(10)[None].repeat(2, 1, 1).requires_grad_()
    nothing = torch.zeros(2, 10, dtype=torch.bool)
    everything = torch.ones(2, 10, dtype=torch.bool)
    for mask, valid in ((nothing, everything), (everything, nothing), (nothing, nothing)):
        terms = silhouette_loss(garment, mask, ring(10)[None].repeat(2, 1, 1), valid, threshold=0.1)
        assert terms["loss"].item() == 0.0 and terms["count"].item() == 0
        terms["loss"].backward()
        assert torch.isfinite(garment.grad).all()
    far = silhouette_loss(garment, everything, ring(10, radius=0.9)[None].repeat(2, 1, 1), everything, threshold=0.1)
    assert far["loss"].item() == 0.0 and far["count"].item() == 0  # every pair is an outlier


def test_silhouette_loss_keeps_samples_apart():
    target = torch.stack([ring(12), ring(12) + 1.5])
    garment = torch.stack([ring(12), ring(12)])  # sample 1 is far off its target: all outliers
    terms = silhouette_loss(garment, torch.ones(2, 12, dtype=torch.bool), target, torch.ones(2, 12, dtype=torch.bool),
                            threshold=0.1)
    assert terms["count"].item() == 24 and terms["loss"].item() < 1e-5


# --- clothing boundary points ----------------------------------------------------------------------

def test_boundary_points_lie_on_the_mask_contour():
    mask = np.zeros((64, 64), bool)
    mask[16:48, 8:40] = True  # rows 16..47, columns 8..39
    points, valid = boundary_points(mask, 50)
    assert points.shape == (50, 2) and points.dtype == np.float32 and valid.all()
    pixels = (points + 1.0) * 32 - 0.5  # back to pixel indices
    on_edge = np.isclose(pixels[:, 0], 8) | np.isclose(pixels[:, 0], 39) | np.isclose(pixels[:, 1], 16) | np.isclose(pixels[:, 1], 47)
    assert on_edge.all()
    assert pixels[:, 0].min() == pytest.approx(8) and pixels[:, 1].max() == pytest.approx(47)  # spread around it
    again, _ = boundary_points(mask, 50)
    assert np.array_equal(points, again)


def test_boundary_points_include_holes_and_pad_small_masks():
    mask = np.zeros((32, 32), bool)
    mask[4:28, 4:28] = True
    mask[12:20, 12:20] = False  # a hole (e.g. an arm in front of the shirt)
    points, valid = boundary_points(mask, 200)
    pixels = (points[valid] + 1.0) * 16 - 0.5
    assert ((pixels >= 11) & (pixels <= 20)).all(axis=1).any()  # some points on the hole's edge
    small = np.zeros((32, 32), bool)
    small[10:12, 10:13] = True  # 6 pixels, all on the contour
    points, valid = boundary_points(small, 20)
    assert valid.sum() == 6 and not points[~valid].any()
    points, valid = boundary_points(np.zeros((32, 32), bool), 8)
    assert not valid.any() and points.shape == (8, 2)


def test_vertex_normals_by_the_incidence_matrix_sum_the_faces_around_each_vertex():
    """``vertex_face_incidence`` (one sparse product) gives each vertex the sum of its faces'
    normals, batched, so the contour of two posed garments is the contour of each alone."""
    from garmentkit.model.silhouette import contour_vertices, hem_vertices, vertex_face_incidence

    rng = np.random.default_rng(0)
    faces = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [1, 2, 5]])
    incidence = vertex_face_incidence(faces, 6).to_dense()
    expected = np.zeros((6, 5))
    for f, face in enumerate(faces):
        expected[face, f] = 1
    np.testing.assert_array_equal(incidence.numpy(), expected)
    vertices = torch.from_numpy(rng.normal(size=(2, 6, 3)).astype(np.float32))
    cameras = torch.from_numpy(rng.normal(size=(2, 6)).astype(np.float32))
    faces_t, hem = torch.from_numpy(faces), hem_vertices(faces, 6)
    sparse = vertex_face_incidence(faces, 6)
    both = contour_vertices(vertices, faces_t, sparse, cameras, hem)
    for b in range(2):
        assert torch.equal(both[b], contour_vertices(vertices[b:b + 1], faces_t, sparse, cameras[b:b + 1], hem)[0])


def test_silhouette_loss_measures_given_pairs_at_the_garment_s_new_place():
    """Pairs found once (``pairs``) and measured again after the garment moved: the same pairs, each at
    its new distance (a translation by less than half the points' spacing keeps every nearest partner)."""
    target = ring(12)[None]
    everything = torch.ones(1, 12, dtype=torch.bool)
    first = silhouette_loss(target + torch.tensor([0.03, 0.0]), everything, target, everything, threshold=0.1)
    moved = target + torch.tensor([0.0, 0.04])
    again = silhouette_loss(moved, None, target, everything, threshold=0.1, pairs=first["pairs"])
    fresh = silhouette_loss(moved, everything, target, everything, threshold=0.1)
    assert again["loss"].item() == pytest.approx(0.04, rel=1e-4) == fresh["loss"].item()
    assert torch.equal(again["pairs"].nearest_target, first["pairs"].nearest_target)
    far = silhouette_loss(target + torch.tensor([0.3, 0.0]), None, target, everything, threshold=0.1, pairs=first["pairs"])
    assert far["count"].item() == 0  # the kept pairs are now beyond the threshold: dropped as before

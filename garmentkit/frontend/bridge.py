"""Synthetic-to-real bridge: rendered 'photos' of posed anny bodies wearing a garment, with exact
ground truth, to measure the front end (keypoint error, clothing-mask IoU) and to calibrate the
synthetic keypoints to the detector's convention (``scripts/calibrate_keypoints.py``).

A photo: skin-coloured body with painted shorts, a coloured garment skinned with its binding,
Lambert shading by ``render.raycast`` through a ``garmentkit.camera`` weak-perspective camera, on
a plain or textured background.
"""

from dataclasses import dataclass

import cv2
import numpy as np
import torch
from scipy.spatial.transform import Rotation

from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.camera import Camera, project, rotation_matrix, to_pixels
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.render.raycast import Mesh, Scene, shade, weak_perspective_rays

SKIN_TONES = ((0.93, 0.78, 0.67), (0.86, 0.67, 0.54), (0.76, 0.57, 0.42), (0.58, 0.40, 0.28), (0.40, 0.27, 0.19))
#: Painted on the body so legs are not bare from hip to toe (pelvis and thighs: shorts).
SHORTS_PARTS = ("pelvis", "thigh_l", "thigh_r")


@dataclass
class SyntheticPhoto:
    """A rendered photo and its ground truth in its pixels (corner-based, like the front end)."""

    image: np.ndarray  # (S, S, 3) uint8 RGB
    keypoints: np.ndarray  # (K, 2) projected body keypoints, ``body.keypoint_names`` order
    person_mask: np.ndarray  # (S, S) bool body or garment
    garment_mask: np.ndarray  # (S, S) bool visible garment pixels
    yaw_deg: float


def _rotation(axis: str, degrees: float) -> np.ndarray:
    return Rotation.from_euler(axis, degrees, degrees=True).as_matrix()


def sample_pose(body: BodyModel, rng: np.random.Generator) -> torch.Tensor:
    """(1, J, 4, 4) simple pose: arms raised or lowered and swung, elbows, hips and knees bent."""
    pose = body.identity_pose(1)
    bone = {name: i for i, name in enumerate(body.bone_labels)}
    for side, sign in (("L", 1.0), ("R", -1.0)):  # the right side mirrors the left
        arm = _rotation("y", -sign * rng.uniform(-20, 35)) @ _rotation("x", -rng.uniform(-15, 35))
        pose[0, bone[f"upperarm01.{side}"], :3, :3] = torch.from_numpy(arm)
        pose[0, bone[f"lowerarm01.{side}"], :3, :3] = torch.from_numpy(_rotation("x", -rng.uniform(0, 60)))
        hip = _rotation("y", -sign * rng.uniform(-4, 14)) @ _rotation("x", -rng.uniform(-20, 30))
        pose[0, bone[f"upperleg01.{side}"], :3, :3] = torch.from_numpy(hip)
        pose[0, bone[f"lowerleg01.{side}"], :3, :3] = torch.from_numpy(_rotation("x", rng.uniform(0, 40)))
    return pose.float()


def sample_shape(body: BodyModel, rng: np.random.Generator) -> torch.Tensor:
    """(1, S) shape near the canonical body (the garment is skinned, not re-fitted)."""
    shape = body.canonical_shape + rng.uniform(-0.25, 0.25, size=body.canonical_shape.shape)
    return torch.from_numpy(shape.clip(0, 1).astype(np.float32))[None]


def background(rng: np.random.Generator, size: int) -> np.ndarray:
    """(S, S, 3) uint8: a plain colour, or smooth colour noise with a few stripes and boxes."""
    base = rng.uniform(40, 230, size=3)
    if rng.uniform() < 0.4:
        return np.broadcast_to(base.astype(np.uint8), (size, size, 3)).copy()
    noise = cv2.resize(rng.uniform(-60, 60, size=(6, 6, 3)).astype(np.float32), (size, size), interpolation=cv2.INTER_CUBIC)
    image = (base + noise).clip(0, 255).astype(np.uint8)
    for _ in range(rng.integers(2, 7)):
        colour = tuple(int(v) for v in rng.uniform(20, 235, size=3))
        p0, p1 = rng.integers(0, size, size=2), rng.integers(0, size, size=2)
        if rng.uniform() < 0.5:
            cv2.line(image, tuple(map(int, p0)), tuple(map(int, p1)), colour, int(rng.integers(2, 12)))
        else:
            cv2.rectangle(image, tuple(map(int, p0)), tuple(map(int, p1)), colour, -1)
    return cv2.GaussianBlur(image, (3, 3), 0)


def _garment_colour(rng: np.random.Generator) -> tuple[float, float, float]:
    hsv = np.array([[[rng.uniform(0, 180), rng.uniform(80, 255), rng.uniform(60, 240)]]], np.uint8)
    return tuple(float(v) / 255 for v in cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0])


def pose_garment(bundle: GarmentBundle, bone_transforms: torch.Tensor) -> np.ndarray:
    """(M, 3) garment vertices skinned with its binding by (J, 4, 4) rest-to-posed bone transforms."""
    weights = torch.from_numpy(bundle.binding.dense_skin_weights())
    blended = torch.einsum("mj,jab->mab", weights, bone_transforms.float())
    rest = torch.from_numpy(bundle.vertices)
    return (torch.einsum("mab,mb->ma", blended[:, :3, :3], rest) + blended[:, :3, 3]).numpy()


def frame_camera(points: np.ndarray, euler: np.ndarray, height: float, shift: np.ndarray) -> Camera:
    """A camera at ``euler`` whose view of ``points`` is ``height`` of the crop tall, centred + ``shift``."""
    cam = Camera(torch.tensor(euler, dtype=torch.float32)[None], torch.zeros(1, 2), torch.ones(1))
    uv = project(torch.from_numpy(points).float()[None], cam)[0].numpy()
    low, high = uv.min(axis=0), uv.max(axis=0)
    scale = 2.0 * height / (high[1] - low[1])
    translation = -scale * (low + high) / 2 + shift
    return Camera(cam.euler, torch.tensor(translation, dtype=torch.float32)[None], torch.tensor([scale], dtype=torch.float32))


def render_photo(body: BodyModel, bundle: GarmentBundle, rng: np.random.Generator, size: int = 512,
                 yaw_range: tuple[float, float] = (-45.0, 45.0), height: tuple[float, float] = (0.6, 0.9),
                 shift: float = 0.12) -> SyntheticPhoto:
    """One random photo: pose, shape, colours, camera (yaw in ``yaw_range`` degrees; the person
    ``height`` of the photo tall, moved up to ``shift`` of it off-centre) and background."""
    with torch.no_grad():
        state = body.forward(sample_pose(body, rng), sample_shape(body, rng))
    vertices = state.vertices[0].numpy()
    garment = pose_garment(bundle, state.bone_transforms[0])
    shorts_parts = [PART_NAMES.index(p) for p in SHORTS_PARTS]
    painted = np.isin(body.vertex_parts[body.faces], shorts_parts).all(axis=1)
    skin, shorts, cloth = SKIN_TONES[rng.integers(len(SKIN_TONES))], _garment_colour(rng), _garment_colour(rng)
    meshes = [Mesh(vertices, body.faces[~painted], skin), Mesh(vertices, body.faces[painted], shorts), Mesh(garment, bundle.faces, cloth)]
    yaw = rng.uniform(*yaw_range)
    euler = np.deg2rad([yaw, rng.uniform(-8, 8), rng.uniform(-5, 5)])
    camera = frame_camera(np.concatenate([vertices, garment]), euler, rng.uniform(*height), rng.uniform(-shift, shift, size=2))
    rotation = rotation_matrix(camera.euler)[0].numpy()
    origins, direction = weak_perspective_rays(rotation, float(camera.scale[0]), camera.translation[0].numpy(), size)
    hits = Scene(meshes).cast(origins, direction)
    image = shade(hits, direction, [m.color for m in meshes], size, (0, 0, 0))
    mesh_id = hits.mesh_id.reshape(size, size)
    backdrop = background(rng, size)
    image[mesh_id < 0] = backdrop[mesh_id < 0]
    keypoints = to_pixels(project(state.keypoints.float(), camera), size)[0].numpy()
    return SyntheticPhoto(image, keypoints, mesh_id >= 0, mesh_id == 2, float(yaw))


@dataclass
class Comparison:
    """Front end vs ground truth on one photo (``errors`` in photo pixels, ``KEYPOINT_NAMES`` order)."""

    errors: np.ndarray  # (K,) distance detected - true keypoint
    box_height: float  # true person box height, pixels
    crop_side: float  # side of the front end's network crop, photo pixels
    mask_iou: float  # clothing mask vs true visible garment
    flipped: bool  # left and right swapped (the swapped labelling fits much better)


def compare(result, photo: SyntheticPhoto, truth: np.ndarray) -> Comparison:
    """Compare a ``DetectionResult`` with ``photo``; ``truth`` (K, 2) are the true keypoints."""
    from garmentkit.body2d import KEYPOINT_NAMES, KP

    errors = np.linalg.norm(result.keypoints - truth, axis=1)
    swap = [KP[n.replace("left_", "@").replace("right_", "left_").replace("@", "right_")] for n in KEYPOINT_NAMES]
    flipped = bool(np.linalg.norm(result.keypoints[swap] - truth, axis=1).mean() < 0.5 * errors.mean())
    ys = np.flatnonzero(photo.person_mask.any(axis=1))
    union = (result.clothing_mask | photo.garment_mask).sum()
    iou = float((result.clothing_mask & photo.garment_mask).sum() / union) if union else 0.0
    return Comparison(errors, float(ys.max() + 1 - ys.min()), float(result.crop.side), iou, flipped)


@dataclass
class BridgeReport:
    """Front end vs ground truth over many photos; flipped (left/right swapped) ones counted apart."""

    photos: int
    found: int
    flipped: int
    error_pct: np.ndarray  # (n, K) keypoint error, % of the true person box height
    error_px256: np.ndarray  # (n, K) keypoint error in pixels of the 256 network crop
    mask_iou: np.ndarray  # (n,)

    def summary(self) -> dict[str, float]:
        return {
            "photos": self.photos, "found": self.found, "flipped": self.flipped,
            "median_pct": float(np.median(self.error_pct)), "p90_pct": float(np.percentile(self.error_pct, 90)),
            "median_px256": float(np.median(self.error_px256)), "p90_px256": float(np.percentile(self.error_px256, 90)),
            "median_iou": float(np.median(self.mask_iou)), "p10_iou": float(np.percentile(self.mask_iou, 10)),
        }


def measure(frontend, body: BodyModel, bundle: GarmentBundle, count: int, seed: int,
            calibrated: bool = True, **render_options) -> BridgeReport:
    """Render ``count`` photos (``render_photo`` options), run ``frontend`` on each, compare with
    the true keypoints (``body2d.body_keypoints_3d``, or the plain body keypoints if not
    ``calibrated``) and the true garment mask."""
    from garmentkit.body2d import KEYPOINT_NAMES, body_keypoints_3d
    from garmentkit.errors import InputError

    rng = np.random.default_rng(seed)
    index = [list(body.keypoint_names).index(n) for n in KEYPOINT_NAMES]
    found, flipped, pct, px, iou = 0, 0, [], [], []
    for _ in range(count):
        photo = render_photo(body, bundle, rng, **render_options)
        truth = body_keypoints_3d(photo.keypoints, body.keypoint_names) if calibrated else photo.keypoints[index]
        try:
            result = frontend.run(photo.image, bundle.spec.segmentation_classes)
        except InputError:
            continue
        found += 1
        check = compare(result, photo, truth)
        iou.append(check.mask_iou)
        if check.flipped:
            flipped += 1
            continue
        pct.append(check.errors / check.box_height * 100)
        px.append(check.errors * 256 / check.crop_side)
    return BridgeReport(count, found, flipped, np.array(pct), np.array(px), np.array(iou))

"""One synthetic sample end to end: body shape and pose, garment deformation, camera, 2D body input.

A sample is a pure function of its random generator. ``SampleGenerator.generate`` takes a list
of generators (one per sample) and runs the body model once per batch. Per sample it stores (all
float32 unless noted; 2D garment quantities in normalised crop coordinates [-1, 1] of
``garmentkit.camera``, keypoints in crop pixels as ``garmentkit.body2d.Body2D`` wants them):

==================  ================  ====================================================
key                 shape             meaning
==================  ================  ====================================================
keypoints           (K, 2)            ``body2d.KEYPOINT_NAMES`` in pixels of the R x R crop
visibility          (K,)              1 where the keypoint is not hidden by the body itself
person_mask         (R, R) bool       body and garment silhouette (the detector's person mask)
garment_mask        (R, R) bool       visible garment pixels (the clothing silhouette, ``L_d``)
delta               (M, 3)            ΔM: posed garment minus template, canonical frame
camera              (6,)              C: yaw, pitch, roll (rad), tx, ty, scale (``camera``)
garment_uv          (M, 2)            projected posed garment vertices
garment_visible     (M,) bool         vertex not occluded (ray cast towards the camera)
anchor_uv           (R_c, 2)          contact anchors: ``region_keypoint_weights`` @ keypoints
region_uv           (R_c, 2)          projected centroid of each region's contact vertices
shape               (S,)              body shape, ``body.shape_names`` order
pose                (P,)              pose angles, ``PoseSampler.angle_names`` order
==================  ================  ====================================================
"""

from dataclasses import dataclass

import numpy as np
import torch
from omegaconf import OmegaConf

from garmentkit import body2d
from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.camera import Camera, project, rotation_matrix, to_camera, to_pixels
from garmentkit.config_schema import SynthConfig
from garmentkit.errors import BundleError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.geometry import MeshQuery
from garmentkit.render.raycast import Mesh, Scene, weak_perspective_rays
from garmentkit.body.poses import PoseSampler
from garmentkit.synth.body_surface import BodySurfaces, face_parts
from garmentkit.synth.samplers import CameraSampler
from garmentkit.synth.solver import GarmentSolver

#: Distance in front of the image plane that keypoint rays start from, metres.
RAY_START = 10.0
#: Garment-vertex visibility rays start this far towards the camera (off their own surface).
VISIBILITY_OFFSET = 0.002


def _keypoint_parts(name: str) -> set[str]:
    """Body parts whose surface may lie in front of keypoint ``name`` without hiding it."""
    if name in ("nose", "left_eye", "right_eye", "left_ear", "right_ear"):
        return {"head"}
    side = "_l" if name.startswith("left") else "_r"
    joint = name.split("_", 1)[1]
    return {
        "shoulder": {"shoulder" + side, "upperarm" + side, "torso", "neck"},
        "elbow": {"upperarm" + side, "forearm" + side},
        "wrist": {"forearm" + side, "hand" + side},
        "hip": {"pelvis", "thigh" + side, "torso"},
        "knee": {"thigh" + side, "calf" + side},
    }.get(joint, {"calf" + side, "foot" + side})  # ankle, heel, big toe


@dataclass
class Sample:
    """The stored arrays of one sample, plus the 3D state they came from (for checks, previews)."""

    arrays: dict[str, np.ndarray]
    body_vertices: np.ndarray  # (V, 3) posed body
    garment_vertices: np.ndarray  # (M, 3) posed garment
    contact_targets: np.ndarray  # (C, 3)


class SampleGenerator:
    """Everything that stays fixed while samples of one garment are made."""

    def __init__(self, bundle: GarmentBundle, body: BodyModel, cfg) -> None:
        # plain dataclasses (from a typed or an untyped config): far faster attribute access per draw
        synth = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(SynthConfig), cfg.synth))
        self.bundle, self.body, self.synth = bundle, body, synth
        self.surfaces = BodySurfaces.of(body)
        self.solver = GarmentSolver(bundle, body, synth.solver, self.surfaces.collision)
        self.poses = PoseSampler(body, synth.pose)
        self.cameras = CameraSampler(synth.camera, cfg.detect.crop_padding)
        names = list(body.keypoint_names)
        binding = bundle.binding
        if list(binding.keypoint_names) != list(body2d.KEYPOINT_NAMES):
            raise BundleError(f"garment '{bundle.name}' was bound to other keypoints than {body2d.__name__}.KEYPOINT_NAMES; re-derive it")
        self._anchor_weights = binding.region_keypoint_weights.astype(np.float32)
        self._regions = list(binding.regions().values())
        self._face_parts = face_parts(body, self.surfaces.raycast)
        selected = body2d.body_keypoints_3d(body.rest_keypoints, names)
        depth = MeshQuery(body.rest_vertices, body.faces).closest(selected).distance
        self._kp_tolerance = 2.0 * depth + 0.03  # how far behind the surface in front a joint may lie
        self._kp_parts = [np.isin(np.arange(len(PART_NAMES)), [PART_NAMES.index(p) for p in _keypoint_parts(n)]) for n in body2d.KEYPOINT_NAMES]

    def generate(self, rngs: list[np.random.Generator]) -> list[Sample]:
        """One sample per generator; the body model runs in batches of ``synth.batch_size``."""
        samples = []
        for start in range(0, len(rngs), self.synth.batch_size):
            batch = rngs[start:start + self.synth.batch_size]
            shapes = np.stack([self.body.sample_shape(rng, self.synth.shape) for rng in batch])
            angles = np.stack([self.poses.sample(rng) for rng in batch])
            with torch.no_grad():
                state = self.body.forward(self.poses.transforms(angles), torch.from_numpy(shapes))
            for i, rng in enumerate(batch):
                samples.append(self._one(rng, state.vertices[i].numpy(), state.bone_transforms[i].numpy(),
                                         state.keypoints[i].numpy(), shapes[i], angles[i]))
        return samples

    def _camera(self, rng: np.random.Generator, points: np.ndarray) -> Camera:
        """A camera seeing ``points`` (the person: body and garment) framed like the detector's crop."""
        euler = torch.from_numpy(self.cameras.sample_euler(rng))[None]
        unit = Camera(euler, torch.zeros(1, 2), torch.ones(1))
        seen = to_camera(torch.from_numpy(points)[None], unit)[0, :, :2].numpy()
        translation, scale = self.cameras.frame(rng, np.concatenate([seen.min(0), seen.max(0)]))
        return Camera(euler, torch.from_numpy(translation)[None], torch.tensor([scale]))

    def _keypoint_visibility(self, scene: Scene, points: np.ndarray, forward: np.ndarray, pixels: np.ndarray) -> np.ndarray:
        """(K,) bool: inside the crop, and the body surface in front of it is the keypoint's own
        part and no deeper than its tolerance (self-occlusion by ray casting; clothes do not hide)."""
        hits = scene.cast(points - forward * RAY_START, forward, only=(0,))
        part = np.where(hits.triangle_id >= 0, self._face_parts[hits.triangle_id.clip(min=0)], -1)
        own = np.array([p >= 0 and bool(allowed[p]) for allowed, p in zip(self._kp_parts, part)])
        in_crop = ((pixels >= 0) & (pixels < self.synth.resolution)).all(axis=1)
        return own & (RAY_START - hits.depth < self._kp_tolerance) & in_crop

    def _one(self, rng: np.random.Generator, body_vertices: np.ndarray, transforms: np.ndarray,
             keypoints: np.ndarray, shape: np.ndarray, angles: np.ndarray) -> Sample:
        deformed = self.solver.solve(body_vertices, transforms)
        garment = deformed.vertices
        camera = self._camera(rng, np.concatenate([body_vertices, garment]))
        resolution = self.synth.resolution

        scene = Scene([Mesh(body_vertices, self.surfaces.raycast), Mesh(garment, self.bundle.faces)])
        origins, forward = weak_perspective_rays(rotation_matrix(camera.euler)[0].numpy(), float(camera.scale[0]),
                                                 camera.translation[0].numpy(), resolution)
        mesh_id = scene.cast(origins, forward).mesh_id.reshape(resolution, resolution)
        behind = scene.cast(garment - forward * VISIBILITY_OFFSET, -forward)

        selected = body2d.body_keypoints_3d(keypoints, list(self.body.keypoint_names))  # detector convention
        uv = project(torch.from_numpy(np.concatenate([garment, selected]))[None], camera)[0]
        garment_uv, keypoint_uv = uv[: len(garment)].numpy(), uv[len(garment):].numpy()
        pixels = to_pixels(uv[len(garment):], resolution).numpy()

        arrays = {
            "keypoints": pixels.astype(np.float32),
            "visibility": self._keypoint_visibility(scene, selected, forward, pixels).astype(np.float32),
            "person_mask": mesh_id >= 0,
            "garment_mask": mesh_id == 1,
            "delta": (garment - self.bundle.vertices).astype(np.float32),
            "camera": camera.as_vector()[0].numpy().astype(np.float32),
            "garment_uv": garment_uv.astype(np.float32),
            "garment_visible": behind.mesh_id < 0,
            "anchor_uv": self._anchor_weights @ keypoint_uv,
            "region_uv": np.stack([garment_uv[ids].mean(axis=0) for ids in self._regions]).astype(np.float32),
            "shape": shape.astype(np.float32),
            "pose": angles.astype(np.float32),
        }
        return Sample(arrays, body_vertices, garment, deformed.contact_targets)

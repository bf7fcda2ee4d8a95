"""One synthetic sample end to end: body shape and pose, garment deformation, camera, 2D body input.

A sample is a pure function of its random generator. ``SampleGenerator.generate`` takes a list
of generators (one per sample) and runs the body model once per batch. Per sample it stores (all
float32 unless noted; 2D garment quantities in normalised crop coordinates [-1, 1] of
``garmentkit.camera``, keypoints in crop pixels as ``garmentkit.body2d.Body2D`` wants them):

==================  ================  ====================================================
key                 shape             meaning
==================  ================  ====================================================
keypoints           (K, 2)            ``body2d.KEYPOINT_NAMES`` in pixels of the R x R crop
visibility          (K,)              1 where the keypoint is in the photo (``body2d.seen``'s rule)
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

Upper-body framings (``synth.camera.upper_body_share``; ``CameraSampler``): the sample is what the
front end makes of a photo that ends at a cut line across the torso (``Sample.cut``). The crop is
framed on the person above the line and reaches below it by the padding; that part of the crop lies
outside the photo, so there ``person_mask`` and ``garment_mask`` are empty, keypoints have
``visibility`` 0 and garment vertices are not ``garment_visible`` (their positions stay exact), as
``frontend.passes.run_pass`` treats keypoints and masks outside the photo.
"""

from dataclasses import dataclass

import numpy as np
import torch

from garmentkit import body2d
from garmentkit.body.model import BodyModel
from garmentkit.camera import project, rotation_matrix, to_pixels
from garmentkit.errors import BundleError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.render.raycast import Mesh, Scene, weak_perspective_rays
from garmentkit.body.poses import PoseSampler
from garmentkit.synth.body_surface import BodySurfaces
from garmentkit.synth.framing import PersonFramer
from garmentkit.synth.samplers import CameraSampler
from garmentkit.synth.solver import GarmentSolver

@dataclass
class Sample:
    """The stored arrays of one sample, plus the 3D state they came from (for checks, previews)."""

    arrays: dict[str, np.ndarray]
    body_vertices: np.ndarray  # (V, 3) posed body
    garment_vertices: np.ndarray  # (M, 3) posed garment
    contact_targets: np.ndarray  # (C, 3)
    cut: float | None = None  # upper-body framing: the photo's bottom edge, normalised crop y; None: full body


class SampleGenerator:
    """Everything that stays fixed while samples of one garment are made."""

    def __init__(self, bundle: GarmentBundle, body: BodyModel, cfg) -> None:
        synth = cfg.synth  # the typed config's section (garmentkit.synth.config.SynthConfig)
        self.bundle, self.body, self.synth = bundle, body, synth
        self.surfaces = BodySurfaces.of(body)
        self.solver = GarmentSolver(bundle, body, synth.solver, self.surfaces.collision)
        self.poses = PoseSampler(body, synth.pose)
        self.framer = PersonFramer(CameraSampler(synth.camera, cfg.detect.crop_padding), synth.resolution)
        binding = bundle.binding
        if list(binding.keypoint_names) != list(body2d.KEYPOINT_NAMES):
            raise BundleError(f"garment '{bundle.name}' was bound to other keypoints than {body2d.__name__}.KEYPOINT_NAMES; re-derive it")
        self._anchor_weights = binding.region_keypoint_weights.astype(np.float32)
        self._regions = list(binding.regions().values())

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

    def _one(self, rng: np.random.Generator, body_vertices: np.ndarray, transforms: np.ndarray,
             keypoints: np.ndarray, shape: np.ndarray, angles: np.ndarray) -> Sample:
        deformed = self.solver.solve(body_vertices, transforms)
        garment = deformed.vertices
        selected = body2d.body_keypoints_3d(keypoints, list(self.body.keypoint_names))  # detector convention
        camera, cut = self.framer.frame(rng, np.concatenate([body_vertices, garment]), selected)
        resolution = self.synth.resolution
        cut_px = None if cut is None else float(to_pixels(torch.tensor(cut), resolution))

        scene = Scene([Mesh(body_vertices, self.surfaces.raycast), Mesh(garment, self.bundle.faces)])
        origins, forward = weak_perspective_rays(rotation_matrix(camera.euler)[0].numpy(), float(camera.scale[0]),
                                                 camera.translation[0].numpy(), resolution)
        mesh_id = scene.cast(origins, forward).mesh_id.reshape(resolution, resolution)

        uv = project(torch.from_numpy(np.concatenate([garment, selected]))[None], camera)[0]
        garment_uv, keypoint_uv = uv[: len(garment)].numpy(), uv[len(garment):].numpy()
        pixels = to_pixels(uv[len(garment):], resolution).numpy()
        garment_visible = scene.unoccluded(garment, forward)
        if cut is not None:  # below the photo's edge: nothing seen (pixel rows by their centres)
            mesh_id[np.arange(resolution) + 0.5 >= cut_px] = -1
            garment_visible &= garment_uv[:, 1] < cut

        arrays = {
            "keypoints": pixels.astype(np.float32),
            "visibility": self.framer.keypoint_visibility(pixels, cut_px),
            "person_mask": mesh_id >= 0,
            "garment_mask": mesh_id == 1,
            "delta": (garment - self.bundle.vertices).astype(np.float32),
            "camera": camera.as_vector()[0].numpy().astype(np.float32),
            "garment_uv": garment_uv.astype(np.float32),
            "garment_visible": garment_visible,
            "anchor_uv": self._anchor_weights @ keypoint_uv,
            "region_uv": np.stack([garment_uv[ids].mean(axis=0) for ids in self._regions]).astype(np.float32),
            "shape": shape.astype(np.float32),
            "pose": angles.astype(np.float32),
        }
        return Sample(arrays, body_vertices, garment, deformed.contact_targets, cut)

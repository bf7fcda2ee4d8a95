"""The body-fit baseline (the paper's "SMPLify + clothing", with anny): fit a body, then dress it.

``BodyFitter.fit`` optimises anny's pose angles and shape and a weak-perspective camera (the
training camera, so the result is evaluated like CRNet's) to what the front end found in a photo:
the detected keypoints (detector convention, ``body2d.body_keypoints_3d``) and the person mask.
The prior is the synthesize stage's own pose and shape distribution (a Gaussian fitted to draws of
``PoseSampler`` and ``BodyModel.sample_shape``), the variables are whitened by it, as SMPLify's
GMM prior on mocap. Stages, as SMPLify: (1) camera alone on the mean body from several yaws,
(2) pose, shape and camera to the keypoints, (3) the same with the person mask added.

``dress`` puts the garment on the fitted body: ``skinned`` (the template skinned to it: the
"body fit only" row) and ``solved`` (the synthesis solver: "body fit + clothing").
"""

import math
import time
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F

from garmentkit import body2d
from garmentkit.adam import Adam
from garmentkit.body.model import BodyModel
from garmentkit.universal.config import BodyFitConfig
from garmentkit.body.poses import PoseSampler
from garmentkit.camera import Camera, project
from garmentkit.frontend.detect import DetectionResult
from garmentkit.photo import outside_distance, photo_boundary
from garmentkit.synth.solver import GarmentSolver

#: Angle entries of ``PoseSampler.angle_names`` that are mode labels, not angles (not fitted).
MODE_SUFFIX = "_mode"
#: Draws of the synthesize stage's distributions the prior is fitted on (fixed seed).
PRIOR_SAMPLES, PRIOR_SEED = 4000, 20_201


@dataclass
class BodyStart:
    """Where a fit starts instead of the mean body's yaw search: pose angles
    (``PoseSampler.angle_names``, degrees), body shape (``body.shape_names``) and camera (6,)."""

    angles: np.ndarray
    shape: np.ndarray
    camera: np.ndarray


@dataclass
class BodyFit:
    """A fitted body in the canonical frame and its camera on the detection crop."""

    vertices: np.ndarray  # (V, 3)
    transforms: np.ndarray  # (J, 4, 4) bone transforms (for skinning and the solver)
    camera: np.ndarray  # (6,) ``garmentkit.camera`` layout
    angles: np.ndarray  # (len(angle_names),) degrees
    shape: np.ndarray  # (S,)
    energy: float
    seconds: float


class GaussianPrior:
    """Mean and Cholesky factor of draws (N, D): ``value = mean + chol @ z`` whitens them."""

    def __init__(self, draws: np.ndarray) -> None:
        draws = np.asarray(draws, np.float64)
        covariance = np.cov(draws, rowvar=False) + 1e-6 * np.eye(draws.shape[1])
        self.mean = torch.tensor(draws.mean(axis=0), dtype=torch.float32)
        self.chol = torch.tensor(np.linalg.cholesky(covariance), dtype=torch.float32)

    @classmethod
    def of(cls, mean: torch.Tensor, chol: torch.Tensor) -> "GaussianPrior":
        """A prior with a known mean and Cholesky factor (e.g. stored with the universal model)."""
        prior = cls.__new__(cls)
        prior.mean, prior.chol = mean.float(), chol.float()
        return prior

    def value(self, z: torch.Tensor) -> torch.Tensor:
        return self.mean + z @ self.chol.T

    def whiten(self, value: torch.Tensor) -> torch.Tensor:
        """The z (B, D) of values (B, D): ``value(whiten(v)) == v``."""
        return torch.linalg.solve_triangular(self.chol, (value - self.mean).T, upper=False).T


class BodyFitter:
    """Fits ``body`` to detections with the synthesize stage's pose and shape draws as the prior."""

    def __init__(self, body: BodyModel, poses: PoseSampler, synth_shape_cfg, cfg: BodyFitConfig,
                 priors: tuple[GaussianPrior, GaussianPrior] | None = None) -> None:
        """``priors``: the pose (fitted angles) and shape priors, if known (the universal model stores
        those of its training samples); else fitted to ``PRIOR_SAMPLES`` draws (about 5 s)."""
        self.body, self.poses, self.cfg = body, poses, cfg
        names = poses.angle_names
        self.fitted = np.array([not n.endswith(MODE_SUFFIX) for n in names])
        if priors is None:
            rng = np.random.default_rng(PRIOR_SEED)
            priors = (GaussianPrior(np.stack([poses.sample(rng) for _ in range(PRIOR_SAMPLES)])[:, self.fitted]),
                      GaussianPrior(np.stack([body.sample_shape(rng, synth_shape_cfg) for _ in range(PRIOR_SAMPLES)])))
        self.pose_prior, self.shape_prior = priors
        self.points = torch.arange(0, len(body.rest_vertices), max(1, len(body.rest_vertices) // cfg.body_points))

    def _pose_shape(self, z_pose: torch.Tensor, z_shape: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Pose angles (B, len(angle_names)) and shape (B, S) of whitened variables."""
        angles = torch.zeros(len(z_pose), len(self.fitted))
        angles[:, torch.from_numpy(self.fitted)] = self.pose_prior.value(z_pose)
        return angles, self.shape_prior.value(z_shape).clamp(0.0, 1.0)

    def _fitted(self, z_pose: torch.Tensor, z_shape: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """What each step's energy sees of the bodies: keypoints (B, K, 3) and the silhouette points (B, N, 3)."""
        angles, shape = self._pose_shape(z_pose, z_shape)
        return self.body.keypoints_and_points(self.poses.transforms(angles), shape, self.points)

    def fit(self, detection: DetectionResult, start: BodyStart | None = None) -> BodyFit:
        """The body and camera that best explain ``detection`` (its crop's keypoints and person mask),
        from ``start`` (e.g. the universal model's prediction: stages 2 and 3 only) or else from the
        mean body seen from each of ``yaw_hypotheses`` yaws."""
        cfg, tick = self.cfg, time.perf_counter()
        crop = detection.body2d
        target = torch.from_numpy(crop.keypoints * (2.0 / crop.size) - 1.0).float()
        weight = torch.from_numpy(body2d.seen(crop) * crop.visibility).float()
        silhouette = _SilhouetteTargets.of(detection, cfg)
        names = list(self.body.keypoint_names)

        def keypoints_2d(keypoints, camera):
            return project(body2d.body_keypoints_3d(keypoints, names), Camera.from_vector(camera))

        def energy(bodies, camera, z_pose, z_shape, with_silhouette):
            keypoints, points = bodies
            error = ((keypoints_2d(keypoints, camera) - target) ** 2).sum(-1) / cfg.keypoint_sigma ** 2
            total = (error * weight).sum(-1) / weight.sum().clamp(min=1e-6)
            total = total + cfg.pose_prior_weight * (z_pose ** 2).mean(-1) + cfg.shape_prior_weight * (z_shape ** 2).mean(-1)
            if with_silhouette:
                uv = project(points, Camera.from_vector(camera))
                total = total + cfg.silhouette_weight * silhouette.energy(uv) / cfg.silhouette_sigma
            return total

        if start is None:
            camera, z_pose, z_shape = self._search(energy, names, target, weight)
        else:
            camera = torch.from_numpy(np.asarray(start.camera, np.float32))[None].clone()
            z_pose = self.pose_prior.whiten(torch.from_numpy(np.asarray(start.angles, np.float32)[self.fitted])[None])
            z_shape = self.shape_prior.whiten(torch.from_numpy(np.asarray(start.shape, np.float32))[None])

        # (2) pose, shape and camera to the keypoints; (3) with the person mask
        for iterations, with_silhouette in ((cfg.pose_iterations, False), (cfg.silhouette_iterations, True)):
            def closure():
                return energy(self._fitted(z_pose, z_shape), camera, z_pose, z_shape, with_silhouette)
            _optimise([camera, z_pose, z_shape], closure, iterations, cfg.lr)
        with torch.no_grad():
            final = energy(self._fitted(z_pose, z_shape), camera, z_pose, z_shape, True)
            best = int(final.argmin())
            angles, shape = self._pose_shape(z_pose[best:best + 1], z_shape[best:best + 1])
            state = self.body.forward(self.poses.transforms(angles), shape)
        return BodyFit(vertices=state.vertices[0].numpy(), transforms=state.bone_transforms[0].numpy(),
                       camera=camera[best].detach().numpy().copy(), angles=angles[0].numpy(), shape=shape[0].numpy(),
                       energy=float(final[best]), seconds=time.perf_counter() - tick)

    def _search(self, energy, names: list[str], target: torch.Tensor, weight: torch.Tensor):
        """Stage 1: the camera alone on the mean body from each initial yaw (closed-form scale and
        shift first); the best two go on. Returns their cameras and (zero) pose and shape z."""
        cfg, count = self.cfg, self.cfg.yaw_hypotheses
        z_pose, z_shape = torch.zeros(count, int(self.fitted.sum())), torch.zeros(count, len(self.body.shape_names))
        with torch.no_grad():
            mean = [part.expand(count, -1, -1) for part in self._fitted(z_pose[:1], z_shape[:1])]
        yaws = torch.arange(count) * (2 * math.pi / count)
        camera = torch.stack([_initial_camera(mean[0][:1], float(y), names, target, weight) for y in yaws])
        camera = _optimise([camera], lambda: energy(mean, camera, z_pose, z_shape, False), cfg.camera_iterations, cfg.lr)
        with torch.no_grad():
            keep = energy(mean, camera, z_pose, z_shape, False).argsort()[:2]
        return camera[keep].detach().clone(), z_pose[keep].clone(), z_shape[keep].clone()


def dress(solver: GarmentSolver, fit: BodyFit) -> dict[str, tuple[np.ndarray, float]]:
    """The garment (M, 3) on a fitted body and the seconds it took: ``skinned`` (template skinned,
    no solver) and ``solved`` (the synthesis solver on the fitted body)."""
    out = {}
    for name, make in (("skinned", lambda: solver.start(fit.vertices, fit.transforms)),
                       ("solved", lambda: solver.solve(fit.vertices, fit.transforms).vertices)):
        tick = time.perf_counter()
        vertices = np.asarray(make(), np.float32)
        out[name] = (vertices, time.perf_counter() - tick)
    return out


@dataclass
class _SilhouetteTargets:
    """The person mask as the fit uses it: distance outside the mask (zero outside the photo, where
    the mask is unknown) and the mask's contour points that are not the photo's edge."""

    outside: torch.Tensor  # (1, 1, R, R)
    boundary: torch.Tensor  # (P, 2)

    @classmethod
    def of(cls, detection: DetectionResult, cfg: BodyFitConfig) -> "_SilhouetteTargets":
        size = detection.body2d.size
        mask = detection.body2d.person_mask if detection.body2d.person_mask is not None else np.zeros((size, size), bool)
        points, valid = photo_boundary(detection, mask, cfg.boundary_points)
        return cls(torch.from_numpy(outside_distance(detection))[None, None], torch.from_numpy(points[valid]))

    def energy(self, uv: torch.Tensor) -> torch.Tensor:
        """(B,) mean distance of body points (B, N, 2) outside the mask plus mean distance of each
        contour point to the nearest body point (coverage), normalised crop units."""
        outside = F.grid_sample(self.outside.expand(len(uv), -1, -1, -1), uv[:, :, None, :], align_corners=False)
        total = outside[:, 0, :, 0].mean(dim=1)
        if len(self.boundary):
            total = total + torch.cdist(self.boundary[None].expand(len(uv), -1, -1), uv).min(dim=2).values.mean(dim=1)
        return total


def _initial_camera(keypoints: torch.Tensor, yaw: float, names: list[str], target: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
    """(6,) a camera at ``yaw`` whose scale and shift best map the body's keypoints (1, K, 3) onto
    ``target`` (weighted least squares, closed form)."""
    unit = torch.tensor([[yaw, 0.0, 0.0, 0.0, 0.0, 1.0]])
    seen = project(body2d.body_keypoints_3d(keypoints, names), Camera.from_vector(unit))[0]
    w = weight[:, None] / weight.sum().clamp(min=1e-6)
    p_mean, q_mean = (w * seen).sum(0), (w * target).sum(0)
    p, q = seen - p_mean, target - q_mean
    scale = float((w * p * q).sum() / (w * p * p).sum().clamp(min=1e-9))
    scale = max(scale, 0.1)
    shift = q_mean - scale * p_mean
    return torch.tensor([yaw, 0.0, 0.0, float(shift[0]), float(shift[1]), scale])


def _optimise(parameters: list[torch.Tensor], closure, iterations: int, lr: float) -> torch.Tensor:
    """Adam on ``parameters`` (in place) for ``iterations`` steps of ``closure().sum()``, cosine-decayed."""
    for p in parameters:
        p.requires_grad_(True)
    optimiser = Adam([(parameters, lr)])
    for step in range(iterations):
        optimiser.zero_grad()
        closure().sum().backward()
        optimiser.step(0.5 * (1 + math.cos(math.pi * step / max(1, iterations))))
    for p in parameters:
        p.requires_grad_(False)
    return parameters[0]

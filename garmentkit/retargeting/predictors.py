"""Where a photo's first garment and camera come from, before refinement: the garment's own CRNet
(``CRNetPredictor``) or, for any garment, the universal model (``UniversalPredictor``: the body and
camera read from the 2D input, the garment draped on that body by the synthesis solver).

Both hand the refiner a CRNet-shaped model whose heads it fine-tunes (paper Algorithm 1). The
universal path's is ``DrapedModel``: its camera head is the camera itself (a free correction of the
six parameters), its deformation head the draped garment plus a free shift, so refinement corrects
the camera first (phase 1, L_c), then the garment's place (phase 2), then camera, shift, hem length
and smooth free offsets on the clothing silhouette (phase 3), as it does CRNet's heads.
"""

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from garmentkit.body.model import BodyModel
from garmentkit.body.poses import PoseSampler
from garmentkit.frontend.detect import DetectionResult
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.synth.body_surface import BodySurfaces
from garmentkit.synth.solver import GarmentSolver
from garmentkit.train.checkpoint import load_checkpoint
from garmentkit.universal import inputs
from garmentkit.universal.bodyfit import BodyFitter, BodyStart
from garmentkit.universal.model import SHIPPED, UniversalNet, load_universal

#: The refiner's camera learning rate is per unit of this many camera parameters (radians,
#: normalised crop units, log scale): its head-weight rate, 2e-3, moves a free camera 1e-2 a step.
CAMERA_STEP = 5.0
#: Input side of the (unused) CRNet input ``s`` the photo arrays carry on the universal path.
UNUSED_INPUT_SIDE = 32


@dataclass
class Prediction:
    """A photo's first fit: ΔM (M, 3), camera (6,) on the detection crop, seconds by step."""

    delta: np.ndarray
    camera: np.ndarray
    seconds: dict[str, float] = field(default_factory=dict)


class CRNetPredictor:
    """The garment's own CRNet from checkpoint ``folder``."""

    name = "crnet"

    def __init__(self, folder: Path, bundle: GarmentBundle) -> None:
        self.model, self.meta = load_checkpoint(Path(folder), bundle)
        self.checkpoint = Path(folder)
        self.resolution = int(self.meta.model["resolution"])

    @torch.no_grad()
    def predict(self, batch: dict[str, torch.Tensor], detection: DetectionResult, refine: bool) -> Prediction:
        """CRNet on one photo's batch."""
        tick = time.perf_counter()
        out = self.model(batch["inputs"])
        return Prediction(out.delta[0].numpy(), out.camera[0].numpy(), {self.name: time.perf_counter() - tick})


class FreeCamera(nn.Module):
    """A camera head that is a camera: ``start`` (6,) plus a free correction (yaw, pitch, roll, tx,
    ty, log scale; scaled by ``CAMERA_STEP``)."""

    def __init__(self) -> None:
        super().__init__()
        self.register_buffer("start", torch.tensor([0.0, 0.0, 0.0, 0.0, 0.0, 1.0]))
        self.correction = nn.Parameter(torch.zeros(6))

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        c = self.correction * CAMERA_STEP
        camera = torch.cat([self.start[:5] + c[:5], self.start[5:] * c[5:].exp()])[None].expand(len(features), -1)
        return camera, torch.stack([camera[:, 0].sin(), camera[:, 0].cos()], dim=1)


class DrapedDeformation(nn.Module):
    """A deformation head that is a garment: ΔM ``drape`` (M, 3) plus a free shift (3,), metres."""

    def __init__(self, vertex_count: int) -> None:
        super().__init__()
        self.register_buffer("drape", torch.zeros(vertex_count, 3))
        self.shift = nn.Parameter(torch.zeros(3))

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, None]:
        return (self.drape + self.shift)[None].expand(len(features), -1, -1), None


class DrapedModel(nn.Module):
    """CRNet's interface over one photo's draped garment and camera (``set``), for the refiner."""

    def __init__(self, vertex_count: int) -> None:
        super().__init__()
        self.deformation_head, self.camera_head = DrapedDeformation(vertex_count), FreeCamera()

    def set(self, delta: np.ndarray, camera: np.ndarray) -> None:
        with torch.no_grad():
            self.deformation_head.drape.copy_(torch.from_numpy(np.asarray(delta, np.float32)))
            self.camera_head.start.copy_(torch.from_numpy(np.asarray(camera, np.float32)))

    def features(self, s: torch.Tensor) -> torch.Tensor:
        return s.new_zeros(len(s), 1)


class UniversalPredictor:
    """The universal network (``universal.checkpoint``, else the shipped one), the body fit that
    refines its body (``universal.bodyfit``) and the synthesis solver that drapes ``bundle`` on it."""

    name = "universal"
    resolution = UNUSED_INPUT_SIDE

    def __init__(self, cfg, bundle: GarmentBundle, body: BodyModel, checkpoint: Path | None = None) -> None:
        self.checkpoint = Path(checkpoint) if checkpoint else SHIPPED
        self.network: UniversalNet = load_universal(self.checkpoint)
        self.body, self.bundle = body, bundle
        self.poses = PoseSampler(body, cfg.synth.pose)
        self.solver = GarmentSolver(bundle, body, cfg.synth.solver, BodySurfaces.of(body).collision)
        self.fitter = BodyFitter(body, self.poses, cfg.synth.shape, cfg.universal.bodyfit, self.network.priors())
        self.model = DrapedModel(len(bundle.vertices))
        self.template = bundle.vertices.astype(np.float32)

    @torch.no_grad()
    def body_of(self, detection: DetectionResult) -> BodyStart:
        """The network's body (pose angles, shape) and camera for the person of ``detection``."""
        keypoints, mask = inputs.of_body(detection.body2d, self.network.meta.mask_size)
        out = self.network(keypoints, mask)
        return BodyStart(out.angles[0].numpy(), out.shape[0].clamp(0.0, 1.0).numpy(), out.camera[0].numpy())

    def drape(self, vertices: np.ndarray, transforms: np.ndarray) -> np.ndarray:
        """ΔM (M, 3) of the garment the synthesis solver puts on a posed body."""
        return self.solver.solve(vertices, transforms).vertices - self.template

    def predict(self, batch: dict[str, torch.Tensor], detection: DetectionResult, refine: bool) -> Prediction:
        """The feed-forward ΔM and camera (the network's body, draped: ``universal`` seconds); with
        ``refine`` the body is then fitted to the detection from there and draped again (``bodyfit``
        seconds), and the model the refiner starts from holds that drape and camera."""
        tick = time.perf_counter()
        start = self.body_of(detection)
        with torch.no_grad():
            state = self.body.forward(self.poses.transforms(start.angles[None]), torch.from_numpy(start.shape)[None])
        prediction = Prediction(self.drape(state.vertices[0].numpy(), state.bone_transforms[0].numpy()), start.camera)
        prediction.seconds[self.name] = time.perf_counter() - tick
        if refine:
            tick = time.perf_counter()
            fit = self.fitter.fit(detection, start)
            self.model.set(self.drape(fit.vertices, fit.transforms), fit.camera)
            prediction.seconds["bodyfit"] = time.perf_counter() - tick
        else:
            self.model.set(prediction.delta, prediction.camera)
        return prediction

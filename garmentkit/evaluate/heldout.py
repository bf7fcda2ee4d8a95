"""CRNet on the held-out shards of its training run, against two baselines in the same run:

- ``template + mean camera``: the undeformed template seen by the training set's mean camera
  (yaw 0 and the mean of the rest): what knowing nothing about the photo gives;
- ``skinned on true body``: the template carried to the true body shape and skinned to its true
  pose (``synth.solver.GarmentSolver.start``, no cloth solve), seen by the true camera: what a
  perfect body fit with no cloth model gives, so the gap to it is the cloth's share of the error.

Measures (``garmentkit.metrics``): the paper's 2D error on visible vertices (% of the crop side),
the mean 3D vertex error (mm; the mean-camera baseline's 3D error is the template's), and yaw error.
"""

from dataclasses import dataclass

import numpy as np
import torch

from garmentkit import metrics
from garmentkit.body.model import BodyModel
from garmentkit.body.poses import PoseSampler
from garmentkit.camera import Camera, project
from garmentkit.data.shards import ShardSet
from garmentkit.data.torch_dataset import SyntheticDataset
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.crnet import CRNet
from garmentkit.synth.body_surface import BodySurfaces
from garmentkit.synth.solver import GarmentSolver

METHODS = ("crnet", "template + mean camera", "skinned on true body")


@dataclass
class Row:
    """Mean and std of each measure of one method over the held-out samples."""

    method: str
    values: dict[str, tuple[float, float]]


def _summary(name: str, per_sample: dict[str, list[float]]) -> Row:
    return Row(name, {k: (float(np.mean(v)), float(np.std(v))) for k, v in per_sample.items()})


@torch.no_grad()
def evaluate_heldout(model: CRNet, bundle: GarmentBundle, body: BodyModel, cfg, shards: ShardSet, held_out: ShardSet,
                     resolution: int) -> list[Row]:
    """The three methods of ``METHODS`` on ``held_out``; ``shards`` (the training part) gives the mean camera."""
    template = torch.from_numpy(bundle.vertices.astype(np.float32))
    train_cameras = np.stack([shards.sample(i)["camera"] for i in range(0, len(shards), max(1, len(shards) // 500))])
    mean_camera = torch.from_numpy(np.concatenate([[0.0], train_cameras[:, 1:].mean(axis=0)]).astype(np.float32))
    solver = GarmentSolver(bundle, body, cfg.synth.solver, BodySurfaces.of(body).collision)
    poses = PoseSampler(body, cfg.synth.pose)
    data = SyntheticDataset(held_out, resolution, inputs="encode")
    scores = {name: {"error_2d_pct": [], "vertex_error_mm": [], "yaw_error_deg": []} for name in METHODS}
    model.eval()
    for start in range(0, len(data), 32):
        indices = range(start, min(start + 32, len(data)))
        items = [data[i] for i in indices]
        batch = {k: torch.stack([item[k] for item in items]) for k in items[0]}
        samples = [held_out.sample(i) for i in indices]
        out = model(batch["input"])
        true = template + batch["delta"]
        with_mean = mean_camera.expand(len(true), -1)
        states = body.forward(poses.transforms(np.stack([s["pose"] for s in samples])), torch.from_numpy(np.stack([s["shape"] for s in samples])))
        skinned = torch.from_numpy(np.stack([solver.start(v.numpy().astype(np.float64), t.numpy().astype(np.float64))
                                             for v, t in zip(states.vertices, states.bone_transforms)]).astype(np.float32))
        for name, vertices, camera in (("crnet", template + out.delta, out.camera), ("template + mean camera", template.expand_as(true), with_mean),
                                       ("skinned on true body", skinned, batch["camera"])):
            uv = project(vertices, Camera.from_vector(camera))
            scores[name]["error_2d_pct"] += metrics.error_2d_percent(uv, batch["garment_uv"], batch["garment_visible"]).tolist()
            scores[name]["vertex_error_mm"] += metrics.vertex_error_mm(vertices, true).tolist()
            scores[name]["yaw_error_deg"] += metrics.camera_errors(camera, batch["camera"])["yaw_deg"].tolist()
    return [_summary(name, scores[name]) for name in METHODS]


def table(rows: list[Row], title: str) -> str:
    """A Markdown table of ``rows`` (mean ± std)."""
    keys = list(rows[0].values)
    lines = [f"**{title}**", "", "| method | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
    for row in rows:
        lines.append(f"| {row.method} | " + " | ".join(f"{m:.2f} ± {s:.2f}" for m, s in row.values.values()) + " |")
    return "\n".join(lines)

"""How one method's garment on one benchmark photo is scored against the photo's exact truth.

Every method (CRNet with or without refinement, the body-fit baselines) gives the garment in the
canonical frame (template topology) and a ``PhotoCamera``; ``PhotoTruth`` holds the true garment
seen by the photo's own camera. The measures (paper Sec. 4):

- ``error_2d_pct``: the paper's 2D error, the mean distance between predicted and true projections
  of the garment vertices the photo shows (z-buffer: not hidden by the body or the garment itself,
  inside the photo), in % of the side of the square box around the true garment (the paper's
  256 x 256 crop around the clothing; % is the same at any crop resolution);
- ``vertex_error_mm``: 3D vertex error after translation and scale alignment;
- ``silhouette_iou``: the predicted garment's silhouette in the photo against the true garment's,
  both drawn alone (a garment-only method predicts no body to hide it behind);
- ``penetration_pct``: share of the (aligned) predicted garment's vertices deeper than
  ``PENETRATION_M`` inside the true body;
- ``edge_change_pct``: mean relative change of the garment's edge lengths from the template.

``SCORING_VERSION`` names this list: stored results scored by another version are scored again
from their stored garments (no method re-runs).
"""

from dataclasses import dataclass

import numpy as np
import torch

from garmentkit import metrics
from garmentkit.benchmark.results import StoredResult
from garmentkit.frontend.crop import CropTransform
from garmentkit.garment.cutting import undirected_edges
from garmentkit.geometry import MeshQuery
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.render.raycast import Mesh, Scene
from garmentkit.retargeting.drawing import render_in_photo
from garmentkit.retargeting.photo_camera import PhotoCamera

SCORING_VERSION = 2
#: Deeper than this inside the true body counts as penetration (metres).
PENETRATION_M = 0.003


@dataclass
class PhotoTruth:
    """A benchmark photo's true garment as its camera sees it."""

    vertices: np.ndarray  # (M, 3) canonical frame
    camera: PhotoCamera
    pixels: np.ndarray  # (M, 2) photo pixels of the vertices
    visible: np.ndarray  # (M,) bool shown in the photo
    box: tuple[float, float, float]  # (centre x, centre y, side): the square around the true garment
    silhouette: np.ndarray  # (H, W) bool the true garment drawn alone
    body: MeshQuery  # the true body

    @classmethod
    def of(cls, truth: dict[str, np.ndarray], image_size: tuple[int, int], bundle: GarmentBundle,
           body_faces: np.ndarray) -> "PhotoTruth":
        """From a ``BenchmarkSet`` photo's truth arrays; ``body_faces`` triangulate its body."""
        width, height = image_size
        vertices = truth["garment_vertices"].astype(np.float32)
        camera = PhotoCamera.of(truth["camera"], CropTransform(0, 0, width, width), image_size)
        pixels = camera.project(vertices)
        scene = Scene([Mesh(truth["body_vertices"], body_faces), Mesh(vertices, bundle.faces)])
        visible = scene.unoccluded(vertices, camera.rotation[2])
        visible &= (pixels >= 0).all(axis=1) & (pixels[:, 0] < width) & (pixels[:, 1] < height)
        _, silhouette = render_in_photo(vertices, bundle, camera, image_size)
        ys, xs = np.nonzero(silhouette)
        if len(xs) == 0:
            low, high = pixels[visible].min(axis=0), pixels[visible].max(axis=0)
        else:
            low, high = np.array([xs.min(), ys.min()], float), np.array([xs.max() + 1, ys.max() + 1], float)
        centre = (low + high) / 2
        return cls(vertices, camera, pixels, visible, (float(centre[0]), float(centre[1]), float((high - low).max())),
                   silhouette, MeshQuery(truth["body_vertices"], body_faces))

    def as_stored(self) -> StoredResult:
        """The true garment in the shape of a method's stored result (for figures)."""
        return StoredResult({"detected": True}, self.vertices, self.camera)

    def score(self, vertices: np.ndarray, camera: PhotoCamera, bundle: GarmentBundle) -> dict[str, float]:
        """The measures of a predicted garment (M, 3) seen by ``camera`` (see the module docstring)."""
        cx, cy, side = self.box
        centre, half = np.array([cx, cy]), side / 2.0

        def crop_uv(pixels: np.ndarray) -> torch.Tensor:
            return torch.from_numpy(((pixels - centre) / half).astype(np.float32))[None]

        error_2d = metrics.error_2d_percent(crop_uv(camera.project(vertices)), crop_uv(self.pixels),
                                            torch.from_numpy(self.visible)[None])
        predicted = torch.from_numpy(np.asarray(vertices, np.float32))[None]
        error_3d = metrics.aligned_vertex_error_mm(predicted, torch.from_numpy(self.vertices)[None])
        aligned = metrics.scale_aligned(predicted, torch.from_numpy(self.vertices)[None])[0].numpy()
        penetration = float((self.body.signed_distance(aligned) < -PENETRATION_M).mean())
        _, mask = render_in_photo(vertices, bundle, camera, self.camera.image_size)
        iou = metrics.silhouette_iou(torch.from_numpy(mask)[None], torch.from_numpy(self.silhouette)[None])
        edges = torch.from_numpy(undirected_edges(bundle.faces)[0].astype(np.int64))
        stretch = metrics.edge_change_pct(predicted, torch.from_numpy(bundle.vertices.astype(np.float32)), edges)
        return {"error_2d_pct": float(error_2d[0]), "vertex_error_mm": float(error_3d[0]), "silhouette_iou": float(iou[0]),
                "penetration_pct": 100.0 * penetration, "edge_change_pct": float(stretch[0]),
                "scoring": SCORING_VERSION}

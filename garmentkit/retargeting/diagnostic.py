"""The diagnostic picture of a retarget: on the detection crop, before and after refinement, the
garment's silhouette against the estimated clothing mask and its contact regions against the
keypoint anchors they are pulled to (``L_c`` and ``L_d`` made visible)."""

import cv2
import numpy as np
import torch

from garmentkit.camera import Camera, from_pixels, rotation_matrix, to_pixels
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.losses import ContactRegions, contact_loss
from garmentkit.model.config import LossConfig
from garmentkit.render.raycast import Mesh, Scene, weak_perspective_rays
from garmentkit.retargeting.result import RetargetState

PANEL = 384
CLOTHING, GARMENT, ANCHOR, CENTROID = (60, 200, 60), (255, 120, 30), (40, 40, 255), (255, 255, 0)


def _silhouette(vertices: np.ndarray, faces: np.ndarray, camera: np.ndarray) -> np.ndarray:
    """(PANEL, PANEL) bool garment mask in the crop seen by CRNet's ``camera`` (6,)."""
    cam = Camera.from_vector(torch.as_tensor(camera, dtype=torch.float32)[None])
    origins, forward = weak_perspective_rays(rotation_matrix(cam.euler)[0].numpy(), float(cam.scale[0]),
                                             cam.translation[0].numpy(), PANEL)
    return (Scene([Mesh(vertices, faces)]).cast(origins, forward).mesh_id == 0).reshape(PANEL, PANEL)


def _contours(panel: np.ndarray, mask: np.ndarray, color: tuple[int, int, int]) -> None:
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(panel, contours, -1, color, 2, cv2.LINE_AA)


def drawn_contacts(state: RetargetState, bundle: GarmentBundle, vertices: np.ndarray, camera: np.ndarray,
              loss_cfg: LossConfig) -> list[tuple[np.ndarray, np.ndarray]]:
    """(anchor, projected region centroid) in panel pixels of each contact region ``L_c`` counts."""
    keypoints = from_pixels(torch.from_numpy(state.crop.to_crop(state.keypoints).astype(np.float32)), state.crop.size)
    found = contact_loss(torch.as_tensor(vertices, dtype=torch.float32)[None], torch.as_tensor(camera, dtype=torch.float32)[None],
                         keypoints[None], torch.as_tensor(state.visibility, dtype=torch.float32)[None],
                         ContactRegions.from_binding(bundle.binding), min_weight=loss_cfg.contact_min_weight,
                         visibility_threshold=loss_cfg.visibility_threshold)
    valid = found["valid"][0].numpy()
    anchors, projected = (to_pixels(found[key][0], PANEL).numpy() for key in ("anchors", "projected"))
    return [(anchors[r], projected[r]) for r in np.flatnonzero(valid)]


def _panel(state: RetargetState, bundle: GarmentBundle, vertices: np.ndarray, camera: np.ndarray, title: str,
           measures: dict, loss_cfg: LossConfig) -> np.ndarray:
    crop = state.crop.resized(PANEL)
    panel = cv2.cvtColor(crop.extract(state.image), cv2.COLOR_RGB2BGR)
    panel = (0.6 * panel + 0.4 * 255).astype(np.uint8)  # faded, so the marks stand out
    _contours(panel, crop.extract(state.clothing_mask), CLOTHING)
    _contours(panel, _silhouette(vertices, bundle.faces, camera), GARMENT)
    for anchor, centroid in drawn_contacts(state, bundle, vertices, camera, loss_cfg):
        a, c = tuple(int(v) for v in np.round(anchor)), tuple(int(v) for v in np.round(centroid))
        cv2.line(panel, a, c, (90, 90, 90), 1, cv2.LINE_AA)
        cv2.drawMarker(panel, a, ANCHOR, cv2.MARKER_CROSS, 12, 2)
        cv2.circle(panel, c, 5, CENTROID, 2, cv2.LINE_AA)
    text = f"{title}: L_c {measures.get('Lc_pct', float('nan')):.2f} %  L_d {measures.get('Ld_pct', float('nan')):.2f} %"
    cv2.putText(panel, text, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return panel


def diagnostic_image(state: RetargetState, bundle: GarmentBundle, loss_cfg: LossConfig) -> np.ndarray:
    """BGR: feed-forward and refined panels side by side, with a legend; the contacts drawn are
    those ``L_c`` counts under ``loss_cfg``."""
    measures = state.measures
    panels = [_panel(state, bundle, state.feed_forward_vertices, state.feed_forward_camera, "feed-forward", measures.get("before", {}),
                     loss_cfg),
              _panel(state, bundle, state.vertices, state.camera, "refined" if measures.get("refined") else "result",
                     measures.get("after", {}), loss_cfg)]
    image = np.concatenate(panels, axis=1)
    legend = np.full((28, image.shape[1], 3), 255, np.uint8)
    items = [("clothing mask", CLOTHING), ("garment silhouette", GARMENT), ("keypoint anchor", ANCHOR), ("contact region", CENTROID)]
    for i, (name, color) in enumerate(items):
        x = 10 + i * image.shape[1] // len(items)
        cv2.rectangle(legend, (x, 8), (x + 14, 20), color, -1)
        cv2.putText(legend, name, (x + 20, 19), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    return np.concatenate([legend, image], axis=0)

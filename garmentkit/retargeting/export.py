"""Export a retargeted photo: one folder, written atomically, that other tools and viewers can use.

Files: ``garment.obj`` (+ ``.mtl`` and texture) and ``garment.glb`` in the photo's camera frame
(``photo_camera``: OpenGL axes, metres), ``camera.json`` (orthographic intrinsics of the photo's
pixels), ``mask.png`` (the garment's silhouette in the photo's pixels), ``overlay.png``,
``views.png`` (other angles), ``diagnostic.png`` (contacts and silhouettes), ``result.json`` (losses
before and after refinement, silhouette IoU with the clothing mask, share inside the person mask,
seconds per step, and ``warnings``: what to check before trusting the fit), ``viewer.html`` (the
refined and feed-forward garments and the photo in the browser, offline: ``viewing``) and what
``garmentkit export`` needs to redo it (``result.RetargetState``).
"""

import json
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np
import torch

from garmentkit.atomic import write_folder_atomic
from garmentkit.errors import InputError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.garment.obj_output import write_obj
from garmentkit.garment.uv import UVMap, read_texture, write_textured_obj
from garmentkit.metrics import silhouette_iou
from garmentkit.model.config import LossConfig
from garmentkit.retargeting.config import ExportConfig
from garmentkit.retargeting.diagnostic import diagnostic_image
from garmentkit.retargeting.drawing import drawn_size, overlay, render_in_photo, view_strip
from garmentkit.retargeting.glb import garment_glb
from garmentkit.retargeting.result import RESULT_FILE, RetargetState
from garmentkit.retargeting.viewing import write_result_viewer


@dataclass
class Exported:
    """The folder written, its files and the ``result.json`` content."""

    folder: Path
    files: list[Path]
    summary: dict


def check_output_folder(out: Path, marker: str = RESULT_FILE, what: str = "retarget result") -> None:
    """Refuse a folder that holds anything but an earlier result (one with ``marker``; it is replaced whole)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} is a file, not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / marker).is_file():
        raise InputError(f"--out {out} holds other files; give an empty or new folder (or an earlier {what})")


def load_texture(path: Path | None, bundle: GarmentBundle) -> tuple[np.ndarray | None, UVMap | None]:
    """The texture to draw with (BGR) and the UV map naming it: ``path``, else the bundle's own."""
    if bundle.uv is None:
        if path is not None:
            raise InputError(f"garment '{bundle.name}' has no UVs, so it cannot be re-textured")
        return None, None
    uvmap = replace(bundle.uv, texture=Path(path)) if path is not None else bundle.uv
    if uvmap.texture is None:
        return None, uvmap
    try:
        return read_texture(uvmap.texture), uvmap
    except ValueError:
        raise InputError(f"--texture {path}: not an image file") from None


def masks_measures(garment: np.ndarray, clothing: np.ndarray, person: np.ndarray) -> dict[str, float]:
    """Silhouette IoU with the clothing mask and the share of the silhouette inside the person mask."""
    area = int(garment.sum())
    iou = silhouette_iou(torch.from_numpy(garment)[None], torch.from_numpy(clothing)[None])
    return {"silhouette_iou": float(iou[0]),
            "inside_person": float((garment & person).sum() / area) if area else 0.0,
            "garment_px": area}


#: The warning of a photo whose person the front end found no clothing on (``photo.has_clothing``).
NO_CLOTHING_WARNING = ("no clothing found on the person (the clothing mask is empty): the garment was fitted "
                       "with the contact points alone (L_c; no silhouette term L_d, so its outline is not matched "
                       "to the photo and L_d and the silhouette IoU measure nothing); check overlay.png, or give --mask")


def clothing_found(state: RetargetState) -> bool:
    """Whether the fit had clothing to match (L_d): the detection's clothing in the network crop
    (``photo.has_clothing``, kept in the measures), else any clothing in the saved mask."""
    areas = state.measures.get("detection", {}).get("mask_areas", {})
    return int(areas.get("crop_clothing_px", int(state.clothing_mask.any()))) > 0


def fit_warnings(measures: dict, cfg: ExportConfig, clothing: bool = True) -> list[str]:
    """What to check before trusting a result (``result.json``'s ``warnings``; empty when nothing
    looks wrong); ``clothing``: whether the front end found clothing on the person (``clothing_found``)."""
    warnings = [] if clothing else [NO_CLOTHING_WARNING]
    contact = measures["after"]["Lc_pct"]
    if measures.get("refined") and contact > cfg.doubt_contact_pct:
        warnings.append(f"after refinement the contact points stay {contact:.1f} % of the crop from their keypoints "
                        f"(export.doubt_contact_pct={cfg.doubt_contact_pct:g}): the detected pose is likely wrong; "
                        "check diagnostic.png, or choose the person with --person / --box, or give --mask")
    return warnings


def _resize_mask(mask: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    return cv2.resize(mask.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST).astype(bool)


def export(state: RetargetState, bundle: GarmentBundle, cfg: ExportConfig, loss_cfg: LossConfig, out: Path,
           texture: Path | None = None) -> Exported:
    """Write ``state``'s export folder at ``out`` (replacing an earlier export there atomically);
    ``loss_cfg`` decides which contacts the diagnostic draws (those ``L_c`` counts)."""
    check_output_folder(out)
    texture_image, uvmap = load_texture(texture, bundle)
    camera = state.photo_camera()
    size = drawn_size(state.image_size)
    rgb, garment = render_in_photo(state.vertices, bundle, camera, size, texture_image)
    clothing, person = _resize_mask(state.clothing_mask, size), _resize_mask(state.person_mask, size)
    _, feed_forward = render_in_photo(state.feed_forward_vertices, bundle, state.photo_camera(feed_forward=True), size)
    summary = {"garment": bundle.name, "image_size": {"width": state.image_size[0], "height": state.image_size[1]},
               "measures": {**state.measures, "silhouette": masks_measures(garment, clothing, person),
                            "silhouette_feed_forward": masks_measures(feed_forward, clothing, person)},
               "camera": camera.as_json(),
               "texture": str(uvmap.texture) if uvmap is not None and uvmap.texture is not None else None,
               "warnings": fit_warnings(state.measures, cfg, clothing_found(state))}

    def build(staging: Path) -> None:
        state.save(staging)
        mesh_vertices = camera.to_mesh_frame(state.vertices)
        if uvmap is not None:
            write_textured_obj(staging / "garment.obj", mesh_vertices, bundle.faces, uvmap)
        else:
            write_obj(staging / "garment.obj", mesh_vertices, bundle.faces)
        (staging / "garment.glb").write_bytes(garment_glb(mesh_vertices, bundle.faces, uvmap, texture_image))
        (staging / "camera.json").write_text(json.dumps(camera.as_json(), indent=1) + "\n")
        full = cv2.resize(garment.astype(np.uint8) * 255, state.image_size, interpolation=cv2.INTER_LINEAR) > 127
        cv2.imwrite(str(staging / "mask.png"), full.astype(np.uint8) * 255)
        cv2.imwrite(str(staging / "overlay.png"), cv2.cvtColor(overlay(state.image, rgb, garment, cfg.overlay_alpha), cv2.COLOR_RGB2BGR))
        strip = view_strip(state.vertices, bundle, float(state.camera[0]), list(cfg.views), cfg.view_size, texture_image)
        cv2.imwrite(str(staging / "views.png"), cv2.cvtColor(strip, cv2.COLOR_RGB2BGR))
        cv2.imwrite(str(staging / "diagnostic.png"), diagnostic_image(state, bundle, loss_cfg))
        (staging / RESULT_FILE).write_text(json.dumps(summary, indent=1) + "\n")
        write_result_viewer(staging, state, bundle, uvmap)

    folder = write_folder_atomic(Path(out), build)
    return Exported(folder, sorted(folder.iterdir()), summary)

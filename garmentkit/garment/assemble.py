"""One way to turn a canonical-frame garment mesh into a bundle: bind, classify, UV map, preview, write."""

import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from garmentkit.atomic import write_png
from garmentkit.body.model import BodyModel
from garmentkit.garment.atlas import make_atlas
from garmentkit.garment.bundle import PREVIEW_FILE, TEXTURE_FILE, UV_FILE, GarmentSpec, write_bundle
from garmentkit.garment.derive import KIND_CLASSES, bind_garment, infer_kind, torso_reach
from garmentkit.garment.fabric import write_fabric_texture
from garmentkit.garment.preview import preview_image
from garmentkit.garment.uv import UVMap


@dataclass(frozen=True)
class WrittenBundle:
    """Where the bundle went, its kind, and the kind the geometry suggested."""

    path: Path
    kind: str
    inferred_kind: str


def bundle_from_mesh(target: Path, vertices: np.ndarray, faces: np.ndarray, body: BodyModel, cfg: Any, *,
                     description: str, source: dict, kind: str | None = None,
                     free: np.ndarray | None = None, uv: UVMap | None = None) -> WrittenBundle:
    """Bind ``vertices``/``faces`` to ``body`` (``cfg.garment_build``; contact anchors fitted over
    ``cfg.synth.pose``), infer kind and segmentation classes (``kind`` overrides), draw the preview
    and write the bundle to ``target`` atomically. ``free`` marks vertices that must not be contacts.
    ``uv`` defaults to an xatlas atlas, its texture to the default fabric."""
    build = cfg.garment_build
    binding = bind_garment(vertices, body, build.contact_threshold_m, build.skin_weights_per_vertex, cfg.synth.pose, free=free)
    inferred, classes = infer_kind(vertices, binding, body)
    if kind is not None and kind != inferred:
        classes = KIND_CLASSES.get(kind, classes)
    uv = make_atlas(vertices, faces) if uv is None else uv
    texture = TEXTURE_FILE if uv.texture is None else f"texture{uv.texture.suffix.lower()}"
    spec = GarmentSpec(name=target.name, kind=kind or inferred, output_size=len(vertices), segmentation_classes=classes,
                       description=description, body_model=body.name, uv=UV_FILE, texture=texture, source=source,
                       torso_reach=torso_reach(vertices, binding, body))
    with tempfile.TemporaryDirectory() as tmp:
        if uv.texture is None:
            uv = replace(uv, texture=write_fabric_texture(Path(tmp) / TEXTURE_FILE))
        image = preview_image(vertices, faces, binding, body, title=target.name, uv=uv)
        preview = write_png(Path(tmp) / PREVIEW_FILE, image)
        write_bundle(target, spec, vertices, faces, binding, extra_files={spec.preview: preview}, uv=uv)
    return WrittenBundle(target, spec.kind, inferred)

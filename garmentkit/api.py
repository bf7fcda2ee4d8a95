"""The Python API (the CLI uses it too): ``load_garment``, ``detect`` and ``retarget``.

    import garmentkit
    result = garmentkit.retarget("photo.jpg", garment="tshirt")
    result.vertices, result.photo_camera, result.after   # mesh, camera in photo pixels, losses
"""

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from garmentkit.components import build_frontend, load_garment, retargeter
from garmentkit.config import load_config
from garmentkit.frontend.detect import DetectionResult
from garmentkit.frontend.image_io import load_image
from garmentkit.retarget.retargeter import Retargeted

__all__ = ["detect", "load_garment", "retarget"]


def _image(image: np.ndarray | str | Path) -> np.ndarray:
    return load_image(Path(image)) if isinstance(image, (str, Path)) else np.asarray(image)


def detect(image: np.ndarray | str | Path, garment: str = "tshirt", overrides: Sequence[str] = ()) -> DetectionResult:
    """The front end on a photo (path or (H, W, 3) uint8 RGB) for ``garment``'s clothing classes."""
    cfg = load_config([f"garment={garment}", *overrides])
    return build_frontend(cfg).run(_image(image), load_garment(garment).spec.segmentation_classes)


def retarget(image: np.ndarray | str | Path, garment: str = "tshirt", *, refine: bool = True, mask: np.ndarray | None = None,
             person: int | None = None, box: Sequence[float] | None = None, checkpoint: str | Path | None = None,
             overrides: Sequence[str] = ()) -> Retargeted:
    """Fit ``garment`` to the person in ``image``: detect, CRNet, online refinement (unless
    ``refine=False``). ``mask``: your (H, W) bool clothing mask; ``person`` / ``box`` pick a person."""
    cfg = load_config([f"garment={garment}", *overrides])
    return retargeter(cfg, Path(checkpoint) if checkpoint else None).run(_image(image), mask, person, box, refine)

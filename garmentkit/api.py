"""The Python API (the CLI's photo path uses it too): ``load``, ``retarget``, ``detect``, ``load_garment``.

    import garmentkit
    fitter = garmentkit.load("tshirt")            # garment, checkpoint and front end, loaded once
    fit = fitter("photo.jpg")                     # detect -> CRNet -> refinement: a ``Fit``
    fit.mesh                                      # trimesh.Trimesh in the photo's camera frame (metres)
    fit.camera.project(fit.vertices)              # photo pixels of the canonical vertices
    fit.save("out/")                              # the folder `garmentkit retarget photo.jpg` writes

``garmentkit.retarget(photo, garment=...)`` is ``load(garment)(photo)`` for a single photo. See
``docs/python.md``.
"""

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from garmentkit.components import build_frontend, load_garment, retargeter
from garmentkit.config import load_config
from garmentkit.config_schema import GarmentkitConfig
from garmentkit.frontend.detect import DetectionResult
from garmentkit.frontend.image_io import load_image
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.retargeting.export import clothing_found, export, fit_warnings
from garmentkit.retargeting.photo_camera import PhotoCamera
from garmentkit.retargeting.retargeter import Retargeted, Retargeter
from garmentkit.retargeting.tracking import ClipFrame, ClipTracker

__all__ = ["Fit", "Fitter", "detect", "load", "load_garment", "retarget"]

Image = np.ndarray | str | Path


def _image(image: Image) -> np.ndarray:
    return load_image(Path(image)) if isinstance(image, (str, Path)) else np.asarray(image)


@dataclass
class Fit:
    """One photo's fitted garment.

    ``mesh``: the garment as a ``trimesh.Trimesh`` in the photo's camera frame (OpenGL axes: x right,
    y up, z towards the viewer; metres), as ``garment.obj`` is written. ``camera``: the photo's
    orthographic camera (``PhotoCamera``: ``pixel = focal * (rotation @ X)[:2] + principal`` for a
    canonical point ``X``; ``camera.as_json()`` is ``camera.json``). ``vertices``: the fitted garment
    in the canonical body frame (template + ΔM). ``before`` / ``after``: ``L_c`` / ``L_d`` in % of
    the crop before and after refinement. ``warnings``: what to check before trusting it (as in
    ``result.json``). ``retargeted``: everything the fit produced (detection, CRNet's own output).
    """

    retargeted: Retargeted
    config: GarmentkitConfig
    bundle: GarmentBundle
    camera: PhotoCamera
    vertices: np.ndarray
    before: dict[str, float]
    after: dict[str, float]

    @classmethod
    def of(cls, retargeted: Retargeted, config: GarmentkitConfig) -> "Fit":
        r = retargeted
        return cls(r, config, r.bundle, r.photo_camera, r.vertices, r.before, r.after)

    @property
    def mesh(self) -> trimesh.Trimesh:
        return trimesh.Trimesh(self.camera.to_mesh_frame(self.vertices), self.bundle.faces, process=False)

    @property
    def warnings(self) -> list[str]:
        state = self.retargeted.state()
        return fit_warnings(state.measures, self.config.export, clothing_found(state))

    def save(self, folder: str | Path, texture: str | Path | None = None) -> Path:
        """Write the folder ``garmentkit retarget`` writes (mesh, camera, masks, pictures, result.json)
        into ``folder``, re-textured with the image ``texture`` if given; the folder."""
        done = export(self.retargeted.state(), self.bundle, self.config.export, self.config.loss, Path(folder),
                      Path(texture) if texture is not None else None)
        return done.folder


class Fitter:
    """A garment with its checkpoint and the front end, loaded once (``load``): call it on each photo
    or video frame. ``previous=`` (the last frame's ``Fit``) follows its person and warm-starts the
    refinement, as ``garmentkit retarget CLIP`` does."""

    def __init__(self, config: GarmentkitConfig, checkpoint: str | Path | None = None, refine: bool = True) -> None:
        self.config = config
        self.refine = refine
        self.retargeter: Retargeter = retargeter(config, Path(checkpoint) if checkpoint else None)
        self.bundle: GarmentBundle = self.retargeter.bundle
        self.checkpoint: Path = self.retargeter.checkpoint

    def __call__(self, image: Image, mask: np.ndarray | None = None, person: int | None = None,
                 box: Sequence[float] | None = None, previous: Fit | None = None) -> Fit:
        """Fit the garment to the person in ``image`` (a path or an (H, W, 3) uint8 RGB array).
        ``mask``: your (H, W) bool clothing mask; ``person`` (0 = largest) or ``box`` (x0, y0, x1,
        y1 photo pixels) picks a person."""
        last = previous.retargeted if previous is not None else None
        return Fit.of(self.retargeter.run(_image(image), mask, person, box, self.refine, last), self.config)

    def clip(self, frames: Iterable[Image], rate: float = 25.0, person: int | None = None,
             box: Sequence[float] | None = None, processes: int = 1) -> Iterator[Fit | None]:
        """Fit a clip's frames (paths or RGB arrays, in order; ``rate`` frames per second) as
        ``garmentkit retarget CLIP`` does (``retargeting.tracking.ClipTracker``: the person followed,
        each frame refined, keypoints filtered, garment and camera smoothed over ``video.*``):
        one ``Fit`` per frame, in order (None for a frame without a person), each a few frames after
        its frame went in (the smoothing window). ``processes``: worker processes that fit frames side
        by side (the CLI uses ``video.fit_processes``, 2); they run the calling script's top level
        again, so a script that asks for them calls ``clip`` under ``if __name__ == "__main__":``."""
        with ClipTracker(self.retargeter, self.config.video, rate, self.refine, person, box, processes) as tracker:
            for index, image in enumerate(frames):
                yield from self._fits(tracker.push(index, index, _image(image)))
            yield from self._fits(tracker.finish())

    def _fits(self, frames: list[ClipFrame]) -> Iterator[Fit | None]:
        for frame in frames:
            yield None if isinstance(frame.result, str) else Fit.of(frame.result, self.config)


def load(garment: str | None = "tshirt", *, refine: bool = True, checkpoint: str | Path | None = None,
         overrides: Sequence[str] = ()) -> Fitter:
    """A ``Fitter`` for ``garment`` (None: the config's ``garment=``); ``refine=False`` keeps
    CRNet's feed-forward result; ``checkpoint``: another trained run; ``overrides``: config
    ``key=value`` strings (e.g. ``refine.time_budget_s=5``)."""
    named = [f"garment={garment}"] if garment is not None else []
    return Fitter(load_config([*named, *overrides]), checkpoint, refine)


def retarget(image: Image, garment: str = "tshirt", *, refine: bool = True, mask: np.ndarray | None = None,
             person: int | None = None, box: Sequence[float] | None = None, checkpoint: str | Path | None = None,
             overrides: Sequence[str] = ()) -> Fit:
    """Fit ``garment`` to the person in one photo; for many photos, ``load`` once and call the fitter."""
    return load(garment, refine=refine, checkpoint=checkpoint, overrides=overrides)(image, mask, person, box)


def detect(image: Image, garment: str = "tshirt", overrides: Sequence[str] = ()) -> DetectionResult:
    """The front end on a photo (path or (H, W, 3) uint8 RGB) for ``garment``'s clothing classes."""
    cfg = load_config([f"garment={garment}", *overrides])
    spec = load_garment(garment).spec
    return build_frontend(cfg).run(_image(image), spec.segmentation_classes, reach=spec.torso_reach)

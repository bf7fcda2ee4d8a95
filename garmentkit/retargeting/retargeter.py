"""Photo in, fitted garment out: detect -> CRNet -> refine, for one garment and its checkpoint.

``Retargeter`` loads the garment, its checkpoint, the front end and the refiner once, so many
photos or video frames reuse them; ``garmentkit.retarget`` (the Python API) and the CLI call it.
"""

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from garmentkit.body.model import BodyModel
from garmentkit.errors import InputError
from garmentkit.frontend.detect import DetectionResult, Frontend
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.model.photo_losses import PhotoTargets
from garmentkit.photo import as_batch, clothing_arrays, outside_clothing_distance, outside_distance, person_arrays
from garmentkit.retargeting.photo_camera import PhotoCamera
from garmentkit.retargeting.predictors import CRNetPredictor, UniversalPredictor
from garmentkit.retargeting.refine import Heads, Refiner, one_thread
from garmentkit.retargeting.result import RetargetState
from garmentkit.train.checkpoint import find_checkpoint


@dataclass
class Retargeted:
    """One photo's result. ``vertices`` (M, 3) is the fitted garment in the canonical frame (template
    + ΔM), ``camera`` (6,) CRNet's camera on the detection crop, ``photo_camera`` the same in photo
    pixels; ``feed_forward`` holds CRNet's own ``vertices`` and ``camera``; ``before``/``after`` the
    measures of ``Refiner.measure`` (equal without refinement); ``seconds`` per step."""

    bundle: GarmentBundle
    image: np.ndarray
    detection: DetectionResult
    vertices: np.ndarray
    camera: np.ndarray
    photo_camera: PhotoCamera
    feed_forward: dict[str, np.ndarray]
    before: dict[str, float]
    after: dict[str, float]
    iterations: list[int]
    refined: bool
    seconds: dict[str, float] = field(default_factory=dict)
    heads: Heads | None = None
    model: str = "crnet"  # which predictor gave the first fit: ``crnet`` or ``universal``

    def state(self) -> RetargetState:
        """What export needs of this result (no network)."""
        d = self.detection
        measures = {"model": self.model, "before": self.before, "after": self.after, "iterations": self.iterations, "refined": self.refined,
                    "seconds": self.seconds, "detection": d.summary()}
        return RetargetState(garment=self.bundle.name, image=self.image, vertices=self.vertices, camera=self.camera,
                             feed_forward_vertices=self.feed_forward["vertices"], feed_forward_camera=self.feed_forward["camera"],
                             crop=d.crop, keypoints=d.keypoints, visibility=d.visibility, person_mask=d.person_mask,
                             clothing_mask=d.clothing_mask, measures=measures)


class Retargeter:
    """``bundle`` with the model that gives its first fit and the front end, ready for photos; ``cfg``
    is the typed config (its ``loss``, ``refine`` and ``universal`` sections). The model
    (``universal.use``): the garment's own CRNet (``checkpoint``, or the registered or shipped one), or
    the universal model for any garment (``auto``: when the garment has no checkpoint or is one of
    ``universal.prefer`` and no ``checkpoint`` is given), which needs
    ``body()``, the configured body model. ``frontend`` None: ``fit`` only (a video's fit worker,
    ``retargeting.fit_workers``). ``garmentkit.components.retargeter(cfg)`` builds the configured one."""

    def __init__(self, cfg, bundle: GarmentBundle, frontend: Frontend | None, checkpoint: Path | None = None,
                 body: Callable[[], BodyModel] | None = None) -> None:
        self.cfg = cfg
        self.bundle = bundle
        self.given = (checkpoint, body)  # what another process needs to build the same (``fit_workers``)
        folder = checkpoint or find_checkpoint(self.bundle)
        use = cfg.universal.use
        preferred = checkpoint is None and self.bundle.name in cfg.universal.prefer
        if use == "universal" or (use == "auto" and body is not None and (folder is None or preferred)):
            self.predictor = UniversalPredictor(cfg, bundle, body(), Path(cfg.universal.checkpoint) if cfg.universal.checkpoint else None)
        elif folder is None:
            raise InputError(f"garment '{self.bundle.name}' has no trained checkpoint; make one with "
                             f"`garmentkit pipeline garment={self.bundle.name}` (or retarget with universal.use=universal)")
        else:
            self.predictor = CRNetPredictor(Path(folder), self.bundle)
        self.model = self.predictor.model
        self.checkpoint = self.predictor.checkpoint
        self.resolution = self.predictor.resolution
        self.loss_cfg = cfg.loss
        self.refine_cfg = cfg.refine
        self.refiner = Refiner(self.model, self.bundle, self.loss_cfg, self.refine_cfg)
        self.frontend = frontend
        self.template = self.bundle.vertices.astype(np.float32)

    def detect(self, image: np.ndarray, mask: np.ndarray | None = None, person: int | None = None,
               box: Sequence[float] | None = None, previous: DetectionResult | None = None, wait: bool = True) -> DetectionResult:
        """The front end on ``image`` with the garment's segmentation classes; following the person
        of ``previous`` (the last video frame's detection) when given. ``wait=False``: the clothing
        may still be segmented when this returns (``Frontend.run``)."""
        spec = self.bundle.spec
        if previous is not None and mask is None:
            return self.frontend.follow(image, spec.segmentation_classes, previous, person, box, reach=spec.torso_reach)
        return self.frontend.run(image, spec.segmentation_classes, mask=mask, person=person, box=box, wait=wait, reach=spec.torso_reach)

    def _start(self, previous: "Retargeted | None", warm_start: str) -> Heads | None:
        """The heads a video frame's refinement starts from (None: CRNet's own)."""
        if previous is None or previous.heads is None or warm_start == "none" or self.predictor.name == "universal":
            return None  # (the universal path's heads hold the previous frame's drape: each frame is draped afresh)
        if warm_start == "camera":
            return replace(self.refiner.fresh_heads(), camera=previous.heads.camera)
        return previous.heads

    def run(self, image: np.ndarray, mask: np.ndarray | None = None, person: int | None = None,
            box: Sequence[float] | None = None, refine: bool = True, previous: "Retargeted | None" = None) -> Retargeted:
        """Retarget the garment onto the person in ``image`` (H, W, 3) uint8 RGB. ``previous``: the
        last video frame's result, whose person is followed and whose refined heads warm-start this
        frame's refinement."""
        tick = time.perf_counter()
        detection = self.detect(image, mask, person, box, previous.detection if previous is not None else None, wait=False)
        detect_seconds = time.perf_counter() - tick  # the person; the clothing is segmented while ``fit`` begins
        result = self.fit(image, detection, refine, previous)
        result.seconds = {"detect": detect_seconds, **result.seconds}
        return result

    def fit(self, image: np.ndarray, detection: DetectionResult, refine: bool = True,
            previous: "Retargeted | None" = None, warm_start: str = "heads", frame: bool | None = None) -> Retargeted:
        """CRNet (and refinement) on a photo the front end has already seen: ``run`` without the
        detection (the benchmark detects once and fits several methods). With ``previous`` (the last
        video frame's result) it is refined as a video frame (``RefineConfig.frame_iterations``),
        starting from ``previous``'s refined heads (``warm_start``: ``heads``), its camera head alone
        (``camera``) or neither (``none``; ``VideoConfig.warm_start``). ``frame``: refine it as a
        video frame or not, whatever ``previous`` is (a fit worker's frames have none)."""
        seconds = {}
        start = self._start(previous, warm_start)
        batch = as_batch({**person_arrays(detection, self.resolution), "outside": outside_distance(detection)})

        def clothing() -> dict[str, torch.Tensor]:
            # a person without clothing found (or an empty --mask) fits with the contacts alone: the arrays'
            # ``has_clothing`` gives L_d weight 0 (export warns, see ``export.fit_warnings``)
            return as_batch({**clothing_arrays(detection, allow_no_clothing=True), "outside_clothing": outside_clothing_distance(detection)})

        # the network (and the universal path's body fit) need the person alone: the clothing may still be
        # segmented meanwhile (``Frontend.run(wait=False)``) on the other core, or a video's next frame be
        # detected there, so this runs on one thread, as refinement does (a clip on the universal path:
        # 1.30 against 1.17 frames/s); the clothing is waited for when refinement needs it
        with one_thread():
            prediction = self.predictor.predict(batch, detection, refine and self.refine_cfg.enabled)
        delta, camera = prediction.delta, prediction.camera
        seconds.update(prediction.seconds)
        refinement = None
        if refine and self.refine_cfg.enabled:
            as_frame = previous is not None if frame is None else frame
            refinement = self.refiner.run(batch, start, frame=as_frame, clothing=clothing)
            seconds["refine"] = refinement.seconds
            final_delta, final_camera = refinement.delta.numpy(), refinement.camera.numpy()
            before, after, iterations = refinement.before, refinement.after, refinement.iterations
        else:
            final_delta, final_camera = delta, camera
            before = after = self.refiner.measure(torch.from_numpy(delta)[None], torch.from_numpy(camera)[None],
                                                  PhotoTargets.of({**batch, **clothing()}))
            iterations = [0, 0, 0]
        vertices = self.template + final_delta
        return Retargeted(
            bundle=self.bundle, image=image, detection=detection, vertices=vertices, camera=final_camera,
            photo_camera=PhotoCamera.of(final_camera, detection.crop, detection.image_size),
            feed_forward={"vertices": self.template + delta, "camera": camera}, before=before, after=after,
            iterations=iterations, refined=refinement is not None, seconds=seconds,
            heads=refinement.heads if refinement is not None else None, model=self.predictor.name)

"""The methods the benchmark compares, each turning one detected photo into a garment and a camera.

Rows (``benchmark.config.METHODS``): ``bodyfit`` (anny fitted to the detection, the template
skinned to it: the paper's SMPLify column), ``bodyfit+clothing`` (the synthesis solver on the
fitted body: "SMPLify + clothing"), ``universal`` (the garment-agnostic model's body and camera,
draped by the synthesis solver; ``+refine``: its body fitted to the detection from there, draped,
refined) and CRNet of each training ablation (``synthetic``, ``contact``, ``full``), feed-forward and
refined. Work two rows share runs once per photo (one body fit for both
body-fit rows, one CRNet pass for an ablation's two rows); each row's seconds are its own path
(detection excluded: every method starts from the same detection, timed apart).
"""

import hashlib
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from garmentkit.benchmark.ablations import fine_tune
from garmentkit.universal.bodyfit import BodyFitter, dress
from garmentkit.universal.model import META_FILE, MODEL_FILE, SHIPPED
from garmentkit.benchmark.config import BenchmarkConfig
from garmentkit.config_checks import updated
from garmentkit.errors import InputError
from garmentkit.frontend.detect import DetectionResult
from garmentkit.retargeting.retargeter import Retargeter
from garmentkit.stages import StageContext
from garmentkit.synth.sample import SampleGenerator
from garmentkit.train.checkpoint import find_checkpoint

REFINED = "+refine"
#: Part of every result's key: raise it when a method's code changes what it returns, so stored
#: results of the old code are not reused (2: the photo's edge is no silhouette for L_d and the fit;
#: 3: refinement's Adam steps fused, numerically a little different; 4: the clothing mask recut by
#: GrabCut, refinement's phase 3 with the clothing containment, hem length and free offsets;
#: 5: the body fit's Adam fused, its cosine schedule in closed form; 6: refinement's phase 3 warms
#: its learning rates up, L_d's nearest pairs from squared distances; 7: GrabCut sees the person
#: alone, in Lab, the feet sure background for a top; the clothing containment 60 / 0.01, not on the contacts;
#: 8: L_d's pairs found every 4 phase-3 steps, edge differences by ``index_select``; 9: the clothing
#: segmenter's torso seed ends above the garment's ``torso_reach``, and a top's mask well below it;
#: 10: a top's clothing mask kept off what the waist's colour split gave a bottom of another colour;
#: 11: ...from the torso-axis slice where that colour takes over; 12: a tunic's clothing mask down to
#: where its colour ends; 13: ...read on the shins where the thighs are in its colour; a collar above the
#: shoulder line; 14: a bottom of the top's main colour in another mix of colours; 15: ...or a coat over one;
#: 16: a belt ends a top over a bottom of its own palette; 17: the shins read only where clothed, and the mix
#: rule only where the thighs bring a colour of their own).
METHODS_VERSION = 17
BODY_FIT_ROWS = ("bodyfit", "bodyfit+clothing")
UNIVERSAL = "universal"
#: The truth's row (``SyntheticSource.oracle``): how much error is left when the body and camera are exact.
ORACLE = "oracle"


@dataclass
class MethodOutput:
    """One method's garment on one photo: canonical vertices (M, 3), the camera on the detection crop (6,)."""

    vertices: np.ndarray
    camera: np.ndarray
    seconds: float


def ablation(method: str) -> str:
    """The training ablation of a CRNet row (``crnet-full+refine`` -> ``full``)."""
    return method.removeprefix("crnet-").removesuffix(REFINED)


class Methods:
    """The configured methods for one garment, built once for many photos."""

    def __init__(self, context: StageContext, generator: SampleGenerator) -> None:
        self.context, self.cfg, self.generator = context, context.config, generator
        self.bench: BenchmarkConfig = self.cfg.benchmark
        self.checkpoints: dict[str, Path] = {}
        self.unavailable: dict[str, str] = {}
        bundle = generator.bundle
        for method in self.bench.methods:
            name = ablation(method)
            if method in (*BODY_FIT_ROWS, ORACLE) or name in self.checkpoints or name == UNIVERSAL:
                continue
            folder = getattr(self.bench.checkpoints, name)
            if not folder and self.bench.train_images:
                folder = fine_tune(context, bundle, self.bench, name)
            elif not folder and name == "synthetic":
                folder = find_checkpoint(bundle)
            if not folder and name == "synthetic":
                self.unavailable[method] = (f"garment '{bundle.name}' has no trained checkpoint; make one with "
                                            f"`garmentkit pipeline garment={bundle.name}`")
            elif not folder:
                self.unavailable[method] = (f"no train={name} checkpoint: give real photos to fine-tune it on "
                                            f"(benchmark.train_images=DIR) or a folder (benchmark.checkpoints.{name}=DIR)")
            elif not (Path(folder) / "model.safetensors").is_file():
                raise InputError(f"benchmark.checkpoints.{name}: {folder} is not a checkpoint folder (no model.safetensors)")
            else:
                self.checkpoints[name] = Path(folder)
        self.names = [m for m in self.bench.methods if m not in self.unavailable]
        self._retargeters: dict[str, Retargeter] = {}
        self._fitter: BodyFitter | None = None

    def retargeter(self, name: str) -> Retargeter:
        """The retargeter of ablation ``name`` (or of the universal model, ``universal``); refinement
        runs to its iteration caps (see ``benchmark.refine_time_budget_s``)."""
        if name not in self._retargeters:
            budget = self.bench.refine_time_budget_s
            cfg = updated(self.cfg, {"refine": {"time_budget_s": budget, "frame_time_budget_s": budget}})
            if name == UNIVERSAL:
                cfg = updated(cfg, {"universal": {"use": UNIVERSAL}})
                self._retargeters[name] = Retargeter(cfg, self.generator.bundle, self.context.frontend, body=self.context.body_factory)
            else:
                self._retargeters[name] = Retargeter(cfg, self.generator.bundle, self.context.frontend, self.checkpoints[name])
        return self._retargeters[name]

    def main_ablation(self) -> str | None:
        """The most complete CRNet ablation available (``full`` before ``contact`` before ``synthetic``):
        the one temporal stability is measured with."""
        return next((name for name in ("full", "contact", "synthetic") if name in self.checkpoints), None)

    @property
    def fitter(self) -> BodyFitter:
        if self._fitter is None:
            g = self.generator
            self._fitter = BodyFitter(g.body, g.poses, g.synth.shape, self.bench.bodyfit)
        return self._fitter

    def key(self, method: str) -> dict:
        """What a method's result depends on besides the photo (hashed into its results folder)."""
        common = {"method": method, "version": METHODS_VERSION, "detect": asdict(self.cfg.detect)}
        if method == ORACLE:
            return {**common, "solver": asdict(self.cfg.synth.solver)}
        if method in BODY_FIT_ROWS:
            return {**common, "bodyfit": asdict(self.cfg.benchmark.bodyfit),
                    "solver": asdict(self.cfg.synth.solver), "body": self.cfg.body.model}
        refined = {"refine": asdict(self.cfg.refine), "loss": asdict(self.cfg.loss), "refine_time_budget_s": self.bench.refine_time_budget_s}
        if ablation(method) == UNIVERSAL:
            checkpoint = Path(self.cfg.universal.checkpoint) if self.cfg.universal.checkpoint else SHIPPED
            return {**common, **refined, "checkpoint": str(checkpoint.resolve()), "step_meta": (checkpoint / META_FILE).read_text(),
                    "weights": hashlib.sha256((checkpoint / MODEL_FILE).read_bytes()).hexdigest()[:16],
                    "bodyfit": asdict(self.cfg.universal.bodyfit), "solver": asdict(self.cfg.synth.solver), "body": self.cfg.body.model}
        checkpoint = self.checkpoints[ablation(method)]
        return {**common, **refined, "checkpoint": str(checkpoint.resolve()), "step_meta": (checkpoint / "checkpoint.json").read_text()}

    def run(self, methods: list[str], image: np.ndarray, detection: DetectionResult,
            oracle: tuple[np.ndarray, np.ndarray] | None = None) -> dict[str, MethodOutput]:
        """The outputs of ``methods`` on one detected photo (shared work done once); ``oracle``: the
        truth's garment and camera, for the oracle row."""
        out: dict[str, MethodOutput] = {}
        if ORACLE in methods:
            out[ORACLE] = MethodOutput(*oracle, 0.0)
        if any(m in BODY_FIT_ROWS for m in methods):
            fit = self.fitter.fit(detection)
            for row, garment in dress(self.generator.solver, fit).items():
                vertices, seconds = garment
                out[BODY_FIT_ROWS[0] if row == "skinned" else BODY_FIT_ROWS[1]] = MethodOutput(vertices, fit.camera, fit.seconds + seconds)
        for name in dict.fromkeys(ablation(m) for m in methods if m not in (*BODY_FIT_ROWS, ORACLE)):
            plain_row = name if name == UNIVERSAL else f"crnet-{name}"
            refined_row = f"{plain_row}{REFINED}"
            refine = refined_row in methods
            tick = time.perf_counter()
            result = self.retargeter(name).fit(image, detection, refine=refine)
            total = time.perf_counter() - tick
            # the universal path's feed-forward seconds include the refined row's body fit when both run
            out[plain_row] = MethodOutput(result.feed_forward["vertices"], result.feed_forward["camera"], result.seconds[result.model])
            if refine:
                out[refined_row] = MethodOutput(result.vertices, result.camera, total)
        return {m: out[m] for m in methods}

"""The built-in garments and components, registered through the same hooks as any plugin.

The plugin manager loads this module by name like any plugin (``manager.BUILTIN_MODULE``); the
factories import what they build only when called (so listing components loads no model).
"""

import importlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from garmentkit.paths import BUILTIN_GARMENTS_DIR, user_garments_dir
from garmentkit.plugins.hookspecs import ComponentSpec, hookimpl


def _lazy(target: str) -> Callable[[], Any]:
    """A factory building ``module:Class`` that imports the module only when called."""
    module, _, name = target.partition(":")

    def build() -> Any:
        return getattr(importlib.import_module(module), name)()

    build.__qualname__ = build.__name__ = f"build_{name}"
    return build


_anny_body_model = _lazy("garmentkit.body.anny_model:AnnyBodyModel")
_mediapipe_detector = _lazy("garmentkit.frontend.detector:MediaPipeDetector")
_skin_clothing_segmenter = _lazy("garmentkit.frontend.clothing:SkinClothingSegmenter")
_synthesize_stage = _lazy("garmentkit.synth.stage:SynthesizeStage")
_train_stage = _lazy("garmentkit.train.stage:TrainStage")
_evaluate_stage = _lazy("garmentkit.evaluate.stage:EvaluateStage")
_benchmark_stage = _lazy("garmentkit.benchmark.stage:BenchmarkStage")


@hookimpl
def register_garments(register: Callable[[Path], None]) -> None:
    register(BUILTIN_GARMENTS_DIR)
    register(user_garments_dir())


@hookimpl
def register_components(register: Callable[[ComponentSpec], None]) -> None:
    register(ComponentSpec("body_model", "anny", _anny_body_model, "anny (Apache-2.0, MakeHuman-based), ships its data"))
    register(ComponentSpec("detector", "mediapipe", _mediapipe_detector, "MediaPipe Pose (bundled full model) + face detector"))
    register(ComponentSpec("clothing_segmenter", "skin", _skin_clothing_segmenter,
                           "clothing = person mask minus a skin-colour model seeded from face and hands"))
    register(ComponentSpec("stage", "synthesize", _synthesize_stage,
                           "synthetic training set: posed bodies, deformed garment, cameras, 2D body input (sharded, resumable)"))
    register(ComponentSpec("stage", "train", _train_stage,
                           "CRNet on the synthetic shards (+ real photos for L_c, L_d): checkpoint, metrics, loss curve (resumable)"))
    register(ComponentSpec("stage", "evaluate", _evaluate_stage,
                           "the trained run on held-out shards: 2D/3D/camera errors next to two baselines"))
    register(ComponentSpec("stage", "benchmark", _benchmark_stage,
                           "Table 1: CRNet ablations vs the anny body-fit baselines on physics-draped held-out photos"))

"""The built-in garments and components, registered through the same hooks as any plugin.

garmentkit declares this module as an entry point of its own group (``pyproject.toml``), so the
plugin manager finds it like a third party's plugin; it sits above everything it registers. Each
factory imports what it builds only when called (so listing components loads no model).
"""

from collections.abc import Callable
from typing import Any

from garmentkit.paths import BUILTIN_GARMENTS_DIR, user_garments_dir
from garmentkit.plugins.hookspecs import ComponentSpec, hookimpl


def _anny_body_model() -> Any:
    from garmentkit.body.anny_model import AnnyBodyModel

    return AnnyBodyModel()


def _mediapipe_detector() -> Any:
    from garmentkit.frontend.detector import MediaPipeDetector

    return MediaPipeDetector()


def _skin_clothing_segmenter() -> Any:
    from garmentkit.frontend.clothing import SkinClothingSegmenter

    return SkinClothingSegmenter()


def _synthesize_stage(context: Any) -> Any:
    from garmentkit.synth.stage import SynthesizeStage

    return SynthesizeStage(context)


def _train_stage(context: Any) -> Any:
    from garmentkit.train.stage import TrainStage

    return TrainStage(context)


def _evaluate_stage(context: Any) -> Any:
    from garmentkit.evaluate.stage import EvaluateStage

    return EvaluateStage(context)


def _benchmark_stage(context: Any) -> Any:
    from garmentkit.benchmark.stage import BenchmarkStage

    return BenchmarkStage(context)


@hookimpl
def register_garments(register: Callable) -> None:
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

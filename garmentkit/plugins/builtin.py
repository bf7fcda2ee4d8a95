"""The built-in garments and components, registered through the same hooks as any plugin.

The plugin manager loads this module by name like any plugin (``manager.BUILTIN_MODULE``); the
factories import what they build only when called.
"""

from collections.abc import Callable
from pathlib import Path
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


def _synthesize_stage() -> Any:
    from garmentkit.synth.stage import SynthesizeStage

    return SynthesizeStage()


def _train_stage() -> Any:
    from garmentkit.train.stage import TrainStage

    return TrainStage()


def _evaluate_stage() -> Any:
    from garmentkit.evaluate.stage import EvaluateStage

    return EvaluateStage()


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

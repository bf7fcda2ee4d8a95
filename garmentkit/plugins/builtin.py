"""The built-in garments and components, registered through the same hooks as any plugin."""

from collections.abc import Callable
from pathlib import Path
from typing import Any

from garmentkit.paths import BUILTIN_GARMENTS_DIR, user_garments_dir
from garmentkit.plugins.hookspecs import hookimpl


def _anny_body_model() -> Any:
    from garmentkit.body.anny_model import AnnyBodyModel

    return AnnyBodyModel()


def _mediapipe_detector() -> Any:
    from garmentkit.frontend.detector import MediaPipeDetector

    return MediaPipeDetector()


def _skin_clothing_segmenter() -> Any:
    from garmentkit.frontend.clothing import SkinClothingSegmenter

    return SkinClothingSegmenter()


@hookimpl
def register_garments(register: Callable[[Path], None]) -> None:
    register(BUILTIN_GARMENTS_DIR)
    register(user_garments_dir())


@hookimpl
def register_components(register: Callable[[str, str, Callable[..., Any]], None]) -> None:
    register("body_model", "anny", _anny_body_model)
    register("detector", "mediapipe", _mediapipe_detector)
    register("clothing_segmenter", "skin", _skin_clothing_segmenter)

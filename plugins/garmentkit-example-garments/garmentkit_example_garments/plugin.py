"""The hooks garmentkit calls: this package's garment bundles live in ``garments/`` beside this file."""

from collections.abc import Callable
from pathlib import Path

from garmentkit.plugins.hookspecs import hookimpl

GARMENTS_DIR = Path(__file__).resolve().parent / "garments"


@hookimpl
def register_garments(register: Callable[[Path], None]) -> None:
    register(GARMENTS_DIR)  # a folder whose subfolders are bundles

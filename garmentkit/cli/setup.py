"""``garmentkit warmup``: build the configured body model's cache and load the configured detector
once (the setup script runs it), through the plugin registry."""

import time

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def warmup(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Build the body-model cache (a few minutes the first time) and load the detector."""
    from garmentkit.components import build_frontend, load_body_model
    from garmentkit.o3d import open3d

    cfg = load_config(overrides or [])
    start = time.perf_counter()
    typer.echo(f"garmentkit warmup: building body model '{cfg.body.model}' ...")
    body = load_body_model(cfg.body.model)
    open3d()
    build_frontend(cfg)
    typer.echo(f"garmentkit warmup: body model ready ({len(body.rest_vertices)} vertices, "
               f"{len(body.bone_labels)} bones), detector '{cfg.detect.detector}' loaded, in {time.perf_counter() - start:.1f} s")


def register(app: typer.Typer) -> None:
    app.command("warmup")(warmup)

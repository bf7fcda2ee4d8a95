"""``garmentkit warmup``: build the body-model cache once (the setup script runs it)."""

import time

import typer


def warmup() -> None:
    """Build the body-model cache (about a minute the first time) and check the dependencies."""
    from garmentkit.body.model import load_body_model
    from garmentkit.o3d import open3d
    from garmentkit.paths import cache_dir

    start = time.perf_counter()
    typer.echo(f"garmentkit warmup: building the body model (cache: {cache_dir() / 'anny'}) ...")
    body = load_body_model("anny")
    open3d()
    import cv2  # noqa: F401
    import mediapipe  # noqa: F401

    typer.echo(f"garmentkit warmup: body model ready ({len(body.rest_vertices)} vertices, "
               f"{len(body.bone_labels)} bones) in {time.perf_counter() - start:.1f} s")


def register(app: typer.Typer) -> None:
    app.command("warmup")(warmup)

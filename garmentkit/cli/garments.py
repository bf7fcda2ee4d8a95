"""Garment commands: ``list-garments`` and ``show-garment``."""

from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def list_garments(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """List every garment: built-in, added with add-garment, and from installed plugins."""
    from garmentkit.errors import BundleError
    from garmentkit.garment.bundle import load_bundle
    from garmentkit.plugins.registry import garment_entries

    load_config(overrides or [])
    entries = garment_entries()
    if not entries:
        typer.echo("no garments found; add one with `garmentkit add-garment PATH.obj`")
        return
    typer.echo(f"{'name':<22}{'kind':<8}{'vertices':>9}  {'classes':<22}{'source'}")
    for name, entry in sorted(entries.items()):
        try:
            bundle = load_bundle(entry.path)
        except BundleError as exc:
            typer.echo(f"{name:<22}{'?':<8}{'?':>9}  {'(broken bundle)':<22}{entry.plugin}: {exc}")
            continue
        classes = ",".join(bundle.spec.segmentation_classes)
        typer.echo(f"{name:<22}{bundle.spec.kind:<8}{bundle.output_size:>9}  {classes:<22}{entry.plugin}")


def show_garment(
    name: str = typer.Argument(..., help="Garment name (see list-garments)."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    out: Path = typer.Option(None, "--out", help="Preview PNG path [default: <output_dir>/garments/NAME.png]."),
) -> None:
    """Print a garment's summary and write its preview (front and side on the body)."""
    from garmentkit.atomic import write_png
    from garmentkit.components import load_body_model, load_garment
    from garmentkit.garment.preview import preview_image
    from garmentkit.garment.summary import summarize

    cfg = load_config(overrides or [])
    bundle = load_garment(name)
    body = load_body_model(cfg.body.model)
    target = out or Path(cfg.output_dir) / "garments" / f"{name}.png"
    write_png(target, preview_image(bundle.vertices, bundle.faces, bundle.binding, body, title=name, uv=bundle.uv))
    typer.echo(summarize(bundle))
    typer.echo(f"preview     {target}")


def register(app: typer.Typer) -> None:
    app.command("list-garments")(list_garments)
    app.command("show-garment")(show_garment)

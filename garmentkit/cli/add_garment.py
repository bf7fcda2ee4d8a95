"""``garmentkit add-garment PATH.obj``: make a garment bundle from an OBJ modelled on a body."""

from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def add_garment(
    obj: Path = typer.Argument(..., help="The garment mesh (.obj, triangles, quads or n-gons), modelled on a body in the A-pose."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    name: str = typer.Option(None, "--name", help="Garment name (default: the file name, plus _partK for one part of an outfit)."),
    kind: str = typer.Option(None, "--kind", help="top, dress, skirt, pants or other (default: inferred from the body parts it covers)."),
    units: str = typer.Option("auto", "--units", help="Units of the file: auto, m, dm, cm or mm."),
    part: str = typer.Option(None, "--part", help="Which garment of a multi-garment OBJ: an index from the listed parts, 'top' or 'bottom'."),
    force: bool = typer.Option(False, "--force", help="Replace an added garment of the same name."),
) -> None:
    """Add a garment from an OBJ: detect units and up axis, fit it to the canonical body, derive
    contacts and classes, and write a bundle to the user's garments folder."""
    from functools import partial

    from garmentkit.components import load_body_model
    from garmentkit.garment.importer import ImportOptions, import_garment
    from garmentkit.garment.summary import summarize
    from garmentkit.plugins.registry import garment_entries

    cfg = load_config(overrides or [])
    options = ImportOptions(name=name, kind=kind, units=units, part=part, force=force)
    result = import_garment(obj, options, cfg, partial(load_body_model, cfg.body.model), garment_entries())
    for note in result.notes:
        typer.echo(f"note        {note}")
    typer.echo(summarize(result.bundle))
    typer.echo(f"preview     {result.preview}")


def register(app: typer.Typer) -> None:
    app.command("add-garment")(add_garment)

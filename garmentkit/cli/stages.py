"""``garmentkit list-stages``, ``garmentkit run STAGE`` and ``garmentkit show-config``: the stages,
built-in and from plugins, and the config they read."""

import dataclasses
import json

import typer
from omegaconf import OmegaConf

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def list_stages(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """List the registered stages (built-in and from plugins), each with its own config keys."""
    from garmentkit.plugins.registry import component_entries

    load_config(overrides or [])
    entries = component_entries("stage")
    typer.echo(f"{'stage':<16}{'source':<26}description")
    for name, entry in entries.items():
        typer.echo(f"{name:<16}{entry.plugin:<26}{entry.spec.description}")
        if entry.spec.config is not None:
            keys = ", ".join(f"{name}.{f.name}" for f in dataclasses.fields(entry.spec.config))
            typer.echo(f"{'':<42}config: {keys}")
    typer.echo("run one with `garmentkit run STAGE garment=G key=value ...`")


def run(
    stage: str = typer.Argument(..., help="A registered stage (see `garmentkit list-stages`)."),
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
) -> None:
    """Run any registered stage, a plugin's as well as the built-ins, on the selected garment;
    a finished result for the same config is found and skipped.

    Examples: `garmentkit run synthesize garment=dress`, `garmentkit run turntable turntable.frames=12`.
    """
    from garmentkit.components import load_garment, stage_context
    from garmentkit.pipeline import run_stage, stage_line

    cfg = load_config(overrides or [])
    result, seconds = run_stage(stage, stage_context(cfg), load_garment(cfg.garment))
    typer.echo(stage_line(stage, result, seconds))
    for path in result.files:
        typer.echo(f"wrote       {path}")
    if result.summary:
        typer.echo(f"summary     {json.dumps(result.summary, default=str)[:400]}")


def show_config(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Print the composed config (defaults, presets, plugin stages' sections and your overrides) as YAML."""
    typer.echo(OmegaConf.to_yaml(OmegaConf.structured(load_config(overrides or []))), nl=False)


def register(app: typer.Typer) -> None:
    app.command("list-stages")(list_stages)
    app.command("run")(run)
    app.command("show-config")(show_config)

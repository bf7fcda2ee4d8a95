"""``garmentkit list-stages`` and ``garmentkit show-config``: what the pipeline is made of."""

import typer
from omegaconf import OmegaConf

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def list_stages(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """List the registered pipeline stages (built-in and from plugins)."""
    from garmentkit.plugins.registry import component_entries

    load_config(overrides or [])
    entries = component_entries("stage")
    typer.echo(f"{'stage':<16}{'source':<22}description")
    for name, entry in entries.items():
        typer.echo(f"{name:<16}{entry.plugin:<22}{entry.spec.description}")


def show_config(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Print the composed config (defaults, presets and your overrides) as YAML."""
    typer.echo(OmegaConf.to_yaml(load_config(overrides or [])), nl=False)


def register(app: typer.Typer) -> None:
    app.command("list-stages")(list_stages)
    app.command("show-config")(show_config)

"""``garmentkit train``: the train stage on the selected garment."""

import os
from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def train(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Train CRNet on a garment's synthetic shards (run `garmentkit synthesize` first); resumable.

    Examples: `garmentkit train garment=dress`, `garmentkit train garment=tshirt train=full
    train.real_images=photos/`, `torchrun --nproc_per_node 2 -m garmentkit train garment=tshirt`.
    """
    from garmentkit.components import load_garment, stage_context
    from garmentkit.pipeline import run_stage

    cfg = load_config(overrides or [])
    result, seconds = run_stage("train", stage_context(cfg), load_garment(cfg.garment))
    n = result.summary
    state = "already trained" if result.skipped else (f"resumed at step {n['resumed_from']}" if n["resumed_from"] else "trained")
    typer.echo(f"{state}: {n['step']} steps in {seconds:.0f} s; run folder {result.folder}")
    shown = {k: v for k, v in n.items() if k not in ("step", "resumed_from")}
    if shown:
        typer.echo("validation   " + ", ".join(f"{k} {v:.3g}" for k, v in shown.items()))


def ship_checkpoint(
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    checkpoint: Path = typer.Option(None, "--checkpoint", help="Checkpoint folder to ship (default: the one `pipeline` registered)."),
) -> None:
    """Copy a trained checkpoint into the garment's bundle (`garment.yaml: checkpoint`), so the
    bundle carries it: how the built-in garments ship theirs, and how a plugin author ships one.

    Example: `garmentkit pipeline garment=dress && garmentkit ship-checkpoint garment=dress`.
    """
    from garmentkit.components import load_garment
    from garmentkit.errors import InputError
    from garmentkit.train.checkpoint import registered_checkpoint
    from garmentkit.train.shipping import ship_checkpoint as ship, shipped_size

    cfg = load_config(overrides or [])
    bundle = load_garment(cfg.garment)
    source = checkpoint or registered_checkpoint(bundle.name)
    if source is None:
        raise InputError(f"garment '{bundle.name}' has no registered checkpoint; run `garmentkit pipeline garment={bundle.name}` "
                         "or pass --checkpoint DIR")
    if not os.access(bundle.path.parent, os.W_OK):
        raise InputError(f"cannot write the bundle {bundle.path} (read-only); copy it somewhere writable first")
    shipped = ship(source, bundle)
    typer.echo(f"shipped {source} in {shipped.path / shipped.spec.checkpoint} ({shipped_size(shipped) / 1e6:.1f} MB)")


def register(app: typer.Typer) -> None:
    app.command("train")(train)
    app.command("ship-checkpoint")(ship_checkpoint)

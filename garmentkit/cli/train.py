"""``garmentkit train``: the train stage on the selected garment."""

import time

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def train(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Train CRNet on a garment's synthetic shards (run `garmentkit synthesize` first); resumable.

    Examples: `garmentkit train garment=dress`, `garmentkit train garment=tshirt train=full
    train.real_images=photos/`, `torchrun --nproc_per_node 2 -m garmentkit train garment=tshirt`.
    """
    from garmentkit.components import load_garment, load_stage

    cfg = load_config(overrides or [])
    start = time.perf_counter()
    result = load_stage("train").run(load_garment(cfg.garment), cfg)
    n = result.summary
    state = "already trained" if result.skipped else (f"resumed at step {n['resumed_from']}" if n["resumed_from"] else "trained")
    typer.echo(f"{state}: {n['step']} steps in {time.perf_counter() - start:.0f} s; run folder {result.folder}")
    shown = {k: v for k, v in n.items() if k not in ("step", "resumed_from")}
    if shown:
        typer.echo("validation   " + ", ".join(f"{k} {v:.3g}" for k, v in shown.items()))


def register(app: typer.Typer) -> None:
    app.command("train")(train)

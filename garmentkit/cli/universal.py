"""``garmentkit train-universal``: the garment-agnostic model, from body-only samples to a checkpoint."""

import functools
import os

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def train_universal(
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    ship: bool = typer.Option(False, "--ship", help="Copy the trained model into the package (what the release ships)."),
) -> None:
    """Make body-only samples and train the universal model (body and camera for any garment); resumable.

    Examples: `garmentkit train-universal` (the shipped model: 60,000 samples, about 30 minutes on 2
    cores), `garmentkit train-universal universal.dir=/shared/u universal.shards=0-9` (one job of an
    array: makes those sample shards and stops), `torchrun --nproc_per_node 2 -m garmentkit train-universal`.
    """
    from garmentkit.components import load_body_model
    from garmentkit.errors import InputError
    from garmentkit.universal import run
    from garmentkit.universal.samples import shard_path

    cfg = load_config(overrides or [])
    plan = run.plan(cfg)
    body = functools.partial(load_body_model, cfg.body.model)
    rank = int(os.environ.get("RANK", 0))
    if rank == 0:
        made = run.make_samples(cfg, body, plan)
        typer.echo(f"samples: {made} made, in {plan.samples}")
    if plan.mine != plan.shards:
        typer.echo(f"made shards {cfg.universal.shards} of {len(plan.shards)}; train once every shard is there")
        return
    missing = [s for s in plan.shards if not shard_path(plan.samples, s).is_file()]
    if missing:
        raise InputError(f"{len(missing)} sample shards are missing in {plan.samples} (first: {missing[0]}); run without universal.shards")
    result = run.train(cfg, body, plan)
    state = "already trained" if result.skipped else "trained"
    typer.echo(f"{state}: {result.step} steps; checkpoint {result.checkpoint}")
    typer.echo("validation   " + ", ".join(f"{k} {v:.3g}" for k, v in result.validation.items()))
    if ship:
        typer.echo(f"shipped in {run.ship(result.checkpoint)}")


def register(app: typer.Typer) -> None:
    app.command("train-universal")(train_universal)

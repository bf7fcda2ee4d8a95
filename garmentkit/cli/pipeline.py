"""``garmentkit evaluate`` and ``garmentkit pipeline``."""

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def evaluate(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Evaluate the config's trained run on its held-out shards, next to the template+mean-camera
    and skinned-on-true-body baselines; prints a table and writes it as JSON and Markdown."""
    from garmentkit.components import load_garment, stage_context
    from garmentkit.pipeline import run_stage

    cfg = load_config(overrides or [])
    result, _ = run_stage("evaluate", stage_context(cfg), load_garment(cfg.garment))
    typer.echo((result.folder / "evaluation.md").read_text().rstrip())
    typer.echo(f"wrote        {result.files[0]}")


def pipeline(
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    multirun: bool = typer.Option(False, "-m", "--multirun", help="Sweep: run once per combination of key=a,b overrides."),
) -> None:
    """Synthesize, train, evaluate and register a checkpoint for a garment, in one resumable command.

    Examples: `garmentkit pipeline garment=dress`, `garmentkit pipeline -m garment=tshirt train.lr=0.001,0.003`,
    `garmentkit pipeline "pipeline.stages=[synthesize,train,evaluate,benchmark]"`.
    """
    from garmentkit.pipeline import run_pipeline, sweep

    runs = sweep(overrides or []) if multirun else [list(overrides or [])]
    for i, run in enumerate(runs):
        if multirun:
            typer.echo(f"[{i + 1}/{len(runs)}] {' '.join(run)}")
        result = run_pipeline(run, report=typer.echo)
        rows = result.results["evaluate"].summary["rows"] if "evaluate" in result.results else []
        for row in rows:
            values = ", ".join(f"{k} {m:.2f}" for k, (m, _) in row["values"].items())
            typer.echo(f"  {row['method']:<24} {values}")
        typer.echo(f"total        {sum(result.seconds.values()):.0f} s")


def register(app: typer.Typer) -> None:
    app.command("evaluate")(evaluate)
    app.command("pipeline")(pipeline)

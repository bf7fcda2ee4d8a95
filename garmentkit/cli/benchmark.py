"""``garmentkit benchmark``: Table 1 for the selected garment (the benchmark stage)."""

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def benchmark(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """CRNet (each training ablation, with and without refinement) against the anny body-fit
    baselines on the garment's physics-draped held-out photos; resumable.

    Examples: `garmentkit benchmark garment=tshirt benchmark.num_images=10`, `garmentkit benchmark
    garment=tshirt benchmark.checkpoints.full=RUN/checkpoint benchmark.real_photos=photos/`.
    """
    from garmentkit.components import load_garment, stage_context
    from garmentkit.pipeline import run_stage

    cfg = load_config(overrides or [])
    result, seconds = run_stage("benchmark", stage_context(cfg), load_garment(cfg.garment))
    typer.echo((result.folder / "benchmark.md").read_text())
    typer.echo(f"benchmark of {cfg.garment} in {seconds:.0f} s; report, JSON and figure in {result.folder}")


def register(app: typer.Typer) -> None:
    app.command("benchmark")(benchmark)

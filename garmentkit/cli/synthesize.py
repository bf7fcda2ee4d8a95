"""Synthetic data commands: ``synthesize`` (the data set) and ``preview-synth`` (a PNG grid)."""

from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def synthesize(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Make the synthetic training set of a garment: sharded (s, ΔM, C) samples, resumable.

    Example: `garmentkit synthesize garment=dress synth.num_samples=5000`.

    `synth=paper`: the paper's 100,000 samples at 256 px. `synth.shards=0-49`: one machine's slice.
    """
    from garmentkit.components import load_garment, stage_context
    from garmentkit.pipeline import run_stage

    cfg = load_config(overrides or [])
    result, seconds = run_stage("synthesize", stage_context(cfg), load_garment(cfg.garment))
    n = result.summary
    typer.echo(f"{n['finished_samples']} of {n['num_samples']} samples ready in {result.folder} "
               f"({n['finished_shards']}/{n['num_shards']} shards, {seconds:.0f} s{', nothing to make' if result.skipped else ''})")
    if n["missing_shards"]:
        typer.echo(f"missing shards (other slices): {len(n['missing_shards'])}, first {n['missing_shards'][:5]}")


def preview_synth(
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    count: int = typer.Option(6, "--count", min=1, max=32, help="Samples to draw."),
    out: Path = typer.Option(None, "--out", help="PNG path [default: <output_dir>/synth/preview-GARMENT.png]."),
) -> None:
    """Draw the first samples of a garment's data set: input s, garment on it, 3D views."""
    from garmentkit.atomic import write_png
    from garmentkit.components import sample_generator
    from garmentkit.synth.shard_making import sample_rngs
    from garmentkit.synth.preview import preview_grid

    cfg = load_config(overrides or [])
    generator = sample_generator(cfg)
    samples = generator.generate(sample_rngs(int(cfg.seed), cfg.garment, 0, count))
    title = f"{cfg.garment}: first {count} samples of shard 0 (seed {cfg.seed}, {cfg.synth.resolution} px input)"
    image = preview_grid(samples, generator.body.faces, generator.bundle.faces, title)
    target = out or Path(cfg.output_dir) / "synth" / f"preview-{cfg.garment}.png"
    write_png(target, image)
    typer.echo(f"preview     {target}")


def register(app: typer.Typer) -> None:
    app.command("synthesize")(synthesize)
    app.command("preview-synth")(preview_synth)

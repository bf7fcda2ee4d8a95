"""Synthetic data commands: ``synthesize`` (the data set) and ``preview-synth`` (a PNG grid)."""

import time
from pathlib import Path

import typer

from garmentkit.cli.app import OVERRIDES_HELP
from garmentkit.config import load_config


def synthesize(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Make the synthetic training set of a garment: sharded (s, ΔM, C) samples, resumable.

    Example: `garmentkit synthesize garment=dress synth.num_samples=5000`.

    `synth=paper`: the paper's 100,000 samples at 256 px. `synth.shards=0-49`: one machine's slice.
    """
    from garmentkit.synth.dataset import synthesize as run

    cfg = load_config(overrides or [])
    start = time.perf_counter()
    folder, manifest = run(cfg)
    seconds = time.perf_counter() - start
    missing = manifest["missing_shards"]
    typer.echo(f"{manifest['finished_samples']} of {manifest['num_samples']} samples ready in {folder} "
               f"({manifest['finished_shards']}/{manifest['num_shards']} shards, {seconds:.0f} s)")
    if missing:
        typer.echo(f"missing shards (other slices): {len(missing)}, first {missing[:5]}")


def preview_synth(
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    count: int = typer.Option(6, "--count", min=1, max=32, help="Samples to draw."),
    out: Path = typer.Option(None, "--out", help="PNG path [default: <output_dir>/synth/preview-GARMENT.png]."),
) -> None:
    """Draw the first samples of a garment's data set: input s, garment on it, 3D views."""
    from garmentkit.atomic import write_png
    from garmentkit.synth.dataset import build_generator, sample_rngs
    from garmentkit.synth.preview import preview_grid

    cfg = load_config(overrides or [])
    generator = build_generator(cfg)
    samples = generator.generate(sample_rngs(int(cfg.seed), cfg.garment, 0, count))
    title = f"{cfg.garment}: first {count} samples of shard 0 (seed {cfg.seed}, {cfg.synth.resolution} px input)"
    image = preview_grid(samples, generator.body.faces, generator.bundle.faces, title)
    target = out or Path(cfg.output_dir) / "synth" / f"preview-{cfg.garment}.png"
    write_png(target, image)
    typer.echo(f"preview     {target}")


def register(app: typer.Typer) -> None:
    app.command("synthesize")(synthesize)
    app.command("preview-synth")(preview_synth)

"""``garmentkit make-builtin-garments``: regenerate the shipped garment bundles from the body model."""

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import typer

from garmentkit.cli import OVERRIDES_HELP
from garmentkit.config import load_config


def make_builtin_garments(
    overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP),
    out: Path = typer.Option(None, "--out", help="Folder to write the bundles into (default: the repository's garments/)."),
    only: list[str] = typer.Option(None, "--only", help="Make only this garment (repeatable)."),
) -> None:
    """Cut, ease and bind the built-in garments (tshirt, longsleeve, sleeveless, dress) from the
    body's helper bodysuit and write their bundles. Deterministic: the same config gives the same files."""
    from tqdm import tqdm

    from garmentkit.components import load_body_model
    from garmentkit.errors import ConfigError
    from garmentkit.garment.bundle import load_bundle
    from garmentkit.garment.builtin_templates import BUILTIN_RECIPES, write_generated_bundle
    from garmentkit.paths import BUILTIN_GARMENTS_DIR

    cfg = load_config(overrides or [])
    names = only or list(BUILTIN_RECIPES)
    unknown = sorted(set(names) - set(BUILTIN_RECIPES))
    if unknown:
        raise ConfigError(f"--only {', '.join(unknown)}: not a built-in garment (choose from {', '.join(BUILTIN_RECIPES)})")
    body = load_body_model(cfg.body.model)
    folder = out or BUILTIN_GARMENTS_DIR
    for name in tqdm(names, desc="garments", unit="garment"):
        with kept_checkpoint(folder / name) as checkpoint:
            target = write_generated_bundle(BUILTIN_RECIPES[name], folder / name, body, cfg)
            tqdm.write(f"wrote {target}")
            if checkpoint is not None:
                tqdm.write(reship(checkpoint, load_bundle(target)))


@contextmanager
def kept_checkpoint(folder: Path) -> Iterator[Path | None]:
    """A copy of the checkpoint the bundle in ``folder`` ships (None if it ships none), kept while
    the bundle is rewritten."""
    from garmentkit.errors import BundleError
    from garmentkit.garment.bundle import load_bundle

    try:
        old = load_bundle(folder) if folder.is_dir() else None
    except BundleError:
        old = None
    if old is None or not old.spec.checkpoint:
        yield None
        return
    with tempfile.TemporaryDirectory() as tmp:
        yield Path(shutil.copytree(old.file(old.spec.checkpoint), Path(tmp) / "checkpoint"))


def reship(checkpoint: Path, bundle) -> str:
    """Ship ``checkpoint`` in the regenerated ``bundle`` again if it still fits its template."""
    from garmentkit.errors import InputError
    from garmentkit.train.shipping import ship_checkpoint

    try:
        ship_checkpoint(checkpoint, bundle)
    except InputError:
        return (f"dropped the shipped checkpoint of {bundle.name}: its template changed; run "
                f"`garmentkit pipeline garment={bundle.name}` and `garmentkit ship-checkpoint garment={bundle.name}`")
    return f"kept the shipped checkpoint of {bundle.name}"


def register(app: typer.Typer) -> None:
    app.command("make-builtin-garments")(make_builtin_garments)

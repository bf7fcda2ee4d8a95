"""``garmentkit warmup``: build the configured body model's cache and load the detector once (the
setup script runs it), through the plugin registry, with a line per step and its time.

On a fresh machine the anny body model builds its cache first (about a minute on two free cores,
about 900 MB): that step shows a bar over the blend-shape target files anny reads (on a terminal).
With the cache present every step takes seconds.
"""

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext

import typer

from garmentkit.cli import OVERRIDES_HELP

PREFIX = "garmentkit warmup:"


def _say(text: str) -> None:
    typer.echo(f"{PREFIX} {text}")


@contextmanager
def _step(what: str) -> Iterator[Callable[[str], None]]:
    """One step: ``what ...`` before, ``what: done in N s`` after; the step may end with other words
    (``finish("cached in")``)."""
    _say(f"{what} ...")
    ending = ["done in"]
    start = time.perf_counter()
    yield lambda words: ending.__setitem__(0, words)
    _say(f"{what}: {ending[0]} {time.perf_counter() - start:.1f} s")


class _BuildProgress:
    """What anny's first-time cache build reports (``anny_model.watch_cache_build``): a step line,
    then a tqdm bar over the target files (on a terminal; none in a log), closed when all are read.
    The bar counts files, not time: the first few hundred (the macro details) are the large ones, so
    it shows files read and the time elapsed, and no rate or time left."""

    def __init__(self, folder) -> None:
        self.folder, self.bar, self.files = folder, None, 0

    def started(self, total: int | None) -> None:
        from tqdm import tqdm

        _say(f"no anny cache under {self.folder}: building it (the first time only: about a minute, about 900 MB) ...")
        self.bar = tqdm(total=total, desc=f"{PREFIX} reading anny's blend-shape targets", unit="file",
                        leave=False, dynamic_ncols=True, disable=None,
                        bar_format="{desc}: {bar} {n_fmt}/{total_fmt} files [{elapsed}]" if total else "{desc}: {n_fmt} files [{elapsed}]")

    def target_read(self) -> None:
        self.files += 1
        self.bar.update()
        if self.bar.total and self.files == self.bar.total:
            self.close()
            _say(f"read anny's {self.files} blend-shape targets; building and compacting the model data ...")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _load_body(name: str):
    """The configured body model; for anny, with the progress of its first-time cache build."""
    from garmentkit.components import load_body_model

    watch, progress = nullcontext(), None
    if name == "anny":
        from garmentkit.body.anny_model import anny_cache_dir, watch_cache_build

        progress = _BuildProgress(anny_cache_dir())
        watch = watch_cache_build(progress.started, progress.target_read)
    with _step(f"loading the body model '{name}'") as finish:
        try:
            with watch:
                body = load_body_model(name)
        finally:
            if progress is not None:
                progress.close()
        if progress is not None:
            finish("built and cached in" if progress.files else "ready (cache found) in")
    return body


def warmup(overrides: list[str] = typer.Argument(None, help=OVERRIDES_HELP)) -> None:
    """Build the body-model cache (about a minute the first time) and load the detector."""
    start = time.perf_counter()
    with _step("loading the config and garmentkit's components"):
        from garmentkit.components import build_frontend
        from garmentkit.config import load_config
        from garmentkit.o3d import open3d

        cfg = load_config(overrides or [])
    body = _load_body(cfg.body.model)
    with _step("loading Open3D"):
        open3d()
    with _step(f"loading the detector '{cfg.detect.detector}' and the clothing segmenter '{cfg.detect.clothing}'"):
        build_frontend(cfg)
    _say(f"ready in {time.perf_counter() - start:.1f} s: body model '{cfg.body.model}' ({len(body.rest_vertices)} vertices, "
         f"{len(body.bone_labels)} bones), detector '{cfg.detect.detector}'")


def register(app: typer.Typer) -> None:
    app.command("warmup")(warmup)

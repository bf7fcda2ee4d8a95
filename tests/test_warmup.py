"""``garmentkit warmup`` says what it is doing: a line per step and its time; with the body-model
cache present the body model is "ready (cache found)", and a first-time anny build is announced
and counted over the blend-shape targets anny reads (``anny_model.watch_cache_build``)."""

import re
from types import SimpleNamespace

import numpy as np
import pytest

import garmentkit.components
from garmentkit.body import anny_model
from garmentkit.cli import setup

STEP_DONE = re.compile(r"^garmentkit warmup: (.+): (done|ready \(cache found\)|built and cached) in \d+\.\d s$")


def _steps(out: str) -> tuple[list[str], list[str]]:
    lines = out.splitlines()
    started = [line.removeprefix("garmentkit warmup: ").removesuffix(" ...") for line in lines if line.endswith(" ...")]
    finished = [STEP_DONE.match(line).group(1) for line in lines if STEP_DONE.match(line)]
    return started, finished


def test_warmup_with_the_cache_present_says_each_step_and_that_the_body_model_is_ready(capsys):
    setup.warmup([])
    out = capsys.readouterr().out
    started, finished = _steps(out)
    assert started == finished and len(started) == 4, out  # config, body model, Open3D, detector: each closed
    assert "garmentkit warmup: loading the body model 'anny': ready (cache found) in" in out
    assert "building" not in out
    assert re.search(r"^garmentkit warmup: ready in \d+\.\d s: body model 'anny' \(13380 vertices, \d+ bones\)", out, re.M), out


def _first_build(count: int):
    """A stand-in for anny's first build: reads ``count`` real target files through anny's reader."""
    import anny.models.full_model as full_model
    from anny.paths import get_anny_root_dir
    import roma
    import torch

    files = sorted((get_anny_root_dir() / "data/mpfb2/targets/nose").glob("*.target.gz"))[:count]
    world = roma.Linear(torch.eye(3, dtype=torch.float64))[None]

    def build(name):
        for path in files:
            full_model.load_blend_shape(str(path), 19158, world, torch.float64)
        return SimpleNamespace(rest_vertices=np.zeros((13380, 3)), bone_labels=["root"])

    return build


def test_a_first_build_is_announced_and_counted_over_the_target_files(capsys, monkeypatch):
    anny = anny_model._import_anny()
    monkeypatch.setitem(anny_model.BUILD_TARGET_FILES, anny.__version__, 3)
    monkeypatch.setattr(garmentkit.components, "load_body_model", _first_build(3))
    monkeypatch.setattr(garmentkit.components, "build_frontend", lambda cfg: None)
    setup.warmup([])
    out = capsys.readouterr().out
    started, finished = _steps(out)
    assert f"no anny cache under {anny_model.anny_cache_dir()}: building it (the first time only: about a minute" in out
    assert "read anny's 3 blend-shape targets; building and compacting the model data ..." in out
    assert "garmentkit warmup: loading the body model 'anny': built and cached in" in out
    assert "loading the body model 'anny'" in finished


def test_the_build_watch_reports_nothing_for_a_cached_model_and_puts_anny_back():
    import anny.models.full_model as full_model

    reader, calls = full_model.load_blend_shape, []
    with anny_model.watch_cache_build(lambda total: calls.append(("build", total)), lambda: calls.append("file")):
        assert full_model.load_blend_shape is not reader
    assert calls == [] and full_model.load_blend_shape is reader
    with pytest.raises(RuntimeError), anny_model.watch_cache_build(calls.append, lambda: None):
        raise RuntimeError("a failed build")
    assert full_model.load_blend_shape is reader

"""``garmentkit pipeline``: one command from a garment to a registered, evaluated checkpoint; a
second run skips every stage; a kill -9 during training resumes from the last checkpoint."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from garmentkit.errors import ConfigError
from garmentkit.pipeline import run_pipeline, sweep

pytestmark = pytest.mark.slow
TINY = ["garment=tshirt", "synth.num_samples=12", "synth.samples_per_shard=4", "synth.workers=1", "synth.resolution=64",
        "model.resolution=64", "model.pool_size=2", "model.basis_size=4", "train.batch_size=4", "train.validation_shards=1",
        "train.workers=0", "train.checkpoint_every=2", "train.validate_every=1000"]


@pytest.fixture()
def isolated(tmp_path, monkeypatch):
    monkeypatch.setenv("GARMENTKIT_HOME", str(tmp_path / "home"))
    monkeypatch.setenv("GARMENTKIT_CACHE", str(tmp_path / "cache"))
    return tmp_path


def test_pipeline_runs_every_stage_then_skips_them(isolated):
    overrides = [*TINY, f"output_dir={isolated}", "train.steps=4"]
    lines: list[str] = []
    first = run_pipeline(overrides, report=lines.append, progress=False)
    assert [line.split()[0] for line in lines] == ["synthesize", "train", "evaluate", "register"]
    assert not any(r.skipped for r in first.results.values())
    current = json.loads((isolated / "home/checkpoints/tshirt/current.json").read_text())
    assert Path(current["checkpoint"]) == Path(first.checkpoint).resolve()
    methods = [row["method"] for row in first.results["evaluate"].summary["rows"]]
    assert methods == ["crnet", "template + mean camera", "skinned on true body"]
    lines.clear()
    second = run_pipeline(overrides, report=lines.append, progress=False)
    assert all(r.skipped for r in second.results.values()) and all("skipped" in line for line in lines[:3])


def test_a_misspelt_stage_fails_before_any_stage_runs(isolated):
    lines: list[str] = []
    with pytest.raises(ConfigError, match=r"unknown stage 'evaluat' \(registered: benchmark, evaluate, synthesize, train"):
        run_pipeline([*TINY, f"output_dir={isolated}", "pipeline.stages=[synthesize,evaluat]"], report=lines.append, progress=False)
    assert lines == [] and not (isolated / "synth").exists()


def test_sweep_expands_hydra_sweeps():
    assert sweep(["garment=dress", "train.lr=0.1,0.2"]) == [["garment=dress", "train.lr=0.1"], ["garment=dress", "train.lr=0.2"]]


def test_kill_9_during_training_then_rerun_resumes(isolated):
    command = [sys.executable, "-m", "garmentkit", "pipeline", *TINY, f"output_dir={isolated}", "train.steps=200",
               "train.checkpoint_every=5"]
    run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    checkpoints = isolated / "home/checkpoints/tshirt"
    deadline = time.time() + 300
    while time.time() < deadline and not list(checkpoints.glob("*/*/checkpoint/checkpoint.json")):
        time.sleep(0.5)
    time.sleep(1)
    os.killpg(run.pid, signal.SIGKILL)
    run.communicate()
    (meta,) = checkpoints.glob("*/*/checkpoint/checkpoint.json")
    killed_at = json.loads(meta.read_text())["step"]
    assert 0 < killed_at < 200
    again = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-2000:]
    assert "synthesize  up to date, skipped" in again.stdout
    resumed = int(again.stdout.split("resumed from step ")[1].split(")")[0])
    assert resumed >= killed_at  # nothing done before the kill is lost

"""Typed component registration: specs are checked when registered, a raising plugin is skipped
with one line, stages are listed, and a plugin's stage has its own typed config section and runs
like a built-in one."""

import dataclasses
import pickle
import subprocess
import sys
from pathlib import Path

import pytest
import typer

from garmentkit.cli import app as cli_app
from garmentkit.components import load_garment, load_stage, stage_context
from garmentkit.config import load_config
from garmentkit.config_checks import require
from garmentkit.errors import ConfigError
from garmentkit.pipeline import run_stage
from garmentkit.stages import StageContext, StageResult
from garmentkit.synth.config import SynthConfig
from garmentkit.plugins.hookspecs import ComponentSpec, hookimpl
from garmentkit.plugins.manager import plugin_manager
from garmentkit.plugins.registry import component_entries, garment_entries


def test_a_misspelt_kind_fails_at_registration():
    with pytest.raises(ValueError, match="unknown component kind 'detecter'"):
        ComponentSpec("detecter", "mine", object)
    with pytest.raises(ValueError, match="not callable"):
        ComponentSpec("detector", "mine", 42)
    with pytest.raises(ValueError, match="non-empty word"):
        ComponentSpec("detector", "my detector", object)


class _Broken:
    """A plugin whose hooks raise or register the wrong thing."""

    @hookimpl
    def register_components(self, register):
        register(ComponentSpec("stage", "half", object))
        register(("detector", "old-style", object))  # not a ComponentSpec

    @hookimpl
    def register_garments(self, register):
        raise RuntimeError("garment folder unreadable")


def test_a_raising_plugin_is_skipped_in_one_line_and_the_others_still_work(capsys):
    manager = plugin_manager()
    manager.register(_Broken(), name="broken-test-plugin")
    try:
        garments = garment_entries()
        stages = component_entries("stage")
    finally:
        manager.unregister(name="broken-test-plugin")
    assert {"tshirt", "dress"} <= set(garments)
    assert "synthesize" in stages and "half" not in stages  # nothing of a failing call is kept
    err = capsys.readouterr().err.splitlines()
    assert "warning: plugin 'broken-test-plugin' skipped: register_garments: garment folder unreadable" in err
    assert any("register_components: register_components takes a garmentkit.plugins.hookspecs.ComponentSpec" in line for line in err)


def test_synthesize_is_a_registered_stage():
    entry = component_entries("stage")["synthesize"]
    assert entry.plugin == "garmentkit.builtin" and "synthetic" in entry.spec.description
    assert callable(load_stage("synthesize", stage_context(load_config())).run)


def test_list_stages_and_show_config_commands():
    listed = subprocess.run([sys.executable, "-m", "garmentkit", "list-stages"], capture_output=True, text=True, timeout=120)
    assert listed.returncode == 0, listed.stderr
    assert any(line.split()[:2] == ["synthesize", "garmentkit.builtin"] for line in listed.stdout.splitlines())
    shown = subprocess.run([sys.executable, "-m", "garmentkit", "show-config", "synth=paper"], capture_output=True, text=True, timeout=120)
    assert shown.returncode == 0, shown.stderr
    assert "num_samples: 100000" in shown.stdout and "crouching:" in shown.stdout


@dataclasses.dataclass
class _CountConfig:
    """A plugin stage's own config section."""

    times: int = 2

    def __post_init__(self) -> None:
        require(self.times >= 1, "counter.times", "must be at least 1")


class _CountingStage:
    """Writes its own section's value; a second run finds it and skips."""

    def __init__(self, context: StageContext) -> None:
        self.times, self.folder = context.section.times, Path(context.config.output_dir) / "counter"

    def run(self, bundle) -> StageResult:
        target = self.folder / f"{bundle.name}-{self.times}.txt"
        if target.is_file():
            return StageResult(self.folder, [target], {"times": self.times}, skipped=True)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(bundle.name * self.times)
        return StageResult(self.folder, [target], {"times": self.times})


class _StagePlugin:
    @hookimpl
    def register_components(self, register):
        register(ComponentSpec("stage", "counter", _CountingStage, "counts", config=_CountConfig))


@pytest.fixture
def stage_plugin():
    manager = plugin_manager()
    manager.register(_StagePlugin(), name="counter-test-plugin")
    yield
    manager.unregister(name="counter-test-plugin")


def test_a_stage_config_must_be_a_dataclass_of_a_stage():
    with pytest.raises(ValueError, match="config must be a dataclass"):
        ComponentSpec("detector", "mine", object, config=_CountConfig)
    with pytest.raises(ValueError, match="config must be a dataclass"):
        ComponentSpec("stage", "mine", object, config=dict)


def test_a_plugin_stage_gets_a_typed_config_section_and_runs_like_a_built_in(stage_plugin, tmp_path):
    cfg = load_config(["counter.times=3", f"output_dir={tmp_path}"])
    assert isinstance(cfg.counter, _CountConfig) and cfg.counter.times == 3
    assert isinstance(load_config().synth, SynthConfig)  # the built-in sections stay typed
    with pytest.raises(ConfigError, match="'counter.times': must be at least 1"):
        load_config(["counter.times=0"])
    with pytest.raises(ConfigError, match="unknown config key 'counter.nope'"):
        load_config(["counter.nope=1"])
    context, bundle = stage_context(cfg, progress=False), load_garment("tshirt")
    first, _ = run_stage("counter", context, bundle)
    again, _ = run_stage("counter", context, bundle)
    assert not first.skipped and again.skipped and first.files[0].read_text() == "tshirt" * 3
    assert pickle.loads(pickle.dumps(cfg)) == cfg  # synthesis workers get the config with its plugin sections


def test_a_broken_plugin_command_hook_is_skipped_and_commands_register_once(monkeypatch, capsys):
    class _BadCommands:
        @hookimpl
        def register_commands(self, cli):
            raise RuntimeError("no such decorator")

    manager = plugin_manager()
    manager.register(_BadCommands(), name="bad-commands-plugin")
    app = typer.Typer()
    monkeypatch.setattr(cli_app, "app", app)
    monkeypatch.setattr(cli_app, "_registered", [])
    try:
        cli_app._register_commands()
        cli_app._register_commands()
    finally:
        manager.unregister(name="bad-commands-plugin")
    names = [command.name for command in app.registered_commands]
    assert {"retarget", "run", "list-stages", "pipeline"} <= set(names) and len(names) == len(set(names))
    assert "warning: plugin 'bad-commands-plugin' skipped: register_commands: no such decorator" in capsys.readouterr().err

"""Typed component registration: specs are checked when registered, a raising plugin is skipped
with one line, stages are listed."""

import subprocess
import sys

import pytest

from garmentkit.components import load_stage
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
    assert callable(load_stage("synthesize").run)


def test_list_stages_and_show_config_commands():
    listed = subprocess.run([sys.executable, "-m", "garmentkit", "list-stages"], capture_output=True, text=True, timeout=120)
    assert listed.returncode == 0, listed.stderr
    assert any(line.split()[:2] == ["synthesize", "garmentkit.builtin"] for line in listed.stdout.splitlines())
    shown = subprocess.run([sys.executable, "-m", "garmentkit", "show-config", "synth=paper"], capture_output=True, text=True, timeout=120)
    assert shown.returncode == 0, shown.stderr
    assert "num_samples: 100000" in shown.stdout and "crouching:" in shown.stdout

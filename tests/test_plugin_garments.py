"""Garments from plugins: the example plugin package installed with pip, a plugin that fails to
import, and name clashes with the built-ins (whatever order pluggy keeps the hooks in)."""

import os
import shutil
import subprocess
import sys
import types
from pathlib import Path

import pluggy
import pytest

from garmentkit.paths import BUILTIN_GARMENTS_DIR
from garmentkit.plugins import builtin, hookspecs
from garmentkit.plugins.hookspecs import hookimpl
from garmentkit.plugins.manager import plugin_manager
from garmentkit.plugins.hookspecs import ComponentSpec
from garmentkit.plugins.registry import component_entries, garment_entries

BUILTINS = {"tshirt", "longsleeve", "sleeveless", "dress"}


def list_garments(site: Path, home: Path) -> subprocess.CompletedProcess:
    """``garmentkit list-garments`` in a subprocess that also sees the packages installed in ``site``."""
    env = dict(os.environ, GARMENTKIT_HOME=str(home), PYTHONPATH=os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]))
    env.pop("GARMENTKIT_NO_PLUGINS", None)
    return subprocess.run([sys.executable, "-m", "garmentkit", "list-garments"], capture_output=True, text=True,
                          env=env, timeout=120)


def rows(stdout: str) -> dict[str, list[str]]:
    return {line.split()[0]: line.split() for line in stdout.splitlines()[1:]}


@pytest.mark.slow
def test_pip_installed_example_plugin_adds_its_garment(example_plugin_site, tmp_path):
    site = example_plugin_site
    assert (site / "garmentkit_example_garments/garments/croptop/template.obj").is_file()  # package data installed
    result = list_garments(site, tmp_path / "home")
    assert result.returncode == 0 and result.stderr == "", result.stderr
    listed = rows(result.stdout)
    assert BUILTINS <= set(listed)
    assert listed["croptop"][1] == "top" and listed["croptop"][-1] == "example_garments"


@pytest.mark.parametrize("target, reason", [
    ("no_such_module_xyz.plugin", "No module named 'no_such_module_xyz'"),
    ("raising_plugin", "boom at import"),
])
def test_a_plugin_that_fails_to_import_is_reported_in_one_line_and_skipped(tmp_path, target, reason):
    site = tmp_path / "site"
    dist = site / "broken_plugin-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(f"[garmentkit]\nbroken = {target}\n")
    (site / "raising_plugin.py").write_text("raise RuntimeError('boom at import')\n")
    result = list_garments(site, tmp_path / "home")
    assert result.returncode == 0
    assert result.stderr.splitlines() == [f"warning: plugin 'broken' ({target}) skipped: {reason}"]
    assert BUILTINS <= set(rows(result.stdout))


def test_pluggy_lists_hooks_in_registration_order_and_calls_them_in_reverse():
    """The behaviour garmentkit.plugins.registry works around: ``get_hookimpls()`` is not call order."""
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    for name in ("first", "second"):
        module = types.ModuleType(name)
        module.register_garments = hookimpl(lambda register, name=name: register(name))
        pm.register(module, name=name)
    assert [pm.get_name(impl.plugin) for impl in pm.hook.register_garments.get_hookimpls()] == ["first", "second"]
    called: list[str] = []
    pm.hook.register_garments(register=called.append)
    assert called == ["second", "first"]


@pytest.fixture(params=[{}, {"tryfirst": True}, {"trylast": True}], ids=["plain", "tryfirst", "trylast"])
def clashing_plugin(request, tmp_path):
    """A plugin (registered last) offering its own 'tshirt' bundle and its own 'anny' body model."""
    shutil.copytree(BUILTIN_GARMENTS_DIR / "tshirt", tmp_path / "tshirt")
    module = types.ModuleType("clashing")
    module.register_garments = hookimpl(**request.param)(lambda register: register(tmp_path))
    module.register_components = hookimpl(**request.param)(lambda register: register(ComponentSpec("body_model", "anny", object)))
    pm = plugin_manager()
    pm.register(module, name="clashing")
    yield
    pm.unregister(name="clashing")


def test_builtins_win_name_clashes(clashing_plugin, capsys):
    entry = garment_entries()["tshirt"]
    assert entry.path == BUILTIN_GARMENTS_DIR / "tshirt" and entry.plugin == "garmentkit.builtin"
    assert "warning: garment 'tshirt' from clashing ignored" in capsys.readouterr().err
    assert component_entries("body_model")["anny"].spec.factory is builtin._anny_body_model

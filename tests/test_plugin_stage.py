"""A third party's stage from the CLI: the example plugin, pip-installed, adds ``turntable``, which
is listed with its config keys, configured with ``key=value``, run with ``garmentkit run``, and
skipped when its result is there."""

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import pytest
from PIL import Image


def garmentkit(site: Path, home: Path, *args: str) -> subprocess.CompletedProcess:
    """The CLI in a subprocess that also sees the packages installed in ``site``."""
    env = dict(os.environ, GARMENTKIT_HOME=str(home), PYTHONPATH=os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]))
    env.pop("GARMENTKIT_NO_PLUGINS", None)
    return subprocess.run([sys.executable, "-m", "garmentkit", *args], capture_output=True, text=True, env=env, timeout=600)


@pytest.mark.slow
def test_the_example_plugins_turntable_stage_runs_from_the_cli(example_plugin_site, tmp_path):
    site, home, out = example_plugin_site, tmp_path / "home", tmp_path / "outputs"
    listed = garmentkit(site, home, "list-stages")
    assert listed.returncode == 0 and listed.stderr == "", listed.stderr
    row = next(line.split() for line in listed.stdout.splitlines() if line.startswith("turntable"))
    assert row[1] == "example_garments"
    assert "config: turntable.result, turntable.frames, turntable.size, turntable.seconds" in listed.stdout

    shown = garmentkit(site, home, "show-config", "turntable.frames=4")
    assert shown.returncode == 0 and "turntable:\n  result: ''\n  frames: 4" in shown.stdout, shown.stdout + shown.stderr
    bad = garmentkit(site, home, "run", "turntable", "turntable.frames=1")
    assert bad.returncode != 0 and bad.stderr.strip() == "error: bad value for config key 'turntable.frames': must be in 2..72"

    fitted = garmentkit(site, home, "retarget", "garment=tshirt", "--out", str(tmp_path / "fit"), "--no-refine")
    assert fitted.returncode == 0, fitted.stderr
    args = ("run", "turntable", "garment=tshirt", f"turntable.result={tmp_path / 'fit'}", "turntable.frames=4",
            "turntable.size=128", f"output_dir={out}")
    first = garmentkit(site, home, *args)
    assert first.returncode == 0, first.stderr
    assert first.stdout.startswith("turntable   done in ")
    folder = next((out / "turntable").iterdir())
    strip = cv2.imread(str(folder / "turntable.png"))
    assert strip.shape == (128, 4 * 128, 3)
    assert all((strip[:, i * 128:(i + 1) * 128] < 200).any() for i in range(4))  # a garment in every view
    with Image.open(folder / "turntable.gif") as gif:
        assert gif.n_frames == 4
    assert json.loads((folder / "turntable.json").read_text())["degrees_per_view"] == 90.0

    again = garmentkit(site, home, *args)
    assert again.returncode == 0 and again.stdout.startswith("turntable   up to date, skipped in "), again.stdout
    wrong = garmentkit(site, home, *args[:2], "garment=dress", *args[3:])
    assert wrong.returncode != 0 and "is a fit of 'tshirt', not of garment=dress" in wrong.stderr

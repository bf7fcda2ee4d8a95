"""The garmentkit command line: help, overrides, and one-line errors with exit codes."""

import os
import subprocess
import sys

import pytest

from garmentkit.garment.bundle import GarmentSpec, write_bundle
from garmentkit.garment.derive import bind_garment


def run_cli(*args: str, home=None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if home is not None:
        env["GARMENTKIT_HOME"] = str(home)
    return subprocess.run([sys.executable, "-m", "garmentkit", *args], capture_output=True, text=True, env=env, timeout=300)


def assert_one_line_error(result: subprocess.CompletedProcess, code: int, text: str) -> None:
    assert result.returncode == code, result.stderr
    assert "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and text in lines[0], result.stderr


def test_help_lists_the_commands():
    result = run_cli("--help")
    assert result.returncode == 0
    for command in ("list-garments", "show-garment", "warmup"):
        assert command in result.stdout


def test_unknown_config_key_exits_2(tmp_path):
    assert_one_line_error(run_cli("list-garments", "nosuch.key=1", home=tmp_path), 2, "unknown config key 'nosuch.key'")


def test_bad_config_value_exits_2(tmp_path):
    assert_one_line_error(run_cli("list-garments", "garment_build.ease_m=-3", home=tmp_path), 2, "garment_build.ease_m")


def test_unknown_garment_is_one_line(tmp_path):
    assert_one_line_error(run_cli("show-garment", "nosuchgarment", home=tmp_path), 1, "unknown garment 'nosuchgarment'")


@pytest.fixture()
def user_bundle(tmp_path, body, tights_top_mesh, default_cfg):
    vertices, faces = tights_top_mesh
    binding = bind_garment(vertices, body, 0.012, 8, default_cfg.synth.pose)
    spec = GarmentSpec(name="mytop", kind="top", output_size=len(vertices), segmentation_classes=["upper_clothes"])
    write_bundle(tmp_path / "home" / "garments" / "mytop", spec, vertices, faces, binding)
    return tmp_path / "home"


@pytest.mark.slow
def test_user_garment_is_listed_and_shown(user_bundle, tmp_path):
    listed = run_cli("list-garments", home=user_bundle)
    assert listed.returncode == 0 and "mytop" in listed.stdout
    preview = tmp_path / "preview.png"
    shown = run_cli("show-garment", "mytop", "--out", str(preview), home=user_bundle)
    assert shown.returncode == 0, shown.stderr
    assert "contacts" in shown.stdout and preview.stat().st_size > 10_000


def test_bundle_with_a_missing_file_is_one_line(user_bundle):
    (user_bundle / "garments" / "mytop" / "derived.npz").unlink()
    assert_one_line_error(run_cli("show-garment", "mytop", home=user_bundle), 1, "missing derived data")
    listed = run_cli("list-garments", home=user_bundle)
    assert listed.returncode == 0 and "broken bundle" in listed.stdout

"""Shared fixtures: the body model, a small garment cut from the body's tights, isolated user data,
the example plugin pip-installed into a folder of its own."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import trimesh

from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.components import load_body_model
from garmentkit.config import load_config
from garmentkit.geometry import MeshQuery, nondegenerate

SHARED = Path(__file__).resolve().parents[2] / "shared"
EXAMPLE_PLUGIN = Path(__file__).resolve().parents[1] / "plugins" / "garmentkit-example-garments"


@pytest.fixture(scope="session")
def body() -> BodyModel:
    return load_body_model("anny")


def tights_top(body: BodyModel) -> tuple[np.ndarray, np.ndarray]:
    """A rough short-sleeved top cut from anny's helper tights (test data, not a shipped garment)."""
    vertices, quads, weights = body.helper_mesh("helper-tights")
    bone_part = np.array([PART_NAMES.index(part) for part in body.bone_parts])[weights.argmax(axis=1)]
    upper = [PART_NAMES.index(p) for p in ("torso", "neck", "shoulder_l", "shoulder_r", "upperarm_l", "upperarm_r")]
    keep = np.isin(bone_part, upper)
    tris = nondegenerate(vertices, trimesh.geometry.triangulate_quads(quads))
    tris = tris[keep[tris].all(axis=1)]
    used, inverse = np.unique(tris, return_inverse=True)
    verts = MeshQuery(body.rest_vertices, body.faces).push_outside(vertices[used], 0.006)
    return verts, inverse.reshape(-1, 3)


@pytest.fixture(scope="session")
def default_cfg():
    """The composed default config."""
    return load_config([])


@pytest.fixture(scope="session")
def tights_top_mesh(body) -> tuple[np.ndarray, np.ndarray]:
    return tights_top(body)


@pytest.fixture()
def user_home(tmp_path, monkeypatch) -> Path:
    """GARMENTKIT_HOME pointing at an empty temporary folder."""
    home = tmp_path / "garmentkit-home"
    monkeypatch.setenv("GARMENTKIT_HOME", str(home))
    return home


@pytest.fixture(scope="session")
def example_plugin_site(tmp_path_factory) -> Path:
    """A real (non-editable) pip install of the example plugin package into a target folder that a
    CLI subprocess sees on its ``PYTHONPATH``: the venv shared by other test runs stays untouched."""
    root = tmp_path_factory.mktemp("example-plugin")
    source = shutil.copytree(EXAMPLE_PLUGIN, root / "source", ignore=shutil.ignore_patterns("build", "*.egg-info"))
    site = root / "site"
    install = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                              "--no-index", "--target", str(site), str(source)], capture_output=True, text=True, timeout=300)
    assert install.returncode == 0, install.stderr
    return site

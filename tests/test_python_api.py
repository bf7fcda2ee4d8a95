"""The Python API as users call it: the top-level names work every time, whatever was imported
before; a loaded ``Fitter`` serves many photos; ``Fit.save`` writes what the CLI writes; the
example in ``docs/python.md`` runs as written."""

import importlib
import json
import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import trimesh

import garmentkit
from garmentkit.paths import ASSETS_DIR

ASTRONAUT = ASSETS_DIR / "astronaut.jpg"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "python.md"


def test_no_subpackage_shadows_a_top_level_name():
    """Importing every subpackage binds it as an attribute of ``garmentkit``; none may take an API name."""
    for module in pkgutil.iter_modules(garmentkit.__path__):
        if module.name != "__main__":  # runs the CLI
            importlib.import_module(f"garmentkit.{module.name}")
        assert module.name not in garmentkit.__all__, f"garmentkit.{module.name} hides the API name"
    assert all(callable(getattr(garmentkit, name)) for name in garmentkit.__all__)


@pytest.fixture(scope="module")
def fitter():
    return garmentkit.load("tshirt")


@pytest.mark.slow
def test_a_loaded_fitter_serves_photos_and_one_off_calls_work_twice(fitter):
    import garmentkit.retargeting.refine  # noqa: F401  (the import that used to hide garmentkit.retarget)

    first, second = fitter(ASTRONAUT), fitter(cv2.cvtColor(cv2.imread(str(ASTRONAUT)), cv2.COLOR_BGR2RGB))
    np.testing.assert_allclose(first.vertices, second.vertices, atol=1e-5)  # a path or an array: the same photo
    mesh = first.mesh
    assert isinstance(mesh, trimesh.Trimesh) and mesh.vertices.shape == first.vertices.shape
    # the mesh frame is the camera's OpenGL frame: pixel = (cx + f x, cy - f y) for each vertex
    f, (cx, cy) = first.camera.focal, first.camera.principal
    pixels = np.stack([cx + f * mesh.vertices[:, 0], cy - f * mesh.vertices[:, 1]], axis=1)
    np.testing.assert_allclose(pixels, first.camera.project(first.vertices), atol=1e-6)
    assert first.after["Lc_pct"] < first.before["Lc_pct"] and first.warnings == []
    once, twice = garmentkit.retarget(ASTRONAUT, garment="tshirt"), garmentkit.retarget(ASTRONAUT, garment="tshirt")
    assert isinstance(twice, garmentkit.Fit) and np.abs(once.vertices - first.vertices).max() < 1e-5


@pytest.mark.slow
def test_a_clip_gives_one_smoothed_fit_per_frame_in_order(fitter):
    frame = cv2.cvtColor(cv2.imread(str(ASTRONAUT)), cv2.COLOR_BGR2RGB)
    blank = np.full_like(frame, 255)  # nobody there
    fits = list(fitter.clip([frame, frame, blank, frame]))
    assert len(fits) == 4 and fits[2] is None and all(isinstance(f, garmentkit.Fit) for f in fits[:2] + fits[3:])
    assert fits[1].retargeted.detection.detection_pass == "followed"
    # the same photo twice: the window keeps both where their fits put them (the first frame's full
    # refinement and the second's shorter one, averaged), within 5 % of the photo (13 px of 512 measured)
    shift = np.linalg.norm(fits[0].camera.project(fits[0].vertices) - fits[1].camera.project(fits[1].vertices), axis=1)
    assert np.median(shift) < 0.05 * frame.shape[1]


@pytest.mark.slow
def test_save_writes_what_the_cli_writes(fitter, tmp_path):
    cli = subprocess.run([sys.executable, "-m", "garmentkit", "retarget", str(ASTRONAUT), "garment=tshirt", "--out", str(tmp_path / "cli")],
                         capture_output=True, text=True, timeout=300)
    assert cli.returncode == 0, cli.stderr
    saved = fitter(ASTRONAUT).save(tmp_path / "api")
    assert saved == tmp_path / "api"
    names = sorted(p.name for p in saved.iterdir())
    assert names == sorted(p.name for p in (tmp_path / "cli").iterdir()) and "garment.obj" in names
    a, b = (json.loads((tmp_path / name / "result.json").read_text()) for name in ("cli", "api"))
    for key in ("Lc_pct", "Ld_pct"):
        assert a["measures"]["after"][key] == pytest.approx(b["measures"]["after"][key], abs=1e-3)
    assert a["warnings"] == b["warnings"] and a["measures"]["iterations"] == b["measures"]["iterations"]
    np.testing.assert_allclose(np.asarray(a["camera"]["K"]), np.asarray(b["camera"]["K"]), atol=1e-3)
    mesh_a, mesh_b = (trimesh.load(tmp_path / name / "garment.obj", process=False, force="mesh") for name in ("cli", "api"))
    np.testing.assert_allclose(mesh_a.vertices, mesh_b.vertices, atol=1e-5)  # metres, after refinement in both
    mask_a, mask_b = (cv2.imread(str(tmp_path / name / "mask.png"), cv2.IMREAD_GRAYSCALE) > 127 for name in ("cli", "api"))
    assert (mask_a & mask_b).sum() / (mask_a | mask_b).sum() > 0.99


def python_example() -> str:
    """The first ``python`` code block of docs/python.md."""
    return re.search(r"```python\n(.*?)```", DOCS.read_text(), re.S).group(1)


@pytest.mark.slow
def test_the_documented_example_runs_in_a_fresh_process_after_a_subpackage_import(tmp_path):
    # and fitting imports no torch._dynamo (torch.optim's first use: ~2 s of a fresh process)
    script = "import garmentkit.retargeting.refine\n" + python_example() + "import sys\nassert 'torch._dynamo' not in sys.modules\n"
    env = dict(os.environ, GARMENTKIT_HOME=str(tmp_path / "home"))
    result = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=300, env=env)
    assert result.returncode == 0, result.stderr
    folder = tmp_path / "outputs" / "python-example"
    assert (folder / "garment.obj").is_file() and (folder / "result.json").is_file()
    assert "trimesh.Trimesh(vertices.shape=" in result.stdout and "'overlay.png'" in result.stdout

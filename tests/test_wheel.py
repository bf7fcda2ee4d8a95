"""The real wheel: built from the working tree, installed into a folder of its own and run from outside
the checkout, so it must carry its config tree, built-in garments and assets (dependencies still come
from the venv).

The wheel is built from a copy of the working tree: an in-tree build would leave ``build/`` and a
rewritten ``garmentkit.egg-info`` in the checkout, and a stale ``build/lib`` would put files that no
longer exist into the wheel.
"""

import os
import shutil
import subprocess
import sys
import zipfile
from collections.abc import Callable
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BUILTINS = ("tshirt", "longsleeve", "sleeveless", "dress")
#: Where the wheel puts what lives outside ``garmentkit/`` in the repository (see pyproject.toml).
PACKAGED_AS = {"conf": "garmentkit/conf", "garments": "garmentkit/builtin_garments", "garmentkit": "garmentkit"}
#: Working-tree contents that are not source: environments, outputs, caches, build leftovers.
NOT_SOURCE = shutil.ignore_patterns(".git", ".venv", "outputs", "multirun", "runs", "build", "dist", "*.egg-info",
                                    "__pycache__", ".pytest_cache", ".ruff_cache")

Run = Callable[..., subprocess.CompletedProcess]


def pip(*args: str) -> None:
    """Run the venv's pip offline-friendly (no build isolation: the venv's setuptools builds)."""
    subprocess.run([sys.executable, "-m", "pip", "--disable-pip-version-check", "-q", *args], check=True,
                   capture_output=True, text=True, timeout=300)


def shipped_files(source: Path) -> set[str]:
    """Wheel entries expected for ``source``: every non-hidden file of conf/, garments/ and garmentkit/."""
    expected = set()
    for top, packaged in PACKAGED_AS.items():
        for path in (source / top).rglob("*"):
            relative = path.relative_to(source / top)
            if path.is_file() and not any(part.startswith(".") for part in relative.parts):
                expected.add(f"{packaged}/{relative.as_posix()}")
    return expected


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> Path:
    """A copy of the working tree (what the wheel is built from)."""
    copy = tmp_path_factory.mktemp("wheel-source") / "garmentkit"
    shutil.copytree(REPO, copy, ignore=NOT_SOURCE)
    return copy


@pytest.fixture(scope="module")
def wheel(source, tmp_path_factory) -> Path:
    """The garmentkit wheel built from ``source``."""
    dist = tmp_path_factory.mktemp("wheel-dist")
    pip("wheel", "--no-deps", "--no-build-isolation", "-w", str(dist), str(source))
    return next(dist.glob("garmentkit-*.whl"))


@pytest.fixture(scope="module")
def wheel_site(wheel, tmp_path_factory) -> Path:
    """A folder holding only the installed wheel."""
    site = tmp_path_factory.mktemp("wheel-install") / "site"
    pip("install", "--no-deps", "--target", str(site), str(wheel))
    return site


@pytest.fixture(scope="module")
def wheel_python(wheel_site, tmp_path_factory) -> Run:
    """``run(*args)``: the venv's python with the installed wheel first on its path, run in an empty
    folder outside the checkout with empty user data. The venv's editable-install hook comes after
    PYTHONPATH on the import path, so it cannot shadow the wheel (the import test checks it)."""
    cwd = tmp_path_factory.mktemp("wheel-cwd")
    env = {**os.environ, "PYTHONPATH": str(wheel_site), "GARMENTKIT_HOME": str(cwd / "home")}

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, *args], check=False, cwd=cwd, env=env, capture_output=True, text=True,
                              timeout=300)

    return run


@pytest.fixture(scope="module")
def installed_wheel(wheel_python) -> Run:
    """``run(*args)``: ``python -m garmentkit *args`` from the installed wheel (see ``wheel_python``)."""
    return lambda *args: wheel_python("-m", "garmentkit", *args)


@pytest.mark.slow
def test_wheel_ships_config_garments_and_assets(source, wheel):
    entries = set(zipfile.ZipFile(wheel).namelist())
    assert {"garmentkit/conf/config.yaml", "garmentkit/builtin_garments/tshirt/garment.yaml"} <= entries
    missing = shipped_files(source) - entries
    assert not missing, f"not in the wheel (a subpackage missing from pyproject's packages?): {sorted(missing)}"


@pytest.mark.slow
def test_installed_wheel_is_what_runs(wheel_python, wheel_site):
    result = wheel_python("-c", "import garmentkit.paths as p; print(p.__file__, p.CONF_DIR, p.BUILTIN_GARMENTS_DIR)")
    assert result.returncode == 0, result.stderr
    module, conf, garments = map(Path, result.stdout.split())
    assert module == wheel_site.resolve() / "garmentkit" / "paths.py"
    assert conf == wheel_site.resolve() / "garmentkit" / "conf" and (conf / "config.yaml").is_file()
    assert garments == wheel_site.resolve() / "garmentkit" / "builtin_garments"


@pytest.mark.slow
def test_installed_wheel_lists_builtin_garments(installed_wheel):
    result = installed_wheel("list-garments")
    assert result.returncode == 0, result.stderr
    listed = {line.split()[0] for line in result.stdout.splitlines()[1:] if line.strip()}
    assert set(BUILTINS) <= listed


@pytest.mark.slow
def test_installed_wheel_shows_a_garment(installed_wheel, wheel_site):
    result = installed_wheel("show-garment", "tshirt")
    assert result.returncode == 0, result.stderr
    bundle = next(line.split(maxsplit=1)[1] for line in result.stdout.splitlines() if line.startswith("bundle"))
    assert Path(bundle) == wheel_site.resolve() / "garmentkit" / "builtin_garments" / "tshirt"


@pytest.mark.slow
def test_installed_wheel_retargets_the_embedded_photo(installed_wheel, wheel_site, tmp_path):
    """The shipped checkpoint and the default photo come from the wheel: no checkout, no user data."""
    out = tmp_path / "fit"
    result = installed_wheel("retarget", "--no-refine", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert str(wheel_site) in result.stdout  # the checkpoint line names the installed bundle's checkpoint
    for name in ("overlay.png", "garment.glb", "garment.obj", "camera.json", "mask.png", "result.json"):
        assert (out / name).is_file(), name

"""Newton and Warp (the benchmark's physics truth) are the ``benchmark`` extra: without them garmentkit
imports and runs, and making physics truth says in one line which extra to install."""

import subprocess
import sys

import numpy as np
import pytest

from garmentkit.benchmark.cloth import drape
from garmentkit.benchmark.config import ClothConfig
from garmentkit.cli import app as cli_app
from garmentkit.errors import GarmentkitError

MESSAGE = "the physics benchmark needs the 'benchmark' extra: pip install 'garmentkit[benchmark]'"


def _drape_a_triangle():
    triangle = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    faces = np.array([[0, 1, 2]])
    return drape(triangle, triangle, faces, triangle - [0.0, 0.0, 1.0], faces, ClothConfig())


@pytest.mark.parametrize("package", ["newton", "warp"])
def test_physics_without_the_extra_is_one_line_naming_it(monkeypatch, package):
    monkeypatch.setitem(sys.modules, package, None)  # `import newton` / `import warp` now raises ImportError
    with pytest.raises(GarmentkitError) as raised:
        _drape_a_triangle()
    assert str(raised.value) == MESSAGE
    assert isinstance(raised.value.__cause__, ImportError)  # GARMENTKIT_DEBUG=1 still shows which import


def test_the_cli_prints_it_as_one_error_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "newton", None)
    monkeypatch.delenv("GARMENTKIT_DEBUG", raising=False)
    monkeypatch.setattr(cli_app, "_register_commands", lambda: None)
    monkeypatch.setattr(cli_app, "app", _drape_a_triangle)  # a command that makes physics truth
    with pytest.raises(SystemExit) as exited:
        cli_app.main()
    assert exited.value.code == 1
    assert capsys.readouterr().err.splitlines() == [f"error: {MESSAGE}"]


def test_newton_and_warp_are_imported_only_to_simulate():
    code = ("import sys, garmentkit.benchmark.cloth, garmentkit.benchmark.dataset, garmentkit.cli.benchmark; "
            "print(sorted(m for m in ('newton', 'warp') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"

"""The measurement scripts stay alive: every ``scripts/*.py`` answers ``--help`` (exit code 0) with
its purpose, the first line of its docstring, as the argparse description. Nothing else runs them,
yet the README and docs cite them."""

import ast
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((ROOT / "scripts").glob("*.py"))  # scripts/setup.sh is a shell script: not here

pytestmark = pytest.mark.slow  # several scripts import torch (the config, the components) before they parse


def _squeeze(text: str) -> str:
    """``text`` without whitespace: argparse rewraps a description (and may break it at hyphens)."""
    return "".join(text.split())


def _help(script: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(script), "--help"], cwd=ROOT, capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def helps() -> dict[str, subprocess.CompletedProcess]:
    """``--help`` of every script, two at a time (the import of torch dominates each run)."""
    with ThreadPoolExecutor(2) as pool:
        return dict(zip((s.name for s in SCRIPTS), pool.map(_help, SCRIPTS)))


def test_there_are_scripts():
    assert len(SCRIPTS) >= 10 and all(s.suffix == ".py" for s in SCRIPTS)


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda s: s.name)
def test_a_script_answers_help_with_its_purpose(script, helps):
    done = helps[script.name]
    assert done.returncode == 0, f"{script.name} --help failed:\n{done.stderr[-3000:]}"
    doc = ast.get_docstring(ast.parse(script.read_text()))
    assert doc, f"{script.name} has no module docstring"
    purpose = doc.splitlines()[0]
    assert _squeeze(purpose) in _squeeze(done.stdout), f"{script.name} --help does not describe it: {purpose!r}\n{done.stdout}"
    assert "usage:" in done.stdout

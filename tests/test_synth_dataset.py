"""The synthetic data set on disk: shard selection, config hashing, resume after a kill, bad input."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from garmentkit.config import load_config
from garmentkit.errors import ConfigError, InputError
from garmentkit.components import load_garment
from garmentkit.paths import BUILTIN_GARMENTS_DIR
from garmentkit.synth.dataset_plan import parse_shards, plan
from garmentkit.synth.shard_files import load_shard, MANIFEST_FILE, prepare_folder, shard_path

GARMENT = "sleeveless"  # the smallest built-in


@pytest.fixture(scope="module")
def bundle():
    if not (BUILTIN_GARMENTS_DIR / GARMENT / "garment.yaml").is_file():
        pytest.skip(f"built-in garment {GARMENT} is not in garments/")
    return load_garment(GARMENT)


def test_shard_selection():
    assert parse_shards("all", 4) == [0, 1, 2, 3]
    assert parse_shards("2", 4) == [2]
    assert parse_shards("0-1, 3", 5) == [0, 1, 3]
    for bad in ("5", "3-1", "x", "1-9"):
        with pytest.raises(ConfigError, match="synth.shards"):
            parse_shards(bad, 5)


def test_folder_is_named_by_what_changes_samples(bundle, tmp_path):
    base = plan(load_config([f"output_dir={tmp_path}"]), bundle)
    same = plan(load_config([f"output_dir={tmp_path}", "synth.num_samples=50000", "synth.workers=7", "synth.shards=3"]), bundle)
    other = plan(load_config([f"output_dir={tmp_path}", "synth.camera.roll=[-5,0,5]"]), bundle)
    assert base.folder == same.folder and base.folder != other.folder
    assert base.folder.parent == tmp_path / "synth" / GARMENT
    assert same.shard_sizes[-1] == 50000 - 100 * (len(same.shard_sizes) - 1) and same.selected == [3]


def test_a_folder_holding_another_config_is_refused(bundle, tmp_path):
    p = plan(load_config([f"output_dir={tmp_path}"]), bundle)
    prepare_folder(p)
    (p.folder / "config.json").write_text(json.dumps({**p.key, "seed": 99}))
    with pytest.raises(InputError, match="does not match this config"):
        prepare_folder(p)


def _cli(*args: str, home) -> subprocess.Popen:
    env = {**os.environ, "GARMENTKIT_HOME": str(home)}
    return subprocess.Popen([sys.executable, "-m", "garmentkit", *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
def test_a_killed_run_resumes_to_exactly_the_requested_count(bundle, tmp_path, user_home):
    args = ("synthesize", f"garment={GARMENT}", f"output_dir={tmp_path}", "synth.num_samples=9",
            "synth.samples_per_shard=2", "synth.workers=1")
    folder = plan(load_config(list(args[1:])), bundle).folder
    run = _cli(*args, home=user_home)
    deadline = time.time() + 300
    while not shard_path(folder, 0).exists() and run.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    assert shard_path(folder, 0).exists(), run.communicate()[1]
    run.send_signal(signal.SIGKILL)
    run.wait()
    assert not all(shard_path(folder, i).exists() for i in range(5))  # killed midway
    again = _cli(*args, home=user_home)
    out, err = again.communicate(timeout=600)
    assert again.returncode == 0, err
    assert "9 of 9 samples" in out
    manifest = json.loads((folder / MANIFEST_FILE).read_text())
    assert manifest["finished_samples"] == 9 and manifest["missing_shards"] == []
    shards = sorted(folder.glob("shard-*.npz"))
    assert [p.name for p in shards] == manifest["shard_files"]
    indices = np.concatenate([load_shard(p)["sample_index"] for p in shards])
    assert sorted(indices.tolist()) == list(range(9))
    assert [len(load_shard(p)["delta"]) for p in shards] == [2, 2, 2, 2, 1]


@pytest.mark.slow
@pytest.mark.parametrize("override, message", [
    ("synth.num_samples=-5", "synth.num_samples"),
    ("synth.resolution=0", "synth.resolution"),
    ("synth.samples_per_shard=0", "synth.samples_per_shard"),
    ("garment=no_such_garment", "unknown garment 'no_such_garment'"),
])
def test_bad_values_fail_in_one_line(override, message, tmp_path, user_home):
    run = _cli("synthesize", override, f"output_dir={tmp_path}", home=user_home)
    _, err = run.communicate(timeout=120)
    assert run.returncode != 0
    assert err.strip().startswith("error:") and message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not list(tmp_path.rglob("shard-*"))


@pytest.mark.slow
def test_an_unwritable_output_folder_fails_in_one_line(bundle, tmp_path, user_home):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    run = _cli("synthesize", f"garment={GARMENT}", f"output_dir={blocker / 'out'}", home=user_home)
    _, err = run.communicate(timeout=120)
    assert run.returncode != 0 and err.strip().startswith("error:") and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not list(tmp_path.rglob("shard-*"))

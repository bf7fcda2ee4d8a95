"""The read-only data-set API: opening shard folders, splits, the torch Dataset and its input cache."""

from functools import partial
import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from garmentkit import body2d
from garmentkit.camera import to_pixels
from garmentkit.components import load_body_model, load_garment
from garmentkit.config import load_config
from garmentkit.data import ShardSet, SyntheticDataset, cache_file
from garmentkit.data import torch_dataset
from garmentkit.errors import InputError
from garmentkit.synth.dataset import synthesize
from garmentkit.synth.shard_files import load_shard, MANIFEST_FILE, shard_path

RESOLUTION = 64


@pytest.fixture(scope="module")
def bundle():
    return load_garment("tshirt")


@pytest.fixture(scope="module")
def folder(tmp_path_factory, bundle) -> Path:
    """A finished data set: 6 samples in 2 shards at 64 px."""
    tmp = tmp_path_factory.mktemp("synth")
    cfg = load_config(["garment=tshirt", "synth.num_samples=6", "synth.samples_per_shard=3", "synth.workers=1",
                       f"synth.resolution={RESOLUTION}", f"synth.dir={tmp}"])
    path, _, _ = synthesize(cfg, bundle, partial(load_body_model, cfg.body.model), progress=False)
    return path


@pytest.fixture(scope="module")
def shards(folder, bundle) -> ShardSet:
    return ShardSet.open(folder, bundle)


@pytest.fixture()
def copy(folder, tmp_path) -> Path:
    """A copy of the data set to break."""
    return Path(shutil.copytree(folder, tmp_path / "copy" / folder.name))


def snapshot(path: Path) -> dict:
    return {p.name: (p.stat().st_mtime_ns, p.stat().st_size) for p in [path, *path.iterdir()]}


def one_line_error(folder: Path, bundle=None) -> str:
    with pytest.raises(InputError) as caught:
        ShardSet.open(folder, bundle)
    message = str(caught.value)
    assert "\n" not in message
    return message


def edit_manifest(folder: Path, **changes) -> None:
    path = folder / MANIFEST_FILE
    path.write_text(json.dumps({**json.loads(path.read_text()), **changes}))


def test_open_reads_the_set_and_changes_nothing(folder, bundle, tmp_path):
    before = snapshot(folder)
    shards = ShardSet.open(folder, bundle)
    dataset = SyntheticDataset(shards, inputs="encode")
    for i in range(len(dataset)):
        dataset[i]
    shards.split(1)
    assert snapshot(folder) == before
    assert (len(shards), shards.garment, shards.resolution, shards.config_hash) == (6, "tshirt", RESOLUTION, folder.name)
    assert shards.vertex_count == len(bundle.vertices)
    assert shards.shard_files == (shard_path(folder, 0), shard_path(folder, 1))
    stored = load_shard(shard_path(folder, 1))
    sample = shards.sample(4)
    assert sample.keys() == stored.keys()
    for name, value in sample.items():
        assert value.dtype == stored[name].dtype and np.array_equal(value, stored[name][1]), name


def test_missing_or_foreign_folders_are_one_line_errors(copy, bundle, tmp_path):
    assert "no synthetic data set at" in one_line_error(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    assert "has no manifest.json" in one_line_error(tmp_path / "empty")
    (copy / MANIFEST_FILE).write_text("{not json")
    assert f"cannot read {copy / MANIFEST_FILE}" in one_line_error(copy)


def test_a_set_without_finished_shards_says_how_to_make_it(copy):
    edit_manifest(copy, missing_shards=[0, 1])
    message = one_line_error(copy)
    assert f"no finished shards in {copy}" in message and "garmentkit synthesize garment=tshirt" in message


def test_another_garment_or_vertex_count_names_both(copy, bundle):
    other = replace(bundle, spec=replace(bundle.spec, name="dress"))
    message = one_line_error(copy, other)
    assert "'tshirt'" in message and "'dress'" in message
    fewer = replace(bundle, vertices=bundle.vertices[:-1])
    message = one_line_error(copy, fewer)
    assert str(len(bundle.vertices)) in message and str(len(bundle.vertices) - 1) in message


@pytest.mark.parametrize("damage", ["truncate", "garbage", "delete"])
def test_a_broken_shard_is_an_error_naming_it(copy, damage):
    path = shard_path(copy, 1)
    data = path.read_bytes()
    if damage == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        path.write_bytes(b"x" * len(data))
    else:
        path.unlink()
    assert str(path) in one_line_error(copy)


def test_shards_the_manifest_lists_as_missing_are_left_out(copy):
    shard_path(copy, 0).unlink()
    edit_manifest(copy, missing_shards=[0])
    shards = ShardSet.open(copy)
    assert shards.shard_files == (shard_path(copy, 1),) and len(shards) == 3
    assert [int(shards.sample(i)["sample_index"]) for i in range(3)] == [3, 4, 5]


def test_split_holds_out_the_last_shards(shards):
    train, val = shards.split(1)
    indices = [{int(s.sample(i)["sample_index"]) for i in range(len(s))} for s in (train, val)]
    assert indices == [{0, 1, 2}, {3, 4, 5}]
    assert train.shard_files == shards.split(1)[0].shard_files
    assert len(shards.split(0)[1]) == 0
    with pytest.raises(InputError, match="cannot hold out 2 of the 2"):
        shards.split(2)


def test_items_have_the_documented_shapes(shards):
    item = SyntheticDataset(shards, resolution=32, boundary_count=100, inputs="encode")[0]
    m, k, r = shards.vertex_count, len(body2d.KEYPOINT_NAMES), shards.sample(0)["anchor_uv"].shape[0]
    expected = {"input": ((body2d.CHANNELS, 32, 32), torch.float32), "delta": ((m, 3), torch.float32),
                "camera": ((6,), torch.float32), "keypoints_uv": ((k, 2), torch.float32),
                "visibility": ((k,), torch.float32), "garment_uv": ((m, 2), torch.float32),
                "garment_visible": ((m,), torch.bool), "boundary": ((100, 2), torch.float32),
                "boundary_valid": ((100,), torch.bool), "anchor_uv": ((r, 2), torch.float32),
                "region_uv": ((r, 2), torch.float32), "index": ((), torch.int64)}
    assert {name: (tuple(v.shape), v.dtype) for name, v in item.items()} == expected


@pytest.mark.parametrize("resolution", [RESOLUTION, 32])
def test_input_is_the_encoding_of_the_stored_body(shards, folder, resolution):
    stored = load_shard(shard_path(folder, 0))
    item = SyntheticDataset(shards, resolution, inputs="encode")[2]
    body = body2d.Body2D(stored["keypoints"][2], stored["visibility"][2], RESOLUTION, stored["person_mask"][2])
    assert np.array_equal(item["input"].numpy(), body2d.encode(body, resolution))


def test_keypoints_uv_map_back_to_the_stored_pixels(shards):
    item = SyntheticDataset(shards, inputs="encode")[3]
    assert torch.allclose(to_pixels(item["keypoints_uv"], RESOLUTION), torch.from_numpy(shards.sample(3)["keypoints"]), atol=1e-4)


def test_boundary_points_lie_on_the_mask_boundary(shards):
    for i in range(len(shards)):
        item = SyntheticDataset(shards, inputs="encode")[i]
        mask = shards.sample(i)["garment_mask"]
        padded = np.pad(mask, 1)
        inner = padded[2:, 1:-1] & padded[:-2, 1:-1] & padded[1:-1, 2:] & padded[1:-1, :-2]
        edge = np.argwhere(mask & ~inner)[:, ::-1] + 0.5  # (x, y) centres of boundary pixels
        valid = item["boundary_valid"]
        points = to_pixels(item["boundary"][valid], RESOLUTION).numpy()
        assert valid[:len(points)].all() and len(points) >= min(256, len(edge)) > 0  # contours may revisit pixels
        nearest = np.linalg.norm(points[:, None] - edge[None], axis=-1).min(axis=1)
        assert nearest.max() <= 1.0


def test_an_empty_garment_mask_gives_only_padding(folder, monkeypatch):
    shards = ShardSet.open(folder)
    read = shards.sample
    monkeypatch.setattr(shards, "sample", lambda i: {**read(i), "garment_mask": np.zeros((RESOLUTION, RESOLUTION), bool)})
    item = SyntheticDataset(shards, boundary_count=16, inputs="encode")[0]
    assert item["boundary"].shape == (16, 2) and not item["boundary_valid"].any() and not item["boundary"].any()


@pytest.mark.parametrize("inputs", ["encode", "cache"])
def test_workers_give_the_same_batches(shards, tmp_path, inputs):
    dataset = SyntheticDataset(shards, inputs=inputs, cache_folder=tmp_path)
    batches = [list(DataLoader(dataset, batch_size=4, num_workers=workers)) for workers in (0, 2)]
    for one, two in zip(*batches, strict=True):
        assert one.keys() == two.keys() and all(torch.equal(one[k], two[k]) for k in one)


def test_the_cache_is_made_once_and_matches_the_encoding(shards, tmp_path, monkeypatch):
    first = SyntheticDataset(shards, inputs="cache", cache_folder=tmp_path)
    made = first.cache.stat()
    assert first.cache == cache_file(shards, RESOLUTION, tmp_path) and list(tmp_path.iterdir()) == [first.cache]
    encoded = SyntheticDataset(shards, inputs="encode")
    for i in range(len(shards)):
        assert torch.allclose(first[i]["input"], encoded[i]["input"], atol=0.5 / 255 + 1e-6)

    def no_encoding(*args):
        raise AssertionError("encoded again")

    monkeypatch.setattr(torch_dataset, "encode_sample", no_encoding)
    again = SyntheticDataset(shards, inputs="auto", cache_folder=tmp_path)
    again[0]
    assert again.cache == first.cache and again.cache.stat().st_mtime_ns == made.st_mtime_ns
    monkeypatch.undo()
    smaller = SyntheticDataset(shards, resolution=32, cache_folder=tmp_path)
    train = SyntheticDataset(shards.split(1)[0], cache_folder=tmp_path)
    assert len({first.cache, smaller.cache, train.cache}) == 3 and len(list(tmp_path.iterdir())) == 3
    monkeypatch.setattr(torch_dataset, "CACHE_LIMIT_BYTES", 0)
    assert SyntheticDataset(shards, cache_folder=tmp_path).cache is None


def test_the_default_cache_folder_is_the_user_cache(shards, tmp_path, monkeypatch):
    monkeypatch.setenv("GARMENTKIT_CACHE", str(tmp_path))
    assert SyntheticDataset(shards).cache.parent == tmp_path / "inputs"

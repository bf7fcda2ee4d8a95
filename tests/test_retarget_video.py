"""``garmentkit retarget CLIP.mp4``: the temporal stability metric (paper Eq. 9) on hand-made
sequences, one short clip end to end (6 frames, about 15-25 s on the shared 2-core CPU), and bad
clips refused in one line with nothing written."""

import json
import math
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from garmentkit.metrics import temporal_stability
from garmentkit.retargeting.video import count_frames, stability

DANCE = Path(__file__).resolve().parents[2] / "shared" / "realdata-train" / "video" / "musepose_dance.mp4"
CLIP_FRAMES = 6


def _line(start: np.ndarray, step: np.ndarray, frames: int) -> torch.Tensor:
    """(frames, M, 3) vertices moving on straight lines at constant speed (``step`` per frame)."""
    return torch.from_numpy(np.stack([start + t * step for t in range(frames)]))


def test_linear_motion_is_exactly_one_and_jitter_is_more():
    rng = np.random.default_rng(0)
    start, step = rng.normal(size=(50, 3)), rng.normal(size=(50, 3)) * 0.01
    linear = _line(start, step, 6)
    assert torch.allclose(temporal_stability(linear), torch.ones(4, dtype=torch.float64), atol=1e-9)
    accelerating = torch.from_numpy(np.stack([start + t * t * step for t in range(6)]))
    assert torch.allclose(temporal_stability(accelerating), torch.ones(4, dtype=torch.float64), atol=1e-9)
    jitter = linear + torch.from_numpy(rng.normal(size=linear.shape) * 0.01)
    assert (temporal_stability(jitter) > 1.05).all()


def test_a_vertex_that_turns_back_counts_more():
    # t-1 -> t -> t+1 = 0 -> 1 -> 2 (ratio 1) and 0 -> 1 -> 0.5 (ratio (0.5 + 1) / 0.5 = 3): mean 2
    sequence = torch.tensor([[[0.0, 0, 0], [0.0, 0, 0]], [[1.0, 0, 0], [1.0, 0, 0]], [[2.0, 0, 0], [0.5, 0, 0]]])
    assert temporal_stability(sequence).tolist() == pytest.approx([2.0])


def test_vertices_that_did_not_move_are_left_out():
    still = torch.zeros(5, 1, 3, dtype=torch.float64)
    moving = _line(np.zeros((1, 3)), np.array([[0.01, 0.0, 0.0]]), 5)
    values = temporal_stability(torch.cat([still, moving], dim=1))
    assert torch.allclose(values, torch.ones(3, dtype=torch.float64))  # the still vertex is not a 0/0 = NaN, nor counted
    assert torch.isnan(temporal_stability(still)).all()  # nothing moved: undefined


def test_stability_of_a_video_restarts_after_a_skipped_frame():
    rng = np.random.default_rng(1)
    start, step = rng.normal(size=(20, 3)), rng.normal(size=(20, 3)) * 0.01
    frames = {t: start + t * step for t in (0, 1, 2, 3, 5, 6)}  # frame 4 skipped
    frames[6] = frames[6] + 0.5  # a jump across the gap must not count
    result = stability(frames)
    assert [entry["frame"] for entry in result["per_frame"]] == [1, 2]
    assert result["mean"] == pytest.approx(1.0)
    assert stability({0: start, 1: start + step})["mean"] is None  # under 3 consecutive frames


def _retarget(clip: Path, out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "garmentkit", "retarget", str(clip), "garment=tshirt", "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=600)


def _assert_one_line_error(result: subprocess.CompletedProcess, text: str, out: Path) -> None:
    assert result.returncode != 0 and "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and text in lines[0], result.stderr
    assert not out.exists() and not any(p.name.startswith(f".{out.name}") for p in out.parent.iterdir())


def _write_clip(path: Path, frames: list[np.ndarray], fps: float = 24.0) -> Path:
    height, width = frames[0].shape[:2] if frames else (64, 64)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (width, height))
    for frame in frames:
        writer.write(frame)
    writer.release()
    return path


def _dance_frames(count: int) -> list[np.ndarray]:
    """The first ``count`` frames of the dance clip at half size (540 x 960), BGR."""
    capture = cv2.VideoCapture(str(DANCE))
    frames = [cv2.resize(capture.read()[1], (540, 960), interpolation=cv2.INTER_AREA) for _ in range(count)]
    capture.release()
    return frames


def _needs_a_checkpoint() -> None:
    from garmentkit.components import load_garment
    from garmentkit.train.checkpoint import find_checkpoint

    if find_checkpoint(load_garment("tshirt")) is None:
        pytest.skip("no trained tshirt checkpoint (garmentkit pipeline garment=tshirt)")


def _retarget_dance(tmp_path: Path, *extra: str) -> tuple[subprocess.CompletedProcess, Path]:
    """``retarget`` of the dance clip's first ``CLIP_FRAMES`` frames into ``tmp_path/out`` (skips without the
    clip or a checkpoint); the process, after asserting it succeeded, and the result folder."""
    if not DANCE.is_file():
        pytest.skip(f"{DANCE} is not beside the checkout")
    _needs_a_checkpoint()
    out = tmp_path / "out"
    result = _retarget(_write_clip(tmp_path / "dance.mp4", _dance_frames(CLIP_FRAMES)), out, *extra)
    assert result.returncode == 0, result.stderr
    return result, out


@pytest.mark.slow
def test_a_short_clip_is_retargeted_frame_by_frame(tmp_path):
    result, out = _retarget_dance(tmp_path)
    assert "frames/s" in result.stdout and "stability" in result.stdout
    assert count_frames(out / "overlay.mp4") == CLIP_FRAMES
    meshes = sorted((out / "frames").glob("*.obj"))
    assert [m.name for m in meshes] == [f"{k:05d}.obj" for k in range(CLIP_FRAMES)]
    assert all(sum(line.startswith("v ") for line in m.read_text().splitlines()) == 5038 for m in meshes)
    cameras = json.loads((out / "cameras.json").read_text())["frames"]
    assert len(cameras) == CLIP_FRAMES and all(c["camera"]["focal_px_per_m"] > 0 for c in cameras)
    summary = json.loads((out / "video.json").read_text())
    assert summary["frames"] == summary["retargeted"] == CLIP_FRAMES and summary["skipped"] == []
    assert summary["refined"] and not any(r["warm_start"] for r in summary["per_frame"])  # each frame afresh (video.warm_start)
    for kind in ("canonical", "camera"):
        mean = summary["temporal_stability"][kind]["mean"]
        assert math.isfinite(mean) and mean >= 1.0
    assert summary["frames_per_second"] > 0
    assert summary["max_frames"] == 0  # the whole clip by default


@pytest.mark.slow
def test_a_long_clip_keeps_a_strided_viewer_and_the_same_person(tmp_path):
    _, out = _retarget_dance(tmp_path, "video.viewer_frames=3", "video.smooth_sigma=0")
    assert (out / "viewer.html").read_text().count('"poses":') == 3  # every 2nd of the 6 frames (each frame's data has one)
    summary = json.loads((out / "video.json").read_text())
    assert [r["detection_pass"] for r in summary["per_frame"]][1:] == ["followed"] * (CLIP_FRAMES - 1)


def test_a_text_file_named_mp4_is_refused(tmp_path):
    clip = tmp_path / "notes.mp4"
    clip.write_text("not a video\n")
    _assert_one_line_error(_retarget(clip, tmp_path / "out"), "not a readable video", tmp_path / "out")


def test_a_video_without_frames_is_refused(tmp_path):
    clip = _write_clip(tmp_path / "empty.mp4", [])
    _assert_one_line_error(_retarget(clip, tmp_path / "out"), "empty.mp4", tmp_path / "out")


@pytest.mark.slow
def test_a_clip_where_nobody_is_seen_is_refused(tmp_path):
    _needs_a_checkpoint()
    clip = _write_clip(tmp_path / "wall.mp4", [np.full((240, 320, 3), 200, np.uint8)] * 3)
    _assert_one_line_error(_retarget(clip, tmp_path / "out"), "no person found in any of the 3 frames", tmp_path / "out")

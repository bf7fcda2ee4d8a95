"""``garmentkit detect``: outputs on a photo, and one clear error line for bad input."""

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

REALDATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
pytestmark = pytest.mark.slow


def _detect(*args: str, home: Path) -> subprocess.CompletedProcess:
    env = os.environ | {"GARMENTKIT_HOME": str(home), "GARMENTKIT_NO_PLUGINS": "1"}
    return subprocess.run([sys.executable, "-m", "garmentkit", "detect", *args], capture_output=True, text=True, env=env, timeout=120)


@pytest.mark.skipif(not (REALDATA / "female-4-sport_0.jpg").is_file(), reason="real photos absent")
def test_detect_writes_diagnostic_and_json(tmp_path):
    run = _detect(str(REALDATA / "female-4-sport_0.jpg"), "garment=tshirt", "--out", str(tmp_path), home=tmp_path / "home")
    assert run.returncode == 0, run.stderr
    assert "people seen  1" in run.stdout
    report = json.loads((tmp_path / "female-4-sport_0.detect.json").read_text())
    assert report["people_count"] == 1 and report["garment"] == "tshirt"
    assert report["clothing"]["classes"] == ["upper_clothes"]
    assert report["mask_areas"]["clothing_inside_person"] > 0.95
    x0, y0, x1, y1 = report["crop"]["box"]
    nose = report["keypoints"]["nose"]
    assert x0 < nose["x"] < x1 and y0 < nose["y"] < y1
    assert abs((nose["x"] - x0) * report["crop"]["scale"] - nose["crop_x"]) < 1e-3
    assert len(report["boundary"]) == report["boundary_points"] > 100
    picture = cv2.imread(str(tmp_path / "female-4-sport_0.detect.png"))
    assert picture is not None and picture.shape[1] == 3 * 512


def _bad_inputs(folder: Path) -> dict[str, Path]:
    blank = folder / "blank.png"
    cv2.imwrite(str(blank), np.full((480, 640, 3), 255, np.uint8))
    landscape = np.zeros((480, 640, 3), np.uint8)  # sky, hills, sun, trees: no person
    landscape[:] = np.linspace([235, 200, 140], [175, 160, 140], 480)[:, None].astype(np.uint8)
    ys, xs = np.mgrid[0:480, 0:640]
    landscape[ys > 260 + 40 * np.sin(xs / 90.0)] = (50, 140, 60)
    cv2.circle(landscape, (520, 90), 40, (80, 230, 255), -1)
    for x in range(40, 640, 55):
        cv2.rectangle(landscape, (x - 4, 300), (x + 4, 340), (30, 60, 90), -1)
        cv2.circle(landscape, (x, 290), 22, (40, 110, 40), -1)
    cv2.imwrite(str(folder / "landscape.png"), landscape)
    (folder / "notes.jpg").write_text("not an image\n")
    ok, jpeg = cv2.imencode(".jpg", cv2.resize(landscape, (1280, 960)))
    (folder / "truncated.jpg").write_bytes(jpeg.tobytes()[: len(jpeg) // 3])
    return {"no person": blank, "no person in a landscape": folder / "landscape.png", "not an image": folder / "notes.jpg",
            "truncated": folder / "truncated.jpg", "missing": folder / "missing.jpg"}


def test_bad_input_is_one_clear_line(tmp_path):
    expected = {"no person": "no person found", "no person in a landscape": "no person found",
                "not an image": "not an image file", "truncated": "corrupt or truncated", "missing": "image not found"}
    for case, path in _bad_inputs(tmp_path).items():
        run = _detect(str(path), "garment=tshirt", "--out", str(tmp_path / "out"), home=tmp_path / "home")
        lines = run.stderr.strip().splitlines()
        assert run.returncode != 0, case
        assert len(lines) == 1 and lines[0].startswith("error: ") and expected[case] in lines[0], (case, run.stderr)
        assert "Traceback" not in run.stderr


def test_bad_options_are_one_clear_line(tmp_path):
    image = tmp_path / "blank.png"
    cv2.imwrite(str(image), np.zeros((64, 64, 3), np.uint8))
    for args, message in ((["--box", "1,2,3"], "four numbers"), (["--box", "5,5,1,1"], "must exceed"),
                          (["--mask", str(tmp_path / "nope.png")], "image not found"), (["detect.resolution=7"], "detect.resolution"),
                          (["detect.detector=nope"], "unknown detector 'nope' (registered: mediapipe)")):
        run = _detect(str(image), *args, home=tmp_path / "home")
        assert run.returncode != 0 and message in run.stderr and "Traceback" not in run.stderr, (args, run.stderr)

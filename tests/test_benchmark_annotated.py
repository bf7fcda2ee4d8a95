"""The annotated-photo measure: mask agreement, and which photos of a folder are scored."""

import json

import cv2
import numpy as np
import pytest

from garmentkit.benchmark.annotated import AnnotatedSource, mask_agreement
from garmentkit.components import load_garment
from garmentkit.errors import InputError


def test_mask_agreement_counts_overlap_against_each_side():
    truth = np.zeros((10, 10), bool)
    truth[:, :5] = True  # 50 px
    predicted = np.zeros((10, 10), bool)
    predicted[:, 3:] = True  # 70 px, 20 of them on the truth
    assert mask_agreement(predicted, truth) == pytest.approx({"iou": 20 / 100, "precision": 20 / 70, "recall": 20 / 50})
    assert mask_agreement(truth, truth) == {"iou": 1.0, "precision": 1.0, "recall": 1.0}
    assert mask_agreement(np.zeros_like(truth), truth) == {"iou": 0.0, "precision": 0.0, "recall": 0.0}


def _photo(folder, name: str, masks: bool = True) -> None:
    cv2.imwrite(str(folder / f"{name}.jpg"), np.full((8, 6, 3), 128, np.uint8))
    if masks:
        for suffix in ("_garment.png", "_person.png"):
            cv2.imwrite(str(folder / f"{name}{suffix}"), np.full((8, 6), 255, np.uint8))


def test_only_annotated_photos_of_the_benchmarked_garment_are_scored(tmp_path):
    tshirt = load_garment("tshirt")
    for name, masks in (("a", True), ("b", True), ("c", False)):
        _photo(tmp_path, name, masks)
    assert AnnotatedSource(tmp_path, tshirt).names == ["a", "b"]  # no labels: every annotated photo; c has no masks
    (tmp_path / "labels.json").write_text(json.dumps({"a": {"garment": "tshirt"}, "b": {"garment": "dress"}}))
    source = AnnotatedSource(tmp_path, tshirt)
    assert source.names == ["a"] and source.key.startswith(f"annotated-{tmp_path.name}-")
    garment, person = source.masks("a", (8, 6))
    assert garment.all() and person.all()
    with pytest.raises(InputError, match="is 6x8, its photo 4x8"):
        source.masks("a", (8, 4))
    with pytest.raises(InputError, match="no photo with _garment.png and _person.png masks labelled longsleeve"):
        AnnotatedSource(tmp_path, load_garment("longsleeve"))
    with pytest.raises(InputError, match="is not a folder"):
        AnnotatedSource(tmp_path / "missing", tshirt)

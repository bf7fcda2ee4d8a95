"""GrabCut (``cv2.grabCut``) inside the person mask: colour models of the garment and of the rest of
the person, learnt from seeds in Lab colour, with a smoothness term that follows image edges.

The cut sees the person alone: pixels outside the person mask (background whatever the cut decides)
are blacked out. Left in, the street's colours pulled the background model, and a sleeve at the
person's edge that matched the wall beside it was cheaper to cut away than to keep (clothing IoU on
realdata-masks 0.788 -> 0.824 with the feet as background seeds, ``clothing``; RGB instead of Lab 0.819)."""

import cv2
import numpy as np

#: GrabCut's EM iterations (the seeds fix the models: clothing IoU on realdata-masks 0.779 / 0.787 /
#: 0.789 with 1 / 2 / 4).
ITERATIONS = 2
#: The region cut is the person's box grown by this share of the crop on each side.
BOX_MARGIN = 0.05


def grabcut(rgb: np.ndarray, person: np.ndarray, initial: np.ndarray, sure: np.ndarray, never: np.ndarray) -> np.ndarray:
    """(S, S) bool garment pixels of the (S, S, 3) uint8 RGB crop: ``initial`` is the first guess,
    ``sure`` pixels are garment and ``never`` pixels (and everything outside ``person``) are not.
    Returns ``initial`` when no pixel may be garment."""
    labels = np.where(person, np.uint8(cv2.GC_PR_BGD), np.uint8(cv2.GC_BGD))
    labels[person & initial] = cv2.GC_PR_FGD
    labels[person & sure] = cv2.GC_FGD
    labels[never] = cv2.GC_BGD
    ys, xs = np.nonzero(person)
    if len(ys) == 0:
        return initial
    margin = int(BOX_MARGIN * person.shape[0])
    y0, x0 = max(ys.min() - margin, 0), max(xs.min() - margin, 0)
    y1, x1 = min(ys.max() + margin + 1, person.shape[0]), min(xs.max() + margin + 1, person.shape[1])
    box = np.ascontiguousarray(labels[y0:y1, x0:x1])
    garment = (box == cv2.GC_FGD) | (box == cv2.GC_PR_FGD)
    if garment.all() or not garment.any():  # GrabCut needs samples of both models
        return initial
    background, foreground = np.zeros((1, 65)), np.zeros((1, 65))
    person_only = np.where(person[y0:y1, x0:x1, None], rgb[y0:y1, x0:x1], np.uint8(0))
    lab = cv2.cvtColor(person_only, cv2.COLOR_RGB2LAB)  # np.where made a contiguous copy
    cv2.setRNGSeed(0)  # GrabCut seeds its colour models by k-means from OpenCV's global RNG: the same cut every run
    cv2.grabCut(lab, box, None, background, foreground, ITERATIONS, cv2.GC_INIT_WITH_MASK)
    found = np.zeros_like(person)
    found[y0:y1, x0:x1] = (box == cv2.GC_FGD) | (box == cv2.GC_PR_FGD)
    return found & person

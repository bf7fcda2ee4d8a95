"""The benchmark's tables (Markdown and JSON, shaped like the paper's Table 1) and its Fig. 7-like figure."""

import math

import numpy as np

from garmentkit.benchmark.results import StoredResult
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.retargeting.drawing import overlay, render_in_photo

#: Measures of each table: key, column title, digits.
SYNTHETIC_MEASURES = (("error_2d_pct", "2D error %", 2), ("vertex_error_mm", "3D error mm", 1), ("silhouette_iou", "silhouette IoU", 3),
                      ("penetration_pct", "in body %", 1), ("edge_change_pct", "edge change %", 1))
REAL_MEASURES = (("Lc_px256", "L_c px (256 crop)", 2), ("clothing_iou", "IoU clothing mask", 3), ("inside_person", "inside person", 3))
ANNOTATED_MEASURES = (("garment_iou", "garment IoU", 3), ("precision", "precision", 3), ("recall", "recall", 3),
                      ("inside_person", "inside person", 3), ("clothing_mask_iou", "front-end clothing IoU", 3))
FIGURE_ROW_PX = 256


def summarise(records: dict[str, list[dict]], measures) -> dict[str, dict]:
    """Per method: photos scored, mean and std of each measure, mean seconds (method, and with detection)."""
    out = {}
    for method, rows in records.items():
        found = [r for r in rows if r.get("detected")]
        entry = {"photos": len(rows), "detected": len(found)}
        for key, _, _ in measures:
            values = np.array([r[key] for r in found], float)
            entry[key] = {"mean": float(values.mean()) if len(values) else float("nan"),
                          "std": float(values.std()) if len(values) else float("nan")}
        entry["seconds"] = float(np.mean([r["seconds"] for r in found])) if found else float("nan")
        entry["seconds_with_detection"] = float(np.mean([r["seconds"] + r["detect_s"] for r in found])) if found else float("nan")
        out[method] = entry
    return out


def markdown_table(summary: dict[str, dict], measures, title: str) -> str:
    """A Markdown table: one row per method, ``mean ± std`` per measure, seconds per image."""
    header = "| method | " + " | ".join(t for _, t, _ in measures) + " | s / image (+ detection) |"
    lines = [f"**{title}**", "", header, "|" + "---|" * (len(measures) + 2)]
    for method, entry in summary.items():
        cells = [f"{entry[k]['mean']:.{d}f} ± {entry[k]['std']:.{d}f}" for k, _, d in measures]
        lines.append(f"| {method} | " + " | ".join(cells) + f" | {entry['seconds']:.2f} ({entry['seconds_with_detection']:.2f}) |")
    return "\n".join(lines)


def figure(images: list[np.ndarray], results: list[dict[str, StoredResult]], bundle: GarmentBundle,
           boxes: list[tuple[int, int, int, int]], outlines: list[np.ndarray] | None = None) -> np.ndarray:
    """RGB grid (Fig. 7): per photo the photo, then each garment of ``results`` (the truth first)
    over it, each panel the photo's ``box`` (x0, y0, x1, y1: around the person) fitted into a
    ``FIGURE_ROW_PX`` square; a header names the columns. ``outlines``: a (H, W) bool mask per photo
    (e.g. the human-annotated garment) drawn as a magenta outline on every panel."""
    import cv2

    side, rows = FIGURE_ROW_PX, []
    for index, (image, row, (x0, y0, x1, y1)) in enumerate(zip(images, results, boxes)):
        height, width = image.shape[:2]
        scale = side / max(x1 - x0, y1 - y0)
        size = (max(1, round(width * scale)), max(1, round(height * scale)))
        window = (slice(round(y0 * scale), round(y0 * scale) + side), slice(round(x0 * scale), round(x0 * scale) + side))
        panels = [cv2.resize(image, size, interpolation=cv2.INTER_AREA)[window]]
        for stored in row.values():
            garment, mask = render_in_photo(stored.vertices, bundle, stored.camera, size)
            panels.append(overlay(image, garment, mask, 0.75)[window])
        if outlines is not None:
            outline = cv2.resize(outlines[index].astype(np.uint8), size, interpolation=cv2.INTER_NEAREST)[window]
            contours, _ = cv2.findContours(np.ascontiguousarray(outline), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
            panels = [cv2.drawContours(np.ascontiguousarray(p), contours, -1, (255, 0, 255), 2, cv2.LINE_AA) for p in panels]
        rows.append(np.concatenate([np.pad(p, ((0, side - p.shape[0]), (0, side - p.shape[1]), (0, 0)), constant_values=255)
                                    for p in panels], axis=1))
    grid = np.concatenate(rows)
    header = np.full((28, grid.shape[1], 3), 255, np.uint8)
    for i, label in enumerate(["photo", *results[0]]):
        cv2.putText(header, label, (i * side + 6, 19), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (20, 20, 20), 1, cv2.LINE_AA)
    return np.concatenate([header, grid])


def person_box(mask: np.ndarray, margin: float = 0.1) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1): a square around the True pixels of ``mask``, ``margin`` of its side wider,
    clipped to the image where it can stay square."""
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return 0, 0, mask.shape[1], mask.shape[0]
    centre = np.array([(xs.min() + xs.max() + 1) / 2, (ys.min() + ys.max() + 1) / 2])
    half = (1 + margin) * max(xs.max() + 1 - xs.min(), ys.max() + 1 - ys.min()) / 2
    x0, y0 = (np.maximum(centre - half, 0)).astype(int)
    return int(x0), int(y0), int(x0 + 2 * half), int(y0 + 2 * half)


def stability_table(clips: dict[str, dict[str, dict]], paper: float) -> str:
    """Markdown: per clip, Eq. 9 for each measured method (and the truth), the mean per-frame 2D and 3D
    errors where the truth is known (and of the frames retargeted alone as photos), L_c, frames per second."""
    methods = list(next(iter(clips.values())))
    names = " / ".join(methods)
    lines = [f"**Temporal stability (paper Eq. 9, lower bound 1; the paper reports {paper} with refinement) and "
             "per-frame accuracy of the clips**", "",
             "| clip | truth | " + " | ".join(methods) + f" | 2D error % ({names} / single photos) | "
             f"3D error mm ({names} / single photos) | L_c % ({names}) | frames/s ({names}) |",
             "|" + "---|" * (len(methods) + 6)]

    def value(v, digits: int = 2) -> str:
        return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"

    def per_method(rows: dict[str, dict], key: str, single: str | None = None, digits: int = 2) -> str:
        cells = [value(rows[m].get(key), digits) for m in methods]
        if single is not None:
            cells.append(value(rows[methods[-1]].get(single), digits))
        return " / ".join(cells)

    for clip, rows in clips.items():
        truth = next(iter(rows.values()))["truth_stability"]
        cells = [value(rows[m]["stability"]) for m in methods]
        lines.append(f"| {clip} | {value(truth)} | " + " | ".join(cells)
                     + f" | {per_method(rows, 'error_2d_pct', 'single_photo_error_2d_pct')}"
                     + f" | {per_method(rows, 'vertex_error_mm', 'single_photo_vertex_error_mm', 1)}"
                     + f" | {per_method(rows, 'Lc_pct')} | {per_method(rows, 'frames_per_second', digits=1)} |")
    return "\n".join(lines)


def speed_line(summary: dict[str, dict], method: str, baseline: str = "bodyfit+clothing") -> str:
    """How many times faster per image ``method`` is than ``baseline`` (detection included and not)."""
    if method not in summary or baseline not in summary:
        return ""
    ours, theirs = summary[method], summary[baseline]
    return (f"{method} is {theirs['seconds'] / ours['seconds']:.1f}x faster per image than {baseline} "
            f"({ours['seconds']:.2f} s vs {theirs['seconds']:.2f} s; with the shared detection "
            f"{ours['seconds_with_detection']:.2f} s vs {theirs['seconds_with_detection']:.2f} s, "
            f"{theirs['seconds_with_detection'] / ours['seconds_with_detection']:.1f}x)")

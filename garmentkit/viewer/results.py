"""``viewer.html`` of a photo result (from its ``garment.glb``, ``photo.jpg`` and ``result.json``) and
of a clip result (from its ``video.json``), with the panel's numbers taken from those files."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from garmentkit.atomic import write_text_atomic
from garmentkit.viewer.page import page_html
from garmentkit.viewer.scene import Frame, Garment, Pose, Scene

VIEWER_FILE = "viewer.html"


def _pct_change(before: dict, after: dict, key: str) -> str:
    return f"{before[key]:.2f} % -> {after[key]:.2f} % of the crop"


def photo_rows(result: dict) -> list[tuple[str, str]]:
    """The panel's numbers of a ``result.json``: losses before (feed-forward) and after refinement,
    the silhouette against the clothing and person masks, seconds per step."""
    m = result["measures"]
    before, after, silhouette = m["before"], m["after"], m["silhouette"]
    feed_forward = m.get("silhouette_feed_forward")
    iterations = f" ({'/'.join(map(str, m['iterations']))} iterations)" if "iterations" in m else ""
    refined = f"yes{iterations}" if m.get("refined") else "no (feed-forward)"
    return [("garment", result["garment"]), ("refined", refined),
            ("L_c contacts", _pct_change(before, after, "Lc_pct")), ("L_d silhouette", _pct_change(before, after, "Ld_pct")),
            ("IoU with clothing", f"{silhouette['silhouette_iou']:.2f}"
             + (f" (feed-forward {feed_forward['silhouette_iou']:.2f})" if feed_forward else "")),
            ("inside the person", f"{100 * silhouette['inside_person']:.0f} %"),
            ("seconds", ", ".join(f"{step} {s:.2f}" for step, s in m.get("seconds", {}).items()))]


def write_photo_viewer(folder: Path, poses: dict[str, Pose], garment_source: np.ndarray) -> Path:
    """Write ``folder/viewer.html`` of the photo result in ``folder`` with the garment's ``poses``
    (``refined``, ``feed-forward``); ``garment_source``: ``Garment.source`` of its ``garment.glb``."""
    folder = Path(folder)
    result = json.loads((folder / "result.json").read_text())
    frame = Frame((folder / "photo.jpg").read_bytes(), poses)
    scene = Scene(f"{result['garment']}: retarget result", Garment((folder / "garment.glb").read_bytes(), garment_source),
                  [frame], photo_rows(result), result["warnings"])
    write_text_atomic(folder / VIEWER_FILE, page_html(scene))
    return folder / VIEWER_FILE


def _mean_losses(summary: dict) -> list[tuple[str, str]]:
    before, after = summary["mean_losses"]["before"], summary["mean_losses"]["after"]
    return [("L_c contacts, mean", _pct_change(before, after, "Lc_pct")), ("L_d silhouette, mean", _pct_change(before, after, "Ld_pct"))]


def clip_rows(summary: dict) -> list[tuple[str, str]]:
    """The panel's numbers of a ``video.json``."""
    stability = summary["temporal_stability"]
    smooth = {kind: "n/a" if stability[kind]["mean"] is None else f"{stability[kind]['mean']:.3f}" for kind in ("canonical", "camera")}
    return [("garment", summary["garment"]), ("refined", "yes, each frame" if summary["refined"] else "no (feed-forward)"),
            ("frames", f"{summary['retargeted']} of {summary['frames']} retargeted, {len(summary['skipped'])} without a person"),
            ("speed", f"{summary['frames_per_second']:.2f} frames/s"), *_mean_losses(summary),
            ("stability (Eq. 9)", f"{smooth['canonical']} 3D garment, {smooth['camera']} meshes (1 = smooth)")]


def frame_rows(record: dict) -> list[tuple[str, str]]:
    """The panel's numbers of one frame of ``video.json``'s ``per_frame``."""
    if record["skipped"] is not None:
        return [("this frame", f"no garment: {record['skipped']}")]
    return [("this frame L_c", _pct_change(record["before"], record["after"], "Lc_pct")),
            ("this frame L_d", _pct_change(record["before"], record["after"], "Ld_pct")),
            *[("this frame", warning) for warning in record["warnings"]]]


def write_clip_viewer(folder: Path, garment: Garment, frames: list[Frame], stride: int = 1) -> Path:
    """Write ``folder/viewer.html`` of the clip result in ``folder`` (``video.json`` written):
    ``frames`` in overlay order (every ``stride``-th overlay frame), played at the overlay's rate."""
    folder = Path(folder)
    summary = json.loads((folder / "video.json").read_text())
    records = summary["per_frame"][::stride]
    frames = [replace(frame, rows=frame_rows(record)) for frame, record in zip(frames, records, strict=True)]
    scene = Scene(f"{summary['garment']}: clip result", garment, frames, clip_rows(summary), summary["warnings"],
                  summary["overlay"]["fps"] / stride)
    write_text_atomic(folder / VIEWER_FILE, page_html(scene))
    return folder / VIEWER_FILE

"""The ``turntable`` stage: a retarget result's garment seen from all around, as one PNG strip and
an animated GIF. A small, real third-party stage: its own typed config section (``turntable.*``,
``config.py``), skip-when-done keyed by what it depends on, atomic writes, a progress bar."""

import hashlib
import io
import json
from dataclasses import asdict
from pathlib import Path

import cv2
import numpy as np
from PIL import Image
from tqdm import tqdm

from garmentkit.atomic import write_atomic, write_png
from garmentkit.errors import InputError
from garmentkit.garment.bundle import GarmentBundle
from garmentkit.retargeting.drawing import view_strip
from garmentkit.retargeting.result import STATE_FILE, RetargetState
from garmentkit.stages import StageContext, StageResult
from garmentkit_example_garments.config import TurntableConfig

STRIP, ANIMATION, SUMMARY = "turntable.png", "turntable.gif", "turntable.json"


class TurntableStage:
    """Renders ``turntable.result``'s fitted garment turned by 360/frames degrees per view."""

    def __init__(self, context: StageContext) -> None:
        self.cfg: TurntableConfig = context.section
        self.output_dir = Path(context.config.output_dir)
        self.progress = context.progress

    def run(self, bundle: GarmentBundle) -> StageResult:
        source = Path(self.cfg.result or self.output_dir / "retarget" / f"astronaut-{bundle.name}")
        state = RetargetState.load(source)
        if state.garment != bundle.name:
            raise InputError(f"turntable.result {source} is a fit of '{state.garment}', not of garment={bundle.name}")
        key = hashlib.sha256((source / STATE_FILE).read_bytes() + json.dumps(asdict(self.cfg), sort_keys=True).encode()).hexdigest()[:10]
        folder = self.output_dir / "turntable" / f"{source.name}-{key}"
        files = [folder / STRIP, folder / ANIMATION, folder / SUMMARY]
        if all(f.is_file() for f in files):
            return StageResult(folder, files, json.loads(files[2].read_text()), skipped=True)
        step = 360.0 / self.cfg.frames
        views = [view_strip(state.vertices, bundle, float(state.camera[0]), [i * step] if i else [], self.cfg.size)[:, -self.cfg.size:]
                 for i in tqdm(range(self.cfg.frames), desc="turntable", unit="view", disable=not self.progress)]
        write_png(files[0], cv2.cvtColor(np.concatenate(views, axis=1), cv2.COLOR_RGB2BGR))
        write_atomic(files[1], lambda path: path.write_bytes(_gif(views, self.cfg.seconds)))
        summary = {"result": str(source), "garment": bundle.name, "frames": self.cfg.frames, "degrees_per_view": step}
        write_atomic(files[2], lambda path: path.write_text(json.dumps(summary, indent=1) + "\n"))
        return StageResult(folder, files, summary)


def _gif(views: list[np.ndarray], seconds: float) -> bytes:
    frames = [Image.fromarray(view) for view in views]
    buffer = io.BytesIO()
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:], loop=0,
                   duration=int(1000 * seconds / len(frames)))
    return buffer.getvalue()

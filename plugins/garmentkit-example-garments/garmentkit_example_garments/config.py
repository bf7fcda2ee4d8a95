"""The ``turntable`` stage's config section; light to import, so registering the plugin loads no renderer."""

from dataclasses import dataclass

from garmentkit.config_checks import require


@dataclass
class TurntableConfig:
    """``turntable.*``: which retarget result to turn, in how many views, how large."""

    result: str = ""  # a folder written by `garmentkit retarget` (empty: <output_dir>/retarget/astronaut-<garment>)
    frames: int = 8  # views, evenly spaced around the vertical axis, the photo's view first
    size: int = 256  # pixels per view
    seconds: float = 3.0  # length of one turn in the GIF

    def __post_init__(self) -> None:
        require(2 <= self.frames <= 72, "turntable.frames", "must be in 2..72")
        require(64 <= self.size <= 1024, "turntable.size", "must be in [64, 1024] pixels")
        require(0.5 <= self.seconds <= 60.0, "turntable.seconds", "must be in [0.5, 60] seconds")

"""The ``detect`` config section: the image front end's detector and clothing plugins, crop framing."""

from dataclasses import dataclass

from garmentkit.config_checks import require


@dataclass
class DetectConfig:
    """The image front end (``garmentkit detect``): detector and clothing plugins, crop framing."""

    detector: str = "mediapipe"  # registered detector plugin (2D keypoints + person mask)
    clothing: str = "skin"  # registered clothing_segmenter plugin (detect --mask overrides it)
    resolution: int = 256  # network input crop, pixels (the paper's 256)
    work_resolution: int = 512  # crop size the detector and the segmenter run on
    crop_padding: float = 1.15  # network crop side = person box's longer side x this
    pass_padding: float = 1.4  # framing of the second detection pass
    second_pass: bool = True  # detect again on a padded crop around the person; keep the more confident
    # ... only when that crop zooms in: its side at most this share of the first pass's (a person who
    # fills the photo gains no pixels from it, and an upper body framed with room below gets invented hips)
    second_pass_zoom: float = 0.8

    def __post_init__(self) -> None:
        require(32 <= self.resolution <= 2048, "detect.resolution", "must be in [32, 2048] pixels")
        require(128 <= self.work_resolution <= 4096, "detect.work_resolution", "must be in [128, 4096] pixels")
        require(1.0 <= self.crop_padding <= 3.0, "detect.crop_padding", "must be in [1, 3]")
        require(1.0 <= self.pass_padding <= 3.0, "detect.pass_padding", "must be in [1, 3]")
        require(0.0 < self.second_pass_zoom <= 10.0, "detect.second_pass_zoom", "must be in (0, 10]")

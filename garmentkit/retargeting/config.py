"""Typed config of ``retarget``: the online refinement (``refine``), the export (``export``) and video clips (``video``)."""

from dataclasses import dataclass

from garmentkit.config_checks import require, values_field


@dataclass
class RefineConfig:
    """Online refinement (paper Sec. 3.4, supplementary Algorithm 1) on a copy of CRNet's heads.

    Phase 1 updates the camera head with L_c, phase 2 the deformation head with L_c, phase 3 both
    with ``phase3_contact_weight``·L_c + L_d at ``phase3_lr_scale`` (camera, deformation) times
    their learning rates (the paper's 0.01 and 0.1). A phase ends when the loss changed by less than
    ``tolerance`` (relative) over ``patience`` iterations, or at its iteration cap; all phases
    together stop at ``time_budget_s`` (a video frame: ``frame_iterations`` and ``frame_time_budget_s``,
    and no refit). ``rigidity_weight`` keeps each edge's length near the
    feed-forward prediction's (squared relative change), so the garment cannot collapse or blow up;
    ``scale_prior_weight`` keeps the camera scale near the feed-forward one (squared log ratio), for
    photos where few contact regions are seen (an upper body: neck and shoulders only);
    ``containment_weights`` (phases 1, 2, 3) pull garment vertices seen outside the person mask back
    in (their mean distance to it); light in the camera phase, where the only way in is to shrink the
    whole garment away from the contact points, and stronger in the deformation phases, which can
    narrow a torso or a sleeve.

    Phase 3 also fits the garment's own shape to the photo's clothing: ``clothing_containment_weights``
    (phases 1, 2, 3) pull garment vertices seen outside the clothing mask (holes filled: an arm in front
    hides the garment, it does not end it) towards it, all but the contact regions' (where L_c holds the
    garment: a strapless dress's clothing mask would pull the template's straps off the shoulders);
    ``clothing_coverage_weight`` is its mirror: each clothing boundary point farther than
    ``clothing_coverage_margin`` from the garment's silhouette pulls the nearest silhouette point out
    (L_d drops such pairs as outliers, so a maxi dress's hem at the ankles pulled nothing on a garment
    that ended at the knees); ``fit_hem`` fits one factor in ``hem_range`` on the garment's length below the waist (``retargeting.hem``: a tucked-in or cropped top, which no
    basis deformation can make); ``fit_offsets`` fits smooth free per-vertex offsets
    (``retargeting.offsets``; ``offset_smoothness_weight`` keeps neighbours together,
    ``offset_size_weight`` keeps them small). These and the phase-3 cap were chosen on the annotated
    real photos of ``realdata-masks`` (docs/method.md, "Fits that follow the clothes").

    ``hand_turn_to_camera``: a turned garment and the opposite turn of the camera give the same photo,
    so the phases let the garment drift from the prediction's orientation; at the end that turn is
    moved into the camera (``retargeting.gauge``), every pixel the same.

    ``restart_outside_share`` and ``restart_contact_below_pct``: when phases 1 and 2 of a photo's fit
    met its contacts (L_c below ``restart_contact_below_pct`` % of the crop) yet leave more than
    ``restart_outside_share`` of the garment's vertices outside the person mask, the camera most
    likely sits in a wrong basin (a person bent at the hips, the garment left upright), so they run
    again with a bolder camera phase (``restart_camera_lr_scale`` times the camera learning rate,
    twice its cap) and the pair with the lower objective (phase 3's) goes on to phase 3. A fit that missed
    its contacts is not refit: there the detection is the doubt, and the bolder refit chased it (it made
    failed detections worse on the development sets). ``restart_outside_share=1`` turns it off.

    Phase 3's learning rates ramp up over its first ``phase3_warmup`` steps: Adam's first step moves
    every parameter by its whole learning rate whatever its gradient, so every free offset jumped by
    ``lr_offsets_m`` at once; the objective tripled on the median annotated photo (300-800x on dresses)
    and three dress fits ended phase 3 worse than they began it (kept at its start, phase 3 lost).

    ``containment_weights`` and the refit's thresholds were picked on the development sets (the
    synthetic benchmark set of seed 8,000,000, a crouching one of seed 8,100,000 and the unlabelled
    ``realdata-train`` photos; the retarget issue's closing notes have the numbers).
    """

    enabled: bool = True
    iterations: list[int] = values_field(10, 10, 40)  # caps of phases 1, 2, 3 (3: on the annotated photos, issue 20)
    frame_iterations: list[int] = values_field(5, 5, 40)  # caps of a video frame (docs/method.md, Video: phase 3's length counts)
    lr_camera: float = 2e-3  # Adam on the camera head
    lr_deformation: float = 1e-3  # Adam on the deformation head
    phase3_lr_scale: list[float] = values_field(0.01, 0.1)  # camera, deformation (paper)
    phase3_contact_weight: float = 1.0  # (0.5 before the clothing containment, which could then pull a fit off its contacts)
    silhouette_weight: float = 1.0
    rigidity_weight: float = 1.0
    scale_prior_weight: float = 2.0
    containment_weights: list[float] = values_field(5.0, 20.0, 20.0)  # phases 1, 2, 3
    clothing_containment_weights: list[float] = values_field(0.0, 0.0, 60.0)  # phases 1, 2, 3
    clothing_containment_margin: float = 0.01  # ...for vertices farther than this outside the clothing mask (crop units)
    clothing_coverage_weight: float = 5.0  # phase 3: clothing boundary points far from the garment's silhouette pull it out...
    clothing_coverage_margin: float = 0.03  # ...by their distance beyond this (crop units)
    fit_hem: bool = True  # phase 3 also fits the garment's length below the waist (retargeting.hem)
    lr_hem: float = 0.3  # Adam on the hem length's logit
    hem_range: list[float] = values_field(0.3, 1.15)  # shortest, longest factor of the length below the waist
    hem_prior_weight: float = 0.5  # keeps the length near the template's (squared log factor)
    hand_turn_to_camera: bool = True  # the refined garment's turn from the prediction goes to the camera (retargeting.gauge)
    fit_offsets: bool = True  # phase 3 also fits smooth free per-vertex offsets (retargeting.offsets)
    lr_offsets_m: float = 5e-3  # Adam on the offsets (metres a step)
    offset_smoothness_weight: float = 1.0  # offsets' squared difference across an edge (in mean edge lengths)
    offset_size_weight: float = 0.001  # offsets' squared length (in mean edge lengths)
    restart_outside_share: float = 0.05  # refit with a bolder camera phase when more than this share is outside...
    restart_contact_below_pct: float = 1.0  # ...and the fit's L_c is below this (% of the crop)
    restart_camera_lr_scale: float = 2.5  # that refit's camera learning rate (and twice its camera-phase cap)
    phase3_warmup: int = 10  # phase 3's learning rates ramp up linearly over this many steps (see the docstring)
    silhouette_pairs_every: int = 4  # L_d's pairs (silhouette vertices, their nearest clothing points) found afresh every this many steps
    tolerance: float = 1e-3
    patience: int = 5
    time_budget_s: float = 3.0  # a cap for slow machines (the slowest annotated photo: 1.9 s with detection, 2-core CPU)
    frame_time_budget_s: float = 0.6  # the budget of a video frame (frames fitted two at a time, video.fit_processes: >= 2 frames/s whole process on the real clips)

    def __post_init__(self) -> None:
        for name in ("iterations", "frame_iterations"):
            caps = getattr(self, name)
            require(len(caps) == 3 and all(0 <= n <= 10_000 for n in caps), f"refine.{name}",
                    "must be three iteration caps in 0..10000 (phases 1, 2, 3)")
        require(1 <= self.silhouette_pairs_every <= 100, "refine.silhouette_pairs_every", "must be a step count in 1..100")
        for name in ("lr_camera", "lr_deformation", "lr_hem", "lr_offsets_m"):
            require(0 < getattr(self, name) <= 1, f"refine.{name}", "learning rates must be in (0, 1]")
        require(len(self.phase3_lr_scale) == 2 and all(0 <= v <= 1 for v in self.phase3_lr_scale), "refine.phase3_lr_scale",
                "must be two factors in [0, 1] (camera, deformation)")
        require(len(self.hem_range) == 2 and 0 < self.hem_range[0] < 1 < self.hem_range[1] <= 3, "refine.hem_range",
                "must be [shortest, longest] with 0 < shortest < 1 < longest <= 3")
        for name in ("containment_weights", "clothing_containment_weights"):
            require(len(getattr(self, name)) == 3 and all(w >= 0 for w in getattr(self, name)),
                    f"refine.{name}", "must be three weights >= 0 (phases 1, 2, 3)")
        require(0 <= self.clothing_containment_margin <= 1, "refine.clothing_containment_margin", "must be in [0, 1] normalised crop units")
        require(self.clothing_coverage_weight >= 0, "refine.clothing_coverage_weight", "must be >= 0")
        require(0 <= self.clothing_coverage_margin <= 1, "refine.clothing_coverage_margin", "must be in [0, 1] normalised crop units")
        for name in ("phase3_contact_weight", "silhouette_weight", "rigidity_weight", "scale_prior_weight", "hem_prior_weight",
                     "offset_smoothness_weight", "offset_size_weight"):
            require(getattr(self, name) >= 0, f"refine.{name}", "must be >= 0")
        require(0 <= self.tolerance < 1, "refine.tolerance", "must be in [0, 1)")
        require(self.patience >= 1, "refine.patience", "must be at least 1")
        require(0 <= self.phase3_warmup <= 10_000, "refine.phase3_warmup", "must be 0..10000 steps (0: the whole learning rate at once)")
        require(0 <= self.restart_outside_share <= 1, "refine.restart_outside_share", "must be a share in [0, 1] (1: never refit)")
        require(self.restart_contact_below_pct > 0, "refine.restart_contact_below_pct", "must be positive (% of the crop)")
        require(1 <= self.restart_camera_lr_scale <= 100, "refine.restart_camera_lr_scale", "must be in 1..100")
        for name in ("time_budget_s", "frame_time_budget_s"):
            require(getattr(self, name) > 0, f"refine.{name}", "must be positive")


@dataclass
class ExportConfig:
    """What ``retarget`` / ``export`` write besides the mesh, camera and masks."""

    views: list[float] = values_field(-90.0, -45.0, 45.0, 90.0, 180.0)  # yaw offsets of the view strip, degrees
    view_size: int = 320  # pixels per view
    overlay_alpha: float = 0.8  # opacity of the garment in overlay.png
    #: ``result.json`` (and ``retarget``) warn when refinement leaves L_c above this (% of the crop):
    #: on the development sets every such fit was a wrong detection (2D error 37-49 %, IoU 0.10-0.13).
    doubt_contact_pct: float = 3.0

    def __post_init__(self) -> None:
        require(1 <= len(self.views) <= 12, "export.views", "must list 1..12 yaw offsets")
        require(64 <= self.view_size <= 2048, "export.view_size", "must be in 64..2048 pixels")
        require(0 < self.overlay_alpha <= 1, "export.overlay_alpha", "must be in (0, 1]")
        require(self.doubt_contact_pct > 0, "export.doubt_contact_pct", "must be positive (% of the crop)")


#: What a video frame's refinement takes from the previous frame's (``VideoConfig.warm_start``).
WARM_STARTS = ("none", "camera", "heads")


@dataclass
class VideoConfig:
    """``retarget CLIP.mp4``: which frames are retargeted (each warm-started from the previous one's
    refined heads), how they are made coherent in time (``retargeting.tracking``), and the size of the
    overlay video. ``keypoint_min_cutoff_hz`` and ``keypoint_beta``: the One-Euro filter of the
    detector's keypoints (in units of the person's box; 0 Hz: off); ``smooth_sigma``: the Gaussian
    window (frames) over which each frame's garment and camera are averaged with its neighbours'
    (0: off; it holds ceil(3 sigma) frames back). ``warm_start``: what each frame's refinement takes
    from the previous frame's refined heads: ``none`` (each frame afresh from CRNet's own prediction:
    a wrong fit does not carry over), ``camera`` (its camera head) or ``heads`` (both: the paper's
    warm start). Chosen on the benchmark's rendered clips, where the
    truth is known (docs/video.md)."""

    every: int = 1  # retarget every N-th frame of the clip; the overlay video plays at the clip's fps / N
    max_frames: int = 0  # stop after this many frames (after the stride); 0: the whole clip
    overlay_side: int = 640  # longest side of overlay.mp4, pixels (the clip's own size if smaller)
    warm_start: str = "none"  # none | camera | heads (docs/method.md, "Video": camera won on the dev clips, lost on the test clips)
    smooth_sigma: float = 1.5  # frames
    keypoint_min_cutoff_hz: float = 4.0  # (1 Hz lagged: 2D error +0.6 points on a dev clip)
    keypoint_beta: float = 20.0
    viewer_frames: int = 300  # viewer.html shows at most this many frames (evenly strided), to stay small
    fit_processes: int = 2  # `retarget CLIP` and the benchmark fit refined frames in this many worker processes (warm_start=none; 1: in the process)

    def __post_init__(self) -> None:
        require(1 <= self.every <= 10_000, "video.every", "must be in 1..10000")
        require(self.max_frames >= 0, "video.max_frames", "must be >= 0 (0: the whole clip)")
        require(64 <= self.overlay_side <= 4096, "video.overlay_side", "must be in 64..4096 pixels")
        require(self.warm_start in WARM_STARTS, "video.warm_start", f"must be one of {', '.join(WARM_STARTS)}")
        require(0 <= self.smooth_sigma <= 30, "video.smooth_sigma", "must be in 0..30 frames (0: off)")
        require(0 <= self.keypoint_min_cutoff_hz <= 100, "video.keypoint_min_cutoff_hz", "must be in 0..100 Hz (0: off)")
        require(0 <= self.keypoint_beta <= 1000, "video.keypoint_beta", "must be in 0..1000")
        require(1 <= self.viewer_frames <= 10_000, "video.viewer_frames", "must be in 1..10000")
        require(1 <= self.fit_processes <= 64, "video.fit_processes", "must be in 1..64 (1: fit in this process)")

"""The clothing-silhouette plugin interface, the built-in skin-colour segmenter, boundary points.

A segmenter returns the pixels of the garment's segmentation classes (``upper_clothes``,
``dress``, ``skirt``, ``pants``; see ``garment.bundle.SEGMENTATION_CLASSES``). Register another
one (a human parser) as ``register("clothing_segmenter", NAME, factory)`` and select it with
``detect.clothing=NAME``; a user's mask file (``detect --mask``) bypasses the segmenter.
"""

from collections.abc import Callable, Sequence
from typing import Protocol

import cv2
import numpy as np

from garmentkit.frontend import colour, skin
from garmentkit.frontend.grabcut import grabcut
from garmentkit.frontend.parts import LOWER_PARTS, PARTS, UPPER_PARTS, head_centre, head_radius, part_map, point, torso_axis

#: Classes drawn from the upper body (above the hip line, with the arms) and from the lower body.
UPPER_CLASSES = ("upper_clothes",)
LOWER_CLASSES = ("dress", "skirt", "pants")
#: Squared colour distance (Lab) under which a pixel may be skin (chi-square, 3 dof, 99.9 %).
SKIN_THRESHOLD = 16.3
#: The top/bottom boundary is searched by colour in this band of the torso axis (0 = shoulders, 1 = hips).
WAIST_BAND = (0.75, 1.45)
#: A torso or thigh colour this close in chroma (squared distance) to the skin model is bare skin
#: in other light, not a garment.
BARE = 6.0
#: Hair is looked for within this many head radii of the head centre.
HAIR_REACH = 3.5
#: Top and bottom colours closer than this (squared distance) count as one garment colour.
SAME_COLOUR = 9.0
#: GrabCut's sure-garment seed: the torso between these torso-axis positions, eroded by this share of
#: the crop, and for a dress (an upper and a lower class) also the body between ``SKIRT_CORE``.
TORSO_CORE, SKIRT_CORE, CORE_EROSION = (0.25, 0.75), (1.1, 1.4), 1 / 40
#: An upper-body garment never reaches the legs past this torso-axis position, nor the feet (GrabCut's background seed).
UPPER_LIMIT = 1.1
#: With the garment's ``torso_reach`` known (``GarmentSpec``), the sure-garment seed ends this far above
#: it (a crop top's bare midriff is no garment seed), and a top never reaches the trunk or legs this far below it.
REACH_SEED_MARGIN, REACH_LIMIT_MARGIN = 0.1, 0.3
#: A top's sure background starts where the torso-axis slices (this long) below it are mostly (this share)
#: of a bottom's other colour (``_bottom_start``).
BOTTOM_STEP, BOTTOM_SHARE = 0.025, 0.8
#: Where the bottom's colour has not taken over at ``UPPER_LIMIT`` (a tunic or a long shirt over trousers),
#: a top goes on down the slices in which less than ``LONG_TOP_SHARE`` of the pixels are likelier the
#: bottom's colour, to ``LONG_TOP_LIMIT`` at most (``_top_end``).
LONG_TOP_LIMIT, LONG_TOP_SHARE = 1.6, 0.5
#: Where the thighs are in the top's own colour (a tunic over them), the bottom's colour is read on the
#: shins, between these torso-axis positions, if at least ``SHIN_CLOTHED`` of them is clothing (bare
#: shins under shorts of a tank top's colour: 0.89 bare, the tunic ran down the shorts; trousers: 0.10).
SHIN_BAND, SHIN_CLOTHED = (1.9, 2.5), 0.5
#: The head's part of the map is sure background only this far above the shoulder line (torso-axis
#: units): a collar or a turtleneck rises above it, the chin begins higher (0.3 took blonde hair and
#: a neck in a top's colour; clothing IoU on realdata-masks 0.838 / 0.841 / 0.838 at 0 / 0.2 / 0.3).
NECK_LINE = 0.2
#: A top over a bottom of the same main colour but another mix of colours (a print): the mixes (shares
#: of the torso's and thighs' colour clusters, summed absolute difference, at most 2) must differ by
#: ``PALETTE_DIFFER``, and a slice is the bottom's where its mix is nearer the thighs' by ``PALETTE_RATIO``
#: (``_pattern_bounds``; looser, a long shirt over shorts and a tucked jumper lost half their length).
PALETTE_DIFFER, PALETTE_RATIO = 0.8, 0.5
#: ...and at least this share of the thighs' pixels must be of a colour the torso has not (a leopard's grey
#: and white under a black vest); without it hair on a navy dress's back, or studs on a black one, ended the
#: dress at the waist (photos of ``realdata-train``, not tuned on; 0.15 to 0.3 all alike on the annotated set).
NOVEL_SHARE = 0.25
#: Where top and bottom share their colours (a checked top over a checked skirt), a belt ends the top: the
#: first torso-axis slice from ``BELT_FROM`` down to ``UPPER_LIMIT`` in which more than ``BELT_SHARE`` of
#: the torso's pixels are unlike every torso and thigh colour cluster and unlike skin (``_belt_start``).
BELT_FROM, BELT_SHARE = 0.45, 0.5
FEET = [PARTS.index("foot_l"), PARTS.index("foot_r")]


class ClothingSegmenter(Protocol):
    """What the front end needs from a clothing segmenter (all arrays in one square crop)."""

    def segment(self, rgb: np.ndarray, keypoints: np.ndarray, visibility: np.ndarray,
                person: np.ndarray, classes: Sequence[str], reach: float | None = None) -> np.ndarray:
        """(S, S) bool garment pixels of ``classes`` in the (S, S, 3) uint8 RGB crop, given the
        (K, 2) crop-pixel keypoints, their visibility and the (S, S) bool person mask; ``reach``: how
        far down the torso the garment goes (``GarmentSpec.torso_reach``: 0 shoulders, 1 hips), if known."""


def _pixel_centres(height: int, width: int) -> np.ndarray:
    """(height, width, 2) float32 (x, y) of every pixel's centre."""
    return np.mgrid[0:height, 0:width][::-1].transpose(1, 2, 0).astype(np.float32) + 0.5


def _axis_position(keypoints: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Position of pixel coordinates (..., 2) along the torso axis (0 at the shoulders, 1 at the hips)."""
    shoulders, hips = torso_axis(keypoints)
    axis = hips - shoulders
    return ((xy - shoulders) @ axis / max(float(axis @ axis), 1.0)).astype(np.float32)


def _groups(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(arms, legs, trunk) pixel masks of a part map."""
    group = np.zeros(len(PARTS), np.uint8)  # 1 arms, 2 legs, 3 trunk, 0 head, hands and feet
    group[[PARTS.index(p) for p in UPPER_PARTS if p != "torso"]] = 1
    group[[PARTS.index(p) for p in LOWER_PARTS if p != "torso"]] = 2
    group[PARTS.index("torso")] = 3
    of = group[labels]
    return of == 1, of == 2, of == 3


def _same(a: colour.Gaussian, b: colour.Gaussian) -> bool:
    return min(a.distance2(b.mean[None])[0], b.distance2(a.mean[None])[0]) < SAME_COLOUR


def _colours_differ(top: colour.Gaussian | None, bottom: colour.Gaussian | None) -> bool:
    """Whether the main torso and thigh colours are two garments (so the waist is split by colour)."""
    return top is not None and bottom is not None and not _same(top, bottom)


def _best(pixels: np.ndarray, models: list[colour.Gaussian]) -> np.ndarray:
    """Highest log-likelihood of (N, 3) pixels over ``models`` (-inf if there are none)."""
    scores = [m.log_likelihood(pixels) for m in models]
    return np.max(scores, axis=0) if scores else np.full(len(pixels), -np.inf, np.float32)


def _bare_skin(lab: np.ndarray, body: np.ndarray, model: colour.Gaussian, garments: list[colour.Gaussian]) -> np.ndarray:
    """Pixels of ``body`` near the skin colour and likelier skin than any garment colour."""
    pixels = lab[body]
    bare = np.zeros_like(body)
    bare[body] = (model.distance2(pixels) < SKIN_THRESHOLD) & (model.log_likelihood(pixels) > _best(pixels, garments))
    return bare


def _hair(lab: np.ndarray, keypoints: np.ndarray, labels: np.ndarray, grid: np.ndarray, along: np.ndarray,
          person: np.ndarray, model: colour.Gaussian, garments: list[colour.Gaussian]) -> np.ndarray:
    """Hair falling on the shoulders: colours of the head above the eyes (not skin, not a garment
    colour) found within reach of the head, above mid-chest."""
    head = person & (labels == PARTS.index("head"))
    eyes = (point(keypoints, "left_eye") + point(keypoints, "right_eye")) / 2
    seeds = head & (along < _axis_position(keypoints, eyes))
    seeds[seeds] = model.distance2(lab[seeds]) > SKIN_THRESHOLD
    hair = [h for h in colour.clusters(lab[seeds], 2) if not any(_same(h, g) for g in garments)]
    if not hair:
        return np.zeros_like(person)
    reach = np.linalg.norm(grid - head_centre(keypoints), axis=-1) < HAIR_REACH * head_radius(keypoints)
    near = person & reach & (along < 0.5)
    pixels = lab[near]
    close = np.min([h.distance2(pixels) for h in hair], axis=0) < SKIN_THRESHOLD
    found = np.zeros_like(person)
    found[near] = close & (_best(pixels, hair) > _best(pixels, garments))
    return found


def _upper_lower(lab: np.ndarray, labels: np.ndarray, along: np.ndarray, cloth: np.ndarray,
                 top: colour.Gaussian | None, bottom: colour.Gaussian | None) -> tuple[np.ndarray, np.ndarray]:
    """Split clothing pixels into upper and lower body: at the hip line, moved by colour in the
    waist band when the main ``top`` and ``bottom`` colours differ."""
    arms, legs, trunk = _groups(labels)
    upper = cloth & (arms | (trunk & (along < 1.0)))
    lower = cloth & (legs | (trunk & (along >= 1.0)))
    if not _colours_differ(top, bottom):
        return upper, lower
    band = cloth & (along > WAIST_BAND[0]) & (along < WAIST_BAND[1])
    pixels = lab[band]
    like_top = np.zeros_like(band)
    like_top[band] = top.log_likelihood(pixels) > bottom.log_likelihood(pixels)
    upper = (upper & ~band) | like_top
    lower = (lower & ~band) | (band & ~like_top)
    return _keep_attached(upper, cloth & (along < WAIST_BAND[0])), _keep_attached(lower, cloth & (along > WAIST_BAND[1]))


def _share_likelier(pixels: np.ndarray, top: colour.Gaussian, bottom: colour.Gaussian) -> float:
    """The share of (N, 3) Lab pixels likelier the bottom's colour than the top's."""
    return float(np.mean(bottom.log_likelihood(pixels) > top.log_likelihood(pixels)))


def _bottom_run_start(lab: np.ndarray, along: np.ndarray, region: np.ndarray,
                      is_bottom: Callable[[np.ndarray], bool]) -> float | None:
    """The top of the run of ``BOTTOM_STEP`` slices of ``region`` up from ``UPPER_LIMIT`` whose Lab
    pixels ``is_bottom`` says are a bottom's (None if the lowest slice is not, or holds under 10 pixels)."""
    start = None
    for high in np.arange(UPPER_LIMIT, WAIST_BAND[0], -BOTTOM_STEP):
        pixels = lab[region & (along > high - BOTTOM_STEP) & (along <= high)]
        if len(pixels) < 10 or not is_bottom(pixels):
            break
        start = float(high - BOTTOM_STEP)
    return start


def _bottom_start(lab: np.ndarray, along: np.ndarray, region: np.ndarray, top: colour.Gaussian,
                  bottom: colour.Gaussian) -> float | None:
    """Where a bottom of another colour begins on the torso axis: the top of the run of slices up from
    ``UPPER_LIMIT`` in which at least ``BOTTOM_SHARE`` of the pixels are likelier the bottom's colour
    than the top's. Whole slices, not pixels: a striped or printed top has pixels of the bottom's colour too."""
    return _bottom_run_start(lab, along, region, lambda pixels: _share_likelier(pixels, top, bottom) >= BOTTOM_SHARE)


def _top_run_end(lab: np.ndarray, along: np.ndarray, region: np.ndarray, is_top: Callable[[np.ndarray], bool]) -> float:
    """The bottom of the run of ``BOTTOM_STEP`` slices of ``region`` down from ``UPPER_LIMIT`` (to
    ``LONG_TOP_LIMIT`` at most) whose Lab pixels ``is_top`` says are the top's (``UPPER_LIMIT`` if the
    first is not, or holds under 10 pixels)."""
    end = UPPER_LIMIT
    for low in np.arange(UPPER_LIMIT, LONG_TOP_LIMIT, BOTTOM_STEP):
        pixels = lab[region & (along > low) & (along <= low + BOTTOM_STEP)]
        if len(pixels) < 10 or not is_top(pixels):
            break
        end = float(low + BOTTOM_STEP)
    return end


def _top_end(lab: np.ndarray, along: np.ndarray, region: np.ndarray, top: colour.Gaussian, bottom: colour.Gaussian) -> float:
    """Where a top that reaches past ``UPPER_LIMIT`` in its own colour ends on the torso axis: the
    bottom of the run of slices down from ``UPPER_LIMIT`` in which less than ``LONG_TOP_SHARE`` of the
    pixels are likelier the bottom's colour."""
    return _top_run_end(lab, along, region, lambda pixels: _share_likelier(pixels, top, bottom) < LONG_TOP_SHARE)


def _palette_shares(pixels: np.ndarray, models: list[colour.Gaussian]) -> np.ndarray:
    """The share of (N, 3) Lab pixels whose likeliest colour is each of ``models``."""
    best = np.argmax([m.log_likelihood(pixels) for m in models], axis=0)
    return np.bincount(best, minlength=len(models)) / max(len(pixels), 1)


def _pattern_bounds(lab: np.ndarray, along: np.ndarray, region: np.ndarray, samples: list[np.ndarray],
                    models: list[colour.Gaussian], torso_count: int) -> tuple[float | None, float]:
    """A top over a bottom of its main colour in another mix of colours (a leopard print under a
    black vest, a light coat over patterned trousers): (where the bottom begins, where the top ends).
    The bottom begins at the top of the run of slices up from ``UPPER_LIMIT`` whose shares of
    ``models`` are nearer the thighs' (``samples[1]``, Lab pixels) than the torso's (``samples[0]``) by
    ``PALETTE_RATIO`` (None if the lowest is not); where it does not, the top goes on down the slices
    nearer the torso's mix. ``models``: the torso's ``torso_count`` clusters, then the thighs'. (None,
    ``UPPER_LIMIT``) where the two mixes are alike, or where under ``NOVEL_SHARE`` of the thighs' pixels are
    of a colour the torso has not."""
    if len(models) < 2 or min(len(s) for s in samples) < 10:
        return None, UPPER_LIMIT
    top, bottom = (_palette_shares(s, models) for s in samples)
    if np.abs(top - bottom).sum() < PALETTE_DIFFER:
        return None, UPPER_LIMIT
    novel = np.array([i >= torso_count and not any(_same(m, t) for t in models[:torso_count]) for i, m in enumerate(models)])
    if bottom[novel].sum() < NOVEL_SHARE:  # the thighs bring no colour of their own: hair or a stud on a one-colour dress
        return None, UPPER_LIMIT

    def nearer_the_bottom(pixels: np.ndarray, ratio: float) -> bool:
        shares = _palette_shares(pixels, models)
        return bool(np.abs(shares - bottom).sum() < ratio * np.abs(shares - top).sum())

    start = _bottom_run_start(lab, along, region, lambda pixels: nearer_the_bottom(pixels, PALETTE_RATIO))
    if start is not None:
        return start, UPPER_LIMIT
    return None, _top_run_end(lab, along, region, lambda pixels: not nearer_the_bottom(pixels, 1.0))


def _belt_start(lab: np.ndarray, along: np.ndarray, region: np.ndarray, models: list[colour.Gaussian],
                skin_model: colour.Gaussian) -> float | None:
    """The top of the first ``BOTTOM_STEP`` slice of ``region`` from ``BELT_FROM`` down to ``UPPER_LIMIT``
    in which more than ``BELT_SHARE`` of the Lab pixels are further than ``SKIN_THRESHOLD`` from every
    one of ``models`` and from the skin: a belt between a top and a bottom of one palette (None if none)."""
    for high in np.arange(BELT_FROM, UPPER_LIMIT, BOTTOM_STEP):
        pixels = lab[region & (along > high) & (along <= high + BOTTOM_STEP)]
        if len(pixels) < 10:
            continue
        unlike = np.min([m.distance2(pixels) for m in models], axis=0) > SKIN_THRESHOLD
        if np.mean(unlike & (skin_model.distance2(pixels) > SKIN_THRESHOLD)) > BELT_SHARE:
            return float(high)
    return None


def _keep_attached(mask: np.ndarray, core: np.ndarray) -> np.ndarray:
    """The parts of ``mask`` connected to ``core`` (all of it if ``core`` is empty)."""
    count, labels = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)
    keep = np.unique(labels[core & mask])
    keep = keep[keep > 0]
    return np.isin(labels, keep) if len(keep) else mask


def _clean(mask: np.ndarray, person: np.ndarray) -> np.ndarray:
    """Open away speckle, drop small islands, fill small holes inside the person."""
    size = mask.shape[0]
    radius = max(1, size // 256)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, kernel)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count > 1:
        big = stats[1:, cv2.CC_STAT_AREA].max()
        mask = np.isin(labels, 1 + np.flatnonzero(stats[1:, cv2.CC_STAT_AREA] >= 0.02 * big)).astype(np.uint8)
    holes = (1 - mask).astype(np.uint8)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(holes, connectivity=4)
    small = 1 + np.flatnonzero(stats[1:, cv2.CC_STAT_AREA] < 0.01 * max(int(mask.sum()), 1))
    fill = np.isin(labels, small) & person
    return (mask > 0) | fill


class SkinClothingSegmenter:
    """Clothing = person minus bare skin, hair, head, hands and feet, split into upper and lower
    body at the hip line (moved by colour at the waist). Skin is a colour model seeded from the
    face and hands that must also beat the garment colours sampled on the torso and thighs. That
    first guess is then recut by GrabCut, seeded with the torso (garment) and the face, hands, the head
    above ``NECK_LINE`` (a collar rises above the shoulders) and (for an upper-body garment) the legs past
    ``UPPER_LIMIT`` (past where a tunic's own colour ends over a bottom of another colour, read on the
    thighs or, where they are in the tunic's colour, on the shins), the feet and, where the top and the
    bottom differ in colour (or, with one main colour, in their mix of colours), the body below where the
    bottom's colour takes over, or below a belt between the two (not garment): a brown or beige
    knit the skin model took for skin comes back with the torso's colours. A garment's ``reach`` keeps
    the torso seed above its hem and, for a top, the trunk and legs well below its hem out (a crop top)."""

    def segment(self, rgb: np.ndarray, keypoints: np.ndarray, visibility: np.ndarray,
                person: np.ndarray, classes: Sequence[str], reach: float | None = None) -> np.ndarray:
        size = person.shape[0]
        lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB)
        labels = part_map(keypoints, size)
        grid = _pixel_centres(size, size)
        along = _axis_position(keypoints, grid)
        arms, legs, trunk = _groups(labels)
        body = person & (arms | legs | trunk)
        seeds = skin.seed_mask(keypoints, visibility, person)
        model = skin.skin_model(lab, seeds)
        cores = [body & trunk & (along > 0.2) & (along < 0.8), body & legs & (along > 1.3) & (along < 1.9),
                 body & legs & (along > SHIN_BAND[0]) & (along < SHIN_BAND[1])]
        palettes = [colour.clusters(lab[core], 3) for core in cores]
        found = [[g for g in palette if model.chroma_distance2(g.mean[None])[0] > BARE] for palette in palettes]
        garments = found[0] + found[1]
        cloth = body & ~_bare_skin(lab, body, model, garments)
        cloth &= ~_hair(lab, keypoints, labels, grid, along, person, model, garments)
        main = [max(g, key=lambda c: c.count) if g else None for g in found]
        upper, lower = _upper_lower(lab, labels, along, cloth, main[0], main[1])
        wants_upper, wants_lower = (any(c in group for c in classes) for group in (UPPER_CLASSES, LOWER_CLASSES))
        mask = (upper if wants_upper else np.zeros_like(person)) | (lower if wants_lower else np.zeros_like(person))
        if not wants_upper:  # a lower-body garment alone keeps the colour split (no torso seed to start from)
            return _clean(mask, person) if mask.any() else mask
        erosion = 2 * max(1, int(CORE_EROSION * size)) + 1
        core_end = TORSO_CORE[1] if reach is None else min(TORSO_CORE[1], reach - REACH_SEED_MARGIN)
        core = body & trunk & (along > TORSO_CORE[0]) & (along < core_end)
        if wants_lower:
            core |= body & (along > SKIRT_CORE[0]) & (along < SKIRT_CORE[1])
        core = cv2.erode(core.astype(np.uint8), np.ones((erosion, erosion), np.uint8)) > 0
        seeds[seeds] = model.distance2(lab[seeds]) < SKIN_THRESHOLD  # a hand on the garment is no skin seed
        never = ~person | seeds | (person & (labels == PARTS.index("head")) & (along < -NECK_LINE))
        if wants_lower:  # a dress: everything the skin model calls clothing, recut
            mask = grabcut(rgb, person, cloth, core, never)
        else:
            feet = np.isin(labels, FEET)  # the cut sees no street now, and shoes could join the garment's colours
            never |= feet
            end, start, region = UPPER_LIMIT, None, cloth & (trunk | legs)
            if _colours_differ(main[0], main[1]):  # a bottom of another colour, which GrabCut would take back
                start = _bottom_start(lab, along, region, main[0], main[1])
                if start is None:
                    end = _top_end(lab, along, region, main[0], main[1])
            elif _colours_differ(main[0], main[2]) and (cloth & cores[2]).sum() >= SHIN_CLOTHED * cores[2].sum():
                # the thighs in the top's colour and the shins clothed in another: a tunic over trousers
                end = _top_end(lab, along, region, main[0], main[2])
            else:  # one main colour in other mixes (a leopard print, a coat over a print): compare the mixes
                mixes = palettes[0] + palettes[1]
                start, end = _pattern_bounds(lab, along, region, [lab[cloth & c] for c in cores[:2]], mixes, len(palettes[0]))
                if start is None and end == UPPER_LIMIT and mixes:  # one palette: look for a belt
                    start = _belt_start(lab, along, body & trunk, mixes, model)
                    if start is not None:  # the sure-garment seed ends at the belt too
                        core &= along <= start
            if start is not None:
                never |= (trunk | legs) & (along > start) & ~core
            never |= legs & (along > end)
            if reach is not None:
                limit = reach + REACH_LIMIT_MARGIN
                if limit >= UPPER_LIMIT:  # a top down to the hips may be worn as a tunic; a short one keeps to its hem
                    limit = max(limit, end)
                never |= (trunk | legs) & (along > limit)
            mask = grabcut(rgb, person, _clean(mask, person) if mask.any() else mask, core, never)
        return _clean(mask, person) if mask.any() else mask


def boundary_points(mask: np.ndarray) -> np.ndarray:
    """(N, 2) float32 pixel-centre (x, y) of every outer and inner contour pixel of ``mask``."""
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return np.zeros((0, 2), np.float32)
    return np.concatenate([c.reshape(-1, 2) for c in contours]).astype(np.float32) + 0.5

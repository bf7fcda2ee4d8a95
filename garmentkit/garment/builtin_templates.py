"""Generate garment templates from the body model's helper bodysuit (no hand-placed vertices).

A recipe says where a garment ends. The template is made in four steps:

1. **Cut** anny's ``helper-tights`` bodysuit (clean quads just off the skin): a vertical tube
   around the neck opens the neckline (round in front, flatter behind); per arm, a plane across the arm at the sleeve end (or a
   near-vertical plane at the shoulder for an armhole) takes off the rest of the arm; a horizontal
   plane takes off the legs. The armpits are let down a little, as cloth hangs there. Each cut removes only the piece connected to its seed (wrist, ankles,
   head), so cuts are clean curves, not jagged dominant-bone labels.
2. **Skirt** (dresses): rings lofted from the torso's hip boundary down to the hem, one tube
   around both legs.
3. **Subdivide** (Loop) for a smooth surface.
4. **Ease**: vertices move off the body to a gap that grows from the collar and shoulders (which
   stay within the contact threshold) to the hem and sleeve ends; below the chest the torso drapes
   like cloth hanging from above (the convex hull of the body cross-sections over a height window,
   so it bridges hollows and spans both legs); nothing ends up inside the body.

Heights are set relative to the canonical body's keypoints, so the recipes read as "hem at the
hips" or "sleeve at mid upper arm".
"""

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.interpolate import RegularGridInterpolator
from scipy.spatial import ConvexHull

from garmentkit.body.model import PART_NAMES, BodyModel
from garmentkit.errors import ConfigError
from garmentkit.garment.assemble import bundle_from_mesh
from garmentkit.garment.cutting import (
    Field,
    boundary_loops,
    connected_side,
    cut_away,
    face_edges,
    neck_field,
    plane_field,
    smooth,
)
from garmentkit.geometry import MeshQuery

#: Body parts whose cross-sections a draped torso or skirt hangs around (not the arms).
DRAPE_PARTS = ("torso", "pelvis", "thigh_l", "thigh_r", "calf_l", "calf_r")
#: Recipe height of the lowest torso cut that stays one tube (the bodysuit's crotch is lower);
#: longer garments get a skirt lofted from there.
SKIRT_TOP = -0.07
#: How far above a height the body cross-sections the cloth hangs around reach (from the bust down,
#: a loose top falls straight).
HANG_M = 0.25
#: Height step of the drape table.
GRID_STEP_M = 0.01


@dataclass(frozen=True)
class GarmentRecipe:
    """Where a generated garment ends and how loose it is.

    ``sleeve_end``: along the arm, 0 = shoulder keypoint, 1 = elbow, 2 = wrist; ``None`` cuts an
    armhole at the shoulder. ``hem``: 1 = shoulder height, 0 = hip keypoints, -1 = knees.
    ``neck``: half-width, front and back reach of the neckline tube around the neck centre
    (metres; a longer front reach gives a lower front neckline). Eases are gaps to the body.
    """

    name: str
    description: str
    sleeve_end: float | None
    hem: float
    neck: tuple[float, float, float] = (0.075, 0.10, 0.07)
    ease_chest_m: float = 0.016
    ease_hem_m: float = 0.035
    ease_cuff_m: float = 0.025
    subdivisions: int = 1


BUILTIN_RECIPES: dict[str, GarmentRecipe] = {
    r.name: r for r in (
        GarmentRecipe("tshirt", "short-sleeved T-shirt, sleeves to mid upper arm, hem at the hips", 0.55, -0.05),
        GarmentRecipe("longsleeve", "long-sleeved top, cuffs at the wrists, hem at the hips", 1.9, -0.05,
                      ease_cuff_m=0.008),
        GarmentRecipe("sleeveless", "sleeveless top with armholes, hem at the hips", None, -0.05),
        GarmentRecipe("dress", "sleeveless dress from the shoulders to just above the knees, one-tube skirt",
                      None, -0.93, neck=(0.09, 0.12, 0.075), ease_hem_m=0.05),
    )
}


@dataclass
class _Landmarks:
    """Canonical-body reference points the recipes are expressed in."""

    shoulder: dict[str, np.ndarray]
    elbow: dict[str, np.ndarray]
    wrist: dict[str, np.ndarray]
    shoulder_z: float
    hip_z: float
    knee_z: float
    ankles: np.ndarray
    head: np.ndarray
    armpit: dict[str, np.ndarray]

    @classmethod
    def of(cls, body: BodyModel) -> "_Landmarks":
        k = dict(zip(body.keypoint_names, body.rest_keypoints.astype(np.float64)))
        side = {"l": "left", "r": "right"}
        return cls(
            shoulder={s: k[f"{n}_shoulder"] for s, n in side.items()},
            elbow={s: k[f"{n}_elbow"] for s, n in side.items()},
            wrist={s: k[f"{n}_wrist"] for s, n in side.items()},
            shoulder_z=float((k["left_shoulder"][2] + k["right_shoulder"][2]) / 2),
            hip_z=float((k["left_hip"][2] + k["right_hip"][2]) / 2),
            knee_z=float((k["left_knee"][2] + k["right_knee"][2]) / 2),
            ankles=(k["left_ankle"] + k["right_ankle"]) / 2,
            head=(k["left_ear"] + k["right_ear"]) / 2,
            armpit={s: _armpit(body, s) for s in side},
        )

    def height(self, level: float) -> float:
        """Canonical z of a recipe height (1 shoulders, 0 hips, -1 knees)."""
        top = self.shoulder_z if level >= 0 else self.knee_z
        return self.hip_z + abs(level) * (top - self.hip_z)

    def arm_point(self, side: str, s: float) -> tuple[np.ndarray, np.ndarray]:
        """Point at arm parameter ``s`` (0 shoulder, 1 elbow, 2 wrist) and the arm direction there."""
        a, b = (self.shoulder[side], self.elbow[side]) if s <= 1 else (self.elbow[side], self.wrist[side])
        t = s if s <= 1 else s - 1
        return a + t * (b - a), (b - a) / np.linalg.norm(b - a)

    def arm_parameter(self, side: str, points: np.ndarray) -> np.ndarray:
        """(N,) arm parameter of each point: projection onto the nearer of upper arm and forearm."""
        best, param = np.full(len(points), np.inf), np.zeros(len(points))
        for start, a, b in ((0.0, self.shoulder[side], self.elbow[side]), (1.0, self.elbow[side], self.wrist[side])):
            t = (points - a) @ (b - a) / np.dot(b - a, b - a)
            foot = a + np.clip(t, 0, 1)[:, None] * (b - a)
            dist = np.linalg.norm(points - foot, axis=1)
            closer = dist < best
            best[closer], param[closer] = dist[closer], start + t[closer]
        return param

    def armhole(self, side: str) -> Field:
        """Near-vertical plane just outside the shoulder keypoint, positive towards the arm."""
        sign = 1.0 if side == "l" else -1.0
        origin = self.shoulder[side] + np.array([sign * 0.005, 0.0, 0.0])
        return plane_field(origin, np.array([sign, 0.0, 0.0]))


def _armpit(body: BodyModel, side: str) -> np.ndarray:
    """Bottom of the crease between torso and arm ``side``: the lowest body points where torso and
    arm skinning regions meet (median of the five lowest)."""
    parts = body.vertex_parts
    torso = parts == PART_NAMES.index("torso")
    arm = np.isin(parts, [PART_NAMES.index(f"{p}_{side}") for p in ("shoulder", "upperarm")])
    edges = face_edges(body.faces)
    meet = np.unique(np.concatenate([edges[torso[edges[:, 0]] & arm[edges[:, 1]], 0],
                                     edges[arm[edges[:, 0]] & torso[edges[:, 1]], 1]]))
    points = body.rest_vertices[meet].astype(np.float64)
    return np.median(points[np.argsort(points[:, 2])[:5]], axis=0)


def _tights(body: BodyModel) -> tuple[np.ndarray, np.ndarray]:
    helper = getattr(body, "helper_mesh", None)
    if helper is None:
        raise ConfigError(f"body model '{body.name}' has no helper bodysuit to cut built-in garments from (use body.model=anny)")
    vertices, quads, _ = helper("helper-tights")
    return vertices.astype(np.float64), trimesh.geometry.triangulate_quads(quads).astype(np.int64)


Plane = tuple[np.ndarray, np.ndarray]  # a point and the unit normal pointing away from the garment


def _end_planes(recipe: GarmentRecipe, marks: _Landmarks) -> list[Plane]:
    """Planes of the open ends across a tube: the bottom hem and the sleeve ends."""
    planes = [(np.array([0.0, 0.0, marks.height(recipe.hem)]), np.array([0.0, 0.0, -1.0]))]
    if recipe.sleeve_end is not None:
        planes += [marks.arm_point(side, recipe.sleeve_end) for side in ("l", "r")]
    return planes


def _cut(recipe: GarmentRecipe, marks: _Landmarks, vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    neck_centre = (marks.shoulder["l"] + marks.shoulder["r"]) / 2
    vertices, faces = cut_away(vertices, faces, neck_field(neck_centre, *recipe.neck), marks.head)
    hem, *sleeve_ends = _end_planes(recipe, marks)
    arms = [plane_field(*plane) for plane in sleeve_ends] or [marks.armhole(side) for side in ("l", "r")]
    for side, arm in zip(("l", "r"), arms):
        vertices, faces = cut_away(vertices, faces, arm, marks.wrist[side])
    z_cut = max(hem[0][2], marks.height(SKIRT_TOP))
    return cut_away(vertices, faces, plane_field(np.array([0.0, 0.0, z_cut]), hem[1]), marks.ankles)


def _loft_skirt(vertices: np.ndarray, faces: np.ndarray, z_hem: float) -> tuple[np.ndarray, np.ndarray]:
    """Extrude the lowest boundary loop straight down to ``z_hem`` in rings about 1.5 edges apart
    (the skirt's shape comes from the drape)."""
    loops = boundary_loops(faces)
    loop = min(loops, key=lambda ids: vertices[ids, 2].mean())
    z_top = vertices[loop, 2].mean()
    spacing = np.linalg.norm(vertices[loop] - vertices[np.roll(loop, -1)], axis=1).mean()
    rings = max(1, int(round((z_top - z_hem) / (1.5 * spacing))))
    new_vertices, new_faces, previous = [vertices], [faces], loop
    for k in range(1, rings + 1):
        ring = vertices[loop].copy()
        ring[:, 2] = z_top + (z_hem - z_top) * k / rings
        ids = np.arange(len(ring)) + sum(len(v) for v in new_vertices)
        a, b = previous, np.roll(previous, -1)
        a2, b2 = ids, np.roll(ids, -1)
        new_faces.append(np.concatenate([np.stack([b, a, a2], 1), np.stack([b, a2, b2], 1)]))
        new_vertices.append(ring)
        previous = ids
    return np.concatenate(new_vertices), np.concatenate(new_faces)


def _upper_envelope(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The least concave function over increasing ``x`` that is >= ``y`` (cloth pulled taut over bumps)."""
    hull: list[int] = []
    for i in range(len(x)):
        while len(hull) >= 2:
            a, b = hull[-2], hull[-1]
            if (x[b] - x[a]) * (y[i] - y[a]) - (y[b] - y[a]) * (x[i] - x[a]) >= 0:
                hull.pop()
            else:
                break
        hull.append(i)
    return np.interp(x, x[hull], y[hull])


class _Drape:
    """Radius of the cloth hanging around the body at each height and angle: the convex hull of the
    body's (non-arm) cross-sections from that height up ``HANG_M`` (from the skirt top for a skirt),
    then pulled taut from top to bottom (concave in height) so it bridges the small of the back."""

    def __init__(self, body: BodyModel, z_low: float, z_high: float, skirt_top: float) -> None:
        parts = [PART_NAMES.index(p) for p in DRAPE_PARTS]
        points = body.rest_vertices[np.isin(body.vertex_parts, parts)].astype(np.float64)
        self.heights = np.arange(z_low - GRID_STEP_M, z_high + 2 * GRID_STEP_M, GRID_STEP_M)
        self.angles = np.linspace(-np.pi, np.pi, 361)
        directions = np.stack([np.cos(self.angles), np.sin(self.angles)], axis=1)
        radii, centres = [], []
        for z in self.heights:
            window = points[(points[:, 2] >= z) & (points[:, 2] <= max(z, skirt_top) + HANG_M), :2]
            centre = np.array([0.0, (window[:, 1].min() + window[:, 1].max()) / 2])
            hull = window[ConvexHull(window).vertices]  # counter-clockwise
            edge = np.roll(hull, -1, axis=0) - hull
            normal = np.stack([edge[:, 1], -edge[:, 0]], axis=1) / np.linalg.norm(edge, axis=1, keepdims=True)
            offset = ((hull - centre) * normal).sum(axis=1)
            facing = directions @ normal.T
            radii.append(np.where(facing > 1e-9, offset / np.where(facing > 1e-9, facing, 1), np.inf).min(axis=1))
            centres.append(centre[1])
        self.centre_y = np.array(centres)
        radii = np.stack([_upper_envelope(self.heights, column) for column in np.array(radii).T], axis=1)
        self.radius = RegularGridInterpolator((self.heights, self.angles), radii)

    def apply(self, vertices: np.ndarray, ease: np.ndarray, weight: np.ndarray) -> np.ndarray:
        """Move vertices radially out to the drape radius plus ``ease`` (blended by ``weight``)."""
        z = np.clip(vertices[:, 2], self.heights[0], self.heights[-1])
        offset = vertices[:, :2] - np.stack([np.zeros(len(z)), np.interp(z, self.heights, self.centre_y)], axis=1)
        r = np.linalg.norm(offset, axis=1)
        target = self.radius(np.stack([z, np.arctan2(offset[:, 1], offset[:, 0])], axis=1)) + ease
        grow = weight * np.maximum(target - r, 0.0)
        out = vertices.copy()
        out[:, :2] += offset / np.maximum(r, 1e-9)[:, None] * grow[:, None]
        return out


def _smoothstep(edge0: float, edge1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _lower_armpits(vertices: np.ndarray, marks: _Landmarks, depth: float = 0.035, radius: float = 0.06) -> np.ndarray:
    """Let the cloth at each armpit hang ``depth`` below the crease between arm and torso (where it
    could not keep any ease), fading out over ``radius``."""
    out = vertices.copy()
    for side in ("l", "r"):
        d = np.linalg.norm(vertices - marks.armpit[side], axis=1) / radius
        out[:, 2] -= depth * np.clip(1 - d**2, 0, None) ** 2
    return out


def _ease_targets(recipe: GarmentRecipe, marks: _Landmarks, vertices: np.ndarray, faces: np.ndarray,
                  ease_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Per vertex: the gap to keep from the body, and how much the torso drape applies.

    On the torso the gap grows from ``ease_m`` at shoulder height to the chest ease at the armpits
    and the hem ease at the hem; on a sleeve from ``ease_m`` at the shoulder to the cuff ease at its
    end, blended over 3 cm past the armhole plane. The drape fades in over 15 cm below the armpits.
    """
    z_hem = marks.height(recipe.hem)
    z_collar, z_armpit = marks.shoulder_z, marks.shoulder_z - 0.10
    torso_ease = np.interp(vertices[:, 2], [z_hem, z_armpit, z_collar], [recipe.ease_hem_m, recipe.ease_chest_m, ease_m])
    ease, sleeve_weight = torso_ease, np.zeros(len(vertices))
    if recipe.sleeve_end is not None:
        for side in ("l", "r"):
            armhole = marks.armhole(side)
            sleeve = connected_side(vertices, faces, armhole, marks.wrist[side])
            s = marks.arm_parameter(side, vertices)
            cuff = np.interp(s, [0.0, 0.3, recipe.sleeve_end], [ease_m, recipe.ease_chest_m, recipe.ease_cuff_m])
            w = sleeve * _smoothstep(0.0, 0.03, armhole(vertices))
            ease = (1 - w) * ease + w * cuff
            sleeve_weight = np.maximum(sleeve_weight, w)
    return ease, (1 - sleeve_weight) * _smoothstep(z_armpit, z_armpit - 0.15, vertices[:, 2])


def _ease(recipe: GarmentRecipe, marks: _Landmarks, vertices: np.ndarray, faces: np.ndarray,
          body: BodyModel, ease_m: float) -> np.ndarray:
    """Move the cut surface off the body to its ease, drape the torso, smooth, and push out of the
    body whatever smoothing pulled closer than ``ease_m``; hem and sleeve ends stay in their planes."""
    ease, drape_weight = _ease_targets(recipe, marks, vertices, faces, ease_m)
    drape = _Drape(body, marks.height(recipe.hem), marks.shoulder_z, marks.height(SKIRT_TOP))
    planes = _loops_on_planes(vertices, faces, _end_planes(recipe, marks))
    query = MeshQuery(body.rest_vertices, body.faces)
    out = vertices.copy()
    for _ in range(3):
        normals = trimesh.Trimesh(out, faces, process=False).vertex_normals
        gap = query.signed_distance(out)
        out = out + normals * np.maximum(ease - gap, 0.0)[:, None]
        out = drape.apply(out, ease, drape_weight)
        out = _keep_on_planes(smooth(out, faces, 4), planes)
    out = _keep_on_planes(smooth(out, faces, 15), planes)
    return query.push_outside(out, ease_m).astype(np.float64)


def _loops_on_planes(vertices: np.ndarray, faces: np.ndarray, planes: list[Plane]) -> list[tuple[np.ndarray, Plane]]:
    """Boundary loops lying on one of ``planes``, with that plane."""
    found = []
    for loop in boundary_loops(faces):
        for origin, normal in planes:
            if np.abs((vertices[loop] - origin) @ normal).max() < 1e-5:
                found.append((loop, (origin, normal)))
    return found


def _keep_on_planes(vertices: np.ndarray, loops: list[tuple[np.ndarray, Plane]]) -> np.ndarray:
    out = vertices.copy()
    for loop, (origin, normal) in loops:
        out[loop] -= ((out[loop] - origin) @ normal)[:, None] * normal
    return out


def make_template(recipe: GarmentRecipe, body: BodyModel, ease_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The canonical-frame template of ``recipe``: (M, 3) float32 vertices, (F, 3) int64 triangles.

    ``ease_m`` is the smallest gap to the body (collar and shoulders).
    """
    marks = _Landmarks.of(body)
    vertices, faces = _cut(recipe, marks, *_tights(body))
    if recipe.hem < SKIRT_TOP:
        vertices, faces = _loft_skirt(vertices, faces, marks.height(recipe.hem))
    if recipe.subdivisions:
        vertices, faces = trimesh.remesh.subdivide_loop(vertices, faces, iterations=recipe.subdivisions)
    vertices = _ease(recipe, marks, _lower_armpits(vertices, marks), faces, body, ease_m)
    return vertices.astype(np.float32), faces.astype(np.int64)


def write_generated_bundle(recipe: GarmentRecipe, target: Path, body: BodyModel, cfg) -> Path:
    """Make ``recipe``'s template, bind it and write the bundle (with preview) to ``target``.

    ``cfg`` is the composed config: ``garment_build`` (contact threshold, smallest ease, skinning
    size) and ``synth.pose`` (the poses the contact anchors are fitted over).
    """
    build = cfg.garment_build
    vertices, faces = make_template(recipe, body, build.ease_m)
    params = {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(recipe).items() if k not in ("name", "description")}
    source = {"generator": f"{__name__}.make_template", "helper_mesh": "helper-tights", "recipe": params,
              "ease_m": build.ease_m, "contact_threshold_m": build.contact_threshold_m}
    return bundle_from_mesh(target, vertices, faces, body, cfg, description=recipe.description, source=source).path

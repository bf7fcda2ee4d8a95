"""``add-garment``: turn a user's OBJ into a garment bundle on the canonical body.

Steps: read and clean the OBJ (``obj_input``), split it into parts (connected components), find
its units and up axis and put it on the body (``align``), pick one part, decimate it if large,
refine the fit, derive its binding and classes (``derive``), write the bundle with a preview. The
OBJ's UVs and material texture go into the bundle when they survive (no decimation, UVs in
[0, 1]); otherwise the bundle gets an xatlas atlas and the default fabric, and a note says why.
"""

import hashlib
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from garmentkit.body.model import BodyModel
from garmentkit.errors import InputError
from garmentkit.garment.align import SCALE_SLACK, UNITS, Placement, fit_similarity, fit_to_body, median_distance, place
from garmentkit.garment.assemble import bundle_from_mesh
from garmentkit.garment.bundle import KINDS, PREVIEW_FILE, GarmentBundle, GarmentEntry, load_bundle
from garmentkit.garment.hems import free_hems
from garmentkit.garment.obj_input import ObjMesh, decimate, read_obj, select_faces
from garmentkit.garment.obj_material import material_texture
from garmentkit.garment.parts import choose_part, split_parts
from garmentkit.garment.uv import UVMap
from garmentkit.geometry import MeshQuery
from garmentkit.paths import user_garments_dir

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


@dataclass
class ImportOptions:
    """What the user asked for on the command line."""

    name: str | None = None
    kind: str | None = None
    units: str = "auto"
    part: str | None = None
    force: bool = False


@dataclass
class ImportResult:
    """The written bundle, its preview and what the user should be told."""

    bundle: GarmentBundle
    preview: Path
    notes: list[str] = field(default_factory=list)


def bundle_target(name: str, force: bool, registered: Mapping[str, GarmentEntry]) -> Path:
    """The bundle folder for ``name`` in the user's garments folder. Refuses names that would
    escape it, names a built-in or plugin garment of ``registered`` has, and an existing garment
    without ``force``."""
    root = user_garments_dir().resolve()
    if not _NAME.match(name) or (root / name).resolve().parent != root:
        raise InputError(f"garment name '{name}' is not allowed: use letters, digits, '_', '-' or '.' "
                         f"(it names a folder in {root})")
    target = root / name
    entry = registered.get(name)
    if entry is not None and entry.path.resolve().parent != root:
        raise InputError(f"garment name '{name}' is already used by {entry.path} (registered by {entry.plugin}); "
                         "choose another --name")
    if target.exists() and not force:
        raise InputError(f"garment '{name}' already exists in {root}; pass --force to replace it or choose another --name")
    return target


def default_name(path: Path, part: int | None) -> str:
    """File stem made safe as a folder name (plus ``_partK`` for one part of an outfit)."""
    stem = re.sub(r"[^A-Za-z0-9_-]+", "_", path.stem).strip("_-").lower() or "garment"
    return f"{stem}_part{part}" if part is not None else stem


def _check_options(options: ImportOptions, registered: Mapping[str, GarmentEntry]) -> None:
    if options.kind is not None and options.kind not in KINDS:
        raise InputError(f"--kind '{options.kind}' is not one of {', '.join(KINDS)}")
    if options.units != "auto" and options.units not in UNITS:
        raise InputError(f"--units '{options.units}' is not one of auto, {', '.join(UNITS)}")
    if options.name is not None:
        bundle_target(options.name, options.force, registered)  # refuse a bad name before the heavy work


def _placement(mesh: ObjMesh, body: BodyModel, query: MeshQuery, options: ImportOptions, cfg) -> Placement:
    units = None if options.units == "auto" else options.units
    placement = place(mesh.vertices, body, query, units, cfg.garment_build.ease_m, cfg.add_garment.fit_iterations)
    if placement is None:
        extent = float(np.ptp(mesh.vertices, axis=0).max())
        raise InputError(f"the mesh is {extent:g} units across: no unit ({', '.join(UNITS)}) makes it "
                         "garment-sized; pass --units")
    _check_residual(placement.residual_m, cfg)
    if not placement.wraps:
        raise InputError(f"the garment is not on the body: under no reading of its units and up axis does it go "
                         f"around the body (best: {placement.units}, {placement.up_axis.upper()} up, on one side of it); "
                         "model it on a body standing at the origin in the A-pose, or pass --units")
    return placement


def _check_residual(residual: float, cfg) -> None:
    limit = cfg.add_garment.max_fit_residual_m
    if residual > limit:
        raise InputError(f"the garment is not on the body: aligned, it stays a median {residual:.3f} m from the "
                         f"body surface (add_garment.max_fit_residual_m={limit}); model it on a body standing "
                         "at the origin in the A-pose")


def _obj_uv(garment: ObjMesh, had_uv: bool, path: Path, notes: list[str]) -> UVMap | None:
    """The OBJ's own UVs (and its material's texture) for the bundle, or None for an atlas; a note
    says which."""
    atlas = "made a UV atlas with the default fabric texture"
    if garment.uv is None:
        notes.append(f"decimation does not keep UVs: {atlas}" if had_uv else f"the OBJ has no UVs (a vt on every face corner): {atlas}")
        return None
    if garment.uv.min() < 0 or garment.uv.max() > 1:
        notes.append(f"UVs outside [0, 1] (a tiling texture) are not supported: {atlas}")
        return None
    texture = material_texture(path)
    notes.append(f"kept the OBJ's UVs; texture {texture.name} from its material" if texture is not None
                 else "kept the OBJ's UVs; no texture in its material: the default fabric texture")
    return UVMap(garment.uv.astype(np.float32), garment.uv_faces, texture)


def import_garment(path: Path, options: ImportOptions, cfg, body_factory: Callable[[], BodyModel],
                   registered: Mapping[str, GarmentEntry]) -> ImportResult:
    """Read, place, fit, bind and write the garment in ``path`` (``cfg``: the typed config;
    ``registered``: the garments already registered, whose names are taken); any problem is an
    ``InputError``. The OBJ is read and checked before ``body_factory()`` loads the body model, so
    bad input fails at once."""
    path = Path(path)
    _check_options(options, registered)
    limits, notes = cfg.add_garment, []
    mesh = read_obj(path, limits.max_faces)
    body = body_factory()
    query = MeshQuery(body.rest_vertices, body.faces)
    placement = _placement(mesh, body, query, options, cfg)
    notes.append(f"read {path.name}: {len(mesh.vertices)} vertices, {len(mesh.faces)} triangles; "
                 f"units {placement.units}, {placement.up_axis.upper()} up")
    parts = split_parts(mesh, placement.transform.apply(mesh.vertices), body, query, notes)
    index = choose_part(parts, options.part, path)
    name = options.name or default_name(path, index)
    target = bundle_target(name, options.force, registered)

    chosen = parts[index or 0].vertices
    garment = select_faces(mesh, np.isin(mesh.faces, chosen).all(axis=1))
    if len(garment.faces) > limits.target_faces:
        dense, garment = len(garment.faces), decimate(garment, limits.target_faces)
        notes.append(f"decimated {dense} triangles to {len(garment.faces)} (add_garment.target_faces={limits.target_faces})")
    if len(garment.vertices) > limits.max_vertices:
        raise InputError(f"the garment has {len(garment.vertices)} vertices after decimation, more than "
                         f"add_garment.max_vertices={limits.max_vertices}")

    factor = UNITS[placement.units]
    transform = fit_similarity(garment.vertices, query, placement.transform, (factor / SCALE_SLACK, factor * SCALE_SLACK),
                               cfg.garment_build.ease_m, limits.fit_iterations)
    aligned = transform.apply(garment.vertices)
    residual = median_distance(aligned, query)
    _check_residual(residual, cfg)
    vertices = fit_to_body(aligned, garment.faces, query, cfg.garment_build.ease_m).astype(np.float32)
    uv = _obj_uv(garment, mesh.uv is not None, path, notes)
    free = free_hems(garment.faces, query.closest(vertices).distance, cfg.garment_build.contact_threshold_m)
    source = {"obj": str(path.resolve()), "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
              "units": placement.units, "up_axis": placement.up_axis, "part": index,
              "scale": round(transform.scale, 6), "fit_residual_m": round(residual, 5)}
    description = f"imported from {path.name}" + (f" (part {index})" if index is not None else "")
    written = bundle_from_mesh(target, vertices, garment.faces, body, cfg, description=description, source=source,
                               kind=options.kind, free=free, uv=uv)
    if written.kind != written.inferred_kind:
        notes.append(f"kind {written.kind} (given) instead of {written.inferred_kind} (inferred)")
    return ImportResult(load_bundle(target), target / PREVIEW_FILE, notes)

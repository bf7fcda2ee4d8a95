"""The garment bundle format: a folder with ``garment.yaml``, the template mesh and derived data.

``garment.yaml`` (declarative)::

    format_version: 1
    name: tshirt                 # = folder name
    kind: top                    # top | dress | skirt | pants | other
    description: ...
    body_model: anny             # the body whose canonical A-pose frame the mesh is in
    units: m                     # metres, Z up, body faces -Y (see garmentkit.body.model)
    template: template.obj       # triangle mesh
    derived: derived.npz         # contacts, anchors, skinning (see GarmentBinding)
    uv: uv.npz                   # texture coordinates per face corner, or null (no UVs)
    texture: texture.png         # the image the UVs index (any file OpenCV reads), or null; needs uv
    output_size: 3120            # vertex count = network output size
    segmentation_classes: [upper_clothes]
    preview: preview.png
    source: {...}                # how the template was made (generator or imported OBJ)
    checkpoint: checkpoint       # shipped CRNet checkpoint folder (safetensors + JSON), or null

``uv.npz`` holds ``uv`` (T, 2) float32 in [0, 1] (OBJ convention, v up: image pixel
(u * width, (1 - v) * height)) and ``uv_faces`` (F, 3) int64, the ``uv`` row of each corner of each
template face. UVs are per face corner, so seams need no vertex split and the vertex count stays the
output size (``garmentkit.garment.uv``). Bundles without ``uv`` load with ``GarmentBundle.uv`` None.

Every array in ``derived.npz`` and ``uv.npz`` is loaded with ``allow_pickle=False``.
"""

import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
import yaml

from garmentkit.atomic import write_folder_atomic
from garmentkit.errors import BundleError
from garmentkit.garment.binding import GarmentBinding
from garmentkit.garment.uv import UVMap, read_texture

FORMAT_VERSION = 1
KINDS = ("top", "dress", "skirt", "pants", "other")
SEGMENTATION_CLASSES = ("upper_clothes", "dress", "skirt", "pants")
TEMPLATE_FILE = "template.obj"
DERIVED_FILE = "derived.npz"
#: The file that makes a folder a garment bundle.
BUNDLE_FILE = "garment.yaml"
PREVIEW_FILE = "preview.png"
UV_FILE = "uv.npz"
TEXTURE_FILE = "texture.png"
#: The file that makes a folder a checkpoint (``garmentkit.train.checkpoint``).
CHECKPOINT_META_FILE = "checkpoint.json"


@dataclass(frozen=True)
class GarmentEntry:
    """Where a registered garment bundle lives and which plugin registered it."""

    name: str
    path: Path
    plugin: str


@dataclass
class GarmentSpec:
    """The declarative part of a bundle (``garment.yaml``)."""

    name: str
    kind: str
    output_size: int
    segmentation_classes: list[str]
    description: str = ""
    body_model: str = "anny"
    units: str = "m"
    template: str = TEMPLATE_FILE
    derived: str = DERIVED_FILE
    uv: str | None = None
    texture: str | None = None
    preview: str = PREVIEW_FILE
    source: dict[str, Any] = field(default_factory=dict)
    checkpoint: str | None = None
    torso_reach: float | None = None  # derive.torso_reach: how far down the torso the garment goes (None: not known)
    format_version: int = FORMAT_VERSION


@dataclass
class GarmentBundle:
    """A loaded, validated garment: spec, canonical template mesh and its binding to the body."""

    path: Path
    spec: GarmentSpec
    vertices: np.ndarray  # (M, 3) float32, canonical frame, metres
    faces: np.ndarray  # (F, 3) int64
    binding: GarmentBinding
    uv: UVMap | None = None  # per-corner texture coordinates and texture, when the bundle has them

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def output_size(self) -> int:
        return self.spec.output_size

    def file(self, relative: str) -> Path:
        return self.path / relative


def _fail(path: Path, message: str) -> None:
    raise BundleError(f"garment bundle {path}: {message}")


def _read_spec(path: Path) -> GarmentSpec:
    spec_file = path / BUNDLE_FILE
    if not spec_file.is_file():
        _fail(path, f"missing {BUNDLE_FILE}")
    try:
        raw = yaml.safe_load(spec_file.read_text())
    except (OSError, yaml.YAMLError) as exc:
        _fail(path, f"{BUNDLE_FILE} is not readable YAML ({' '.join(str(exc).split())[:120]})")
    if not isinstance(raw, dict):
        _fail(path, f"{BUNDLE_FILE} must be a mapping")
    known = set(GarmentSpec.__dataclass_fields__)
    unknown = sorted(set(raw) - known)
    if unknown:
        _fail(path, f"{BUNDLE_FILE} has unknown keys {unknown}")
    missing = sorted(k for k in ("name", "kind", "output_size", "segmentation_classes") if k not in raw)
    if missing:
        _fail(path, f"{BUNDLE_FILE} lacks {missing}")
    spec = GarmentSpec(**raw)
    if spec.format_version != FORMAT_VERSION:
        _fail(path, f"format_version {spec.format_version} is not supported (expected {FORMAT_VERSION})")
    if spec.kind not in KINDS:
        _fail(path, f"kind '{spec.kind}' is not one of {list(KINDS)}")
    if spec.units != "m":
        _fail(path, f"units '{spec.units}': bundles are stored in metres ('m')")
    reach = spec.torso_reach
    if reach is not None and not (isinstance(reach, (int, float)) and not isinstance(reach, bool) and 0 < reach < 10):
        _fail(path, f"torso_reach {reach!r} must be a number in (0, 10) (0 shoulders, 1 hips) or absent")
    bad = [c for c in spec.segmentation_classes if c not in SEGMENTATION_CLASSES]
    if not spec.segmentation_classes or bad:
        _fail(path, f"segmentation_classes must be a non-empty subset of {list(SEGMENTATION_CLASSES)}")
    for key in ("template", "derived", "uv", "texture", "preview", "checkpoint"):
        value = getattr(spec, key)
        if value is not None and (Path(value).is_absolute() or ".." in Path(value).parts):
            _fail(path, f"{key} '{value}' must be a path inside the bundle")
    return spec


def _read_mesh(path: Path, spec: GarmentSpec) -> tuple[np.ndarray, np.ndarray]:
    mesh_file = path / spec.template
    if not mesh_file.is_file():
        _fail(path, f"missing template mesh {spec.template}")
    try:
        mesh = trimesh.load(mesh_file, file_type="obj", process=False, force="mesh")
    except Exception as exc:  # trimesh raises many types on a corrupt file
        _fail(path, f"template mesh {spec.template} is unreadable ({type(exc).__name__})")
    vertices = np.asarray(mesh.vertices, dtype=np.float32)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if len(vertices) == 0 or len(faces) == 0:
        _fail(path, f"template mesh {spec.template} is empty")
    if not np.isfinite(vertices).all():
        _fail(path, f"template mesh {spec.template} has NaN or infinite vertices")
    if len(vertices) != spec.output_size:
        _fail(path, f"output_size {spec.output_size} != {len(vertices)} template vertices")
    return vertices, faces


def _read_uv(path: Path, spec: GarmentSpec, face_count: int) -> UVMap | None:
    """The bundle's UV map with its texture (None without ``uv``), checked against the template."""
    if spec.uv is None:
        if spec.texture is not None:
            _fail(path, f"texture {spec.texture} needs texture coordinates (garment.yaml: uv)")
        return None
    if not (path / spec.uv).is_file():
        _fail(path, f"missing UV map {spec.uv}")
    texture = None if spec.texture is None else path / spec.texture
    if texture is not None:
        if not texture.is_file():
            _fail(path, f"missing texture {spec.texture}")
        try:
            read_texture(texture)
        except ValueError as exc:
            _fail(path, f"texture {exc}")
    try:
        return UVMap.load(path / spec.uv, face_count, texture)
    except (OSError, ValueError) as exc:
        _fail(path, f"UV map {spec.uv} is invalid ({' '.join(str(exc).split())[:160]})")


def load_bundle(path: Path) -> GarmentBundle:
    """Load and validate the bundle in ``path``; any problem is a one-line ``BundleError``."""
    path = Path(path)
    if not path.is_dir():
        raise BundleError(f"garment bundle {path}: not a directory")
    spec = _read_spec(path)
    if spec.name != path.name:
        _fail(path, f"name '{spec.name}' differs from the folder name '{path.name}'")
    vertices, faces = _read_mesh(path, spec)
    derived = path / spec.derived
    if not derived.is_file():
        _fail(path, f"missing derived data {spec.derived} (re-run `garmentkit add-garment` on the OBJ)")
    try:
        binding = GarmentBinding.load(derived, vertex_count=len(vertices))
    except (OSError, ValueError, KeyError) as exc:
        _fail(path, f"derived data {spec.derived} is invalid ({' '.join(str(exc).split())[:160]})")
    if spec.checkpoint is not None and not (path / spec.checkpoint / CHECKPOINT_META_FILE).is_file():
        _fail(path, f"missing checkpoint {spec.checkpoint} (a folder with {CHECKPOINT_META_FILE})")
    uv = _read_uv(path, spec, len(faces))
    return GarmentBundle(path=path, spec=spec, vertices=vertices, faces=faces, binding=binding, uv=uv)


def write_bundle(
    target: Path, spec: GarmentSpec, vertices: np.ndarray, faces: np.ndarray, binding: GarmentBinding,
    extra_files: dict[str, Path] | None = None, uv: UVMap | None = None,
) -> Path:
    """Write a complete bundle to ``target`` atomically (built in a temporary folder, then moved).

    ``extra_files`` maps bundle-relative names to files to copy in (e.g. the preview PNG). ``uv``
    is written to ``spec.uv`` and its texture copied to ``spec.texture`` (both must be set then).
    An existing bundle at ``target`` is replaced only once the new one is complete.
    """
    def build(staging: Path) -> None:
        mesh = trimesh.Trimesh(vertices=np.asarray(vertices, dtype=np.float64), faces=faces, process=False)
        mesh.export(staging / spec.template, file_type="obj", include_normals=False, include_texture=False)
        binding.save(staging / spec.derived)
        if uv is not None:
            uv.save(staging / spec.uv)
            if uv.texture is not None:
                shutil.copyfile(uv.texture, staging / spec.texture)
        for name, source in (extra_files or {}).items():
            shutil.copyfile(source, staging / name)
        write_spec(staging, spec)

    return write_folder_atomic(Path(target), build)


def write_spec(folder: Path, spec: GarmentSpec) -> None:
    """Write ``spec`` as ``folder``'s ``garment.yaml`` (not atomic: for a staging folder)."""
    (Path(folder) / BUNDLE_FILE).write_text(yaml.safe_dump(asdict(spec), sort_keys=False))

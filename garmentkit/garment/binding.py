"""How a garment template is bound to the canonical body: contacts, keypoint anchors, skinning.

Contacts (paper Sec. 4): garment vertices within a threshold of the canonical body, each with its
closest body point (triangle + barycentric weights). They are grouped into regions by the body
part they touch. For the sparse contact loss each region has an *anchor*: fixed affine weights over
the ``body2d`` keypoints (the detector's convention) whose combination best follows the centroid of
the region's body contact points over the canonical pose and a set of natural poses (least squares;
an exact fit in the canonical pose alone extrapolates badly once the arms move). Under a weak-perspective camera an affine combination of 3D points projects to the
same combination of their projections, so ``L_c`` compares the projected centroid of the region's
garment vertices with ``weights @ detected_keypoints_2d`` (shared DESIGN.md section 2).
"""

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from garmentkit.atomic import atomic_path

#: Body parts under a garment's sleeves (``GarmentBinding.part_names`` starting so).
SLEEVE_PARTS = ("shoulder", "upperarm", "forearm", "hand")


@dataclass
class GarmentBinding:
    """Derived per-garment arrays (all plain numpy, saved as one ``.npz``)."""

    contact_vertices: np.ndarray  # (C,) int64 garment vertex ids
    contact_body_faces: np.ndarray  # (C,) int64 body triangle of each contact's body point
    contact_body_barycentric: np.ndarray  # (C, 3) float32
    contact_region: np.ndarray  # (C,) int64 index into region_names
    region_names: np.ndarray  # (R,) str
    region_keypoint_weights: np.ndarray  # (R, K) float32 affine weights (rows sum to 1)
    keypoint_names: np.ndarray  # (K,) str
    skin_bones: np.ndarray  # (M, k) int64 bone ids
    skin_weights: np.ndarray  # (M, k) float32 rows sum to 1
    bone_labels: np.ndarray  # (J,) str
    vertex_parts: np.ndarray  # (M,) int64 index into part_names: body part under each vertex
    part_names: np.ndarray  # (P,) str
    body_distance: np.ndarray  # (M,) float32 canonical distance of each vertex to the body

    def save(self, path: Path) -> None:
        """Write atomically as an uncompressed ``.npz``."""
        with atomic_path(Path(path)) as tmp:
            with open(tmp, "wb") as handle:
                np.savez(handle, **{f.name: getattr(self, f.name) for f in fields(self)})

    @classmethod
    def load(cls, path: Path, vertex_count: int) -> "GarmentBinding":
        """Load and check shapes against the template's ``vertex_count``."""
        with np.load(path, allow_pickle=False) as data:
            binding = cls(**{f.name: data[f.name] for f in fields(cls)})
        binding.validate(vertex_count)
        return binding

    def validate(self, vertex_count: int) -> None:
        """Raise ``ValueError`` if arrays disagree with each other or with ``vertex_count``."""
        count = len(self.contact_vertices)
        if count == 0:
            raise ValueError("no contact vertices")
        for name in ("contact_body_faces", "contact_body_barycentric", "contact_region"):
            if len(getattr(self, name)) != count:
                raise ValueError(f"{name} has {len(getattr(self, name))} rows, expected {count}")
        if self.contact_vertices.min() < 0 or self.contact_vertices.max() >= vertex_count:
            raise ValueError("contact vertex index out of range")
        if self.contact_region.max() >= len(self.region_names):
            raise ValueError("contact region index out of range")
        if self.region_keypoint_weights.shape != (len(self.region_names), len(self.keypoint_names)):
            raise ValueError("region_keypoint_weights shape does not match regions x keypoints")
        for name in ("skin_bones", "skin_weights", "vertex_parts", "body_distance"):
            if len(getattr(self, name)) != vertex_count:
                raise ValueError(f"{name} has {len(getattr(self, name))} rows, expected {vertex_count}")
        if self.skin_bones.max() >= len(self.bone_labels):
            raise ValueError("skinning bone index out of range")
        arrays = [self.contact_body_barycentric, self.region_keypoint_weights, self.skin_weights, self.body_distance]
        if not all(np.isfinite(a).all() for a in arrays):
            raise ValueError("NaN or infinite values")

    def sleeve_vertices(self) -> np.ndarray:
        """(M,) bool: the vertices over a sleeve's body parts (``SLEEVE_PARTS``); the rest is the garment's body."""
        names = [str(n) for n in self.part_names]
        return np.array([name.startswith(SLEEVE_PARTS) for name in names], bool)[np.asarray(self.vertex_parts)]

    def regions(self) -> dict[str, np.ndarray]:
        """Contact garment vertex ids of each region, by region name."""
        return {str(name): self.contact_vertices[self.contact_region == i] for i, name in enumerate(self.region_names)}

    def dense_skin_weights(self) -> np.ndarray:
        """(M, J) dense skinning weights."""
        dense = np.zeros((len(self.skin_bones), len(self.bone_labels)), dtype=np.float32)
        np.put_along_axis(dense, self.skin_bones, self.skin_weights, axis=1)
        return dense

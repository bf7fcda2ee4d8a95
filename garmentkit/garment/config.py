"""The garment config sections: ``garment_build`` (binding a template to the canonical body) and
``add_garment`` (limits and fitting of an imported OBJ)."""

from dataclasses import dataclass

from garmentkit.config_checks import require


@dataclass
class GarmentBuildConfig:
    """How a garment template is bound to the canonical body (paper Sec. 4)."""

    contact_threshold_m: float = 0.012  # garment vertices closer than this to the canonical body are contacts
    ease_m: float = 0.006  # minimum gap between garment and canonical body
    skin_weights_per_vertex: int = 8

    def __post_init__(self) -> None:
        require(0.0 < self.contact_threshold_m <= 0.1, "garment_build.contact_threshold_m", "must be in (0, 0.1] metres")
        require(0.0 <= self.ease_m <= 0.05, "garment_build.ease_m", "must be in [0, 0.05] metres")
        require(1 <= self.skin_weights_per_vertex <= 16, "garment_build.skin_weights_per_vertex", "must be 1..16")


@dataclass
class AddGarmentConfig:
    """Limits and fitting settings for ``add-garment``."""

    max_faces: int = 200_000  # larger meshes are refused (decimate them first)
    target_faces: int = 12_000  # meshes above this are decimated to it
    max_vertices: int = 8_000  # output size limit of a garment (network output = vertex count)
    fit_iterations: int = 30
    max_fit_residual_m: float = 0.08  # refuse a garment whose fitted surface stays this far from the body

    def __post_init__(self) -> None:
        require(self.max_faces > 0, "add_garment.max_faces", "must be positive")
        require(100 <= self.target_faces <= self.max_faces, "add_garment.target_faces", "must be in [100, max_faces]")
        require(self.max_vertices >= 100, "add_garment.max_vertices", "must be at least 100")
        require(self.fit_iterations >= 0, "add_garment.fit_iterations", "must be >= 0")
        require(self.max_fit_residual_m > 0, "add_garment.max_fit_residual_m", "must be positive")

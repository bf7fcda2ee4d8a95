"""garmentkit: put a 3D garment onto the person in a single photo (CRNet clothes retargeting)."""

__version__ = "0.1.0"

"""CRNet (paper Sec. 3.3): the network, its deformation basis, config and losses."""

from garmentkit.model.basis import DeformationBasis, fit_deformation_basis
from garmentkit.model.config import PRESETS, LossConfig, ModelConfig, preset
from garmentkit.model.crnet import CRNet, CRNetOutput, camera_statistics

__all__ = ["CRNet", "CRNetOutput", "DeformationBasis", "LossConfig", "ModelConfig", "PRESETS",
           "camera_statistics", "fit_deformation_basis", "preset"]

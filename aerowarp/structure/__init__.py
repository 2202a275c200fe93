"""Structure: modal models, plate finite-element modes, the linear-acceleration integrator.

NumPy/SciPy only; nothing here imports Warp (docs/structure.md, docs/plate-fe.md).
"""
from .fullspan import (FullSpanPlate, RigidBody, antisymmetric_modes, full_span_modes,
                       symmetric_modes)
from .integrator import IntegratorError, LinearAcceleration
from .modal import ModalModel, ModalModelError
from .modal_io import (ModalFormatError, load_modes, read_agard445_modes, read_tecplot_modes,
                       save_modes)
from .nastran import read_nastran_modes
from .plate import Isotropic, Orthotropic, PlateFE, PlatePanel, PointMass, plate_modes
from .spline import SurfaceSpline, interpolate_modes

__all__ = ["ModalModel", "ModalModelError", "ModalFormatError", "load_modes", "save_modes",
           "read_tecplot_modes", "read_agard445_modes", "read_nastran_modes", "SurfaceSpline", "interpolate_modes",
           "LinearAcceleration", "IntegratorError", "Isotropic", "Orthotropic", "PlatePanel",
           "PointMass", "PlateFE", "plate_modes", "full_span_modes", "symmetric_modes",
           "antisymmetric_modes", "FullSpanPlate", "RigidBody"]

"""aerowarp: full-span transonic small-perturbation aeroelasticity on NVIDIA Warp.

The names a script needs (``import aerowarp as aw``)::

    case = aw.load_case("cases/rectangular_wing_ar5.toml")   # or aw.parse_case(text)
    grid = aw.build_grid(case)
    flow = aw.FlowSolver(case, grid, device="cpu")           # "cuda:0" on a GPU
    flow.steady()                                            # the steady flow
    aw.run_forced_motion(flow, "pitch", 0.01, 0.2)           # forced motion, harmonics
    ae, structure, free = aw.coupled_solver(case, flow)      # the aeroelastic stepper
    sweep = aw.flutter_sweep(case, "speed_index", [0.4, 0.5, 0.6], refine=2)
    modes = aw.plate_modes(aw.PlatePanel(...), 6, 10, 5)     # a ModalModel
    modes = aw.read_nastran_modes("wing.op2", mode_numbers=[1, 2, 3])   # SOL 103 modes
    aw.identify_response(t, q)                               # damping of a record
    aw.run_case(case, "out/")                                # what `aerowarp run` does

Examples opening with what they compute, the command and the cost: ``examples/``.
Warp is imported only by the flow side (``FlowSolver`` and what runs it, loaded on first
use), so the case reader and the structure work without it.
"""
__version__ = "0.7.1"

from .case import Case, CaseError, load_case, parse_case  # noqa: E402
from .grid import Grid, GridError, build_grid  # noqa: E402
from .structure.modal import ModalModel, ModalModelError  # noqa: E402
from .structure.plate import Isotropic, Orthotropic, PlatePanel, PointMass, plate_modes  # noqa: E402
from .structure.nastran import read_nastran_modes  # noqa: E402  (pyNastran imported on use)
from .analysis.damping import identify_response  # noqa: E402

__all__ = ["Case", "CaseError", "load_case", "parse_case", "Grid", "GridError", "build_grid",
           "ModalModel", "ModalModelError", "PlatePanel", "Isotropic", "Orthotropic",
           "PointMass", "plate_modes", "read_nastran_modes", "identify_response",
           "FlowSolver", "AeroelasticSolver", "coupled_solver", "run_forced_motion",
           "flutter_sweep", "run_case", "DeviceError", "resolve_device", "__version__"]

_LAZY = {"DeviceError": ("device", "DeviceError"), "resolve_device": ("device", "resolve_device"),
         "run_case": ("run", "run_case"), "flutter_sweep": ("flutter", "flutter_sweep"),
         "FlowSolver": ("solver", "FlowSolver"),
         "AeroelasticSolver": ("aeroelastic", "AeroelasticSolver"),
         "coupled_solver": ("aeroelastic", "from_case"),
         "run_forced_motion": ("forced", "run_forced_motion")}


def __getattr__(name):  # these import Warp: load them on first use
    if name in _LAZY:
        import importlib
        module, attr = _LAZY[name]
        return getattr(importlib.import_module(f".{module}", __name__), attr)
    raise AttributeError(f"module 'aerowarp' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))

"""aerowarp: full-span transonic small-perturbation aeroelasticity on NVIDIA Warp.

Public namespace (kept small): case files, grids, devices, a whole run (``run_case``)
and a flutter sweep (``flutter_sweep``). Warp is imported only
by the flow side (``aerowarp.device``, ``aerowarp.solver``, ``aerowarp.kernels``), so
``aerowarp.structure`` and the case reader work without it.
"""
__version__ = "0.3.0"

from .case import Case, CaseError, load_case, parse_case  # noqa: E402
from .grid import Grid, GridError, build_grid  # noqa: E402

__all__ = ["Case", "CaseError", "load_case", "parse_case", "Grid", "GridError", "build_grid",
           "DeviceError", "resolve_device", "run_case", "flutter_sweep", "__version__"]

_LAZY = {"DeviceError": "device", "resolve_device": "device", "run_case": "run",
         "flutter_sweep": "flutter"}


def __getattr__(name):  # these import Warp: load them on first use
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'aerowarp' has no attribute {name!r}")

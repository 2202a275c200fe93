"""Wing tangency on the cut: phi_z(0+-) = dz+-/dx + dz/dtau (DESIGN.md section 2).

z+-(x, y, tau) = the sections' surfaces (thickness, camber) - alpha x + sum_m q_m(tau)
h_m(x, y): a static part, set up here once, and motion shapes h_m with their x-slopes,
combined on the device every step by ``kernels.cut.tangency_kernel``. Rigid shapes:
pitch per radian nose up about x = x_p, h = -(x - x_p); plunge per chord, h = 1.
"""
from __future__ import annotations

import math

import numpy as np

from .geometry.sections import make_section

__all__ = ["static_tangency", "rigid_shapes", "RIGID_MOTIONS"]

RIGID_MOTIONS = ("pitch", "plunge")


def static_tangency(grid, wing, alpha_deg: float):
    """(phi_z upper, phi_z lower) = dz+-/dx - alpha at the wing points of ``grid``, (nx, ny)
    each, zero off the wing; ``wing`` a :class:`aerowarp.case.Wing`."""
    nx, ny = grid.shape[:2]
    up = np.zeros((nx, ny))
    lo = np.zeros((nx, ny))
    alpha = math.radians(alpha_deg)
    on_wing = grid.wing_mask
    sections = {}
    for j in range(ny):
        panel = wing.right if grid.y[j] >= 0 else wing.left_panel
        sec = sections.setdefault(id(panel), make_section(panel))
        on = on_wing[:, j]
        xi = grid.xi[on]
        up[on, j] = sec.upper_slope(xi) - alpha
        lo[on, j] = sec.lower_slope(xi) - alpha
    return up, lo


def rigid_shapes(grid, kind: str, pitch_axis: float = 0.25):
    """(h, dh/dx), each (1, nx, ny), of a rigid pitch (per radian, nose up, about
    x = pitch_axis in reference chords) or plunge (per chord, up +)."""
    x = grid.x
    if kind == "pitch":
        return -(x - pitch_axis)[None], -np.ones((1,) + x.shape)
    if kind == "plunge":
        return np.ones((1,) + x.shape), np.zeros((1,) + x.shape)
    raise ValueError(f"rigid motion kind must be 'pitch' or 'plunge', got {kind!r}")

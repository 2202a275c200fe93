"""Wing loads from surface pressures: one place for point areas, strip weights and the
section and total loads (NumPy; the solver's kernels use the same widths).

Sectional cl and cm are per local chord, cm about x = x_axis (reference chords, grid
x) nose up +; CL and CM are area-weighted means per reference chord:
CL = sum cl_j S_j / S, CM = sum cm_j c_j S_j / S, S_j the planform area of station
j's strip (cells clipped to the panels). 2-D: per unit span. Half span: the right
panel's strips only.
"""
from __future__ import annotations

import numpy as np

from .metrics import cell_edges

__all__ = ["chord_widths", "span_weights", "point_areas", "section_loads", "total_loads"]


def chord_widths(grid) -> np.ndarray:
    """Width in xi of each point's cell clipped to the chord 0 < xi < 1, (nx,)."""
    e = np.clip(cell_edges(grid.xi), 0.0, 1.0)
    return np.diff(e)


def span_weights(grid) -> np.ndarray:
    """Planform area of each station's strip (chords^2), (ny,); 2-D: 1 (per unit span)."""
    if grid.span == "2d":
        return np.ones(1)
    edges = cell_edges(grid.y, 0.0 if grid.span == "half" else None)
    w = np.zeros(grid.y.size)
    for p in grid.planform.panels:
        lo, hi = sorted((p.side * p.root_y, p.tip_y))
        w += np.clip(np.minimum(edges[1:], hi) - np.maximum(edges[:-1], lo), 0.0, None)
    return w * grid.chord


def point_areas(grid) -> np.ndarray:
    """Planform area (chords^2) of each wing point's cell, (nx, ny); zero off the wing."""
    strip = span_weights(grid) / grid.chord  # spanwise width of each station's strip
    return np.where(grid.wing_mask, chord_widths(grid)[:, None] * (grid.chord * strip)[None, :],
                    0.0)


def section_loads(grid, cp_upper: np.ndarray, cp_lower: np.ndarray, x_axis: float = 0.25):
    """Sectional cl(y) and cm(y) about x = x_axis (nose up +), per local chord, from the
    surface Cp (nx, ny) of each side; complex Cp harmonics give complex loads."""
    dcp = np.where(grid.wing_mask, cp_lower - cp_upper, 0.0)
    width = chord_widths(grid)
    cl = np.einsum("ij,i->j", dcp, width)
    arm = (x_axis - grid.x) / grid.chord[None, :]
    cm = np.einsum("ij,ij,i->j", dcp, arm, width)
    return cl, cm


def total_loads(grid, cl, cm):
    """CL and CM per reference chord from sectional cl, cm (area-weighted means);
    real or complex (harmonics), or (n, ny) histories giving (n,) series."""
    w = span_weights(grid)
    area = w.sum()
    cl, cm = np.asarray(cl), np.asarray(cm)
    CL = np.sum(cl * w, axis=-1) / area
    CM = np.sum(cm * grid.chord * w, axis=-1) / area
    if CL.ndim == 0:
        return (complex(CL), complex(CM)) if np.iscomplexobj(CL) else (float(CL), float(CM))
    return CL, CM

"""Metrics of a grid for the flow kernels: 1-D spacings, cell widths, face chords, the cut.

Cells end at the midpoints between points (a half-span grid's first cell reaches the
symmetry plane y = 0); ``inv_h[m] = 1 / (s_m - s_{m-1})`` with zeros at both ends
closes every line with zero-flux ends. Everything here is NumPy; :func:`device_grid`
packs it (with the body condition) into the kernels' :class:`TSPGrid`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["GridMetrics", "inverse_spacings", "cell_widths", "grid_metrics", "device_grid",
           "MASK_OFF", "MASK_WING", "MASK_WAKE"]

MASK_OFF, MASK_WING, MASK_WAKE = 0, 1, 2  # the values of kernels.structs


def cell_edges(coords: np.ndarray, lower_edge: float | None = None) -> np.ndarray:
    """Cell edges: the midpoints between points, closed by the end points (or
    ``lower_edge`` below the first point)."""
    first = coords[0] if lower_edge is None else lower_edge
    return np.r_[first, 0.5 * (coords[1:] + coords[:-1]), coords[-1]]


def cell_widths(coords: np.ndarray, lower_edge: float | None = None) -> np.ndarray:
    """Width of each point's cell (1 for a single point: 2-D)."""
    if coords.size == 1:
        return np.ones(1)
    return np.diff(cell_edges(coords, lower_edge))


def inverse_spacings(coords: np.ndarray, lower_edge: float | None = None):
    """1/(s_i - s_{i-1}) with zeros at both ends, and 1/cell width."""
    n = coords.size
    inv_h = np.zeros(n + 1)
    if n > 1:
        inv_h[1:-1] = 1.0 / np.diff(coords)
    return inv_h, 1.0 / cell_widths(coords, lower_edge)


def face_average(a: np.ndarray, axis: int) -> np.ndarray:
    """Values on the faces of ``axis`` (n + 1): means inside, end values at the ends."""
    a = np.moveaxis(np.asarray(a, float), axis, 0)
    out = np.concatenate([a[:1], 0.5 * (a[1:] + a[:-1]), a[-1:]], axis=0)
    return np.moveaxis(out, 0, axis)


@dataclass(frozen=True)
class GridMetrics:
    """Host metrics of a :class:`aerowarp.grid.Grid` (the arrays the kernels read)."""
    inv_hx: np.ndarray       # (nx+1,)
    inv_wx: np.ndarray       # (nx,)
    inv_hy: np.ndarray       # (ny+1,)
    inv_wy: np.ndarray       # (ny,)
    inv_hz: np.ndarray       # (nz+1,)
    inv_wz: np.ndarray       # (nz,)
    chord_face: np.ndarray   # (ny+1,) c at the y-faces j - 1/2
    xi_y: np.ndarray         # (nx, ny)
    xi_y_face: np.ndarray    # (nx, ny+1)
    mask: np.ndarray         # (nx, ny) int32: MASK_OFF, MASK_WING, MASK_WAKE
    i_te: np.ndarray         # (ny,) int32: last wing point of each station, -1 off the wing


def grid_metrics(grid) -> GridMetrics:
    nx, ny, _ = grid.shape
    ihx, iwx = inverse_spacings(grid.xi)
    # half span: the first cell reaches the symmetry plane y = 0, as in the full span
    ihy, iwy = inverse_spacings(grid.y, 0.0 if grid.span == "half" else None)
    ihz, iwz = inverse_spacings(grid.z)
    mask = np.zeros((nx, ny), dtype=np.int32)
    mask[grid.wing_mask] = MASK_WING
    mask[grid.wake_mask] = MASK_WAKE
    i_te = np.full(ny, -1, dtype=np.int32)
    on = grid.wing_mask
    has = on.any(axis=0)
    i_te[has] = nx - 1 - np.argmax(on[::-1, has], axis=0)
    xi_y = grid.xi_y
    return GridMetrics(ihx, iwx, ihy, iwy, ihz, iwz, face_average(grid.chord, 0), xi_y,
                       face_average(xi_y, 1), mask, i_te)


def central_reciprocals(coords, mirror: bool = False) -> np.ndarray:
    """1 / (c_{i+1} - c_{i-1}) at every point, one-sided at the ends (the span of the
    kernels' central differences, phi_xi_at and phi_eta_at); ``mirror``: at a symmetry
    plane the mirror of point 0 lies at -c_0, so 1 / (c_1 + c_0) there; 1 for a single
    point (a 2-D case, where the difference is not taken)."""
    c = np.asarray(coords, dtype=float)
    n = len(c)
    if n == 1:
        return np.ones(1)
    i = np.arange(n)
    span = c[np.minimum(i + 1, n - 1)] - c[np.maximum(i - 1, 0)]
    if mirror:
        span[0] = c[1] + c[0]
    return 1.0 / span


def device_grid(grid, metrics: GridMetrics, body, far_field: str, device):
    """The kernels' :class:`TSPGrid` on ``device``; ``body`` a
    :class:`aerowarp.body.BodyCondition` or None."""
    import warp as wp

    from .kernels.structs import TSPGrid

    def arr(a, dtype=wp.float64):
        return wp.array(np.ascontiguousarray(a), dtype=dtype, device=device)

    nx, ny, _ = grid.shape
    g = TSPGrid()
    m = metrics
    g.xi, g.inv_hx, g.inv_wx = arr(grid.xi), arr(m.inv_hx), arr(m.inv_wx)
    g.y, g.inv_hy, g.inv_wy = arr(grid.y), arr(m.inv_hy), arr(m.inv_wy)
    g.z, g.inv_hz, g.inv_wz = arr(grid.z), arr(m.inv_hz), arr(m.inv_wz)
    g.chord, g.chord_face = arr(grid.chord), arr(m.chord_face)
    g.inv_chord = arr(1.0 / np.asarray(grid.chord, dtype=float))
    cf = np.asarray(m.chord_face, dtype=float)
    g.inv_chord_face = arr(np.divide(1.0, cf, out=np.zeros_like(cf), where=cf != 0.0))
    g.inv_xi_span, g.inv_eta_span = arr(central_reciprocals(grid.xi)), arr(
        central_reciprocals(grid.y, mirror=grid.span == "half"))
    g.xi_y, g.xi_y_face = arr(m.xi_y), arr(m.xi_y_face)
    g.mask = arr(m.mask, wp.int32)
    g.k_upper = grid.k_upper
    g.symmetry_plane = 1 if grid.span == "half" else 0
    g.nonreflecting = 1 if far_field == "nonreflecting" else 0
    g.body_w = wp.zeros((nx, ny), dtype=wp.float64, device=device)  # written by the tangency kernel
    if body is None:
        g.has_body = 0
        g.body_lo = wp.vec3i(0, 0, 0)
        g.body_hi = wp.vec3i(-1, -1, -1)
        one_i = np.zeros((1, 1, 1), dtype=np.int32)
        one = np.zeros((1, 1, 1))
        g.body_inside = arr(one_i, wp.int32)
        g.body_yface = arr(one_i, wp.int32)
        g.body_zface = arr(one_i, wp.int32)
        g.body_yflux, g.body_zflux = arr(one), arr(one)
        g.body_ymotion, g.body_zmotion = arr(one), arr(one)
        g.body_ycut, g.body_zcut = arr(one), arr(one)
        g.body_station = 0
        return g
    p = body.points
    g.has_body = 1
    g.body_station = body.station
    g.body_lo = wp.vec3i(*map(int, body.box_lo))
    g.body_hi = wp.vec3i(*map(int, body.box_hi))
    g.body_inside = arr(p.inside.astype(np.int32), wp.int32)
    g.body_yface = arr(p.y_faces.astype(np.int32), wp.int32)
    g.body_zface = arr(p.z_faces.astype(np.int32), wp.int32)
    g.body_yflux, g.body_zflux = arr(body.y_flux), arr(body.z_flux)
    g.body_ymotion, g.body_zmotion = arr(body.y_motion), arr(body.z_motion)
    g.body_ycut, g.body_zcut = arr(body.y_cut), arr(body.z_cut)
    return g

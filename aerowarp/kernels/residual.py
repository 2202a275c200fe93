"""The residual R of the fully discrete TSP equation at every point, and its norm.

R = c M^2 phi_tt + 2 M^2 phi_xi,t - N(phi), N the flux-difference operator of
:mod:`.fluxes` and :mod:`.cut` (the fuselage's part is added by
:mod:`.body` after this kernel).
"""

import functools

import warp as wp

from .cut import z_flux_above, z_flux_below
from .farfield import outer_flux_term
from .fluxes import x_face_central_flux, x_face_upwind_flux, y_face_flux
from .structs import TS_A0, TS_A1, TS_A2, TS_B0, TS_B1, TS_B2, TS_B3, TSPCoef, TSPGrid, f64
from .sweeps import x_diagonal_row

wp.set_module_options({"enable_backward": False})


@wp.func
def spatial_operator(phi: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef,
                     w_up: wp.array2d(dtype=f64), w_lo: wp.array2d(dtype=f64),
                     gam: wp.array2d(dtype=f64), i: int, j: int, k: int):
    """N(phi) at an interior x point (1 <= i <= nx-2)."""
    dx = (x_face_central_flux(phi, g, co, i, j, k) - x_face_central_flux(phi, g, co, i - 1, j, k)
          + x_face_upwind_flux(phi, g, co, i - 1, j, k)
          - x_face_upwind_flux(phi, g, co, i - 2, j, k)) * g.inv_wx[i]
    dy = (y_face_flux(phi, g, co, i, j + 1, k) - y_face_flux(phi, g, co, i, j, k)) * g.inv_wy[j]
    dz = (z_flux_above(phi, g, w_lo, gam, i, j, k)
          - z_flux_below(phi, g, w_up, gam, i, j, k)) * g.inv_wz[k]
    return dx + dy + g.chord[j] * dz


@wp.func
def residual_at(phi: wp.array3d(dtype=f64), phi_n: wp.array3d(dtype=f64),
                phi_n1: wp.array3d(dtype=f64), phi_n2: wp.array3d(dtype=f64),
                g: TSPGrid, co: TSPCoef, ts: wp.array(dtype=f64), w_up: wp.array2d(dtype=f64),
                w_lo: wp.array2d(dtype=f64), gam: wp.array2d(dtype=f64),
                i: int, j: int, k: int):
    """R at a point (0 on the upstream and downstream planes)."""
    nx = phi.shape[0]
    # i = 0: phi = 0. i = nx-1: phi_t + phi_x = 0 is imposed after each iteration
    # (farfield.downstream_kernel).
    if i == 0 or i == nx - 1:
        return f64(0.0)
    c = g.chord[j]
    r = -spatial_operator(phi, g, co, w_up, w_lo, gam, i, j, k)
    a0 = ts[TS_A0]
    if a0 != f64(0.0):  # the time terms (a steady march skips their reads of the old levels)
        a1 = ts[TS_A1]
        a2 = ts[TS_A2]
        ptt = (ts[TS_B0] * phi[i, j, k] + ts[TS_B1] * phi_n[i, j, k]
               + ts[TS_B2] * phi_n1[i, j, k] + ts[TS_B3] * phi_n2[i, j, k])
        # central d/dxi of phi_t
        tp = (a0 * phi[i + 1, j, k] + a1 * phi_n[i + 1, j, k] + a2 * phi_n1[i + 1, j, k])
        tm = (a0 * phi[i - 1, j, k] + a1 * phi_n[i - 1, j, k] + a2 * phi_n1[i - 1, j, k])
        pxt = (tp - tm) * g.inv_xi_span[i]
        r = c * co.mach2 * ptt + f64(2.0) * co.mach2 * pxt + r
    if k == 0 or k == phi.shape[2] - 1:  # the upper and lower boundary faces
        r = r - c * outer_flux_term(phi, phi_n, phi_n1, g, co, ts, i, j, k) * g.inv_wz[k]
    return r


@wp.func
def store_residual(phi: wp.array3d(dtype=f64), phi_n: wp.array3d(dtype=f64),
                   phi_n1: wp.array3d(dtype=f64), phi_n2: wp.array3d(dtype=f64),
                   g: TSPGrid, co: TSPCoef, ts: wp.array(dtype=f64), w_up: wp.array2d(dtype=f64),
                   w_lo: wp.array2d(dtype=f64), gam: wp.array2d(dtype=f64),
                   theta: wp.array(dtype=f64), rhs: wp.array3d(dtype=f64),
                   res: wp.array3d(dtype=f64), i: int, j: int, k: int):
    """res = R and rhs = -theta_j R at a point (+0 on the upstream and downstream planes)."""
    r = residual_at(phi, phi_n, phi_n1, phi_n2, g, co, ts, w_up, w_lo, gam, i, j, k)
    res[i, j, k] = r
    rhs[i, j, k] = -theta[j] * r
    if i == 0 or i == phi.shape[0] - 1:
        rhs[i, j, k] = f64(0.0)   # +0, not -theta * 0


@wp.kernel
def residual_kernel(phi: wp.array3d(dtype=f64), phi_n: wp.array3d(dtype=f64),
                    phi_n1: wp.array3d(dtype=f64), phi_n2: wp.array3d(dtype=f64),
                    g: TSPGrid, co: TSPCoef, ts: wp.array(dtype=f64), w_up: wp.array2d(dtype=f64),
                    w_lo: wp.array2d(dtype=f64), gam: wp.array2d(dtype=f64),
                    theta: wp.array(dtype=f64), rhs: wp.array3d(dtype=f64),
                    res: wp.array3d(dtype=f64)):
    """rhs = -theta_j R (the sweeps' right side) and res = R (unscaled, for norms)."""
    i, j, k = wp.tid()
    store_residual(phi, phi_n, phi_n1, phi_n2, g, co, ts, w_up, w_lo, gam, theta, rhs, res,
                   i, j, k)


@wp.kernel
def residual_x_diagonals_kernel(phi: wp.array3d(dtype=f64), phi_n: wp.array3d(dtype=f64),
                                phi_n1: wp.array3d(dtype=f64), phi_n2: wp.array3d(dtype=f64),
                                g: TSPGrid, co: TSPCoef, ts: wp.array(dtype=f64),
                                w_up: wp.array2d(dtype=f64), w_lo: wp.array2d(dtype=f64),
                                gam: wp.array2d(dtype=f64), theta: wp.array(dtype=f64),
                                alpha: wp.array(dtype=f64), alpha_sup: wp.array(dtype=f64),
                                rhs: wp.array3d(dtype=f64), res: wp.array3d(dtype=f64),
                                a: wp.array3d(dtype=f64), b: wp.array3d(dtype=f64),
                                c: wp.array3d(dtype=f64)):
    """residual_kernel and sweeps.x_diagonals_kernel in one launch (a GPU: one launch and
    one read of the neighbourhood instead of two)."""
    i, j, k = wp.tid()
    store_residual(phi, phi_n, phi_n1, phi_n2, g, co, ts, w_up, w_lo, gam, theta, rhs, res,
                   i, j, k)
    v = x_diagonal_row(phi, g, co, ts, theta, alpha, alpha_sup, i, j, k)
    a[i, j, k] = v[0]
    b[i, j, k] = v[1]
    c[i, j, k] = v[2]


@functools.cache
def residual_x_diagonals_capped(max_registers: int):
    """:func:`residual_x_diagonals_kernel` compiled with at most ``max_registers`` registers
    a thread on CUDA (``__maxnreg__``; ignored on the CPU): more threads resident on a
    streaming multiprocessor (uncapped on sm_90: 106 registers, 18 warps an SM), at the
    cost of spills (112 bytes at 80; scripts/kernel_resources.py)."""
    return wp.kernel(residual_x_diagonals_kernel.func, cuda_max_registers=int(max_registers),
                     module="unique", enable_backward=False)


@wp.kernel
def max_abs_kernel(field: wp.array3d(dtype=f64), out: wp.array(dtype=f64), slot: int):
    """out[slot] = max(out[slot], max |field|); a NaN counts as 1e308 (never converged).

    Launched over (ny, nz): each thread takes the maximum along its x-line and makes
    one atomic update (one per point would serialise on a GPU).
    """
    j, k = wp.tid()
    m = f64(0.0)
    for i in range(field.shape[0]):
        v = wp.abs(field[i, j, k])
        if wp.isnan(v):
            v = f64(1e308)  # a NaN must not read as converged
        m = wp.max(m, v)
    wp.atomic_max(out, slot, m)


@wp.kernel
def max_abs_difference_kernel(a: wp.array3d(dtype=f64), b: wp.array3d(dtype=f64),
                              out: wp.array(dtype=f64), slot: int):
    """out[slot] = max(out[slot], max |a - b|) (NaN as 1e308), over (ny, nz) like max_abs_kernel."""
    j, k = wp.tid()
    m = f64(0.0)
    for i in range(a.shape[0]):
        v = wp.abs(a[i, j, k] - b[i, j, k])
        if wp.isnan(v):
            v = f64(1e308)
        m = wp.max(m, v)
    wp.atomic_max(out, slot, m)

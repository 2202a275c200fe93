"""Far-field boundaries.

phi = 0 upstream (i = 0, identity rows); phi_x + phi_t = 0 downstream (i = nx-1),
imposed after each iteration (the sweeps' intermediate results are not
increments, so a boundary row inside one sweep would take the wrong one), and
its increment form dphi_{nx-1} = kappa dphi_{nx-2} the last row of L_xi (so
the x-sweep sees the condition implicitly: :func:`downstream_coupling`); zero
normal flux on the spanwise boundaries; on the upper and lower ones either zero
flux ('paper', Guruswamy & Tu Eq. 2c) or phi_z -+ M phi_t = 0 ('nonreflecting':
first-order outgoing waves at normal incidence, after Whitlow, NASA TM-100523),
the latter implicit in the z-sweep through ``TS_NONREFLECT``. In a supersonic free
stream the non-reflecting faces take phi_z -+ (M phi_t + beta phi_x) = 0, beta =
sqrt(M^2 - 1): exact for the waves at normal incidence and for the steady Mach
waves phi(x -+ beta z) alike; phi_x backward (the Mach waves run downstream), its
diagonal part implicit in the z-sweep too.
"""

import warp as wp

from .structs import (TS_A0, TS_A1, TS_A2, TS_DOWNSTREAM, TS_OUTER_BETA, TSPCoef, TSPGrid, f64,
                      time_derivative)

wp.set_module_options({"enable_backward": False})


@wp.func
def outer_flux_term(phi: wp.array3d(dtype=f64), phi_n: wp.array3d(dtype=f64),
                    phi_n1: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef,
                    ts: wp.array(dtype=f64), i: int, j: int, k: int):
    """Non-reflecting upper/lower faces: phi_z = -(M phi_t + beta phi_x) above the top
    point and +(M phi_t + beta phi_x) below the bottom point (beta = 0 subsonic); returns
    their contribution to (flux_above - flux_below)."""
    nz = phi.shape[2]
    if (k != 0 and k != nz - 1) or g.nonreflecting == 0:
        return f64(0.0)
    out_going = wp.sqrt(co.mach2) * time_derivative(ts, phi, phi_n, phi_n1, i, j, k)
    beta = ts[TS_OUTER_BETA]
    if beta != f64(0.0):
        out_going += beta * (phi[i, j, k] - phi[i - 1, j, k]) * g.inv_hx[i] / g.chord[j]
    out = f64(0.0)
    if k == nz - 1:
        out -= out_going
    if k == 0:
        out -= out_going
    return out


@wp.func
def downstream_value(phi_inner: f64, phi_n: wp.array3d(dtype=f64),
                     phi_n1: wp.array3d(dtype=f64), g: TSPGrid, ts: wp.array(dtype=f64),
                     j: int, k: int):
    """phi at i = nx-1 from phi_t + phi_x = 0 given phi at nx-2 (``phi_inner``)."""
    i = phi_n.shape[0] - 1
    q = g.inv_hx[i] / g.chord[j]
    num = q * phi_inner - (ts[TS_A1] * phi_n[i, j, k] + ts[TS_A2] * phi_n1[i, j, k])
    return num / (ts[TS_A0] + q)


@wp.func
def downstream_coupling(g: TSPGrid, ts: wp.array(dtype=f64), nx: int, j: int):
    """kappa of the downstream row of L_xi, dphi_{nx-1} = kappa dphi_{nx-2}: the increment
    form of phi_t + phi_x = 0 (kappa = q / (A0 + q), q = 1 / dx of the last cell; 1 for
    steady flow). The row only preconditions (the update at nx-1 is overwritten by
    :func:`downstream_value`), but with the identity row it had, the sweeps saw phi held
    at nx-1 while the condition then moved it: a lagged Neumann condition, whose smooth
    error (phi ~ x, uniform in y and z) fell by half every 50 iterations at any theta.
    ts[TS_DOWNSTREAM] = 0 gives that identity row back (FlowSolver.DOWNSTREAM_ROW)."""
    q = g.inv_hx[nx - 1] / g.chord[j]
    return ts[TS_DOWNSTREAM] * q / (ts[TS_A0] + q)


@wp.kernel
def downstream_kernel(phi: wp.array3d(dtype=f64), phi_n: wp.array3d(dtype=f64),
                      phi_n1: wp.array3d(dtype=f64), g: TSPGrid, ts: wp.array(dtype=f64)):
    """phi_t + phi_x = 0 at i = nx-1 given the interior (phi_x = 0 for steady flow)."""
    j, k = wp.tid()
    i = phi.shape[0] - 1
    phi[i, j, k] = downstream_value(phi[i - 1, j, k], phi_n, phi_n1, g, ts, j, k)

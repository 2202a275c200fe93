"""The wing/wake cut: tangency on the wing, the wake jump, the Kutta condition.

The wing is a cut between the planes k_upper - 1 and k_upper (z = 0 midway): on
the wing the face flux phi_z is the tangency condition of each side, phi_z(0+-) =
dz+-/dx + dz/dtau; in the wake phi jumps by Gamma and phi_z is continuous
([phi_z] = 0), the jump convected with the free stream (Gamma_t + Gamma_x = 0,
so [Cp] = 0); elsewhere phi is continuous across z = 0.
"""

import functools

import warp as wp

from .structs import MASK_WAKE, MASK_WING, TS_A0, TS_A1, TS_A2, TS_RELAX, TSPGrid, f64

wp.set_module_options({"enable_backward": False})


@wp.func
def z_flux_below(phi: wp.array3d(dtype=f64), g: TSPGrid, w_up: wp.array2d(dtype=f64),
                 gam: wp.array2d(dtype=f64), i: int, j: int, k: int):
    """phi_z on the face below point k (k - 1/2); the lower boundary face for k = 0."""
    if k == 0:
        return f64(0.0)  # zero flux; the non-reflecting term is added by outer_flux_term
    if k == g.k_upper:
        m = g.mask[i, j]
        if m == MASK_WING:
            return w_up[i, j]
        if m == MASK_WAKE:
            return (phi[i, j, k] - phi[i, j, k - 1] - gam[i, j]) * g.inv_hz[k]
    return (phi[i, j, k] - phi[i, j, k - 1]) * g.inv_hz[k]


@wp.func
def z_flux_above(phi: wp.array3d(dtype=f64), g: TSPGrid, w_lo: wp.array2d(dtype=f64),
                 gam: wp.array2d(dtype=f64), i: int, j: int, k: int):
    """phi_z on the face above point k (k + 1/2)."""
    if k + 1 >= phi.shape[2]:
        return f64(0.0)
    if k + 1 == g.k_upper:
        m = g.mask[i, j]
        if m == MASK_WING:
            return w_lo[i, j]
        if m == MASK_WAKE:
            return (phi[i, j, k + 1] - phi[i, j, k] - gam[i, j]) * g.inv_hz[k + 1]
    return (phi[i, j, k + 1] - phi[i, j, k]) * g.inv_hz[k + 1]


@wp.func
def surface_phi(phi: wp.array3d(dtype=f64), g: TSPGrid, w: wp.array2d(dtype=f64),
                i: int, j: int, k: int):
    """phi on plane k carried to z = 0 on wing points (by phi_z = w); the plane value elsewhere."""
    if g.mask[i, j] == MASK_WING:
        return phi[i, j, k] - g.z[k] * w[i, j]
    return phi[i, j, k]


@wp.func
def surface_jump(phi: wp.array3d(dtype=f64), g: TSPGrid, w_up: wp.array2d(dtype=f64),
                 w_lo: wp.array2d(dtype=f64), i: int, j: int):
    """phi(0+) - phi(0-) at a wing point, each side carried to z = 0 by its phi_z."""
    ku = g.k_upper
    up = phi[i, j, ku] - g.z[ku] * w_up[i, j]
    lo = phi[i, j, ku - 1] - g.z[ku - 1] * w_lo[i, j]
    return up - lo


@wp.kernel
def wake_weights_kernel(g: TSPGrid, i_te: wp.array(dtype=wp.int32),
                        weights: wp.array3d(dtype=f64)):
    """The wake march's difference weights, once for a grid: d Gamma / dx at wake point i
    is (cg G_i + cp G_prev + cpp G_prev2) / c (second-order backward differences on the
    uneven points, first order off the edge); ``weights[:, i, j]`` = (cg / c, -cp / c,
    -cpp / c), 0 off the wake. One thread per station."""
    j = wp.tid()
    it = i_te[j]
    if it < 1:
        return
    nx = g.xi.shape[0]
    inv_c = f64(1.0) / g.chord[j]
    # the edge's Gamma sits at xi = 1, the last wing point's at xi[it]
    prev_x = f64(1.0)
    prev2_x = g.xi[it]
    for i in range(it + 1, nx):
        if g.mask[i, j] == MASK_WAKE:
            xi_i = g.xi[i]
            h1 = xi_i - prev_x
            h2 = prev_x - prev2_x
            cg = f64(1.0) / h1
            cp = -cg
            cpp = f64(0.0)
            if i != it + 1:
                r = f64(1.0) / (h1 * h2 * (h1 + h2))
                cg = (f64(2.0) * h1 + h2) * h2 * r
                cp = -(h1 + h2) * (h1 + h2) * r
                cpp = h1 * h1 * r
            weights[0, i, j] = cg * inv_c
            weights[1, i, j] = -cp * inv_c
            weights[2, i, j] = -cpp * inv_c
            prev2_x = prev_x
            prev_x = xi_i


@functools.cache
def make_wake_kernel(nx: int):
    """The Kutta condition and the wake march (Gamma_t + Gamma_x = 0) for grids of ``nx``
    x-points: a block a station. Its threads load the station's wake inputs (mask,
    weights, the two earlier levels) into shared memory together, one memory wait for the
    whole line; its first thread then marches the recurrence from there. (Loaded a chunk
    at a time by one thread, the line waited on memory once a chunk: 11 us of a 108-us
    iteration on the paper grid, the chunk's divisions taken out of it or not.)
    Launch with ``wp.launch_tiled(..., dim=[ny], block_dim=WAKE_BLOCK)`` (1 on the CPU)."""
    NX = int(nx)

    def wake(phi: wp.array3d(dtype=f64), g: TSPGrid, ts: wp.array(dtype=f64),
             w_up: wp.array2d(dtype=f64), w_lo: wp.array2d(dtype=f64),
             gam_n: wp.array2d(dtype=f64), gam_n1: wp.array2d(dtype=f64),
             i_te: wp.array(dtype=wp.int32), weights: wp.array3d(dtype=f64),
             gam: wp.array2d(dtype=f64), gam_te: wp.array(dtype=f64)):
        """Gamma at the trailing edge, then convected: one block per station j;
        ``i_te[j]`` is the last wing point (-1 off the wing); ``weights`` from
        :func:`wake_weights_kernel`."""
        j, lane = wp.tid()
        it = i_te[j]
        if it < 1:
            if lane == 0:
                gam_te[j] = f64(0.0)
            return
        tm = wp.tile_load(g.mask, shape=(NX, 1), offset=(0, j), storage="shared")
        tw = wp.tile_load(weights, shape=(3, NX, 1), offset=(0, 0, j), storage="shared")
        tn = wp.tile_load(gam_n, shape=(NX, 1), offset=(0, j), storage="shared")
        tn1 = wp.tile_load(gam_n1, shape=(NX, 1), offset=(0, j), storage="shared")
        if lane != 0:
            return
        a0 = ts[TS_A0]  # a_k / dt
        a1 = ts[TS_A1]
        a2 = ts[TS_A2]
        # Gamma at the trailing edge = the jump at the last wing point (half a cell ahead
        # of the edge). Extrapolating from two points amplifies the wake-to-edge feedback
        # of the iteration (gain 1.5) and diverges at large theta; near the edge the jump
        # is flat (the Kutta condition), so the error is small.
        # under-relaxed towards the jump (relax = 1: no relaxation)
        gte = gam_te[j] + ts[TS_RELAX] * (surface_jump(phi, g, w_up, w_lo, it, j) - gam_te[j])
        gam_te[j] = gte
        prev_g = gte
        prev2_g = gte
        # (a0 G + a1 G^n + a2 G^{n-1})/dt + (cg G + cp G_prev + cpp G_prev2)/c = 0, i.e.
        # G_i = f_i + p_i G_prev + pp_i G_prev2
        for i in range(it + 1, NX):
            if tm[i, 0] == MASK_WAKE:
                inv_den = f64(1.0) / (a0 + tw[0, i, 0])
                f = -(a1 * tn[i, 0] + a2 * tn1[i, 0]) * inv_den
                gi = f + tw[1, i, 0] * inv_den * prev_g + tw[2, i, 0] * inv_den * prev2_g
                gam[i, j] = gi
                prev2_g = prev_g
                prev_g = gi

    return wp.kernel(wake, name=f"wake_nx{NX}", module="unique",
                     module_options={"enable_backward": False})


WAKE_BLOCK = 64   # threads a station's block on CUDA (they share the loads)


@wp.kernel
def tangency_kernel(w_up_static: wp.array2d(dtype=f64), w_lo_static: wp.array2d(dtype=f64),
                    shape_h: wp.array3d(dtype=f64), shape_hx: wp.array3d(dtype=f64),
                    q: wp.array(dtype=f64), q_dot: wp.array(dtype=f64),
                    w_up: wp.array2d(dtype=f64), w_lo: wp.array2d(dtype=f64),
                    body_w: wp.array2d(dtype=f64)):
    """phi_z(0+-) = dz+-/dx + dz/dt with z = z_static + sum_m q_m h_m(x, y).

    shape_h[m] is the deflection of motion shape m (up +), shape_hx[m] its dx
    (physical x). Pitch about x_p: h = -(x - x_p) per radian; plunge: h = 1.
    body_w gets the motion part alone, Z_x + Z_tau, for the body condition
    (the same shapes move the body axis).
    """
    i, j = wp.tid()
    add = f64(0.0)
    for m in range(q.shape[0]):
        add += q[m] * shape_hx[m, i, j] + q_dot[m] * shape_h[m, i, j]
    w_up[i, j] = w_up_static[i, j] + add
    w_lo[i, j] = w_lo_static[i, j] + add
    body_w[i, j] = add

"""The time scheme's kernels: ADI/dual-time parameters, time levels, the update, counters.

An iteration (a steady iteration or a sub-iteration of a time step) solves
L_xi L_eta L_zeta dphi = -theta R with theta_j = 1 / (1/theta_p + c_j M^2 b0 / dt^2):
the physical diagonal of the time terms plus a pseudo-time term 1/theta_p
(dual time), taken from a device sequence indexed by the iteration counter so a
captured step cycles it by itself. A step starts by shifting the time levels
(copies, not pointer swaps, so a captured graph stays valid) and advancing the
clock; the update closes an iteration and counts it.
"""

import functools

import warp as wp

from .structs import (CT_ITER, CT_REST, CT_STEP, CT_SUB, TS_A0, TS_ALPHA_P, TS_B0, TS_DT, TS_FIRST,
                      TS_NONREFLECT, TS_NSEQ, TS_OUTER_M, TS_PREDICT, TS_REGULAR, TSPCoef,
                      TSPGrid, f64)
from .farfield import downstream_value

wp.set_module_options({"enable_backward": False})


@wp.kernel
def theta_kernel(chord: wp.array(dtype=f64), co: TSPCoef, ts: wp.array(dtype=f64),
                 inv_pseudo: wp.array(dtype=f64), counters: wp.array(dtype=wp.int32),
                 theta: wp.array(dtype=f64), alpha: wp.array(dtype=f64),
                 alpha_sup: wp.array(dtype=f64)):
    """theta_j = 1 / (1/theta_p + c_j M^2 b0 / dt^2) and the delta_xi weights.

    1/theta_p = inv_pseudo[counters[CT_ITER] % n], n = ts[TS_NSEQ] (0: the physical
    step alone).
    alpha_j is the physical phi_xt term; alpha_sup_j the pseudo-time one, applied
    at near-sonic and supersonic points only (where the steady march needs it).
    """
    j = wp.tid()
    ip = inv_pseudo[counters[CT_ITER] % int(ts[TS_NSEQ])]
    d = ip + chord[j] * co.mach2 * ts[TS_B0]  # B0 = b0 / dt^2
    th = f64(1.0) / d
    theta[j] = th
    alpha[j] = th * f64(2.0) * co.mach2 * ts[TS_A0]  # A0 = a0 / dt
    alpha_sup[j] = th * ts[TS_ALPHA_P]


@wp.kernel
def update_kernel(phi: wp.array3d(dtype=f64), dphi: wp.array3d(dtype=f64),
                  counters: wp.array(dtype=wp.int32)):
    """phi += dphi; the first thread counts the iteration (the next one takes the next
    pseudo-time parameter)."""
    i, j, k = wp.tid()
    phi[i, j, k] = phi[i, j, k] + dphi[i, j, k]
    if i == 0 and j == 0 and k == 0:
        counters[CT_ITER] = counters[CT_ITER] + 1
        counters[CT_SUB] = counters[CT_SUB] + 1


@wp.kernel
def update_downstream_kernel(phi: wp.array3d(dtype=f64), dphi: wp.array3d(dtype=f64),
                             phi_n: wp.array3d(dtype=f64), phi_n1: wp.array3d(dtype=f64),
                             g: TSPGrid, ts: wp.array(dtype=f64),
                             counters: wp.array(dtype=wp.int32)):
    """update_kernel then farfield.downstream_kernel in one launch (a GPU: one graph node
    fewer). The thread of (nx-2, j, k) writes the downstream point from the value it has
    just made (no other thread's write is read); the update at nx-1, overwritten by the
    downstream condition, is skipped."""
    i, j, k = wp.tid()
    nx = phi.shape[0]
    if i == nx - 1:
        return
    p = phi[i, j, k] + dphi[i, j, k]
    phi[i, j, k] = p
    if i == nx - 2:
        phi[nx - 1, j, k] = downstream_value(p, phi_n, phi_n1, g, ts, j, k)
    if i == 0 and j == 0 and k == 0:
        counters[CT_ITER] = counters[CT_ITER] + 1
        counters[CT_SUB] = counters[CT_SUB] + 1


@functools.cache
def make_update_lanes(width: int):
    """update_kernel on flat views of ``width``-lane vectors (the CPU: one thread for
    ``width`` points, SIMD). Launch dim: the field's size / width."""
    vec = wp.types.vector(length=int(width), dtype=f64)

    def update_lanes(phi: wp.array(dtype=vec), dphi: wp.array(dtype=vec),
                     counters: wp.array(dtype=wp.int32)):
        n = wp.tid()
        phi[n] = phi[n] + dphi[n]
        if n == 0:
            counters[CT_ITER] = counters[CT_ITER] + 1
            counters[CT_SUB] = counters[CT_SUB] + 1

    return wp.kernel(update_lanes, name=f"update_lanes_w{width}", module="unique",
                     module_options={"enable_backward": False})


@wp.kernel
def to_float32_kernel(rhs: wp.array3d(dtype=f64), a: wp.array3d(dtype=f64),
                      b: wp.array3d(dtype=f64), c: wp.array3d(dtype=f64),
                      rhs32: wp.array3d(dtype=wp.float32), a32: wp.array3d(dtype=wp.float32),
                      b32: wp.array3d(dtype=wp.float32), c32: wp.array3d(dtype=wp.float32)):
    """The sweeps' right side and L_xi's diagonals rounded to float32 (line_precision
    'float32': the residual stays float64, the line solves run in float32)."""
    i, j, k = wp.tid()
    rhs32[i, j, k] = wp.float32(rhs[i, j, k])
    a32[i, j, k] = wp.float32(a[i, j, k])
    b32[i, j, k] = wp.float32(b[i, j, k])
    c32[i, j, k] = wp.float32(c[i, j, k])


@wp.kernel
def update_from_float32_kernel(phi: wp.array3d(dtype=f64), dphi32: wp.array3d(dtype=wp.float32),
                               dphi: wp.array3d(dtype=f64), counters: wp.array(dtype=wp.int32)):
    """update_kernel from a float32 correction (kept in dphi as float64 for the norms)."""
    i, j, k = wp.tid()
    d = f64(dphi32[i, j, k])
    dphi[i, j, k] = d
    phi[i, j, k] = phi[i, j, k] + d
    if i == 0 and j == 0 and k == 0:
        counters[CT_ITER] = counters[CT_ITER] + 1
        counters[CT_SUB] = counters[CT_SUB] + 1


@wp.kernel
def begin_step_kernel(phi: wp.array3d(dtype=f64), phi_n: wp.array3d(dtype=f64),
                      phi_n1: wp.array3d(dtype=f64), phi_n2: wp.array3d(dtype=f64),
                      gam: wp.array2d(dtype=f64), gam_n: wp.array2d(dtype=f64),
                      gam_n1: wp.array2d(dtype=f64), ts: wp.array(dtype=f64),
                      clock: wp.array(dtype=f64), counters: wp.array(dtype=wp.int32)):
    """Shift the time levels (n-2 <- n-1 <- n <- current), advance the clock and choose
    the step's weights.

    The first guess of the new level (phi, Gamma): the old level, or extrapolated from it
    and the levels before (ts[TS_PREDICT] 1: linear, 2: quadratic). After this kernel
    clock[0] is the new level's tau and counters[CT_STEP] counts it. A step from rest
    (counters[CT_REST] = 1: its history is one level repeated) takes the first-step
    weights (first order), every later one the regular weights (second order).
    """
    i, j, k = wp.tid()
    p0 = phi[i, j, k]
    p1 = phi_n[i, j, k]
    p2 = phi_n1[i, j, k]
    phi_n2[i, j, k] = p2
    phi_n1[i, j, k] = p1
    phi_n[i, j, k] = p0
    order = ts[TS_PREDICT]
    if order == f64(1.0):
        phi[i, j, k] = f64(2.0) * p0 - p1
    elif order == f64(2.0):
        phi[i, j, k] = f64(3.0) * (p0 - p1) + p2
    if k == 0:
        g0 = gam[i, j]
        g1 = gam_n[i, j]
        g2 = gam_n1[i, j]
        gam_n1[i, j] = g1
        gam_n[i, j] = g0
        if order == f64(1.0):
            gam[i, j] = f64(2.0) * g0 - g1
        elif order == f64(2.0):
            gam[i, j] = f64(3.0) * (g0 - g1) + g2
    if i == 0 and j == 0 and k == 0:
        clock[0] = clock[0] + ts[TS_DT]
        counters[CT_STEP] = counters[CT_STEP] + 1
        counters[CT_ITER] = 0
        counters[CT_SUB] = 0
        src = TS_REGULAR
        if counters[CT_REST] != 0:
            src = TS_FIRST
        dt = ts[TS_DT]
        for m in range(3):
            ts[TS_A0 + m] = ts[src + m] / dt
        for m in range(4):
            ts[TS_B0 + m] = ts[src + 3 + m] / (dt * dt)
        ts[TS_NONREFLECT] = ts[TS_OUTER_M] * ts[TS_A0]
        counters[CT_REST] = 0


@wp.kernel
def subiteration_check_kernel(norms: wp.array(dtype=f64), counters: wp.array(dtype=wp.int32),
                              tolerance: f64, max_subiterations: int,
                              keep_going: wp.array(dtype=wp.int32)):
    """keep_going = 1 while the last correction max |dphi| (norms[0]) is not below
    tolerance x the change over the step max |phi - phi^n| (norms[1]) and fewer than
    max_subiterations are done; 0 on a non-finite correction (the driver's check
    reports it). norms[2] = their ratio; norms[0..1] are cleared for the next cycle."""
    correction = norms[0]
    change = norms[1]
    ratio = f64(0.0)
    if change > f64(0.0):
        ratio = correction / change
    elif correction > f64(0.0):
        ratio = f64(1e308)
    norms[2] = ratio
    go = 1
    if correction < tolerance * change or correction == f64(0.0):
        go = 0
    if counters[CT_SUB] >= max_subiterations or correction >= f64(1e300):
        go = 0
    keep_going[0] = go
    norms[0] = f64(0.0)
    norms[1] = f64(0.0)


@wp.kernel
def set_flag_kernel(flag: wp.array(dtype=wp.int32), value: int):
    flag[0] = value


@wp.kernel
def log_subiterations_kernel(counters: wp.array(dtype=wp.int32), norms: wp.array(dtype=f64),
                             log: wp.array2d(dtype=f64)):
    """Row (step - 1) mod rows of ``log``: the step's sub-iterations and its last ratio."""
    row = (counters[CT_STEP] - 1) % log.shape[0]
    log[row, 0] = f64(counters[CT_SUB])
    log[row, 1] = norms[2]

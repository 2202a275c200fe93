"""The small kernels (time scheme, cut and wake, far field, loads, motion) against NumPy
transcriptions of their documented formulas, on every device (DESIGN.md section 5).

The residual, the sweeps and the line solves have theirs in test_tsp_kernels.py and
test_tridiag.py.
"""
import math

import numpy as np
import pytest
import warp as wp

from aerowarp import loads as L
from aerowarp.case import parse_case
from aerowarp.grid import build_grid
from aerowarp.kernels import farfield as KF
from aerowarp.kernels import loads as KL
from aerowarp.kernels import motion as KM
from aerowarp.kernels import residual as KR
from aerowarp.kernels import timestep as KT
from aerowarp.kernels.structs import CT_ITER, CT_REST, CT_STEP, CT_SUB
from aerowarp.metrics import MASK_WAKE, MASK_WING
from aerowarp.solver import BDF1, BDF2, FlowSolver

# the asymmetric swept, tapered wing of the residual and sweep references
from test_tsp_kernels import CASE  # noqa: E402


@pytest.fixture
def solver(device):
    case = parse_case(CASE, "numpy_refs.toml")
    return FlowSolver(case, build_grid(case), device=device, graphs=False)


def _randomize(s, rng, scale=0.1):
    levels = [scale * rng.standard_normal(s.shape) for _ in range(4)]
    for a, v in zip((s.phi, s.phi_n, s.phi_n1, s.phi_n2), levels):
        a.assign(v)
    return levels


def test_theta_kernel(solver):
    """theta_j = 1 / (1/theta_p + c_j M^2 b0 / dt^2), alpha_j = theta_j 2 M^2 a0 / dt,
    alpha_sup_j = theta_j alpha_p, theta_p from the sequence at the iteration counter."""
    s = solver
    dt, alpha_p = 0.3, 7.0
    seq = s.adi_parameters()
    s.set_time_weights(BDF2, dt, alpha_p, seq)
    s.state.counters.assign(np.array([4, 0, 0, 0], dtype=np.int32))  # the 5th parameter
    dict(s.iteration_launches)["theta"]()
    m2, c = s.coefficients.A, s.grid.chord
    th = 1.0 / (1.0 / seq[4] + c * m2 * BDF2["b"][0] / dt ** 2)
    np.testing.assert_allclose(s.theta.numpy(), th, rtol=1e-14)
    np.testing.assert_allclose(s.alpha.numpy(), th * 2 * m2 * BDF2["a"][0] / dt, rtol=1e-14)
    np.testing.assert_allclose(s.alpha_sup.numpy(), th * alpha_p, rtol=1e-14)


def test_begin_step_and_update_kernels(solver):
    """A step shifts n-2 <- n-1 <- n <- phi (and Gamma), starts the new level from the
    default first guess (the quadratic extrapolation 3 (phi^n - phi^{n-1}) + phi^{n-2}),
    advances the clock by dt and counts; the update adds dphi and counts the iteration."""
    s = solver
    rng = np.random.default_rng(1)
    lv = _randomize(s, rng)
    gam = [rng.standard_normal(s.shape[:2]) for _ in range(3)]
    for a, v in zip((s.gam, s.gam_n, s.gam_n1), gam):
        a.assign(v)
    s.set_time_step(0.25)
    s.state.clock.assign([1.5, 0.0])
    s.state.counters.assign(np.array([3, 7, 5, 0], dtype=np.int32))
    wp.launch(KT.begin_step_kernel, dim=s.shape, inputs=[
        s.phi, s.phi_n, s.phi_n1, s.phi_n2, s.gam, s.gam_n, s.gam_n1, s.scheme, s.state.clock,
        s.state.counters], device=s.device)
    for a, v in zip((s.phi_n, s.phi_n1, s.phi_n2), (lv[0], lv[1], lv[2])):
        np.testing.assert_array_equal(a.numpy(), v)
    np.testing.assert_allclose(s.phi.numpy(), 3 * (lv[0] - lv[1]) + lv[2], rtol=0, atol=1e-14)
    for a, v in zip((s.gam_n, s.gam_n1), (gam[0], gam[1])):
        np.testing.assert_array_equal(a.numpy(), v)
    np.testing.assert_allclose(s.gam.numpy(), 3 * (gam[0] - gam[1]) + gam[2], rtol=0,
                               atol=1e-14)
    assert s.state.clock.numpy()[0] == 1.75
    c = s.state.counters.numpy()
    assert (c[CT_ITER], c[CT_STEP], c[CT_SUB]) == (0, 8, 0)
    scale = np.r_[[0.25] * 3, [0.25 ** 2] * 4]  # the kernels read a / dt, b / dt^2
    np.testing.assert_allclose(s.scheme.numpy()[:7], np.r_[BDF2["a"], BDF2["b"]] / scale, rtol=1e-15)
    # a step from rest takes the first-order weights, and the state leaves rest
    s.start_from_rest()
    wp.launch(KT.begin_step_kernel, dim=s.shape, inputs=[
        s.phi, s.phi_n, s.phi_n1, s.phi_n2, s.gam, s.gam_n, s.gam_n1, s.scheme, s.state.clock,
        s.state.counters], device=s.device)
    np.testing.assert_allclose(s.scheme.numpy()[:7], np.r_[BDF1["a"], BDF1["b"]] / scale, rtol=1e-15)
    assert s.state.counters.numpy()[CT_REST] == 0
    # from rest every level is the same: the extrapolation is the old level, exactly
    np.testing.assert_array_equal(s.phi.numpy(), s.phi_n.numpy())
    s.state.counters.assign(np.array([3, 7, 5, 0], dtype=np.int32))
    d = rng.standard_normal(s.shape)
    s.rhs.assign(d)
    p0 = s.phi.numpy().copy()
    wp.launch(KT.update_kernel, dim=s.shape, inputs=[s.phi, s.rhs, s.state.counters],
              device=s.device)
    np.testing.assert_allclose(s.phi.numpy(), p0 + d, rtol=1e-15)
    c = s.state.counters.numpy()
    assert (c[CT_ITER], c[CT_SUB]) == (4, 6)  # one more than before the update


def test_norm_and_subiteration_check_kernels(device):
    rng = np.random.default_rng(2)
    a, b = rng.standard_normal((5, 3, 4)), rng.standard_normal((5, 3, 4))
    a[2, 1, 3] = 9.0
    norms = wp.zeros(4, dtype=wp.float64, device=device)
    da, db = (wp.array(v, dtype=wp.float64, device=device) for v in (a, b))
    wp.launch(KR.max_abs_kernel, dim=(3, 4), inputs=[da, norms, 0], device=device)
    wp.launch(KR.max_abs_difference_kernel, dim=(3, 4), inputs=[da, db, norms, 1], device=device)
    n = norms.numpy()
    assert n[0] == np.abs(a).max() and n[1] == np.abs(a - b).max()
    a[0, 0, 0] = np.nan  # a NaN never reads as converged
    norms.zero_()
    wp.launch(KR.max_abs_kernel, dim=(3, 4), inputs=[wp.array(a, dtype=wp.float64, device=device),
              norms, 0], device=device)
    assert norms.numpy()[0] == 1e308
    flag = wp.ones(1, dtype=wp.int32, device=device)
    counters = wp.array(np.array([0, 0, 12, 0], dtype=np.int32), device=device)
    for correction, change, cap, go in ((1e-2, 1.0, 96, 1), (1e-4, 1.0, 96, 0), (1e-2, 1.0, 12, 0),
                                        (1e308, 1.0, 96, 0)):
        norms.assign([correction, change, 0.0, 0.0])
        wp.launch(KT.subiteration_check_kernel, dim=1, inputs=[norms, counters, 1e-3, cap, flag],
                  device=device)
        n = norms.numpy()
        assert flag.numpy()[0] == go and n[2] == pytest.approx(correction / change)
        assert n[0] == 0.0 and n[1] == 0.0


def test_downstream_kernel(solver):
    """phi_t + phi_x = 0 at i = nx-1: (a0 phi + a1 phi^n + a2 phi^{n-1}) / dt
    + (phi - phi_{nx-2}) / (dxi c) = 0 solved for phi."""
    s = solver
    rng = np.random.default_rng(3)
    lv = _randomize(s, rng)
    dt = 0.2
    s.set_time_weights(BDF2, dt)
    wp.launch(KF.downstream_kernel, dim=s.shape[1:], inputs=[
        s.phi, s.phi_n, s.phi_n1, s.tsp_grid, s.scheme], device=s.device)
    a = BDF2["a"]
    g = s.grid
    q = 1.0 / ((g.xi[-1] - g.xi[-2]) * g.chord)[:, None]
    ref = (q * lv[0][-2] - (a[1] * lv[1][-1] + a[2] * lv[2][-1]) / dt) / (a[0] / dt + q)
    got = s.phi.numpy()
    # the kernel's weights come pre-divided by dt: the same formula rounded otherwise, so
    # a value left small by cancellation is compared on the field's own scale
    np.testing.assert_allclose(got[-1], ref, rtol=1e-13, atol=1e-14 * np.abs(ref).max())
    np.testing.assert_array_equal(got[:-1], lv[0][:-1])


def test_wake_kernel(solver):
    """Kutta: Gamma_TE = the jump at the last wing point, each side carried to z = 0 by
    its phi_z; wake: (a0 G + a1 G^n + a2 G^{n-1}) / dt + dG/dx = 0 marched downstream with
    second-order backward differences on the uneven points (first order off the edge)."""
    s = solver
    rng = np.random.default_rng(4)
    lv = _randomize(s, rng)
    m = s.metrics
    wake = m.mask == MASK_WAKE
    gn, gn1 = (np.where(wake, rng.standard_normal(s.shape[:2]), 0.0) for _ in range(2))
    s.gam_n.assign(gn)
    s.gam_n1.assign(gn1)
    w_up, w_lo = (0.05 * rng.standard_normal(s.shape[:2]) for _ in range(2))
    s.w_up.assign(w_up)
    s.w_lo.assign(w_lo)
    dt = 0.3
    s.set_time_weights(BDF2, dt)
    dict(s.iteration_launches)["wake"]()
    g, a = s.grid, BDF2["a"]
    ku, z = g.k_upper, g.z
    gam, gam_te = s.gam.numpy(), s.gam_te.numpy()
    for j in range(s.shape[1]):
        it = m.i_te[j]
        if it < 1:
            assert gam_te[j] == 0.0
            continue
        te = (lv[0][it, j, ku] - z[ku] * w_up[it, j]) - (lv[0][it, j, ku - 1] - z[ku - 1] * w_lo[it, j])
        assert gam_te[j] == pytest.approx(te, rel=1e-13)
        xs, gs = [g.xi[it], 1.0], [te, te]  # the edge value at xi = 1 and at the last wing point
        for i in np.nonzero(wake[:, j])[0]:
            h1, h2 = g.xi[i] - xs[-1], xs[-1] - xs[-2]
            if len(xs) == 2:
                cg, cp, cpp = 1 / h1, -1 / h1, 0.0
            else:
                cg, cp, cpp = (2 * h1 + h2) / (h1 * (h1 + h2)), -(h1 + h2) / (h1 * h2), h1 / (h2 * (h1 + h2))
            c = g.chord[j]
            gi = (-(a[1] * gn[i, j] + a[2] * gn1[i, j]) / dt - (cp * gs[-1] + cpp * gs[-2]) / c) \
                / (a[0] / dt + cg / c)
            assert gam[i, j] == pytest.approx(gi, rel=1e-12, abs=1e-14)
            xs.append(g.xi[i])
            gs.append(gi)


def test_tangency_kernel(solver):
    """phi_z(0+-) = static + sum_m (q_m dh_m/dx + q_dot_m h_m); the body's motion is the sum."""
    s = solver
    rng = np.random.default_rng(5)
    h, hx = rng.standard_normal((2, 3) + s.shape[:2])
    s.set_motion_shapes(h, hx)
    q, qd = rng.standard_normal(3), rng.standard_normal(3)
    s.q.assign(q)
    s.q_dot.assign(qd)
    s.update_tangency()
    add = np.einsum("m,mij->ij", q, hx) + np.einsum("m,mij->ij", qd, h)
    np.testing.assert_allclose(s.w_up.numpy(), s.w_up_static + add, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(s.w_lo.numpy(), s.w_lo_static + add, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(s.tsp_grid.body_w.numpy(), add, rtol=1e-13, atol=1e-15)


def surface_cp_reference(s, levels, dt, weights):
    """Cp = -2 (phi_x + phi_t) on each side of the cut, written out from the kernel's
    documented rule: wing points carried to z = 0 by their phi_z, phi_x as the difference
    of face means (no jump on the leading-edge face), phi_t from the plane values."""
    g, m = s.grid, s.metrics
    nx = s.shape[0]
    ku = g.k_upper
    phi = levels[0]
    wing = m.mask == MASK_WING
    out = []
    for k, w in ((ku, s.w_up.numpy()), (ku - 1, s.w_lo.numpy())):
        out.append(np.where(wing, phi[:, :, k] - g.z[k] * w, phi[:, :, k]))
    up, lo = out
    cps = []
    i = np.arange(nx)
    im, ip = np.maximum(i - 1, 0), np.minimum(i + 1, nx - 1)
    le = wing & ~wing[im]
    up_p, up_m = 0.5 * (up + up[ip]), 0.5 * (up + up[im])
    lo_p, lo_m = 0.5 * (lo + lo[ip]), 0.5 * (lo + lo[im])
    mid = 0.5 * (up_m + lo_m)
    up_m, lo_m = np.where(le, mid, up_m), np.where(le, mid, lo_m)
    dx = (0.5 * (g.xi[ip] - g.xi[im]))[:, None] * g.chord[None, :]
    a = weights["a"]
    for side_p, side_m, k in ((up_p, up_m, ku), (lo_p, lo_m, ku - 1)):
        pt = (a[0] * levels[0][:, :, k] + a[1] * levels[1][:, :, k] + a[2] * levels[2][:, :, k]) / dt
        cps.append(-2.0 * ((side_p - side_m) / dx + pt))
    return cps


def test_surface_cp_and_section_loads_kernels(solver):
    s = solver
    rng = np.random.default_rng(6)
    lv = _randomize(s, rng)
    s.w_up.assign(0.05 * rng.standard_normal(s.shape[:2]))
    s.w_lo.assign(0.05 * rng.standard_normal(s.shape[:2]))
    dt = 0.4
    s.set_time_weights(BDF2, dt)
    cpu, cpl = s.surface_cp()
    ru, rl = surface_cp_reference(s, lv, dt, BDF2)
    np.testing.assert_allclose(cpu, ru, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(cpl, rl, rtol=1e-12, atol=1e-12)
    hist = wp.zeros((2, s.shape[1], 2), dtype=wp.float64, device=s.device)
    s.record_loads(hist, 1, x_axis=0.3)
    cl, cm = L.section_loads(s.grid, ru, rl, x_axis=0.3)
    np.testing.assert_allclose(hist.numpy()[1, :, 0], cl, rtol=1e-11, atol=1e-13)
    np.testing.assert_allclose(hist.numpy()[1, :, 1], cm, rtol=1e-11, atol=1e-13)
    # the counter-driven form writes the row of the step just taken
    s.state.counters.assign(np.array([0, 5, 0, 0], dtype=np.int32))
    hist.zero_()
    wp.launch(KL.section_loads_step_kernel, dim=s.shape[1], inputs=[
        s.cp_up, s.cp_lo, s.tsp_grid, s.x_le, 0.3, s.state.counters, 4, hist], device=s.device)
    np.testing.assert_allclose(hist.numpy()[0, :, 0], cl, rtol=1e-11, atol=1e-13)
    assert np.all(hist.numpy()[1] == 0.0)


def test_generalized_force_kernel(solver):
    """sum h_m Delta Cp dA over the wing points, dA from aerowarp.loads.point_areas."""
    s = solver
    rng = np.random.default_rng(7)
    _randomize(s, rng)
    shapes = rng.standard_normal((3,) + s.shape[:2])
    got = s.generalized_forces(wp.array(shapes, dtype=wp.float64, device=s.device)).numpy()
    cpu, cpl = s.surface_cp()
    ref = np.einsum("mij,ij->m", shapes, np.where(s.grid.wing_mask, cpl - cpu, 0.0)
                    * L.point_areas(s.grid))
    np.testing.assert_allclose(got, ref, rtol=1e-12)


def test_harmonic_motion_and_accumulate_kernels(device):
    """q = A sin(k (tau - tau0)), q_dot = A k cos(...); the Fourier sums add w (cos, -sin)
    (k tau) Cp only after step from_step."""
    clock = wp.array([2.5, 0.0], dtype=wp.float64, device=device)
    q, qd = wp.zeros(1, dtype=wp.float64, device=device), wp.zeros(1, dtype=wp.float64, device=device)
    wp.launch(KM.harmonic_motion_kernel, dim=1, inputs=[clock, 0.02, 0.7, 0.5, q, qd], device=device)
    assert q.numpy()[0] == pytest.approx(0.02 * math.sin(0.7 * 2.0), rel=1e-14)
    assert qd.numpy()[0] == pytest.approx(0.02 * 0.7 * math.cos(0.7 * 2.0), rel=1e-14)
    rng = np.random.default_rng(8)
    cu, cl = rng.standard_normal((2, 4, 3))
    acc = wp.zeros((4, 4, 3), dtype=wp.float64, device=device)
    args = [wp.array(cu, dtype=wp.float64, device=device), wp.array(cl, dtype=wp.float64, device=device),
            clock]
    for step, expect in ((3, 0.0), (4, 1.0)):
        counters = wp.array(np.array([0, step, 0, 0], dtype=np.int32), device=device)
        wp.launch(KL.harmonic_accumulate_kernel, dim=(4, 3), inputs=args + [counters, 3, 0.7, 0.25, acc],
                  device=device)
    ph = 0.7 * 2.5
    a = acc.numpy()
    np.testing.assert_allclose(a[0], 0.25 * math.cos(ph) * cu, rtol=1e-14)
    np.testing.assert_allclose(a[1], -0.25 * math.sin(ph) * cu, rtol=1e-14)
    np.testing.assert_allclose(a[2], 0.25 * math.cos(ph) * cl, rtol=1e-14)
    np.testing.assert_allclose(a[3], -0.25 * math.sin(ph) * cl, rtol=1e-14)


def test_update_downstream_kernel_is_update_then_downstream(solver):
    """The fused launch (a GPU's, and the CPU's point path) gives the two kernels' numbers
    to the bit, the iteration counted once."""
    s = solver
    rng = np.random.default_rng(4)
    lv = _randomize(s, rng)
    d = rng.standard_normal(s.shape)
    s.set_time_weights(BDF2, 0.2)
    s.rhs.assign(d)
    s.state.counters.assign(np.array([3, 7, 5, 0], dtype=np.int32))
    wp.launch(KT.update_kernel, dim=s.shape, inputs=[s.phi, s.rhs, s.state.counters],
              device=s.device)
    wp.launch(KF.downstream_kernel, dim=s.shape[1:], inputs=[
        s.phi, s.phi_n, s.phi_n1, s.tsp_grid, s.scheme], device=s.device)
    ref, ref_counters = s.phi.numpy(), s.state.counters.numpy()
    s.phi.assign(lv[0])
    s.state.counters.assign(np.array([3, 7, 5, 0], dtype=np.int32))
    wp.launch(KT.update_downstream_kernel, dim=s.shape, inputs=[
        s.phi, s.rhs, s.phi_n, s.phi_n1, s.tsp_grid, s.scheme, s.state.counters],
        device=s.device)
    np.testing.assert_array_equal(s.phi.numpy(), ref)
    np.testing.assert_array_equal(s.state.counters.numpy(), ref_counters)

"""TSP kernels against a NumPy reference of the same discrete operators, each device.

The reference below is an independent, vectorised transcription of the operator
documented in aerowarp/kernels/ (structs, fluxes, cut: faces, EO split, cut and wake), evaluated
on a small swept, tapered, asymmetric 3-D grid with a random potential large
enough to make part of the field supersonic.
"""
import numpy as np
import pytest
import warp as wp

from aerowarp.case import parse_case
from aerowarp.grid import build_grid
from aerowarp.kernels import residual as KR
from aerowarp.kernels import sweeps as KS
from aerowarp.kernels.structs import TS_A0
from aerowarp.metrics import MASK_WAKE, MASK_WING
from aerowarp.solver import BDF2, FlowSolver

CASE = """
[flow]
mach = 0.85
coefficients = "ames"
alpha_deg = 1.0
[wing.right]
tip_chord = 0.6
semispan = 1.0
sweep_le_deg = 30.0
section = "naca4"
thickness = 0.1
camber = 0.02
[wing.left]
tip_chord = 0.5
semispan = 0.8
sweep_le_deg = 25.0
section = "parabolic_arc"
thickness = 0.06
[grid]
points_on_chord = 8
edge_spacing = 0.1
upstream = 2.0
downstream = 2.0
points_on_semispan = 4
tip_spacing = 0.2
beyond_tip = 1.0
plane_spacing = 0.1
vertical = 1.0
max_stretch = 1.5
far_field = "paper"
"""


def central(f, coords, axis):
    """Central difference along ``axis`` (one-sided at the ends), as the kernels do."""
    n = f.shape[axis]
    if n == 1:
        return np.zeros_like(f)
    idx = np.arange(n)
    im, ip = np.maximum(idx - 1, 0), np.minimum(idx + 1, n - 1)
    num = np.take(f, ip, axis) - np.take(f, im, axis)
    den = (coords[ip] - coords[im]).reshape([-1 if a == axis else 1 for a in range(f.ndim)])
    return num / den


def cut_widths(g, body, bp):
    """Width from the true surface to the far face of each flow point on a crossing
    face, (nx, ny, nz) for y and z (0 elsewhere), point by point."""
    nx, ny, nz = g.shape
    R = body.radius_at(g.x)  # (nx, ny)
    ye = np.r_[g.y[0], 0.5 * (g.y[1:] + g.y[:-1]), g.y[-1]]
    ze = np.r_[g.z[0], 0.5 * (g.z[1:] + g.z[:-1]), g.z[-1]]
    wy, wz = np.zeros((nx, ny, nz)), np.zeros((nx, ny, nz))
    for i, j, k in zip(*np.nonzero(bp.boundary)):
        # R at the interior point's station (Cartesian: the body's x)
        ys = lambda jb: np.sqrt(max(R[i, jb] ** 2 - g.z[k] ** 2, 0.0))  # noqa: E731
        zs = np.sqrt(max(R[i, j] ** 2 - g.y[j] ** 2, 0.0))
        if bp.y_faces[i, j, k] == 1:       # interior at j-1: surface at +ys, far face j+1/2
            wy[i, j, k] = ye[j + 1] - ys(j - 1)
        if bp.y_faces[i, j + 1, k] == -1:  # interior at j+1: surface at -ys, far face j-1/2
            wy[i, j, k] = -ys(j + 1) - ye[j]
        if bp.z_faces[i, j, k] == 1:       # interior below
            wz[i, j, k] = ze[k + 1] - zs
        if bp.z_faces[i, j, k + 1] == -1:  # interior above
            wz[i, j, k] = -zs - ze[k]
    return wy, wz


def body_face_fluxes(s, w_axis):
    """phi.n = R' + n_z (w - alpha) at the true surface point of every crossing face, split
    along the face (phi_y = V_n n_y, phi_z = V_n n_z), from the geometry alone; w_axis
    (nx,) is Z_x + Z_tau of the body axis."""
    g, body, bp = s.grid, s.body, s.body_points
    alpha = np.radians(s.case.flow.alpha_deg)
    R, dR = body.radius_at(g.x), body.slope_at(g.x)  # (nx, ny)
    yf, zf = np.zeros(bp.y_faces.shape), np.zeros(bp.z_faces.shape)
    for i, jf, k in zip(*np.nonzero(bp.y_faces)):
        side = bp.y_faces[i, jf, k]
        jb = jf - 1 if side > 0 else jf  # the interior point's station
        y = side * np.sqrt(max(R[i, jb] ** 2 - g.z[k] ** 2, 0.0))
        n_y, n_z = y / R[i, jb], g.z[k] / R[i, jb]
        yf[i, jf, k] = (dR[i, jb] + n_z * (w_axis[i] - alpha)) * n_y
    for i, j, kf in zip(*np.nonzero(bp.z_faces)):
        z = bp.z_faces[i, j, kf] * np.sqrt(max(R[i, j] ** 2 - g.y[j] ** 2, 0.0))
        n_z = z / R[i, j]
        zf[i, j, kf] = (dR[i, j] + n_z * (w_axis[i] - alpha)) * n_z
    return yf, zf


def reference_residual(s, phi, phis, weights, dt, theta, w_axis=None):
    g, t = s.grid, s.coefficients
    nx, ny, nz = phi.shape
    h = s.metrics
    ihx = np.r_[0, 1 / np.diff(g.xi), 0]
    ihy = np.r_[0, 1 / np.diff(g.y), 0]
    ihz = np.r_[0, 1 / np.diff(g.z), 0]
    c = g.chord
    cf = np.r_[c[0], 0.5 * (c[1:] + c[:-1]), c[-1]]
    xy = g.xi_y
    xyf = np.concatenate([xy[:, :1], 0.5 * (xy[:, 1:] + xy[:, :-1]), xy[:, -1:]], axis=1)
    E, F, G, H = t.E, t.F, t.G, t.H
    us = -E / (2 * F)

    def fe(u):
        v = np.minimum(u, us)
        return E * v + F * v * v

    def fh(u):
        return np.where(u <= us, 0.0, (u - us) * (E + F * (u + us)))

    # x faces f = i + 1/2, i = 0..nx-2
    dxi = np.diff(phi, axis=0) * ihx[1:-1, None, None]
    u = dxi / c[None, :, None]
    pe = central(phi, g.y, 1)
    xyx = 0.5 * (xy[1:] + xy[:-1])[..., None]
    v = 0.5 * (pe[1:] + pe[:-1]) + xyx * dxi
    fc = fe(u) + G * v * v + c[None, :, None] * xyx * (v + H * u * v)
    fu = fh(u)
    bp = s.body_points
    if bp is not None:
        cut_y, cut_z = cut_widths(g, s.body, bp)
        flux_y, flux_z = body_face_fluxes(s, np.zeros(nx) if w_axis is None else w_axis)
    if bp is not None:  # no x-flux into the body
        blocked = bp.inside[1:] | bp.inside[:-1]
        fc = np.where(blocked, 0.0, fc)
        fu = np.where(blocked, 0.0, fu)
    fhh = np.concatenate([np.zeros((1, ny, nz)), fu], axis=0)  # fhh[i] = face i - 1/2
    dx = np.zeros_like(phi)
    iwx = h.inv_wx
    for i in range(1, nx - 1):
        dx[i] = (fc[i] - fc[i - 1] + fhh[i] - fhh[i - 1]) * iwx[i]
    # y faces jf = 1..ny-1
    edges = np.r_[g.y[0], 0.5 * (g.y[1:] + g.y[:-1]), g.y[-1]]
    iwy = 1 / np.diff(edges)
    pxi = central(phi, g.xi, 0)
    pxf = 0.5 * (pxi[:, 1:] + pxi[:, :-1])
    vy = np.diff(phi, axis=1) * ihy[None, 1:-1, None] + xyf[:, 1:-1, None] * pxf
    uy = pxf / cf[None, 1:-1, None]
    gy = cf[None, 1:-1, None] * (vy + H * uy * vy)
    gy = np.concatenate([np.zeros((nx, 1, nz)), gy, np.zeros((nx, 1, nz))], axis=1)
    if bp is not None:  # body faces carry phi_y = V_n n_y
        gy = np.where(bp.y_faces != 0, cf[None, :, None] * flux_y, gy)
    dy = np.diff(gy, axis=1) * iwy[None, :, None]
    if bp is not None:  # cut cells: the y-difference spans the true surface to the far face
        dy = np.where(cut_y > 0, np.diff(gy, axis=1) / np.where(cut_y > 0, cut_y, 1.0), dy)
    # z faces with the cut
    ku = g.k_upper
    mask = h.mask
    hz = np.diff(phi, axis=2) * ihz[None, None, 1:-1]
    gam = s.gam.numpy()
    hz[:, :, ku - 1] -= np.where(mask == MASK_WAKE, gam * ihz[ku], 0.0)
    above = np.concatenate([hz, np.zeros((nx, ny, 1))], axis=2)
    below = np.concatenate([np.zeros((nx, ny, 1)), hz], axis=2)
    wing = mask == MASK_WING
    below[:, :, ku] = np.where(wing, s.w_up.numpy(), below[:, :, ku])
    above[:, :, ku - 1] = np.where(wing, s.w_lo.numpy(), above[:, :, ku - 1])
    if bp is not None:  # body faces carry phi_z = V_n n_z
        zf = flux_z
        above = np.where(bp.z_faces[:, :, 1:] != 0, zf[:, :, 1:], above)
        below = np.where(bp.z_faces[:, :, :-1] != 0, zf[:, :, :-1], below)
    zed = np.r_[g.z[0], 0.5 * (g.z[1:] + g.z[:-1]), g.z[-1]]
    dz = (above - below) / np.diff(zed)[None, None, :]
    if bp is not None:
        dz = np.where(cut_z > 0, (above - below) / np.where(cut_z > 0, cut_z, 1.0), dz)
    n_op = dx + dy + c[None, :, None] * dz
    a, b = weights["a"], weights["b"]
    p_n, p_n1, p_n2 = phis
    ptt = (b[0] * phi + b[1] * p_n + b[2] * p_n1 + b[3] * p_n2) / dt**2
    pt = (a[0] * phi + a[1] * p_n + a[2] * p_n1) / dt
    pxt = central(pt, g.xi, 0)
    r = c[None, :, None] * t.A * ptt + 2 * t.A * pxt - n_op
    if s.case.grid.far_field == "nonreflecting":  # phi_z = -+ M phi_t on the top/bottom faces
        for k in (0, nz - 1):
            r[:, :, k] += c[None, :] * np.sqrt(t.A) * pt[:, :, k] / np.diff(zed)[k]
    rhs = -theta[None, :, None] * r
    rhs[0] = 0.0
    rhs[-1] = 0.0
    if bp is not None:
        rhs[bp.inside] = 0.0
    return rhs


BODY_CASE = (CASE.replace("[wing.right]", "[wing.right]\nroot_y = 0.25")
             .replace("[wing.left]", "[wing.left]\nroot_y = 0.25")
             .replace("points_on_semispan = 4", "points_on_semispan = 6") + """[body]
kind = "ogive_cylinder"
length = 4.0
radius = 0.25
nose_length = 1.0
x_nose = -1.5
""").replace("tip_spacing = 0.2", "tip_spacing = 0.1").replace("plane_spacing = 0.1",
                                                              "plane_spacing = 0.03")  # nz = 16: vector y-lanes


CASES = {"wing": CASE, "wing-body": BODY_CASE,
         "wing-nonreflecting": CASE.replace('far_field = "paper"', 'far_field = "nonreflecting"')}


@pytest.fixture(params=list(CASES))
def solver(device, request):
    case = parse_case(CASES[request.param])
    s = FlowSolver(case, build_grid(case), device=device)
    if request.param == "wing-body":
        assert s.body_points.counts["inside"] > 0 and s.body_points.counts["boundary"] > 0
    return s


def residual_launch(s, form):
    """The residual (and L_xi's diagonals) as ``form`` computes them: 'point', the point
    kernels; 'solver', the solver's own launch (on the CPU the lane march of
    aerowarp.kernels.march, which makes both in one pass)."""
    launches = dict(s.iteration_launches)
    if form == "solver":
        return launches.get("residual + x-diagonals") or launches["residual"]
    return lambda: wp.launch(KR.residual_kernel, dim=s.shape, inputs=[
        s.phi, s.phi_n, s.phi_n1, s.phi_n2, s.tsp_grid, s.coef, s.scheme, s.w_up, s.w_lo,
        s.gam, s.theta, s.rhs, s.res], device=s.device)


def x_diagonals_launch(s, form):
    launches = dict(s.iteration_launches)
    if form == "solver":
        return launches.get("residual + x-diagonals") or launches["x-diagonals"]
    return lambda: wp.launch(KS.x_diagonals_kernel, dim=s.shape, inputs=[
        s.phi, s.tsp_grid, s.coef, s.scheme, s.theta, s.alpha, s.alpha_sup, s.a, s.b,
        s.c],
        device=s.device)


@pytest.mark.parametrize("form", ["point", "solver"])
def test_residual_matches_numpy_reference(solver, device, form):
    s = solver
    rng = np.random.default_rng(3)
    shape = s.shape
    fields = [0.15 * rng.standard_normal(shape) for _ in range(4)]
    for arr, f in zip((s.phi, s.phi_n, s.phi_n1, s.phi_n2), fields):
        arr.assign(f)
    s.gam.assign(np.where(s.metrics.mask == MASK_WAKE, rng.standard_normal(s.shape[:2]), 0.0))
    dt = 0.05
    s.set_time_weights(BDF2, dt)
    theta = 1.0 / (s.grid.chord * s.coefficients.A * BDF2["b"][0] / dt**2)
    s.theta.assign(theta)
    residual_launch(s, form)()
    w_axis = None
    if s.body_points is not None:  # as FlowSolver.iterate: the body's part after the rest
        # a body in motion: pitch-rate-like Z_x + Z_tau varying along the axis, and other
        # values on the other stations (the kernel must read the axis station)
        x_axis = s.grid.x[:, int(np.argmin(np.abs(s.grid.y)))]
        w_axis = 0.05 + 0.03 * x_axis
        body_w = rng.standard_normal(shape[:2])
        body_w[:, int(np.argmin(np.abs(s.grid.y)))] = w_axis
        s.tsp_grid.body_w.assign(body_w)
        dict(s.iteration_launches)["body residual"]()  # over the body's box only: the
        # reference covers every point
    ref = reference_residual(s, *[f for f in fields[:1]], fields[1:], BDF2, dt, theta, w_axis)
    got = s.rhs.numpy()
    # the random field is supersonic on part of the faces: both branches are exercised
    u = np.diff(fields[0], axis=0) / np.diff(s.grid.xi)[:, None, None]
    assert (u > s.coefficients.sonic_u).mean() > 0.05
    np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("lines", ["thomas", "pcr", "partition", "chunk ahead"])
@pytest.mark.parametrize("axis", [1, 2])
def test_y_and_z_sweeps_match_dense_solves(solver, device, axis, lines):
    """The on-the-fly y/z sweep diagonals (metrics, theta_j, the wing cut) against
    dense NumPy solves of the matrices written out from the documented formulas; the
    lines solved by Thomas (a thread a line), by parallel cyclic reduction and by the
    partition method (segments of 5 rows: the cut's planes fall inside and on the
    interfaces), and by a thread a line with 4 rows formed and read ahead."""
    s = solver
    if lines == "thomas" and s.partition_axes:   # (a GPU's default for few lines)
        s = FlowSolver(s.case, s.grid, device=device, partition_axes="")
    elif lines == "pcr":
        s = FlowSolver(s.case, s.grid, device=device, pcr_axes="xyz")
    elif lines == "partition":
        s = FlowSolver(s.case, s.grid, device=device, partition_axes="xyz", partition_rows=5)
    elif lines == "chunk ahead":
        s = FlowSolver(s.case, s.grid, device=device, line_chunk=4, line_form_ahead=True,
                       partition_axes="")
    g = s.grid
    nx, ny, nz = s.shape
    theta = 0.05 + 0.1 * np.arange(ny) / ny
    s.theta.assign(theta)
    dt = 0.05
    s.set_time_weights(BDF2, dt)  # the time terms on: the non-reflecting rows are live
    outer = np.sqrt(s.coefficients.A) * BDF2["a"][0] / dt if s.case.grid.far_field == "nonreflecting" else 0.0
    rng = np.random.default_rng(axis)
    d = rng.standard_normal(s.shape)
    s.rhs.assign(d)
    # the sweep as FlowSolver.iterate launches it (on CUDA: the transposed z route)
    name = "y-lines" if axis == 1 else ("z-lines (T)" if s.z_transposed else "z-lines")
    if lines == "pcr":
        name = f"{'yz'[axis - 1]}-lines (PCR)"
    elif lines == "partition":
        name = ("y-lines (partition)" if axis == 1 else
                "z-lines (T, partition)" if s.z_transposed else "z-lines (partition)")
    dict(s.iteration_launches)[name]()
    got = s.rhs.numpy()
    coords = g.y if axis == 1 else g.z
    inv_h = np.r_[0.0, 1.0 / np.diff(coords), 0.0]
    w = np.diff(np.r_[coords[0], 0.5 * (coords[1:] + coords[:-1]), coords[-1]])
    ref = d.copy()  # i = 0 and nx-1 are identity rows
    bp = s.body_points
    if bp is not None:  # cut cells: 1 / (true surface to far face) replaces 1 / w
        cut = cut_widths(g, s.body, bp)[axis - 1]
    if axis == 1:
        cf = np.r_[g.chord[0], 0.5 * (g.chord[1:] + g.chord[:-1]), g.chord[-1]]
        for i in range(1, nx - 1):
            for k in range(nz):
                width = w if bp is None else np.where(cut[i, :, k] > 0, cut[i, :, k], w)
                lo = theta * cf[:-1] * inv_h[:-1] / width
                hi = theta * cf[1:] * inv_h[1:] / width
                if bp is not None:  # body: interior rows identity, crossing faces decoupled
                    lo = np.where((bp.y_faces[i, :-1, k] != 0) | bp.inside[i, :, k], 0.0, lo)
                    hi = np.where((bp.y_faces[i, 1:, k] != 0) | bp.inside[i, :, k], 0.0, hi)
                ref[i, :, k] = np.linalg.solve(_tridiag(lo, hi), d[i, :, k])
    else:
        wing = s.metrics.mask == MASK_WING
        ku = g.k_upper
        for i in range(1, nx - 1):
            for j in range(ny):
                width = w if bp is None else np.where(cut[i, j] > 0, cut[i, j], w)
                lo = theta[j] * g.chord[j] * inv_h[:-1] / width
                hi = theta[j] * g.chord[j] * inv_h[1:] / width
                if wing[i, j]:  # the cut: no coupling across z = 0 on the wing
                    lo[ku], hi[ku - 1] = 0.0, 0.0
                # non-reflecting top/bottom: phi_z = -+ M phi_t, its dphi part implicit
                extra = np.zeros(nz)
                extra[[0, -1]] = theta[j] * g.chord[j] / width[[0, -1]] * outer
                if bp is not None:
                    lo = np.where((bp.z_faces[i, j, :-1] != 0) | bp.inside[i, j], 0.0, lo)
                    hi = np.where((bp.z_faces[i, j, 1:] != 0) | bp.inside[i, j], 0.0, hi)
                    extra = np.where(bp.inside[i, j], 0.0, extra)
                ref[i, j] = np.linalg.solve(_tridiag(lo, hi) + np.diag(extra), d[i, j])
    np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-12)


def _tridiag(lo, hi):
    """Matrix with rows -lo x[q-1] + (1 + lo + hi) x[q] - hi x[q+1]."""
    n = lo.size
    return np.eye(n) + np.diag(lo + hi) - np.diag(lo[1:], -1) - np.diag(hi[:-1], 1)


def _x_diagonals_reference(s, phi, theta, alpha, alpha_sup):
    """L_xi's rows (a, b, c) in NumPy from the documented formulas (i-2 term dropped),
    identity rows upstream and in the body, downstream the increment form of
    phi_t + phi_x = 0 (dphi_N = q dphi_{N-1} / (a0/dt + q), q = 1/dx of the last cell);
    and whether the backward (supersonic) part is present somewhere."""
    g, t = s.grid, s.coefficients
    nx, ny, nz = s.shape
    ihx = np.r_[0, 1 / np.diff(g.xi), 0]
    iw = s.metrics.inv_wx
    ch = g.chord[None, :, None]
    xy = g.xi_y
    u = np.diff(phi, axis=0) * ihx[1:-1, None, None] / ch          # faces i+1/2, i = 0..nx-2
    fp = t.E + 2 * t.F * u
    xyf = (0.5 * (xy[1:] + xy[:-1]))[..., None]
    kappa = (np.maximum(fp, 0) / ch + ch * xyf ** 2) * ihx[1:-1, None, None]
    mu = np.where(u > t.sonic_u, np.minimum(fp, 0), 0.0) / ch * ihx[1:-1, None, None]
    bp = s.body_points
    if bp is not None:  # no coupling into the body
        blocked = bp.inside[1:] | bp.inside[:-1]
        kappa = np.where(blocked, 0.0, kappa)
        mu = np.where(blocked, 0.0, mu)
    a, b, c = np.zeros(s.shape), np.ones(s.shape), np.zeros(s.shape)
    for i in range(1, nx - 1):
        th, wi = theta[None, :, None], iw[i]
        near_sonic = np.minimum(fp[i], fp[i - 1]) < 0.5 * abs(t.E)
        al = (alpha[None, :, None] + np.where(near_sonic, alpha_sup[None, :, None], 0.0)) * ihx[i]
        ra = -al - th * kappa[i - 1] * wi + th * mu[i - 1] * wi
        rc = -th * kappa[i] * wi
        rb = 1 + al + th * (kappa[i] + kappa[i - 1]) * wi - th * mu[i - 1] * wi
        if bp is not None:  # interior points: identity rows
            ra, rb, rc = (np.where(bp.inside[i][None], v0, q) for v0, q in ((0.0, ra), (1.0, rb), (0.0, rc)))
        a[i], b[i], c[i] = ra[0], rb[0], rc[0]
    q = 1.0 / ((g.xi[-1] - g.xi[-2]) * g.chord)
    a[-1] = -(q / (s.scheme.numpy()[TS_A0] + q))[:, None]
    return a, b, c, bool(np.any(mu != 0))


@pytest.mark.parametrize("form", ["point", "solver", "x-sweep from phi"])
def test_x_diagonals_match_numpy_reference(solver, device, form):
    """L_xi = 1 + alpha delta_back - theta N'_xi with the EO linearisation (i-2 term
    dropped): the stored diagonals against the NumPy rows; where the x-sweep forms them
    from phi itself (a GPU's default, and the form asked for), its solution against a
    dense solve of the NumPy rows."""
    s = solver
    if form == "x-sweep from phi":
        s = FlowSolver(s.case, s.grid, device=device, lane_march=False, line_chunk=8,
                       x_diagonals="on the fly")
    rng = np.random.default_rng(7)
    phi = 0.15 * rng.standard_normal(s.shape)
    s.phi.assign(phi)
    s.set_time_weights(BDF2, 0.05)
    nx, ny, nz = s.shape
    theta = 0.02 + 0.01 * np.arange(ny) / ny
    alpha = 0.3 + 0.1 * np.arange(ny) / ny
    alpha_sup = 0.7 * np.ones(ny)
    s.theta.assign(theta)
    s.alpha.assign(alpha)
    s.alpha_sup.assign(alpha_sup)
    ra, rb, rc, supersonic = _x_diagonals_reference(s, phi, theta, alpha, alpha_sup)
    assert supersonic   # the backward (supersonic) part is present somewhere in this field
    if form != "point" and s.x_diagonals == "on the fly":
        d = rng.standard_normal(s.shape)
        s.rhs.assign(d)
        dict(s.iteration_launches)["x-lines (L_xi from phi)"]()
        got = s.rhs.numpy()
        ref = np.empty_like(d)
        for j in range(ny):
            for k in range(nz):
                m = np.diag(rb[:, j, k]) + np.diag(ra[1:, j, k], -1) + np.diag(rc[:-1, j, k], 1)
                ref[:, j, k] = np.linalg.solve(m, d[:, j, k])
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-11 * np.abs(ref).max())
        return
    x_diagonals_launch(s, form)()
    a, b, c = s.a.numpy(), s.b.numpy(), s.c.numpy()
    np.testing.assert_allclose(a[1:], ra[1:], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(b[1:-1], rb[1:-1], rtol=1e-12)
    np.testing.assert_allclose(c[1:-1], rc[1:-1], rtol=1e-12, atol=1e-14)
    assert np.all(b[[0, -1]] == 1) and np.all(a[0] == 0) and np.all(c[[0, -1]] == 0)
    assert np.all((a[-1] < 0) & (a[-1] > -1))   # the time term on: kappa below 1


@pytest.mark.parametrize("lines", [dict(pcr_axes="xyz"), dict(partition_axes="xyz"),
                                   dict(partition_axes="xyz", partition_rows=3),
                                   dict(partition_axes="xyz", z_transposed=True),
                                   dict(partition_axes="xyz", z_transposed=False)],
                         ids=["pcr", "partition 8", "partition 3", "partition z transposed",
                              "partition z in place"])
def test_line_methods_iterate_as_thomas(device, lines):
    """Forty iterations of the factored scheme with every sweep by parallel cyclic
    reduction, or by the partition method, against the same with Thomas lines: the same
    linear systems, so the same potential up to round-off (transonic CASE: the EO switch
    live in L_xi's rows)."""
    case = parse_case(CASE)
    grid = build_grid(case)
    out = []
    for kw in (dict(pcr_axes="", partition_axes=""), lines):
        s = FlowSolver(case, grid, device=device, **kw)
        s.steady(40, 1e-30, parameters=s.adi_parameters())
        out.append(s.phi.numpy().copy())
    scale = np.abs(out[0]).max()
    assert scale > 1e-3
    np.testing.assert_allclose(out[1], out[0], rtol=0, atol=1e-11 * scale)


def test_float32_line_solves_converge_to_the_float64_flow(device):
    """line_precision 'float32' rounds only the corrections (the residual is float64), so
    the converged steady flow is the float64 one: phi to the convergence tolerance, not
    to float32's 1e-7 (transonic CASE, both marched to max |R| < 1e-10)."""
    case = parse_case(CASE)
    grid = build_grid(case)
    out = []
    for prec in ("float64", "float32"):
        s = FlowSolver(case, grid, device=device, line_precision=prec)
        r = s.steady(4000, 1e-10)
        assert r.converged, (prec, r.residual[-1])
        out.append(s.phi.numpy().copy())
    scale = np.abs(out[0]).max()
    np.testing.assert_allclose(out[1], out[0], rtol=0, atol=1e-9 * scale)
    assert np.abs(out[1] - out[0]).max() > 0.0   # the float32 path did run

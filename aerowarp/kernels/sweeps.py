"""The three sweeps of the approximately factored scheme, L_xi L_eta L_zeta dphi = -theta R.

L_xi = 1 + alpha delta_xi^back - theta N'_xi (Engquist-Osher linearisation; the
diagonals depend on the local flow, so a kernel stores them), L_eta = 1 - theta
N'_eta and L_zeta = 1 - theta N'_zeta (second differences, formed on the fly
inside the line kernels of :mod:`.tridiag` from 1-D metrics and theta_j: the
*coefficient sources* below). The wing cut decouples the planes on either side
of z = 0 on wing points; the body's interior rows are identities and its
crossing faces decoupled (cut cells).
"""

import functools

import warp as wp

from .body import body_blocks_x_face, near_body
from .farfield import downstream_coupling
from .fluxes import dflux, x_face_u
from .structs import MASK_WING, TS_NONREFLECT, TS_OUTER_BETA, TSPCoef, TSPGrid, f64

wp.set_module_options({"enable_backward": False})


@wp.func
def x_diagonal_row(phi: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef,
                   ts: wp.array(dtype=f64), theta: wp.array(dtype=f64),
                   alpha: wp.array(dtype=f64), alpha_sup: wp.array(dtype=f64),
                   i: int, j: int, k: int):
    """(a, b, c) of row i of L_xi = 1 + alpha delta_xi^back - theta N'_xi (EO-linearised);
    the last row the downstream condition's increment form (farfield.downstream_coupling)."""
    nx = phi.shape[0]
    inside = False
    if near_body(g, i, j, k):
        inside = g.body_inside[i, j, k] != 0
    if i == nx - 1:
        return wp.vec3d(-downstream_coupling(g, ts, nx, j), f64(1.0), f64(0.0))
    if i == 0 or inside:  # identity rows: phi = 0 upstream, the interior of the body
        return wp.vec3d(f64(0.0), f64(1.0), f64(0.0))
    ch = g.chord[j]
    ic = g.inv_chord[j]
    th = theta[j]
    iw = g.inv_wx[i]
    # face i+1/2
    up = x_face_u(phi, g, i, j, k)
    xyp = f64(0.5) * (g.xi_y[i, j] + g.xi_y[i + 1, j])
    kp = (wp.max(dflux(co, up), f64(0.0)) * ic + ch * xyp * xyp) * g.inv_hx[i + 1]
    # face i-1/2
    um = x_face_u(phi, g, i - 1, j, k)
    xym = f64(0.5) * (g.xi_y[i - 1, j] + g.xi_y[i, j])
    fm = dflux(co, um)
    km = (wp.max(fm, f64(0.0)) * ic + ch * xym * xym) * g.inv_hx[i]
    mu = f64(0.0)
    if co.linear_sign < f64(0.0) or (co.linear_sign == f64(0.0) and um > co.u_star):
        mu = wp.min(fm, f64(0.0)) * ic * g.inv_hx[i]
    if co.linear_sign > f64(0.0):
        kp = (co.E * ic + ch * xyp * xyp) * g.inv_hx[i + 1]
        km = (co.E * ic + ch * xym * xym) * g.inv_hx[i]
    elif co.linear_sign < f64(0.0):
        kp = ch * xyp * xyp * g.inv_hx[i + 1]
        km = ch * xym * xym * g.inv_hx[i]
    if body_blocks_x_face(g, i, j, k):
        kp = f64(0.0)
    if body_blocks_x_face(g, i - 1, j, k):
        km = f64(0.0)
        mu = f64(0.0)
    al = alpha[j]
    # near-sonic and supersonic points: f' below half its free-stream magnitude |E| (in a
    # supersonic free stream too, where E < 0 and the sonic pocket lies at f' ~ 0)
    if wp.min(dflux(co, up), fm) < f64(0.5) * wp.abs(co.E):
        al = al + alpha_sup[j]
    al = al * g.inv_hx[i]
    return wp.vec3d(-al - th * km * iw + th * mu * iw,
                    f64(1.0) + al + th * (kp + km) * iw - th * mu * iw,
                    -th * kp * iw)


@wp.kernel
def x_diagonals_kernel(phi: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef,
                       ts: wp.array(dtype=f64), theta: wp.array(dtype=f64),
                       alpha: wp.array(dtype=f64), alpha_sup: wp.array(dtype=f64),
                       a: wp.array3d(dtype=f64), b: wp.array3d(dtype=f64),
                       c: wp.array3d(dtype=f64)):
    """L_xi's diagonals at every point (:func:`x_diagonal_row`)."""
    i, j, k = wp.tid()
    v = x_diagonal_row(phi, g, co, ts, theta, alpha, alpha_sup, i, j, k)
    a[i, j, k] = v[0]
    b[i, j, k] = v[1]
    c[i, j, k] = v[2]


# ---------------------------------------------------------------- on-the-fly sweep diagonals
def _scalar_of(lane_type):
    return lane_type._wp_scalar_type_ if wp.types.type_is_vector(lane_type) else lane_type


@functools.cache
def y_sweep_source(lane_type):
    """Coefficient source of L_eta for y-line views (nx, ny, nz): (o, m, r) = (i, j, k).

    Formed from 1-D metrics and theta_j in the kernel; identical for every k, so a
    vector of k-lanes gets one broadcast value.
    """
    scalar = _scalar_of(lane_type)

    @wp.struct
    class YSweep:
        g: TSPGrid
        theta: wp.array(dtype=f64)

    @wp.func
    def y_point_abc(s: YSweep, i: int, j: int, k: int):
        nx = s.g.xi.shape[0]
        lo = f64(0.0)
        hi = f64(0.0)
        if i > 0 and i < nx - 1:
            th = s.theta[j] * s.g.inv_wy[j]
            body = near_body(s.g, i, j, k)
            if body:
                if s.g.body_ycut[i, j, k] != f64(0.0):
                    th = s.theta[j] * s.g.body_ycut[i, j, k]
            lo = th * s.g.chord_face[j] * s.g.inv_hy[j]
            hi = th * s.g.chord_face[j + 1] * s.g.inv_hy[j + 1]
            if body:
                if s.g.body_inside[i, j, k] != 0:
                    lo = f64(0.0)
                    hi = f64(0.0)
                if s.g.body_yface[i, j, k] != 0:
                    lo = f64(0.0)
                if s.g.body_yface[i, j + 1, k] != 0:
                    hi = f64(0.0)
        return wp.vec3d(-lo, f64(1.0) + lo + hi, -hi)

    width = lane_type._length_ if wp.types.type_is_vector(lane_type) else 1

    @wp.func(inline=True)
    def y_abc(s: YSweep, o: int, m: int, r: int):
        if wp.static(width == 1):
            v = y_point_abc(s, o, m, r)
            return lane_type(scalar(v[0])), lane_type(scalar(v[1])), lane_type(scalar(v[2]))
        else:
            a = lane_type()
            b = lane_type()
            c = lane_type()
            lanes_near = False
            if s.g.has_body != 0:
                k0 = r * width
                lanes_near = (o >= s.g.body_lo[0] and o <= s.g.body_hi[0] and m >= s.g.body_lo[1]
                              and m <= s.g.body_hi[1] and k0 + width - 1 >= s.g.body_lo[2]
                              and k0 <= s.g.body_hi[2])
            if not lanes_near:
                # identical for every k-lane: one value broadcast
                v = y_point_abc(s, o, m, r * width)
                a = lane_type(scalar(v[0]))
                b = lane_type(scalar(v[1]))
                c = lane_type(scalar(v[2]))
            else:
                for q in range(width):
                    v = y_point_abc(s, o, m, r * width + q)
                    a[q] = scalar(v[0])
                    b[q] = scalar(v[1])
                    c[q] = scalar(v[2])
            return a, b, c

    return YSweep, y_abc


def _make_z_source(transposed: bool):
    @functools.cache
    def z_sweep_source(lane_type):
        """Coefficient source of L_zeta for z-line views, formed from metrics and theta_j.

        In place, the view is (nx*ny, nz, 1) and the line is o = i*ny + j; transposed
        (fields stored (nz, nx, ny), coalesced on a GPU) it is (1, nz, nx*ny) and the
        line is r. m = k. The wing cut decouples the planes k_upper-1, k_upper on wing
        points.
        """
        scalar = _scalar_of(lane_type)

        @wp.struct
        class ZSweep:
            g: TSPGrid
            theta: wp.array(dtype=f64)
            ts: wp.array(dtype=f64)  # the time scheme: ts[TS_NONREFLECT] = M a0 / dt or 0
            line_i: wp.array(dtype=wp.int32)  # i of line i*ny + j (no division per unknown)

        @wp.func
        def z_line_abc(s: ZSweep, line: int, m: int):
            ny = s.g.y.shape[0]
            nx = s.g.xi.shape[0]
            i = s.line_i[line]
            j = line - i * ny
            lo = f64(0.0)
            hi = f64(0.0)
            extra = f64(0.0)
            if i > 0 and i < nx - 1:
                th = s.theta[j] * s.g.chord[j] * s.g.inv_wz[m]
                body = near_body(s.g, i, j, m)
                if body:
                    if s.g.body_zcut[i, j, m] != f64(0.0):
                        th = s.theta[j] * s.g.chord[j] * s.g.body_zcut[i, j, m]
                lo = th * s.g.inv_hz[m]
                hi = th * s.g.inv_hz[m + 1]
                ku = s.g.k_upper
                if m == ku or m + 1 == ku:   # (the mask read on the cut's planes only)
                    if s.g.mask[i, j] == MASK_WING:
                        if m == ku:
                            lo = f64(0.0)
                        if m + 1 == ku:
                            hi = f64(0.0)
                if m == 0 or m == s.g.z.shape[0] - 1:
                    # phi_t's and the backward phi_x's own-point parts (supersonic)
                    extra = th * (s.ts[TS_NONREFLECT]
                                  + s.ts[TS_OUTER_BETA] * s.g.inv_hx[i] / s.g.chord[j])
                if body:
                    if s.g.body_inside[i, j, m] != 0:
                        lo = f64(0.0)
                        hi = f64(0.0)
                        extra = f64(0.0)
                    if s.g.body_zface[i, j, m] != 0:
                        lo = f64(0.0)
                    if s.g.body_zface[i, j, m + 1] != 0:
                        hi = f64(0.0)
            return wp.vec3d(-lo, f64(1.0) + lo + hi + extra, -hi)

        width = lane_type._length_ if wp.types.type_is_vector(lane_type) else 1

        @wp.func(inline=True)
        def z_abc(s: ZSweep, o: int, m: int, r: int):
            if wp.static(width == 1):
                line = o
                if wp.static(transposed):
                    line = r
                v = z_line_abc(s, line, m)
                return lane_type(scalar(v[0])), lane_type(scalar(v[1])), lane_type(scalar(v[2]))
            else:
                # vector lanes (CPU, transposed storage): lane q is the line r * width + q
                a = lane_type()
                b = lane_type()
                c = lane_type()
                for q in range(width):
                    v = z_line_abc(s, r * width + q, m)
                    a[q] = scalar(v[0])
                    b[q] = scalar(v[1])
                    c[q] = scalar(v[2])
                return a, b, c

        return ZSweep, z_abc

    return z_sweep_source


z_sweep_source = _make_z_source(False)
z_sweep_source_transposed = _make_z_source(True)


# ---------------------------------------------------------------- L_xi formed from phi
@functools.cache
def x_sweep_source(lane_type):
    """Coefficient source of L_xi for x-line views (1, nx, ny*nz): (o, m, r) = (0, i, j*nz + k).

    The rows are :func:`x_diagonal_row` of phi, formed inside the line solve (a GPU's
    x-sweep with a chunked plan, :func:`.tridiag.make_chunked_line_solver`), so the
    residual pass stores no diagonals and the sweep reads phi instead of three fields.
    It reads a field, so the chunked solver forms the rows ahead with their right sides.
    One lane a thread (scalar lane type).
    """
    if wp.types.type_is_vector(lane_type):
        raise TypeError("x_sweep_source forms one line a thread (scalar lanes)")

    @wp.struct
    class XSweep:
        phi: wp.array3d(dtype=f64)
        g: TSPGrid
        co: TSPCoef
        ts: wp.array(dtype=f64)
        theta: wp.array(dtype=f64)
        alpha: wp.array(dtype=f64)
        alpha_sup: wp.array(dtype=f64)

    @wp.func(inline=True)
    def x_abc(s: XSweep, o: int, m: int, r: int):
        nz = s.phi.shape[2]
        j = r // nz
        v = x_diagonal_row(s.phi, s.g, s.co, s.ts, s.theta, s.alpha, s.alpha_sup, m, j, r - j * nz)
        return v[0], v[1], v[2]

    return XSweep, x_abc


x_sweep_source.reads_fields = True

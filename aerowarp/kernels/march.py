"""The residual and the x-diagonals in one pass, for the CPU: k-lanes, marching in x.

The same operator as :func:`.residual.residual_kernel` followed by
:func:`.sweeps.x_diagonals_kernel`, arranged for Warp's one-thread CPU backend. A thread
takes the x-line of ``width`` neighbouring z-points (j, k0 .. k0+width-1) held in Warp
vectors (SIMD arithmetic, one thread for ``width`` points), marches i outermost and
carries what neighbouring x-faces share (the face i-1/2's flux and u, the upwind
fluxes, phi_eta, the phi values of the three stations j-1, j, j+1 at i-1, i, i+1), so
each x-face is evaluated once where the point kernels evaluate it twice, and phi is read
once a point. The expressions are the point kernels', in their order: the results are
the same to the bit (tests/test_march.py).

Lanes that need the point kernels' special cases (the wing cut's planes, the upper and
lower boundary planes, the body's box) are recomputed with the point functions.
Reads one point beyond the lane block in k (phi at k0-1 and k0+width, through views of
phi shifted by one point) only at interior i, where those are points of the same field.
"""

import functools

import warp as wp

from .cut import z_flux_above, z_flux_below
from .farfield import downstream_coupling, outer_flux_term
from .residual import residual_at
from .structs import TS_A0, TS_A1, TS_A2, TS_B0, TS_B1, TS_B2, TS_B3, TSPCoef, TSPGrid, f64
from .sweeps import x_diagonal_row

_MODULE_OPTIONS = {"enable_backward": False, "max_unroll": 64}
WIDTHS = (8, 12, 16, 10, 6, 4, 5, 7, 9, 3, 2)   # lanes a thread: the first that divides nz


def lane_width(nz: int) -> int:
    """Lanes a thread for ``nz`` z-points, 0 when none of WIDTHS divides it."""
    return next((w for w in WIDTHS if nz % w == 0 and nz >= w), 0)


def march_segments(nx: int, rows: int) -> int:
    """Segments of the interior x-rows 1 .. nx-2 a march of ``rows`` rows a thread takes
    (``rows`` 0: one, the whole line)."""
    return 1 if rows <= 0 else -(-(nx - 2) // rows)


@functools.cache
def make_residual_march(width: int, rows: int = 0, max_registers: int = 0):
    """The fused residual + x-diagonals kernel of ``width`` k-lanes, a thread marching
    ``rows`` interior x-rows (0: the whole line).

    Launch dim (march_segments(nx, rows), ny, nz // width): consecutive threads take
    neighbouring lane blocks of one station, whose reads share pages (j fastest instead:
    4.3M points 32 -> 41 ns a point, the paper grid 14.1 -> 15.2), and on a GPU make one
    coalesced read. A segment starts by evaluating the faces it carries in (i0 - 1/2 and
    the upwind flux of i0 - 3/2) with the same expressions, so any ``rows`` gives the same
    numbers. Vector arguments are views (:func:`lane_views`). ``max_registers``: a cap of
    registers a thread on CUDA (0: none; spills move data, not arithmetic)."""
    W = int(width)
    ROWS = int(rows)
    vec = wp.types.vector(length=W, dtype=f64)

    @wp.func
    def sel(mask: vec, v: vec):
        return wp.cw_mul(mask, v)

    @wp.func
    def flux_elliptic_v(co: TSPCoef, u: vec):
        if co.linear_sign > f64(0.0):
            return co.E * u
        if co.linear_sign < f64(0.0):
            return vec()
        m = wp.min(u, vec(co.u_star))
        return co.E * m + wp.cw_mul(co.F * m, m)

    @wp.func
    def flux_hyperbolic_v(co: TSPCoef, u: vec):
        if co.linear_sign > f64(0.0):
            return vec()
        if co.linear_sign < f64(0.0):
            return co.E * u
        # branch-free (the supersonic lanes change from point to point): at u <= u* the
        # product is (u* - u*) (...) = 0, the point function's value
        us = vec(co.u_star)
        m = wp.max(u, us)
        return wp.cw_mul(m - us, vec(co.E) + co.F * (m + us))

    @wp.func
    def dflux_v(co: TSPCoef, u: vec):
        return vec(co.E) + f64(2.0) * co.F * u

    def residual_march(phi: wp.array3d(dtype=vec), phi_km: wp.array3d(dtype=vec),
                       phi_kp: wp.array3d(dtype=vec), phi_n: wp.array3d(dtype=vec),
                       phi_n1: wp.array3d(dtype=vec), phi_n2: wp.array3d(dtype=vec),
                       phis: wp.array3d(dtype=f64), phins: wp.array3d(dtype=f64),
                       phin1s: wp.array3d(dtype=f64), phin2s: wp.array3d(dtype=f64),
                       g: TSPGrid, co: TSPCoef,
                       ts: wp.array(dtype=f64), w_up: wp.array2d(dtype=f64),
                       w_lo: wp.array2d(dtype=f64), gam: wp.array2d(dtype=f64),
                       theta: wp.array(dtype=f64), alpha: wp.array(dtype=f64),
                       alpha_sup: wp.array(dtype=f64), inv_hz_lo: wp.array(dtype=vec),
                       inv_hz_hi: wp.array(dtype=vec), inv_wz: wp.array(dtype=vec),
                       rhs: wp.array3d(dtype=vec), res: wp.array3d(dtype=vec),
                       a: wp.array3d(dtype=vec), b: wp.array3d(dtype=vec),
                       c: wp.array3d(dtype=vec)):
        seg, j, r = wp.tid()
        nx = phis.shape[0]
        ny = phis.shape[1]
        nz = phis.shape[2]
        i0 = 1
        i1 = nx - 1
        if ROWS > 0:
            i0 = 1 + seg * ROWS
            i1 = wp.min(i0 + ROWS, nx - 1)
        k0 = r * W
        ch = g.chord[j]
        th = theta[j]
        iwy = g.inv_wy[j]
        zero = vec()
        one = vec(f64(1.0))
        # the boundary rows i = 0, nx-1: R = 0; L_xi's rows the identity upstream and the
        # downstream condition's increment form (sweeps.x_diagonal_row)
        if seg == 0:
            for ie in range(2):
                i = ie * (nx - 1)
                rhs[i, j, r] = zero
                res[i, j, r] = zero
                b[i, j, r] = one
                c[i, j, r] = zero
            a[0, j, r] = zero
            a[nx - 1, j, r] = vec(-downstream_coupling(g, ts, nx, j))
        # stations of phi_eta (one-sided at the ends, the mirror at a symmetry plane) and
        # of the y-faces below (j-1/2) and above (j+1/2)
        ja = wp.max(j - 1, 0)
        jb = wp.min(j + 1, ny - 1)
        eta_on = ny > 1
        inv_eta = g.inv_eta_span[j]   # (1 / (y_1 + y_0) at a symmetry plane)
        ic = g.inv_chord[j]
        below = j > 0
        above = j + 1 < ny
        # lanes that take the point functions: the cut's planes and the outer planes
        ku = g.k_upper
        special_z = (ku - 1 >= k0 and ku - 1 < k0 + W) or (ku >= k0 and ku < k0 + W)
        outer = k0 == 0 or k0 + W == nz
        a0 = ts[TS_A0]
        a1 = ts[TS_A1]
        a2 = ts[TS_A2]
        # the body's box in this thread's lanes (x-diagonals per point there)
        body_lanes = False
        if g.has_body != 0:
            body_lanes = (j >= g.body_lo[1] and j <= g.body_hi[1] and k0 + W - 1 >= g.body_lo[2]
                          and k0 <= g.body_hi[2])
        if wp.static(W == 1):
            # one lane (a GPU): a special lane's thread takes the point functions for its
            # whole segment, so the march below carries no special case (fewer registers)
            if special_z or outer or body_lanes:
                for i in range(i0, i1):
                    rp = residual_at(phis, phins, phin1s, phin2s, g, co, ts, w_up, w_lo, gam,
                                     i, j, k0)
                    res[i, j, r] = vec(rp)
                    rhs[i, j, r] = vec((-th) * rp)
                    row = x_diagonal_row(phis, g, co, ts, theta, alpha, alpha_sup, i, j, k0)
                    a[i, j, r] = vec(row[0])
                    b[i, j, r] = vec(row[1])
                    c[i, j, r] = vec(row[2])
                return
        ivz = inv_wz[r]
        ihz_lo = inv_hz_lo[r]
        ihz_hi = inv_hz_hi[r]
        # the window: stations ja, j, jb at i-1 (m), i (0), i+1 (p), from i = i0
        pa_m = phi[i0 - 1, ja, r]
        p_m = phi[i0 - 1, j, r]
        pb_m = phi[i0 - 1, jb, r]
        pa_0 = phi[i0, ja, r]
        p_0 = phi[i0, j, r]
        pb_0 = phi[i0, jb, r]
        # face i0-1/2: its central flux, u, and phi_eta at i0-1 and i0
        eta_m = zero
        eta_0 = zero
        if eta_on:
            eta_m = (pb_m - pa_m) * inv_eta
            eta_0 = (pb_0 - pa_0) * inv_eta
        dxi = (p_0 - p_m) * g.inv_hx[i0]
        u_m = dxi * ic
        xiy = f64(0.5) * (g.xi_y[i0 - 1, j] + g.xi_y[i0, j])
        v = f64(0.5) * (eta_m + eta_0) + xiy * dxi
        gy = v + wp.cw_mul(co.H * u_m, v)
        cf_m = flux_elliptic_v(co, u_m) + wp.cw_mul(co.G * v, v) + ch * xiy * gy
        uf_m = flux_hyperbolic_v(co, u_m)   # the upwind flux of face i-1/2
        uf_mm = zero                        # of face i-3/2 (outside the grid at i = 1)
        if i0 > 1:
            uf_mm = flux_hyperbolic_v(co, ((p_m - phi[i0 - 2, j, r]) * g.inv_hx[i0 - 1]) * ic)
        for i in range(i0, i1):
            pa_p = phi[i + 1, ja, r]
            p_p = phi[i + 1, j, r]
            pb_p = phi[i + 1, jb, r]
            # face i+1/2
            eta_p = zero
            if eta_on:
                eta_p = (pb_p - pa_p) * inv_eta
            dxi = (p_p - p_0) * g.inv_hx[i + 1]
            u_p = dxi * ic
            xiy = f64(0.5) * (g.xi_y[i, j] + g.xi_y[i + 1, j])
            v = f64(0.5) * (eta_0 + eta_p) + xiy * dxi
            gy = v + wp.cw_mul(co.H * u_p, v)
            cf_p = flux_elliptic_v(co, u_p) + wp.cw_mul(co.G * v, v) + ch * xiy * gy
            dx = (cf_p - cf_m + uf_m - uf_mm) * g.inv_wx[i]
            # y-faces j-1/2 and j+1/2
            ixs = g.inv_xi_span[i]
            pxi_0 = (p_p - p_m) * ixs
            fy_lo = zero
            fy_hi = zero
            if below:
                pxi_a = (pa_p - pa_m) * ixs
                dphi = (p_0 - pa_0) * g.inv_hy[j]
                pxi = f64(0.5) * (pxi_a + pxi_0)
                cfc = g.chord_face[j]
                vy = dphi + g.xi_y_face[i, j] * pxi
                uy = pxi * g.inv_chord_face[j]
                fy_lo = cfc * (vy + wp.cw_mul(co.H * uy, vy))
            if above:
                pxi_b = (pb_p - pb_m) * ixs
                dphi = (pb_0 - p_0) * g.inv_hy[j + 1]
                pxi = f64(0.5) * (pxi_0 + pxi_b)
                cfc = g.chord_face[j + 1]
                vy = dphi + g.xi_y_face[i, j + 1] * pxi
                uy = pxi * g.inv_chord_face[j + 1]
                fy_hi = cfc * (vy + wp.cw_mul(co.H * uy, vy))
            dy = (fy_hi - fy_lo) * iwy
            # z-faces k-1/2 and k+1/2 (zero-flux outer faces; the cut below)
            zk = wp.cw_mul(phi_kp[i, j, r] - p_0, ihz_hi)
            zb = wp.cw_mul(p_0 - phi_km[i, j, r], ihz_lo)
            dz = wp.cw_mul(zk - zb, ivz)
            if wp.static(W > 1) and (special_z or outer):
                for q in range(W):
                    k = k0 + q
                    if k == 0 or k == nz - 1 or k == ku - 1 or k == ku:
                        dz[q] = (z_flux_above(phis, g, w_lo, gam, i, j, k)
                                 - z_flux_below(phis, g, w_up, gam, i, j, k)) * g.inv_wz[k]
            rr = -(dx + dy + ch * dz)
            if a0 != f64(0.0):
                ptt = (ts[TS_B0] * p_0 + ts[TS_B1] * phi_n[i, j, r]
                       + ts[TS_B2] * phi_n1[i, j, r] + ts[TS_B3] * phi_n2[i, j, r])
                tp = (a0 * p_p + a1 * phi_n[i + 1, j, r] + a2 * phi_n1[i + 1, j, r])
                tm = (a0 * p_m + a1 * phi_n[i - 1, j, r] + a2 * phi_n1[i - 1, j, r])
                pxt = (tp - tm) * ixs
                rr = ch * co.mach2 * ptt + f64(2.0) * co.mach2 * pxt + rr
            if wp.static(W > 1) and outer:
                for q in range(W):
                    k = k0 + q
                    if k == 0 or k == nz - 1:
                        rr[q] = rr[q] - ch * outer_flux_term(phis, phins, phin1s, g, co, ts,
                                                             i, j, k) * g.inv_wz[k]
            res[i, j, r] = rr
            rhs[i, j, r] = (-th) * rr
            # L_xi's row i (sweeps.x_diagonal_row, lane by lane in the body's box)
            near = False
            if wp.static(W > 1) and body_lanes:
                near = i >= g.body_lo[0] and i <= g.body_hi[0]
            if near:
                av = vec()
                bv = vec()
                cv = vec()
                for q in range(W):
                    row = x_diagonal_row(phis, g, co, ts, theta, alpha, alpha_sup, i, j, k0 + q)
                    av[q] = row[0]
                    bv[q] = row[1]
                    cv[q] = row[2]
                a[i, j, r] = av
                b[i, j, r] = bv
                c[i, j, r] = cv
            else:
                iw = g.inv_wx[i]
                xyp = xiy
                xym = f64(0.5) * (g.xi_y[i - 1, j] + g.xi_y[i, j])
                fp = dflux_v(co, u_p)
                fm = dflux_v(co, u_m)
                kp = (wp.max(fp, zero) * ic + vec(ch * xyp * xyp)) * g.inv_hx[i + 1]
                km = (wp.max(fm, zero) * ic + vec(ch * xym * xym)) * g.inv_hx[i]
                mu = zero
                if co.linear_sign < f64(0.0):
                    mu = wp.min(fm, zero) * ic * g.inv_hx[i]
                elif co.linear_sign == f64(0.0):
                    sup = vec()
                    for q in range(W):
                        sup[q] = wp.where(u_m[q] > co.u_star, f64(1.0), f64(0.0))
                    mu = sel(sup, wp.min(fm, zero) * ic * g.inv_hx[i])
                if co.linear_sign > f64(0.0):
                    kp = vec((co.E * ic + ch * xyp * xyp) * g.inv_hx[i + 1])
                    km = vec((co.E * ic + ch * xym * xym) * g.inv_hx[i])
                elif co.linear_sign < f64(0.0):
                    kp = vec(ch * xyp * xyp * g.inv_hx[i + 1])
                    km = vec(ch * xym * xym * g.inv_hx[i])
                lim = f64(0.5) * wp.abs(co.E)
                al = vec(alpha[j])
                al_sup = alpha[j] + alpha_sup[j]
                for q in range(W):
                    al[q] = wp.where(wp.min(fp[q], fm[q]) < lim, al_sup, al[q])
                al = al * g.inv_hx[i]
                a[i, j, r] = -al - th * km * iw + th * mu * iw
                b[i, j, r] = one + al + th * (kp + km) * iw - th * mu * iw
                c[i, j, r] = -th * kp * iw
            # march the window and the carried faces
            pa_m = pa_0
            p_m = p_0
            pb_m = pb_0
            pa_0 = pa_p
            p_0 = p_p
            pb_0 = pb_p
            eta_0 = eta_p
            cf_m = cf_p
            uf_mm = uf_m
            uf_m = flux_hyperbolic_v(co, u_p)
            u_m = u_p

    cap = dict(cuda_max_registers=int(max_registers)) if max_registers else {}
    return wp.kernel(residual_march, name=f"residual_march_w{W}_r{ROWS}", module="unique",
                     module_options=_MODULE_OPTIONS, **cap)


def lane_views(field: wp.array, width: int, shift: int = 0) -> wp.array:
    """``field`` (nx, ny, nz) read ``width`` k-points at a time, ``shift`` points along k
    (views of the same memory; a shifted view reads one point past its lane block)."""
    nx, ny, nz = field.shape
    vec = wp.types.vector(length=width, dtype=field.dtype)
    s = field.strides
    out = wp.array(ptr=field.ptr + shift * s[2], dtype=vec, shape=(nx, ny, nz // width),
                   strides=(s[0], s[1], s[2] * width), device=field.device)
    out._aerowarp_base = field
    return out


def lane_views_1d(values: wp.array, width: int, count: int, shift: int = 0) -> wp.array:
    """``count`` lane vectors of a 1-D array from element ``shift``."""
    vec = wp.types.vector(length=width, dtype=values.dtype)
    out = wp.array(ptr=values.ptr + shift * values.strides[0], dtype=vec, shape=(count,),
                   strides=(values.strides[0] * width,), device=values.device)
    out._aerowarp_base = values
    return out

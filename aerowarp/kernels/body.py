"""The fuselage on the Cartesian grid: its part of the residual, and the tests the
sweeps use to leave its interior out.

The body condition g_tau + g_x + phi_y g_y + phi_z g_z = 0 (Guruswamy & Tu, Eq. 4b)
for g = sqrt(y^2 + (z - Z)^2) - R(x), linearised at the mean position, is
phi . n = V_n = R' + n_z (Z_x + Z_tau - alpha); its face fluxes and cut widths are
set up on the host (:mod:`aerowarp.body.condition`). Body code runs only inside
the body's box (interior points plus 2 in x and 1 in y and z).
"""

import warp as wp

from .cut import z_flux_above, z_flux_below
from .fluxes import x_face_central_flux, x_face_upwind_flux, y_face_flux
from .structs import TSPCoef, TSPGrid, f64

wp.set_module_options({"enable_backward": False})


@wp.func
def near_body(g: TSPGrid, i: int, j: int, k: int):
    """True inside the body's box (integer compares only: no body array is read outside)."""
    if g.has_body == 0:
        return False
    return (i >= g.body_lo[0] and i <= g.body_hi[0] and j >= g.body_lo[1] and j <= g.body_hi[1]
            and k >= g.body_lo[2] and k <= g.body_hi[2])


@wp.func
def body_blocks_x_face(g: TSPGrid, i: int, j: int, k: int):
    """True if the x-face between i and i+1 touches a point inside the body."""
    if not near_body(g, i, j, k):
        return False
    return g.body_inside[i, j, k] != 0 or g.body_inside[i + 1, j, k] != 0


@wp.func
def inside_at(g: TSPGrid, i: int, j: int, k: int):
    if i < 0 or i >= g.body_inside.shape[0]:
        return False
    return g.body_inside[i, j, k] != 0


@wp.kernel
def body_residual_kernel(phi: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef,
                         w_up: wp.array2d(dtype=f64), w_lo: wp.array2d(dtype=f64),
                         gam: wp.array2d(dtype=f64), theta: wp.array(dtype=f64),
                         rhs: wp.array3d(dtype=f64), res: wp.array3d(dtype=f64)):
    """The fuselage's part of the residual, applied after residual_kernel (bodies only),
    launched over the body's box alone (dim = body_hi - body_lo + 1).

    Interior points leave the solution (R = 0). At flow points next to the body the
    face fluxes that cross it are replaced: x-faces touching an interior point carry
    nothing; y- and z-faces crossing the surface carry phi.n = V_n (body_yflux,
    body_zflux). Kept out of residual_kernel so a wing alone pays nothing for it.
    """
    bi, bj, bk = wp.tid()
    i = bi + g.body_lo[0]
    j = bj + g.body_lo[1]
    k = bk + g.body_lo[2]
    nx = phi.shape[0]
    if i == 0 or i == nx - 1:
        return
    if g.body_inside[i, j, k] != 0:
        rhs[i, j, k] = f64(0.0)
        res[i, j, k] = f64(0.0)
        return
    dn = f64(0.0)
    iw = g.inv_wx[i]
    # x: central faces i+1/2, i-1/2; upwind faces i-1/2, i-3/2
    if inside_at(g, i + 1, j, k):
        dn -= x_face_central_flux(phi, g, co, i, j, k) * iw
    if inside_at(g, i - 1, j, k):
        dn += x_face_central_flux(phi, g, co, i - 1, j, k) * iw
        dn -= x_face_upwind_flux(phi, g, co, i - 1, j, k) * iw
    if inside_at(g, i - 1, j, k) or inside_at(g, i - 2, j, k):
        dn += x_face_upwind_flux(phi, g, co, i - 2, j, k) * iw
    # y: faces j+1 (above) and j (below)
    # y and z: a crossing face carries phi.n = V_n at the true surface, and the
    # second difference spans the surface to the far face (a cut cell:
    # (F_far - V_n) / (y_far - y_s)), so the condition is imposed where the
    # surface is, not on the staircase. A body in rigid motion (axis at
    # z = Z(x, tau)) adds n_z (Z_x + Z_tau) to V_n.
    wm = g.body_w[i, g.body_station]  # the axis' motion: a flow point may be on a sheared station
    ya = g.body_yface[i, j + 1, k] != 0
    yb = g.body_yface[i, j, k] != 0
    if ya or yb:
        fa = y_face_flux(phi, g, co, i, j + 1, k)
        fb = y_face_flux(phi, g, co, i, j, k)
        old = (fa - fb) * g.inv_wy[j]
        if ya:
            fa = g.chord_face[j + 1] * (g.body_yflux[i, j + 1, k] + g.body_ymotion[i, j + 1, k] * wm)
        if yb:
            fb = g.chord_face[j] * (g.body_yflux[i, j, k] + g.body_ymotion[i, j, k] * wm)
        dn += (fa - fb) * g.body_ycut[i, j, k] - old
    za = g.body_zface[i, j, k + 1] != 0
    zb = g.body_zface[i, j, k] != 0
    if za or zb:
        c = g.chord[j]
        fa = z_flux_above(phi, g, w_lo, gam, i, j, k)
        fb = z_flux_below(phi, g, w_up, gam, i, j, k)
        old = c * (fa - fb) * g.inv_wz[k]
        if za:
            fa = g.body_zflux[i, j, k + 1] + g.body_zmotion[i, j, k + 1] * wm
        if zb:
            fb = g.body_zflux[i, j, k] + g.body_zmotion[i, j, k] * wm
        dn += c * (fa - fb) * g.body_zcut[i, j, k] - old
    if dn != f64(0.0):
        res[i, j, k] = res[i, j, k] - dn
        rhs[i, j, k] = rhs[i, j, k] + theta[j] * dn

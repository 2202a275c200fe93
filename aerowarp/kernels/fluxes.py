"""Face fluxes of the TSP operator (Warp functions; no kernels here).

Fluxes live on faces (half points); the operator is the flux difference over the
cell width. The x-flux f(u) = E u + F u^2 is split Engquist-Osher style at the
sonic value u*: f_e(u) = f(min(u, u*)) is differenced centrally, f_h(u) =
f(max(u, u*)) - f(u*) backward, both over the same cell so the scheme is
conservative (shock jumps right) and monotone (Goorjian, Meagher & van Buskirk,
AIAA J 23(4), 1985). z-faces, which carry the wing cut, are in :mod:`.cut`.
"""

import warp as wp

from .structs import TSPCoef, TSPGrid, f64

wp.set_module_options({"enable_backward": False})


@wp.func
def f_quad(co: TSPCoef, u: f64):
    return co.E * u + co.F * u * u


@wp.func
def flux_elliptic(co: TSPCoef, u: f64):
    """f_e(u): the part of f differenced centrally."""
    if co.linear_sign > f64(0.0):
        return co.E * u
    if co.linear_sign < f64(0.0):
        return f64(0.0)
    return f_quad(co, wp.min(u, co.u_star))


@wp.func
def flux_hyperbolic(co: TSPCoef, u: f64):
    """f_h(u): the part of f differenced backward (supersonic)."""
    if co.linear_sign > f64(0.0):
        return f64(0.0)
    if co.linear_sign < f64(0.0):
        return co.E * u
    us = co.u_star
    if u <= us:
        return f64(0.0)
    return (u - us) * (co.E + co.F * (u + us))


@wp.func
def dflux(co: TSPCoef, u: f64):
    """f'(u) = E + 2 F u."""
    return co.E + f64(2.0) * co.F * u


@wp.func
def phi_eta_at(phi: wp.array3d(dtype=f64), g: TSPGrid, i: int, j: int, k: int):
    """Central d phi / d eta at a point (one-sided at the ends, 0 in 2-D)."""
    ny = phi.shape[1]
    if ny == 1:
        return f64(0.0)
    # at a symmetry plane the mirror image phi(-y_0) = phi(y_0) makes the difference at
    # j = 0 phi_1 - phi_0 over y_1 + y_0: inv_eta_span carries that span
    jm = wp.max(j - 1, 0)
    jp = wp.min(j + 1, ny - 1)
    return (phi[i, jp, k] - phi[i, jm, k]) * g.inv_eta_span[j]


@wp.func
def phi_xi_at(phi: wp.array3d(dtype=f64), g: TSPGrid, i: int, j: int, k: int):
    """Central d phi / d xi at a point (one-sided at the ends)."""
    nx = phi.shape[0]
    im = wp.max(i - 1, 0)
    ip = wp.min(i + 1, nx - 1)
    return (phi[ip, j, k] - phi[im, j, k]) * g.inv_xi_span[i]


@wp.func
def x_face_u(phi: wp.array3d(dtype=f64), g: TSPGrid, i: int, j: int, k: int):
    """phi_x on the x-face between i and i+1."""
    return (phi[i + 1, j, k] - phi[i, j, k]) * g.inv_hx[i + 1] * g.inv_chord[j]


@wp.func
def x_face_central_flux(phi: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef,
                        i: int, j: int, k: int):
    """f_e(u) + G v^2 + c xi_y g on the x-face between i and i+1."""
    dxi = (phi[i + 1, j, k] - phi[i, j, k]) * g.inv_hx[i + 1]
    c = g.chord[j]
    u = dxi * g.inv_chord[j]
    xiy = f64(0.5) * (g.xi_y[i, j] + g.xi_y[i + 1, j])
    v = f64(0.5) * (phi_eta_at(phi, g, i, j, k) + phi_eta_at(phi, g, i + 1, j, k)) + xiy * dxi
    gy = v + co.H * u * v
    return flux_elliptic(co, u) + co.G * v * v + c * xiy * gy


@wp.func
def x_face_upwind_flux(phi: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef,
                       i: int, j: int, k: int):
    """f_h(u) on the x-face between i and i+1 (0 for faces outside the grid)."""
    if i < 0 or i + 1 >= phi.shape[0]:
        return f64(0.0)
    return flux_hyperbolic(co, x_face_u(phi, g, i, j, k))


@wp.func
def y_face_flux(phi: wp.array3d(dtype=f64), g: TSPGrid, co: TSPCoef, i: int, jf: int, k: int):
    """c g on the y-face jf - 1/2 (between jf-1 and jf); 0 on the boundaries."""
    ny = phi.shape[1]
    if jf <= 0 or jf >= ny:
        return f64(0.0)
    dphi = (phi[i, jf, k] - phi[i, jf - 1, k]) * g.inv_hy[jf]
    pxi = f64(0.5) * (phi_xi_at(phi, g, i, jf - 1, k) + phi_xi_at(phi, g, i, jf, k))
    c = g.chord_face[jf]
    v = dphi + g.xi_y_face[i, jf] * pxi
    u = pxi * g.inv_chord_face[jf]
    return c * (v + co.H * u * v)

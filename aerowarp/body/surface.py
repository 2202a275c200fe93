"""Read-out of the fuselage surface: potential, Cp along generators and round stations,
normal force and pitching moment (NumPy, at output time; nothing here runs in a step).

The body lives on the Cartesian grid as a staircase: the body condition is imposed
as the flux phi.n = V_n through every y- or z-face that crosses the surface
(:func:`aerowarp.grid.identify_body_points`). Each crossing face gives one surface
point, where its grid line meets the true surface r = R(x):

* z-face at station y_j: (y_j, +-sqrt(R^2 - y_j^2)); y-face at plane z_k:
  (+-sqrt(R^2 - z_k^2), z_k); its polar angle theta = atan2(z, y) (0 = side,
  +90 deg = top, -90 deg = bottom).
* The surface potential is carried from the face's flow point (radius r_p) in to
  the surface with the body condition: phi_s = phi_p - V_n R ln(r_p / R).
  Near a slender body r phi_r is the local source strength R V_n, so the
  logarithm is the exact near-field profile of the axisymmetric part; it removes
  the jump the staircase would otherwise put into phi_s where the face's
  distance d changes from one station to the next.
* Cp = -2 (phi_x + phi_tau) - R'^2. Along a generator phi_s(x) = phi(x, R(x), theta),
  so its derivative (central differences over the stations) is phi_x + phi_r R';
  phi_r = V_n there, hence phi_x = dphi_s/dx - V_n R'. R'^2 is slender-body
  theory's crossflow term, of the same order as phi_x on a slender body
  (Ashley & Landahl, Aerodynamics of Wings and Bodies, sec. 6.3): Cp = -2 phi_x
  - |grad_c phi + alpha e_z|^2 + alpha^2, whose crossflow relative to the body is
  R' normal to the surface plus a tangential part that is O(alpha) and drops
  out to first order in alpha. (Squaring the perturbation V_n instead would
  halve the part of Cp linear in alpha: -2 alpha R' sin(theta) for -4.)

Normal force per dynamic pressure and c^2, forward of station x (slender-body
theory's form of the surface integral of -Cp n_z, Ward 1955):
N(x) = 2 oint phi_s n_z ds = 2 R oint phi_s sin(theta) dtheta.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid  # numpy 1.x and 2.x alike

__all__ = ["BodySurface", "body_surface"]


@dataclass(frozen=True)
class BodySurface:
    """Surface points of a body at every station that cuts it.

    ``x`` (nx,) station positions; for station i, ``theta[i]`` and ``phi[i]`` are the
    angles (radians, increasing) and surface potentials of its points (full
    circle; a half-span grid is mirrored), ``radius`` (nx,) R(x). Stations with no
    crossing faces have empty arrays.
    """
    x: np.ndarray
    radius: np.ndarray
    slope: np.ndarray
    theta: list
    phi: list
    mach: float
    alpha: float = 0.0                 # radians
    motion: np.ndarray | None = None   # (nx,) Z_x + Z_tau of the body axis
    phi_t: list | None = None          # phi_tau at the same points (None: steady)

    def normal_velocity(self, angle_deg: float) -> np.ndarray:
        """V_n = R' + sin(theta) (Z_x + Z_tau - alpha) along a generator, (nx,)."""
        w = 0.0 if self.motion is None else self.motion
        return self.slope + np.sin(np.radians(angle_deg)) * (w - self.alpha)

    def generator(self, angle_deg: float, values: list | None = None):
        """Surface phi (or ``values``, one array per station like ``phi``) along the
        generator at ``angle_deg`` (90 top, 0 side, -90 bottom), by periodic linear
        interpolation in theta at each station; NaN where the station has no surface
        points."""
        a = np.radians(angle_deg)
        out = np.full(self.x.size, np.nan)
        for i, (t, p) in enumerate(zip(self.theta, self.phi if values is None else values)):
            if t.size >= 2:
                tt = np.r_[t, t[0] + 2 * np.pi]
                pp = np.r_[p, p[0]]
                out[i] = np.interp((a - t[0]) % (2 * np.pi) + t[0], tt, pp)
        return out

    def cp_generator(self, angle_deg: float):
        """Cp = -2 (phi_x + phi_tau) - R'^2 along a generator (phi_tau from ``phi_t``)."""
        ps = self.generator(angle_deg)
        ds = np.full_like(ps, np.nan)
        x = self.x
        ok = np.isfinite(ps)
        for i in range(1, x.size - 1):
            if ok[i - 1] and ok[i] and ok[i + 1]:
                ds[i] = _central(x[i - 1:i + 2], ps[i - 1:i + 2])
        vn = self.normal_velocity(angle_deg)
        cp = -2.0 * (ds - vn * self.slope) - self.slope ** 2
        if self.phi_t is not None:
            cp = cp - 2.0 * self.generator(angle_deg, self.phi_t)
        return cp

    def cp_map(self, angles_deg) -> np.ndarray:
        """Cp on the generators at ``angles_deg``, shape (n_angles, nx)."""
        return np.array([self.cp_generator(a) for a in angles_deg])

    def normal_force(self) -> np.ndarray:
        """N(x) = 2 R oint phi_s sin(theta) dtheta at each station (per q c^2), up +."""
        out = np.zeros(self.x.size)
        for i, (t, p) in enumerate(zip(self.theta, self.phi)):
            if t.size >= 3:
                tt = np.r_[t, t[0] + 2 * np.pi]
                f = np.r_[p, p[0]] * np.sin(tt)
                out[i] = 2.0 * self.radius[i] * trapezoid(f, tt)
        return out


def _central(x3, f3):
    """df/dx at the middle of three points (second order on uneven spacing)."""
    h0, h1 = x3[1] - x3[0], x3[2] - x3[1]
    return (-(h1 / (h0 * (h0 + h1))) * f3[0] + ((h1 - h0) / (h0 * h1)) * f3[1]
            + (h0 / (h1 * (h0 + h1))) * f3[2])


def body_surface(grid, condition, phi: np.ndarray, alpha: float, mach: float,
                 motion: np.ndarray | None = None, phi_t: np.ndarray | None = None) -> BodySurface:
    """The surface of a body from the flow's potential.

    ``condition``: the run's :class:`aerowarp.body.BodyCondition`; ``phi`` (nx, ny, nz)
    host copy of the potential; ``alpha`` the incidence (radians); ``motion`` (nx, ny)
    Z_x + Z_tau of the motion shapes (the solver's ``body_w``), None at rest;
    ``phi_t`` (nx, ny, nz) phi_tau at the same level, None for steady flow.
    """
    bp, body = condition.points, condition.body
    nx, ny, nz = grid.shape
    jc = condition.station  # a station through the body (Cartesian: x(i) alone)
    x = grid.x[:, jc]
    radius = body.radius_at(x)
    slope = body.slope_at(x)
    w_motion = np.zeros(nx) if motion is None else np.asarray(motion)[:, jc]
    y, z = grid.y, grid.z
    thetas, phis, rates = [], [], []
    for i in range(nx):
        R = radius[i]
        pts = []
        # z-faces: face kf lies between planes kf-1 and kf; +1: flow point at kf (above)
        jj, kf = np.nonzero(bp.z_faces[i])
        for j, f in zip(jj, kf):
            sgn = int(bp.z_faces[i, j, f])
            k = f if sgn > 0 else f - 1
            pts.append((y[j], sgn * np.sqrt(max(R * R - y[j] ** 2, 0.0)), phi[i, j, k],
                        np.hypot(y[j], z[k]), 0.0 if phi_t is None else phi_t[i, j, k]))
        jf, kk = np.nonzero(bp.y_faces[i])
        for f, k in zip(jf, kk):
            sgn = int(bp.y_faces[i, f, k])
            j = f if sgn > 0 else f - 1
            pts.append((sgn * np.sqrt(max(R * R - z[k] ** 2, 0.0)), z[k], phi[i, j, k],
                        np.hypot(y[j], z[k]), 0.0 if phi_t is None else phi_t[i, j, k]))
        if not pts or R <= 0.0:
            thetas.append(np.zeros(0))
            phis.append(np.zeros(0))
            rates.append(np.zeros(0))
            continue
        a = np.array(pts)
        ys, zs, pp, rp, pt = a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4]
        nz_ = zs / R
        vn = slope[i] + nz_ * (w_motion[i] - alpha)
        ps = pp - vn * R * np.log(np.maximum(rp, R) / R)
        th = np.arctan2(zs, ys)
        if grid.span == "half":  # mirror: (y, z) -> (-y, z)
            th = np.r_[th, np.arctan2(zs, -ys)]
            ps = np.r_[ps, ps]
            pt = np.r_[pt, pt]
        th, idx = np.unique(np.round(th, 12), return_index=True)
        thetas.append(th)
        phis.append(ps[idx])
        rates.append(pt[idx])
    return BodySurface(x, radius, slope, thetas, phis, mach, alpha, w_motion.copy(),
                       None if phi_t is None else rates)

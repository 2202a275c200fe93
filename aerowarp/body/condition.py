"""The fuselage's body condition on the Cartesian grid (NumPy set-up, once per run).

g = sqrt(y^2 + (z - Z)^2) - R(x), the axis at z = Z(x, tau) moved by the motion
shapes, in g_tau + g_x + phi_y g_y + phi_z g_z = 0 (Guruswamy & Tu, Eq. 4b),
linearised at the mean position: phi . n = V_n = R'(x) + n_z (Z_x + Z_tau - alpha).
It is applied as phi_y = V_n n_y on the y-faces and phi_z = V_n n_z on the z-faces
that cross the surface, each at the true surface point on its grid line (n there);
the flow point's second difference in that direction then spans the true surface
to its far face, a cut cell of width 1 / ``*_cut``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..grid import BodyPoints, GridError, identify_body_points

__all__ = ["BodyCondition", "body_condition"]


@dataclass(frozen=True)
class BodyCondition:
    """Body points and the face data of the body condition, host arrays.

    ``y_flux`` / ``z_flux``: V_n n_y, V_n n_z of the body at rest on crossing faces
    ((nx, ny+1, nz) / (nx, ny, nz+1)); ``y_motion`` / ``z_motion``: n_z n_y and
    n_z n_z there, the factors of the axis motion Z_x + Z_tau; ``y_cut`` /
    ``z_cut`` (nx, ny, nz): 1 / (surface to far face) at the flow points on a
    crossing face, 0 elsewhere. ``box_lo``/``box_hi``: the points the body code
    touches (interior points, plus 2 in x and 1 in y and z), inclusive.
    ``station``: the station through the body's axis (where its motion is read).
    """
    body: object
    points: BodyPoints
    y_flux: np.ndarray
    z_flux: np.ndarray
    y_motion: np.ndarray
    z_motion: np.ndarray
    y_cut: np.ndarray
    z_cut: np.ndarray
    box_lo: tuple
    box_hi: tuple
    station: int

    @property
    def box_shape(self) -> tuple:
        return tuple(int(h - l + 1) for l, h in zip(self.box_lo, self.box_hi))


def body_condition(grid, body, alpha: float, where: str = "", hint: str = "") -> BodyCondition:
    """Set up the body condition of ``body`` (a :class:`BodyOfRevolution` in chords) at
    incidence ``alpha`` (radians) on ``grid``; ``where`` prefixes error messages and
    ``hint`` ends the one for a body that no grid point lies in."""
    nx, ny, nz = grid.shape
    bp = identify_body_points(grid, body)
    if not bp.inside.any():
        raise GridError(f"{where}no grid point lies inside the body{hint}")
    x = grid.x  # (nx, ny); Cartesian near the body, so x depends on i there
    radius = body.radius_at(x)
    slope = body.slope_at(x)
    fluxes, motions, cuts = [], [], []
    for axis, faces in ((1, bp.y_faces), (2, bp.z_faces)):
        flux, motion = np.zeros(faces.shape), np.zeros(faces.shape)
        cut = np.zeros((nx, ny, nz))
        ii, jf, kf = np.nonzero(faces)
        sgn = faces[ii, jf, kf].astype(int)
        face = jf if axis == 1 else kf
        flow = np.where(sgn > 0, face, face - 1)   # the flow point's index on this axis
        # R at the interior point's station: Cartesian, so its x is the body's x (a
        # flow point outboard of it may already be on the sheared wing grid)
        jb = np.where(sgn > 0, jf - 1, jf) if axis == 1 else jf
        rad = radius[ii, jb]
        across = grid.z[kf] if axis == 1 else grid.y[jf]   # the other crossflow coordinate
        s_pos = sgn * np.sqrt(np.maximum(rad ** 2 - across ** 2, 0.0))  # surface point
        n_along = s_pos / rad
        n_z = across / rad if axis == 1 else n_along
        flux[ii, jf, kf] = (slope[ii, jb] - alpha * n_z) * n_along
        motion[ii, jf, kf] = n_z * n_along
        # cut width: from the surface to the flow point's far face
        c = grid.y if axis == 1 else grid.z
        far = 0.5 * (c[flow] + c[np.clip(flow + sgn, 0, c.size - 1)])
        cut[(ii, flow, kf) if axis == 1 else (ii, jf, flow)] = 1.0 / (sgn * (far - s_pos))
        fluxes.append(flux)
        motions.append(motion)
        cuts.append(cut)
    (y_flux, z_flux), (y_motion, z_motion), (y_cut, z_cut) = fluxes, motions, cuts
    if np.any(y_cut < 0) or np.any(z_cut < 0):  # the face rules of identify_body_points
        raise AssertionError(f"{where}negative cut width at body points "
                             f"{np.argwhere((y_cut < 0) | (z_cut < 0))[:3].tolist()}")
    ii, jj, kk = np.nonzero(bp.inside)
    lo = np.maximum([ii.min() - 2, jj.min() - 1, kk.min() - 1], 0)
    hi = np.minimum([ii.max() + 2, jj.max() + 1, kk.max() + 1], np.array(grid.shape) - 1)
    return BodyCondition(body, bp, y_flux, z_flux, y_motion, z_motion, y_cut, z_cut,
                         tuple(int(v) for v in lo), tuple(int(v) for v in hi),
                         int(np.argmin(np.abs(grid.y))))

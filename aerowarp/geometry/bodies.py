"""Bodies of revolution on the x axis: radius R(x) and slope dR/dx (the fuselage issue).

The body surface is g(x, y, z) = sqrt(y^2 + z^2) - R(x) = 0; lengths in the
case's unit until scaled by the reference chord. Shapes (s = x - x_nose):

* ``ellipsoid``: R = R_max sqrt(1 - (2 s / L - 1)^2)
* ``parabolic_arc_body``: R = 4 R_max (s / L)(1 - s / L)
* ``ogive_cylinder``: a tangent ogive of length L_n (arc radius
  rho = (R_max^2 + L_n^2) / (2 R_max)) then a cylinder
* ``parabolic_nose_cylinder``: R = R_max (2 u - u^2), u = s / L_n, then a cylinder
* ``table``: monotone cubic (PCHIP) through (stations, radii)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

RAE_BODY_MISSING = ("the RAE body B2's dimensions (AGARD-AR-138, case B4) are not public "
                    "here; give the body as kind = 'table' (stations, radii): "
                    "cases/paper/rae_wing_body.toml has a documented stand-in")


@dataclass(frozen=True)
class BodyOfRevolution:
    kind: str
    length: float
    radius: float
    nose_length: float = 0.0
    x_nose: float = 0.0
    stations: tuple = ()
    radii: tuple = ()

    @classmethod
    def from_case(cls, body, scale: float = 1.0):
        """From a :class:`aerowarp.case.Body`, lengths divided by ``scale`` (the reference chord)."""
        if body.kind == "rae":      # refused when the case is read, with this message
            raise NotImplementedError(RAE_BODY_MISSING)
        return cls(body.kind, body.length / scale, body.radius / scale, body.nose_length / scale,
                   body.x_nose / scale, tuple(np.asarray(body.stations) / scale),
                   tuple(np.asarray(body.radii) / scale))

    def radius_at(self, x):
        return self._eval(np.asarray(x, dtype=float), 0)

    def slope_at(self, x):
        """dR/dx (infinite slopes at blunt ends are returned as large finite values)."""
        return self._eval(np.asarray(x, dtype=float), 1)

    def _eval(self, x, der):
        s = x - self.x_nose
        L, R = self.length, self.radius
        inside = (s >= 0) & (s <= L)
        sc = np.clip(s, 0.0, L)
        if self.kind == "ellipsoid":
            t = 2.0 * sc / L - 1.0
            root = np.sqrt(np.maximum(1.0 - t * t, 1e-300))
            out = R * root if der == 0 else -R * t / root * (2.0 / L)
        elif self.kind == "parabolic_arc_body":
            u = sc / L
            out = 4 * R * u * (1 - u) if der == 0 else 4 * R * (1 - 2 * u) / L
        elif self.kind in ("ogive_cylinder", "parabolic_nose_cylinder"):
            Ln = self.nose_length
            nose = sc < Ln
            if self.kind == "ogive_cylinder":
                rho = (R * R + Ln * Ln) / (2.0 * R)
                d = Ln - np.minimum(sc, Ln)
                root = np.sqrt(np.maximum(rho * rho - d * d, 1e-300))
                val = root + R - rho if der == 0 else d / root
            else:
                u = np.minimum(sc, Ln) / Ln
                val = R * (2 * u - u * u) if der == 0 else R * (2 - 2 * u) / Ln
            out = np.where(nose, val, R if der == 0 else 0.0)
        elif self.kind == "table":
            p = PchipInterpolator(np.asarray(self.stations), np.asarray(self.radii))
            out = p(sc, der)
        else:
            raise ValueError(f"unknown body kind {self.kind!r}")
        return np.where(inside, out, 0.0)

    def volume(self, n: int = 20001) -> float:
        x = self.x_nose + np.linspace(0.0, self.length, n)
        a = np.pi * self.radius_at(x) ** 2
        return float(np.sum(0.5 * (a[1:] + a[:-1]) * np.diff(x)))

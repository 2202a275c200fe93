"""Spectral radius of the steady ADI iteration on the modes uniform in z, by sweep order.

Physics: the linear TSP operator (F = G = H = 0, E = 1 - M^2) on a sheared grid
x = x_LE(y) + xi c(y), discretised exactly as aerowarp/kernels/fluxes.py does it, for
phi independent of z: there the z-sweep is the identity and one iteration is
phi <- phi + L2^-1 L1^-1 theta N(phi) with L1, L2 the x- and y-factors (1 - theta A_x),
(1 - theta A_y) in the order solved (phi = 0 upstream, phi_x = 0 downstream, zero flux at
the spanwise ends). The factors do not commute where L_xi's coefficients (c_j, xi_y) vary
from station to station, so the order matters: solved y then x the iteration is
unstable above theta ~ 3 on a tapered or kinked planform's grid; x then y it is stable
(docs/flow-solver.md, "Sweep order"). Dense eigenvalues of the iteration matrix.

    python scripts/sweep_order_model.py [CASE.toml] [--thetas 2,5,20,1000] [--unswept]
                                        [--coarse]

Default case: cases/agard445_6.toml. Cost: about a minute on one CPU core for the
coarse grid (--coarse, 54 x 38 stations in xi, y), several on the shipped one.
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from aerowarp.case import parse_case
from aerowarp.flow import tsp_coefficients
from aerowarp.grid import build_grid
from aerowarp.metrics import grid_metrics

ROOT = Path(__file__).resolve().parents[1]


def operators(grid, E):
    """N (the x-y part of the TSP operator), A_x and A_y (the factors' operators), as
    sparse matrices over the (xi, y) stations, index i * ny + j."""
    m = grid_metrics(grid)
    xi, y, c = grid.xi, grid.y, grid.chord
    nx, ny = len(xi), len(y)
    X, Yf, cf = m.xi_y, m.xi_y_face, m.chord_face
    n = nx * ny
    N, Ax, Ay = (sp.lil_matrix((n, n)) for _ in range(3))

    def at(i, j):
        return i * ny + j

    def eta(i, j):   # fluxes.phi_eta_at (one-sided at the ends)
        jm, jp = max(j - 1, 0), min(j + 1, ny - 1)
        d = 1.0 / (y[jp] - y[jm])
        return ((i, jp, d), (i, jm, -d))

    def dxi(i, j):   # fluxes.phi_xi_at
        im, ip = max(i - 1, 0), min(i + 1, nx - 1)
        d = 1.0 / (xi[ip] - xi[im])
        return ((ip, j, d), (im, j, -d))

    for i in range(1, nx - 1):
        for j in range(ny):
            r = at(i, j)
            for f, sign in ((i, 1.0), (i - 1, -1.0)):   # x-face f + 1/2
                s = sign * m.inv_wx[i]
                xf = 0.5 * (X[f, j] + X[f + 1, j])
                k = (E / c[j] + c[j] * xf * xf) * m.inv_hx[f + 1]
                N[r, at(f + 1, j)] += s * k
                N[r, at(f, j)] -= s * k
                for ii in (f, f + 1):   # c xi_y <phi_eta>
                    for a, b, w in eta(ii, j):
                        N[r, at(a, b)] += s * c[j] * xf * 0.5 * w
            for jf, sign in ((j + 1, 1.0), (j, -1.0)):  # y-face jf - 1/2
                if 0 < jf < ny:
                    s = sign * m.inv_wy[j]
                    k = cf[jf] * m.inv_hy[jf]
                    N[r, at(i, jf)] += s * k
                    N[r, at(i, jf - 1)] -= s * k
                    for jj in (jf - 1, jf):   # c xi_y <phi_xi>
                        for a, b, w in dxi(i, jj):
                            N[r, at(a, b)] += s * cf[jf] * Yf[i, jf] * 0.5 * w
            for ii, f in ((i + 1, i), (i - 1, i - 1)):    # L_xi (sweeps.x_diagonal_row)
                xf = 0.5 * (X[f, j] + X[f + 1, j])
                k = (E / c[j] + c[j] * xf * xf) * m.inv_hx[f + 1] * m.inv_wx[i]
                Ax[r, at(ii, j)] += k
                Ax[r, r] -= k
            for jj, jf in ((j - 1, j), (j + 1, j + 1)):   # L_eta (sweeps.y_sweep_source)
                if 0 <= jj < ny:
                    k = cf[jf] * m.inv_hy[jf] * m.inv_wy[j]
                    Ay[r, at(i, jj)] += k
                    Ay[r, r] -= k
    return N.tocsr(), Ax.tocsc(), Ay.tocsc()


def iteration_matrix(grid, N, Ax, Ay, theta, x_first):
    """The dense iteration matrix on the interior stations (i = 1 .. nx-2)."""
    nx, ny = len(grid.xi), len(grid.y)
    n = nx * ny
    eye = sp.identity(n, format="csc")
    lx, ly = sla.splu(eye - theta * Ax), sla.splu(eye - theta * Ay)
    inner = np.arange(ny, (nx - 1) * ny)
    cols = []
    for q in range(inner.size):
        v = np.zeros(n)
        v[inner[q]] = 1.0
        v[(nx - 1) * ny:] = v[(nx - 2) * ny:(nx - 1) * ny]   # phi_x = 0 downstream
        r = theta * (N @ v)
        r[:ny] = r[(nx - 1) * ny:] = 0.0
        d = ly.solve(lx.solve(r)) if x_first else lx.solve(ly.solve(r))
        cols.append((v + d)[inner])
    return np.array(cols).T


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case", nargs="?", default=str(ROOT / "cases" / "agard445_6.toml"))
    ap.add_argument("--thetas", default="2,5,20,1000")
    ap.add_argument("--unswept", action="store_true", help="the planform with 0 sweep")
    ap.add_argument("--coarse", action="store_true", help="12 chord, 8 semispan points")
    args = ap.parse_args()
    text = Path(args.case).read_text()
    keys = {}
    if args.unswept:
        keys["sweep_le_deg"] = "0.0"
    if args.coarse:
        keys.update(points_on_chord=12, points_on_semispan=8, edge_spacing=0.05,
                    tip_spacing=0.15)
    for key, value in keys.items():
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
    case = parse_case(text, Path(args.case).name)
    grid = build_grid(case)
    E = tsp_coefficients(case.flow.mach, "linear").E
    N, Ax, Ay = operators(grid, E)
    print(f"{Path(args.case).name}{' unswept' if args.unswept else ''}: M {case.flow.mach:g}, "
          f"{len(grid.xi)} x {len(grid.y)} stations, max |xi_y| {np.abs(grid.xi_y).max():.2f}")
    print("| theta | spectral radius, x then y | y then x |")
    print("|---|---|---|")
    for theta in (float(t) for t in args.thetas.split(",")):
        rho = [np.abs(np.linalg.eigvals(iteration_matrix(grid, N, Ax, Ay, theta, x))).max()
               for x in (True, False)]
        print(f"| {theta:g} | {rho[0]:.5f} | {rho[1]:.5f} |", flush=True)


if __name__ == "__main__":
    main()

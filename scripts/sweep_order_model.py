"""Spectral radius of the steady ADI iteration on the modes uniform in z, by sweep order.

Physics: the linear TSP operator (F = G = H = 0, E = 1 - M^2) on a sheared grid
x = x_LE(y) + xi c(y), for phi independent of z: there the z-sweep is the identity and
one iteration is phi <- phi + L2^-1 L1^-1 theta N(phi) with L1, L2 the x- and y-factors
(1 - theta A_x), (1 - theta A_y) in the order solved (phi = 0 upstream, phi_x = 0
downstream, zero flux at the spanwise ends). N is the solver's own residual kernel
applied to one z-uniform unit field per station, L_xi its own x-diagonals kernel, L_eta
the y-sweep's rows (sweeps.y_sweep_source). The factors do not commute where L_xi's
coefficients (c_j, xi_y) vary from station to station, so the order matters: solved y
then x the iteration is unstable on a tapered or kinked planform's grid (above theta ~ 3
with the downstream condition lagged, above ~100 with it in the x-sweep); x then y it is
stable (docs/flow-solver.md, "Sweep order"). Dense eigenvalues of the
iteration matrix.

    python scripts/sweep_order_model.py [CASE.toml] [--thetas 2,5,20,1000] [--unswept]
                                        [--coarse] [--downstream implicit|lagged]

``--downstream lagged``: L_xi's last row the identity, as until 0.5.1 (0.99935 / 1.23833
at theta 20 on ``--coarse --unswept``); implicit (0.5.2 on): y then x is stable there up
to theta 100 and grows at 1000 (2.62008), x then y stays below 1.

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
from aerowarp.device import init_warp
from aerowarp.grid import build_grid
from aerowarp.solver import STEADY, FlowSolver

ROOT = Path(__file__).resolve().parents[1]


def operators(solver):
    """N (the x-y part of the TSP operator), A_x and A_y (the factors' operators), as
    sparse matrices over the (xi, y) stations, index i * ny + j, from the solver's
    kernels at theta = 1 (linear coefficients, no forcing)."""
    import warp as wp

    from aerowarp.kernels import residual as KR
    from aerowarp.kernels import sweeps as KS
    s = solver
    nx, ny, nz = s.shape
    n = nx * ny
    s.w_up.zero_()
    s.w_lo.zero_()
    s.state.gam.zero_()
    s.set_time_weights(STEADY, 1.0, 0.0, pseudo=[1.0])
    s.theta.fill_(1.0)
    s.alpha.zero_()
    s.alpha_sup.zero_()
    st = s.state
    cols = []
    unit = np.zeros((nx, ny, nz))
    for q in range(n):   # N e_q = -R(e_q), the field uniform in z
        i, j = divmod(q, ny)
        unit[i, j, :] = 1.0
        st.phi.assign(unit)
        unit[i, j, :] = 0.0
        wp.launch(KR.residual_kernel, dim=s.shape, inputs=[
            st.phi, st.phi_n, st.phi_n1, st.phi_n2, s.tsp_grid, s.coef, s.scheme, s.w_up,
            s.w_lo, st.gam, s.theta, s.rhs, s.res], device=s.device)
        cols.append(sp.csc_matrix(-s.res.numpy()[:, :, 0].reshape(n, 1)))
    N = sp.hstack(cols).tocsr()
    # L_xi at theta 1 (no delta_xi terms): rows (a, b, c) = (-km, 1 + kp + km, -kp)
    st.phi.zero_()
    wp.launch(KS.x_diagonals_kernel, dim=s.shape, inputs=[
        st.phi, s.tsp_grid, s.coef, s.scheme, s.theta, s.alpha, s.alpha_sup, s.a, s.b, s.c],
        device=s.device)
    a, b, c = (x.numpy()[:, :, 0].ravel() for x in (s.a, s.b, s.c))
    # the boundary rows do not scale with theta: upstream the identity, downstream
    # dphi_N = kappa dphi_{N-1} (kappa 0 with the condition lagged): kept apart
    down = -a[(nx - 1) * ny:].copy()
    a[(nx - 1) * ny:] = 0.0
    Ax = sp.diags([-a[ny:], 1.0 - b, -c[:-ny]], [-ny, 0, ny], format="csc")
    Dx = sp.csc_matrix((-down, ((nx - 1) * ny + np.arange(ny), (nx - 2) * ny + np.arange(ny))),
                       shape=(n, n))
    # L_eta (sweeps.y_sweep_source at theta 1)
    m = s.metrics
    lo = np.tile(m.chord_face[:-1] * m.inv_hy[:-1] * m.inv_wy, nx)
    hi = np.tile(m.chord_face[1:] * m.inv_hy[1:] * m.inv_wy, nx)
    interior = np.repeat((np.arange(nx) > 0) & (np.arange(nx) < nx - 1), ny)
    lo, hi = lo * interior, hi * interior
    Ay = sp.diags([lo[1:], -(lo + hi), hi[:-1]], [-1, 0, 1], format="csc")
    return N, Ax, Ay, Dx


def iteration_matrix(grid, N, Ax, Ay, Dx, theta, x_first):
    """The dense iteration matrix on the interior stations (i = 1 .. nx-2)."""
    nx, ny = len(grid.xi), len(grid.y)
    n = nx * ny
    eye = sp.identity(n, format="csc")
    lx, ly = sla.splu(eye - theta * Ax + Dx), sla.splu(eye - theta * Ay)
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
    ap.add_argument("--downstream", choices=("implicit", "lagged"),
                    default=FlowSolver.DOWNSTREAM_ROW,
                    help="the downstream condition a row of L_xi (0.5.2 on) or lagged (0.5.1)")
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
    text = re.sub(r"^coefficients = .*$", "", text, flags=re.M)
    text = re.sub(r"^(mach = .*)$", r'\1\ncoefficients = "linear"', text, count=1, flags=re.M)
    case = parse_case(text, Path(args.case).name)
    grid = build_grid(case)
    init_warp()
    solver = type("Solver", (FlowSolver,), {"DOWNSTREAM_ROW": args.downstream})
    N, Ax, Ay, Dx = operators(solver(case, grid, device="cpu", graphs=False,
                                     lane_march=False, x_diagonals="stored"))
    print(f"{Path(args.case).name}{' unswept' if args.unswept else ''}: M {case.flow.mach:g}, "
          f"{len(grid.xi)} x {len(grid.y)} stations, max |xi_y| {np.abs(grid.xi_y).max():.2f}, "
          f"downstream condition {args.downstream}")
    print("| theta | spectral radius, x then y | y then x |")
    print("|---|---|---|")
    for theta in (float(t) for t in args.thetas.split(",")):
        rho = [np.abs(np.linalg.eigvals(iteration_matrix(grid, N, Ax, Ay, Dx, theta, x))).max()
               for x in (True, False)]
        print(f"| {theta:g} | {rho[0]:.5f} | {rho[1]:.5f} |", flush=True)


if __name__ == "__main__":
    main()

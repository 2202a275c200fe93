"""Steady flow about a wing: the lift slope of an aspect-ratio-5 rectangular wing.

Physics: the linear small-disturbance equation (M 0.5, a flat plate at 1 deg) about the
paper's AR 5 rectangular wing, half span with a symmetry plane, marched to a steady
state by the approximately factored scheme; CL per radian against the vortex-lattice
method of aerowarp.analysis.vlm (converged 4.314 at M 0.5). Then the shipped transonic
case (cases/rectangular_wing_ar5.toml, 6 % parabolic arc at M 0.875), whose upper
surface carries a shock: its Cp at mid-semispan is printed (and plotted with --plot).

    python examples/steady_wing.py [--coarse] [--device cpu] [--plot cp.png]

Expected cost on the 2-core CPU: about 10 s (--coarse: 5 s); a second or two on a GPU.
"""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

import aerowarp as aw
from aerowarp.analysis.vlm import vlm_lift_slope
from aerowarp.problems import rectangular_wing_ar5

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--coarse", action="store_true", help="coarse grids (a quick check)")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--plot", default=None, help="write the transonic Cp figure here")
    args = ap.parse_args(argv)

    # 1. subsonic, linear: the lift slope against the vortex lattice
    case = (rectangular_wing_ar5(points=16, semispan_points=10, tip_spacing=0.25, far=8.0)
            if args.coarse else rectangular_wing_ar5())
    flow = aw.FlowSolver(case, aw.build_grid(case), device=args.device)
    r = flow.steady(4000, 1e-7)
    CL, _ = flow.total_loads(*flow.section_loads())
    slope = CL / np.radians(case.flow.alpha_deg)
    vlm = 2.0 * vlm_lift_slope(2.5, 1.0, 1.0, 0.0, 0.5, 16, 80) - \
        vlm_lift_slope(2.5, 1.0, 1.0, 0.0, 0.5, 8, 40)   # extrapolated in 1/N
    print(f"M 0.5, AR 5 flat plate: {r.iterations} iterations, CL_alpha {slope:.4f} per "
          f"radian; vortex lattice {vlm:.4f} ({100 * (slope / vlm - 1):+.1f} %)")

    # 2. transonic: the shipped case
    case = aw.load_case(ROOT / "cases" / "rectangular_wing_ar5.toml")
    if args.coarse:
        case = dataclasses.replace(case, grid=dataclasses.replace(
            case.grid, points_on_chord=16, edge_spacing=0.04, points_on_semispan=8,
            tip_spacing=0.25, upstream=5.0, downstream=5.0, vertical=5.0, beyond_tip=3.0))
    grid = aw.build_grid(case)
    flow = aw.FlowSolver(case, grid, device=args.device)
    t = flow.steady()
    cp_up, _ = flow.surface_cp()
    j = int(np.argmin(np.abs(grid.y - 0.5 * 2.5)))
    on = (grid.xi >= 0.0) & (grid.xi <= 1.0)
    x, cp = grid.xi[on], cp_up[on, j]
    i_min = int(np.argmin(cp))
    sonic_cp = -2.0 * flow.coefficients.sonic_u      # Cp = -2 phi_x in the TSP
    print(f"M {case.flow.mach}, 6 % parabolic arc: {t.iterations} iterations "
          f"({'converged' if t.converged else 'NOT converged'}); mid-semispan upper Cp "
          f"lowest {cp[i_min]:.3f} at x/c {x[i_min]:.2f}, sonic Cp* {sonic_cp:.3f}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(x, cp, "o-", ms=3, label="upper surface, y = 1.25 c")
        ax.axhline(sonic_cp, ls="--", color="0.5", label="sonic Cp*")
        ax.invert_yaxis()
        ax.set(xlabel="x / c", ylabel="Cp", title=f"AR 5 wing, M {case.flow.mach}")
        ax.legend()
        fig.savefig(args.plot, dpi=110)
    return {"lift_slope": slope, "vlm": vlm, "transonic_converged": t.converged,
            "cp_min": float(cp[i_min]), "sonic_cp": float(sonic_cp)}


if __name__ == "__main__":
    main()

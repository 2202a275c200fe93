"""Iterations and wall time of the steady march on every shipped case, before and after.

Physics: the steady 3-D TSP equation (time terms off) marched by the factored ADI
iteration of aerowarp.solver from the free stream to max |R| below each case's
``steady_tolerance`` (1e-8 by default). "before": the fixed pseudo-time sequence that
was the default until 0.2 (theta 1e-4 to 10, six values, alpha_p 0.5 / finest dx),
passed to ``FlowSolver.steady(parameters=...)``; "after": the adaptive march that is
the default now (theta_max grown while max |R| falls, cut back with the state put
back when it rises or stalls; FlowSolver.MARCH_*). Both on the same device in the
same run; the converged CL and CM beside each, the loads the march is for.
``--before zyx``: "before" is the adaptive march as in 0.5.0 (sweep order z, y, x, the
downstream condition lagged) instead of the fixed sequence; ``--before lagged``: as in
0.5.1 (z, x, y; the downstream condition imposed after each iteration only, an identity
row in the x-sweep); ``--before unmixed``: as in 0.6.1 (theta_max grown from 10, no
Anderson mixing). "after" takes FlowSolver's defaults (z, x, y; the condition a row;
blocks mixed, theta_max 160 and grown back to it after a cut).

    python scripts/bench_steady.py [--cases a.toml,b.toml] [--device cpu] [--cap 6000]
                                   [--before fixed|zyx|lagged|unmixed]

Cost: about ten minutes on the 2-core CPU (the "before" runs take most of it).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from aerowarp.case import load_case
from aerowarp.device import init_warp
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver, NonFiniteFlowError

ROOT = Path(__file__).resolve().parents[1]
CASES = ["rectangular_wing_ar5.toml", "agard445_6.toml", "rectangular_wing_body_modes.toml",
         "rectangular_wing_alone_pitch.toml", "rectangular_wing_cylinder_pitch.toml",
         "paper/rae_wing_body.toml", "paper/rectangular_wing_body.toml",
         "paper/fighter_wing_body.toml", "agard445_6/mach_0954.toml", "agard445_6/mach_0960.toml"]


def march(case, grid, device, fixed: bool, cap: int, **settings):
    """One march; ``settings``: FlowSolver class attributes of the 'before' form."""
    cls = type("Solver", (FlowSolver,), settings) if settings else FlowSolver
    s = cls(case, grid, device=device)
    t0 = time.perf_counter()
    try:
        r = s.steady(max_iterations=cap, tolerance=case.time.steady_tolerance,
                     parameters=FlowSolver.adi_parameters() if fixed else None)
    except NonFiniteFlowError:
        return dict(its=None, res=float("inf"), wall=time.perf_counter() - t0, cl=None, cm=None)
    wall = time.perf_counter() - t0
    cl, cm = s.total_loads(*s.section_loads())
    thetas = [t for _, t in r.theta_max]
    return dict(its=r.iterations if r.converged else None, res=r.residual[-1][1], wall=wall,
                cl=cl, cm=cm, ran=r.iterations,
                theta=f"{max(thetas):g} / {thetas[-1]:g}" if thetas else None)


# --before: (what it is, the FlowSolver settings it takes)
BEFORE = {"fixed": ("the fixed sequence", {}),
          "zyx": ("the adaptive march with z-y-x sweeps (0.5.0)",
                  {"SWEEP_ORDER": (2, 1, 0), "DOWNSTREAM_ROW": "lagged", "MARCH_ANDERSON": 0,
                   "MARCH_THETA_START": 10.0, "MARCH_THETA_MAX": 1e4,
                   "MARCH_GROW_AFTER": 3}),
          "lagged": ("the adaptive march with the downstream condition lagged (0.5.1)",
                     {"DOWNSTREAM_ROW": "lagged", "MARCH_ANDERSON": 0,
                      "MARCH_THETA_START": 10.0, "MARCH_THETA_MAX": 1e4,
                      "MARCH_GROW_AFTER": 3}),
          "unmixed": ("the adaptive march of 0.6.1 (no mixing, theta_max grown from 10)",
                      {"MARCH_ANDERSON": 0, "MARCH_THETA_START": 10.0,
                       "MARCH_THETA_MAX": 1e4, "MARCH_GROW_AFTER": 3})}


def cell(m):
    its = f"{m['its']}" if m["its"] is not None else f"not in {m.get('ran', '?')}"
    return f"{its} | {m['res']:.1e} | {m['wall']:.0f} s"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--cap", type=int, default=6000, help="most iterations of a march")
    ap.add_argument("--before", choices=tuple(BEFORE), default="fixed",
                    help="the 'before' march: the fixed sequence; the adaptive march with "
                    "the z-y-x sweep order of 0.5.0; with 0.5.1's lagged downstream "
                    "condition; or 0.6.1's (grown theta_max, no Anderson mixing)")
    args = ap.parse_args()
    init_warp()
    before = BEFORE[args.before][0]
    print(f"steady march to each case's steady_tolerance, device {args.device}, at most "
          f"{args.cap} iterations; before: {before}; after: the adaptive march, sweeps "
          f"{'-'.join('xyz'[a] for a in FlowSolver.SWEEP_ORDER)}, downstream condition "
          f"{FlowSolver.DOWNSTREAM_ROW}\n")
    print("| case | grid | M | before: iterations | max abs R | wall | after: iterations "
          "| max abs R | wall | highest / last theta_max | CL before / after | CM before / after |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in args.cases.split(","):
        path = ROOT / "cases" / name if not Path(name).exists() else Path(name)
        case = load_case(path)
        grid = build_grid(case)
        b = march(case, grid, args.device, args.before == "fixed", args.cap,
                  **BEFORE[args.before][1])
        a = march(case, grid, args.device, False, args.cap)
        loads = lambda k: " / ".join("-" if m[k] is None else f"{m[k]:+.5f}"  # noqa: E731
                                     for m in (b, a))
        print(f"| {name} | {'x'.join(map(str, grid.shape))} | {case.flow.mach:g} | {cell(b)} | "
              f"{cell(a)} | {a.get('theta') or '-'} | {loads('cl')} | {loads('cm')} |",
              flush=True)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()

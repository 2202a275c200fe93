"""Forced motion: the unsteady lift of a pitching flat plate against Theodorsen.

Physics: a 2-D flat plate at M 0.1 (linear small-disturbance equation, nearly
incompressible) pitching harmonically about its quarter chord, alpha = A sin(k tau),
tau = t U / c, at reduced frequencies k = omega c / U of 0.1, 0.2 and 0.5; time-accurate
dual-time steps (64 a cycle, sub-iterations to convergence), the first harmonic of cl
over the last of three cycles against Theodorsen's function (NACA Report 496):
magnitude and phase lead per radian of pitch.

    python examples/forced_pitch.py [--coarse] [--device cpu]

Expected cost on the 2-core CPU: about 5 s (--coarse: 4 s).
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import aerowarp as aw
from aerowarp.analysis.theory import theodorsen_lift
from aerowarp.problems import airfoil_2d


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--coarse", action="store_true", help="a coarse grid (a quick check)")
    ap.add_argument("--device", default="cpu")
    args = ap.parse_args(argv)
    case = airfoil_2d(0.1, "flat", 0.0, 0.0, 20 if args.coarse else 40)
    flow = aw.FlowSolver(case, aw.build_grid(case), device=args.device)
    out = {}
    print(" k     |cl| TSP  |cl| Theodorsen   phase TSP  phase Theodorsen (deg)")
    for k in (0.1, 0.2, 0.5):
        flow.steady()
        r = aw.run_forced_motion(flow, "pitch", math.radians(0.5), k, cycles=3,
                                 steps_per_cycle=64, pitch_axis=0.25)
        cl = complex(r.cl_harmonic[0])
        ref = theodorsen_lift(k, "pitch", pitch_axis=0.25)
        print(f" {k:.1f}  {abs(cl):9.4f}  {abs(ref):12.4f}   {math.degrees(np.angle(cl)):9.2f}  "
              f"{math.degrees(np.angle(ref)):9.2f}")
        out[k] = (cl, ref)
    return out


if __name__ == "__main__":
    main()

"""The same steady wing-body solution on two Warp devices (a CPU/GPU consistency check).

Physics: the shipped rectangular wing on an ogive-cylinder
(cases/rectangular_wing_cylinder_pitch.toml) at 1 deg, marched 400 iterations
from rest on each device; prints the largest difference of the potentials
relative to max |phi|, CL, and the body normal force, per device.

    python scripts/compare_devices.py [--devices cpu,cuda:0] [--iterations 400]

Cost: about a minute on the 2-core CPU, seconds on a GPU.
"""
from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from aerowarp.case import load_case
from aerowarp.device import available_devices
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--devices", default=None)
    ap.add_argument("--iterations", type=int, default=400)
    ap.add_argument("--forced", action="store_true", help="also a short forced pitch")
    args = ap.parse_args()
    devices = args.devices.split(",") if args.devices else available_devices()
    case = load_case(ROOT / "cases" / "rectangular_wing_cylinder_pitch.toml")
    case = dataclasses.replace(case, flow=dataclasses.replace(case.flow, alpha_deg=1.0))
    grid = build_grid(case)
    phis = {}
    for dev in devices:
        s = FlowSolver(case, grid, device=dev)
        t0 = time.time()
        r = s.steady(max_iterations=args.iterations, tolerance=1e-30, check_every=args.iterations)
        wall = time.time() - t0
        cl, cm = s.section_loads()
        CL, _ = s.total_loads(cl, cm)
        bs = s.body_surface()
        n = bs.normal_force()[bs.radius > 0][-1]
        phis[dev] = s.phi.numpy()
        print(f"{dev:8s} {wall:7.2f} s  max|R| {r.residual[-1][1]:.3e}  CL {CL:.10f}  "
              f"body N {n:.10f}  z-transposed {s.z_transposed}")
    ref = phis[devices[0]]
    for dev in devices[1:]:
        d = np.abs(phis[dev] - ref).max() / np.abs(ref).max()
        print(f"max |phi_{dev} - phi_{devices[0]}| / max |phi| = {d:.3e}")
    if args.forced:  # a short forced pitch: the captured step (with its device-side
        from aerowarp.forced import run_forced_motion  # sub-iteration loop) on every device
        out = {}
        for dev in devices:
            s = FlowSolver(case, grid, device=dev)
            s.steady(max_iterations=200, tolerance=1e-30, check_every=200)
            t0 = time.time()
            r = run_forced_motion(s, "pitch", np.radians(0.5), 0.2, cycles=1, steps_per_cycle=16)
            out[dev] = r.cl
            print(f"{dev:8s} forced pitch, 16 steps: {time.time() - t0:7.2f} s, "
                  f"{r.subiterations:.1f} sub-iterations a step")
        for dev in devices[1:]:
            d = np.abs(out[dev] - out[devices[0]]).max() / np.abs(out[devices[0]]).max()
            print(f"forced: max |cl_{dev} - cl_{devices[0]}| / max |cl| = {d:.3e}")


if __name__ == "__main__":
    main()

"""The block-cooperative PCR-Thomas hybrid (aerowarp.kernels.tile_lines) against the flow
solver's GPU line solves, on the sweeps of the paper grid and of ~4.3M points.

Physics: none; every x-, y- and (transposed) z-line of a field solved with stored random
diagonally dominant coefficients, as the x-sweep solves L_xi. Forms, each replayed from
a CUDA graph (20 launches a capture), microseconds a sweep and ns a point:
  Thomas, planned  LinePlan (CUDA: a thread a line, 8 rows read ahead, the large grids' form)
  partition 8      PartitionSolve: a thread a segment of 8 rows, three launches (the
                   paper grid's form since 0.6.0)
  tile G/S/B       tile_lines: G lines a block, S PCR steps, B threads a block
The largest difference from a dense reference of a sample of lines is printed per form.

    python scripts/bench_tile_lines.py [--devices cuda:0] [--small-only]

Cost: a minute or two on a GPU (compilation of each form); minutes on the CPU.
"""
from __future__ import annotations

import argparse

import numpy as np
import warp as wp

from aerowarp.device import available_devices, init_warp
from aerowarp.kernels.tile_lines import launch_tile_hybrid
from aerowarp.kernels.tridiag import (PartitionSolve, line_view, plan_lines, stored_diagonals,
                                      stored_source)
from bench_tridiag import best_time

GRIDS = {"paper 82x50x40": (82, 50, 40), "~4.3M 246x146x120": (246, 146, 120)}
TILE_FORMS = [(8, 3, 64), (8, 2, 64), (4, 3, 32), (16, 3, 128), (8, 4, 128), (16, 2, 64)]
REPEATS = 20


def systems(shape, seed):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, shape)
    c = rng.uniform(-1.0, 1.0, shape)
    b = (np.abs(a) + np.abs(c)) * rng.uniform(1.2, 2.0, shape)
    d = rng.uniform(-1.0, 1.0, shape)
    return a, b, c, d


def reference_error(x, a, b, c, d, axis):
    """Largest |x - dense solve| over a sample of lines, over max |solution|."""
    err, scale = 0.0, 0.0
    mv = [np.moveaxis(q, axis, -1).reshape(-1, q.shape[axis]) for q in (a, b, c, d, x)]
    for line in np.linspace(0, mv[0].shape[0] - 1, 7).astype(int):
        al, bl, cl, dl, xl = (q[line] for q in mv)
        m = np.diag(bl) + np.diag(al[1:], -1) + np.diag(cl[:-1], 1)
        ref = np.linalg.solve(m, dl)
        err, scale = max(err, np.abs(xl - ref).max()), max(scale, np.abs(ref).max())
    return err / scale


def timed(fn, dev, reps):
    fn()
    with wp.ScopedCapture(device=dev) as cap:
        for _ in range(REPEATS):
            fn()
    return best_time(lambda: wp.capture_launch(cap.graph), reps, dev) / REPEATS


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--devices", default=None)
    ap.add_argument("--small-only", action="store_true")
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    init_warp()
    devices = args.devices.split(",") if args.devices else available_devices()
    f64 = wp.float64
    for dev in devices:
        print(f"device {dev}: {wp.get_device(dev).name}; us a sweep (ns a point)")
        for gname, shape in GRIDS.items():
            if args.small_only and gname != "paper 82x50x40":
                continue
            nx, ny, nz = shape
            npts = nx * ny * nz
            # x: axis 0; y: axis 1; z: axis 0 of the transposed field (nz, nx, ny)
            sweeps = [("x", shape, 0), ("y", shape, 1), ("z (T)", (nz, nx, ny), 0)]
            print(f"{gname}: {npts:,} points")
            for sname, fshape, axis in sweeps:
                host = systems(fshape, 7)
                a, b, c, d0 = (wp.array(q, dtype=f64, device=dev) for q in host)
                d = wp.empty_like(d0)
                views = [line_view(q, axis) for q in (a, b, c, d)]
                vshape = views[3].shape
                src_fresh = lambda: wp.copy(d, d0)   # noqa: E731 (each solve in place)
                copy = timed(lambda: wp.copy(d, d0), dev, args.reps)
                forms = []
                plan = plan_lines(fshape, axis, f64, dev)
                pv = [plan.view(v) for v in views]
                sc = wp.empty_like(d)
                src = stored_diagonals(*pv[:3], plan.lane_type)
                forms.append(("Thomas, planned", lambda: plan.launch(
                    src, pv[3], pv[3], plan.view(line_view(sc, axis)), source=stored_source)))
                part = PartitionSolve(vshape, f64, dev, 8)
                psrc = stored_diagonals(*views[:3], part.lane_type)
                forms.append(("partition 8", lambda: part.launch(psrc, views[3], views[3],
                                                                 source=stored_source)))
                for g, s, bd in TILE_FORMS:
                    forms.append((f"tile {g}/{s}/{bd}", lambda g=g, s=s, bd=bd: launch_tile_hybrid(
                        *views, views[3], lines=g, steps=s, block_dim=bd)))
                row = []
                for fname, fn in forms:
                    src_fresh()
                    try:
                        fn()
                    except RuntimeError as exc:   # a tile past the shared memory
                        row.append(f"{fname}: not launched ({str(exc).split(':')[0]})")
                        continue
                    err = reference_error(d.numpy(), *host[:3], d0.numpy(), axis)
                    t = timed(lambda fn=fn: (src_fresh(), fn()), dev, args.reps) - copy
                    row.append(f"{fname} {t * 1e6:7.2f} ({t / npts * 1e9:.3f}) err {err:.0e}")
                print(f" {sname:6s} lines {vshape[0] * vshape[2]:6d} of {vshape[1]:3d}: "
                      f"copy {copy * 1e6:.2f} us")
                for r in row:
                    print("   " + r)


if __name__ == "__main__":
    main()

"""Benchmark of the batched tridiagonal line solves (a benchmark, not a test).

Physics: none; the kernel at the heart of the ADI sweeps, the Thomas algorithm
on every x-, y- or z-line of a 3-D field, with stored random diagonally
dominant coefficients (a, b, c, d read, x written: 40 bytes per unknown in
float64 at the least).

    python scripts/bench_tridiag.py [--dtype float32] [--devices cpu,cuda:0] [--big]

Rows "x", "y", "z": stored diagonals. Rows "x*", "y*", "z*": the ADI-sweep
form, 1 - theta d2/ds2 on a stretched line, diagonals formed in the kernel from
1-D metrics (second_difference_source): only d is read and x written (16 B per
unknown at the least), so its yardstick is one plain copy.

Columns, in ns per unknown (best of the repetitions):
  warp       the kernel as planned for the device (CPU: blocks of up to 512 lines
             per thread, 8 or 16 at a time in a Warp vector; 8 scalar lanes for z;
             CUDA: one thread per line reading 8 rows ahead, z in place)
  warp-1     one thread per line (the plain kernel)
  numpy      NumPy-vectorized Thomas over the same lines (marching index outer,
             all lines in one vector operation), on the host, on the arrays as
             stored (for z-lines that is a strided view, which slows NumPy down)
  yardstick  a plain device copy (wp.copy) of the bytes the solve must move
             (40 B per unknown in float64), the memory-bandwidth bound
  x numpy    numpy / warp;  of copy: yardstick / warp (1 = copy speed)
On CUDA the z row is also given solved on transposed storage ("z-T", see
aerowarp/kernels/tridiag.py) with and without its two transposes of d and x;
kernels are timed replayed from a CUDA graph (launch overhead excluded).

Cost: about 1 minute on the 2-core CPU; seconds on a GPU.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import warp as wp

from aerowarp.device import available_devices, init_warp
from aerowarp.kernels.tridiag import (line_view, plan_lines, second_difference_coefficients,
                                      second_difference_source, stored_diagonals,
                                      transpose_first_to_last, transpose_last_to_first)

GRIDS = {"paper 82x50x40": (82, 50, 40), "4.1M 160^3": (160, 160, 160)}
BIG = {"16.8M 256^3": (256, 256, 256)}


def numpy_thomas(a, b, c, d, axis):
    """Thomas with the marching index outer and all lines in one vector operation.

    ``a``, ``b``, ``c`` are fields like ``d`` or 1-D arrays along ``axis``.
    """
    d = np.moveaxis(d, axis, 0)
    a, b, c = (np.moveaxis(q, axis, 0) if q.ndim == 3 else
               q.reshape((-1,) + (1,) * (d.ndim - 1)) for q in (a, b, c))
    n = d.shape[0]
    cp = np.empty_like(d)
    x = np.empty_like(d)
    r = 1.0 / b[0]
    cp[0] = c[0] * r
    x[0] = d[0] * r
    for m in range(1, n):
        r = 1.0 / (b[m] - a[m] * cp[m - 1])
        cp[m] = c[m] * r
        x[m] = (d[m] - a[m] * x[m - 1]) * r
    for m in range(n - 2, -1, -1):
        x[m] -= cp[m] * x[m + 1]
    return np.moveaxis(x, 0, axis)


def second_difference_1d(coords, theta):
    """The diagonals of 1 - theta d2/ds2 (as second_difference_source forms them)."""
    inv_h = np.r_[0.0, 1.0 / np.diff(coords), 0.0]
    edges = np.r_[coords[0], 0.5 * (coords[1:] + coords[:-1]), coords[-1]]
    tw = theta / np.diff(edges)
    lo, hi = tw * inv_h[:-1], tw * inv_h[1:]
    return -lo, 1.0 + lo + hi, -hi


def stored_solver(a, b, c, d, x, scratch, axis, lanes=None):
    """Plan, views and coefficient struct made once; the returned call only launches."""
    plan = plan_lines(d.shape, axis, d.dtype, d.device, lanes)
    v = [plan.view(line_view(q, axis)) for q in (a, b, c, d, x, scratch)]
    src = stored_diagonals(v[0], v[1], v[2], plan.lane_type)
    return plan, lambda: plan.launch(src, v[3], v[4], v[5])


def best_time(fn, reps, device):
    fn()
    wp.synchronize_device(device)
    best = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        wp.synchronize_device(device)
        best = min(best, time.perf_counter() - t0)
    return best


def device_time(fn, device, reps):
    """Seconds per call of ``fn`` (kernel launches only)."""
    if wp.get_device(device).is_cuda:
        fn()  # compile/load before capture
        with wp.ScopedCapture(device=device) as cap:
            for _ in range(10):
                fn()
        return best_time(lambda: wp.capture_launch(cap.graph), reps, device) / 10
    return best_time(fn, reps, device)


def systems(shape, dtype, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1, 1, shape).astype(dtype)
    c = rng.uniform(-1, 1, shape).astype(dtype)
    b = (4.0 + rng.uniform(0, 1, shape)).astype(dtype)
    d = rng.uniform(-1, 1, shape).astype(dtype)
    return a, b, c, d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dtype", default="float64", choices=("float64", "float32"))
    ap.add_argument("--devices", default=None, help="comma list (default: every device)")
    ap.add_argument("--big", action="store_true", help="add a 16.8M-point grid (GPU)")
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    init_warp()
    np_dtype = np.float64 if args.dtype == "float64" else np.float32
    wdt = wp.float64 if args.dtype == "float64" else wp.float32
    nbytes = np.dtype(np_dtype).itemsize
    devices = args.devices.split(",") if args.devices else available_devices()
    grids = dict(GRIDS, **(BIG if args.big else {}))

    print(f"warp {wp.__version__}, {args.dtype}, ns per unknown (best of {args.reps})")
    for dev in devices:
        d_obj = wp.get_device(dev)
        print(f"\ndevice {dev}: {d_obj.name}")
        print(f"{'grid':16s} {'lines':6s} {'warp':>8s} {'warp-1':>8s} {'numpy':>8s} "
              f"{'yardstick':>9s} {'x numpy':>8s} {'of copy':>8s} {'GB/s':>7s}   warp kernel")
        for gname, shape in grids.items():
            if not d_obj.is_cuda and shape in BIG.values():
                continue
            n = int(np.prod(shape))
            host = systems(shape, np_dtype)
            arrs = [wp.array(q, dtype=wdt, device=dev) for q in host]
            x = wp.zeros(shape, dtype=wdt, device=dev)
            scratch = wp.zeros(shape, dtype=wdt, device=dev)
            src = wp.zeros(shape, dtype=wdt, device=dev)
            t_copy = device_time(lambda: wp.copy(x, src), dev, args.reps)
            yard = t_copy * (5.0 / 2.0) / n * 1e9  # copy moves 2 words per unknown, solve 5
            reps_np = max(1, args.reps // 2) if n > 1e6 else args.reps
            for axis, name in enumerate("xyz"):
                plan, solve = stored_solver(*arrs, x, scratch, axis)
                _, solve1 = stored_solver(*arrs, x, scratch, axis, lanes=1)
                t = device_time(solve, dev, args.reps) / n * 1e9
                if axis == 0:  # the timed kernel's own answer
                    ref = numpy_thomas(*host, axis)
                    err = np.max(np.abs(x.numpy() - ref)) / np.max(np.abs(ref))
                    assert err < (1e-10 if nbytes == 8 else 1e-4), f"solve error {err:.1e}"
                t1 = device_time(solve1, dev, max(1, args.reps // 2)) / n * 1e9
                t_np = best_time(lambda: numpy_thomas(*host, axis), reps_np, "cpu") / n * 1e9
                print(f"{gname:16s} {name:6s} {t:8.3f} {t1:8.3f} {t_np:8.2f} {yard:9.3f} "
                      f"{t_np / t:8.1f} {yard / t:8.2f} {5 * nbytes / t:7.1f}   {plan.describe()}")
                # the ADI-sweep form: diagonals formed from 1-D metrics, d in and x out only
                coords = np.cumsum(np.r_[0.0, 0.02 * 1.1 ** np.arange(shape[axis] - 1)])
                a1, b1, c1 = second_difference_1d(coords, 0.01)
                fly = []
                for lanes in (None, 1):
                    p = plan_lines(shape, axis, wdt, dev, lanes)
                    src = second_difference_coefficients(coords, 0.01, p.lane_type, dev)
                    views = [p.view(line_view(q, axis)) for q in (arrs[3], x, scratch)]
                    fly.append(device_time(lambda p=p, src=src, views=views: p.launch(
                        src, *views, source=second_difference_source), dev, args.reps) / n * 1e9)
                if axis == 0:
                    ref = numpy_thomas(a1, b1, c1, host[3], axis)
                    err = np.max(np.abs(x.numpy() - ref)) / np.max(np.abs(ref))
                    assert err < (1e-10 if nbytes == 8 else 1e-4), f"solve error {err:.1e}"
                t_np = best_time(lambda: numpy_thomas(a1, b1, c1, host[3], axis), reps_np, "cpu") / n * 1e9
                yard2 = t_copy / n * 1e9  # d in, x out: one copy
                print(f"{gname:16s} {name + '*':6s} {fly[0]:8.3f} {fly[1]:8.3f} {t_np:8.2f} {yard2:9.3f} "
                      f"{t_np / fly[0]:8.1f} {yard2 / fly[0]:8.2f} {2 * nbytes / fly[0]:7.1f}   "
                      "coefficients on the fly")
            if d_obj.is_cuda:
                tshape = (shape[2], shape[0], shape[1])
                tarrs = [wp.zeros(tshape, dtype=wdt, device=dev) for _ in range(6)]
                for s_, t_ in zip(arrs, tarrs):
                    transpose_last_to_first(s_, t_)
                ta, tb, tc, td, tx, ts = tarrs
                _, solve_t = stored_solver(ta, tb, tc, td, tx, ts, 0)
                t_solve = device_time(solve_t, dev, args.reps) / n * 1e9

                def with_transposes():
                    transpose_last_to_first(arrs[3], td)
                    solve_t()
                    transpose_first_to_last(tx, x)

                t_all = device_time(with_transposes, dev, args.reps) / n * 1e9
                print(f"{gname:16s} {'z-T':6s} {t_solve:8.3f} {'':8s} {'':8s} {yard:9.3f} "
                      f"{'':8s} {yard / t_solve:8.2f} {5 * nbytes / t_solve:7.1f}   solve only")
                print(f"{gname:16s} {'z-T+tr':6s} {t_all:8.3f} {'':8s} {'':8s} {yard:9.3f} "
                      f"{'':8s} {yard / t_all:8.2f} {'':7s}   with both transposes")


if __name__ == "__main__":
    main()

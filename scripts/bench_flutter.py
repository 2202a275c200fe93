"""Wall time of one flutter point: a whole `aerowarp flutter` search at one Mach number.

Physics: the AGARD 445.6 weakened wing (cases/agard445_6/mach_0954.toml, M 0.954, the
experiment's density, four modes, half span on 82 x 62 x 40): the steady flow, then a
coupled response (1221 steps, automatic sub-iterations) at each speed index of the
bracket and ``--refine`` secant refinements, the flutter speed index interpolated at
zero damping of the flutter branch (aerowarp.flutter.flutter_sweep).

    python scripts/bench_flutter.py [--workers 1,2] [--device cpu] [--batch 1]
                                    [--values 0.245:0.367:5] [--refine 2]
                                    [--first-guess quadratic,"old level"]
                                    [--case cases/agard445_6/mach_0954.toml]

Prints, for each worker count (local Dask processes; 1: serially in this process), the
wall time of the whole search, the number of responses, the time of one response and
the flutter point, so serial and parallel runs on the same machine sit side by side
(their flutter points must agree to the digit: the same responses). Nothing is kept
between runs (each starts in a new folder).
Cost: on the 2-core CPU about 9.5 minutes serially and 7 with two workers (0.4.1; 0.5.2
took 18 minutes with two workers on a slower day); on an H100 23 s serially, 14 s with
--batch 8 (0.5.2).
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def values_of(text: str):
    a, b, n = text.split(":")
    return list(np.linspace(float(a), float(b), int(n)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default=str(ROOT / "cases" / "agard445_6" / "mach_0954.toml"))
    ap.add_argument("--variable", default="speed_index")
    ap.add_argument("--values", default="0.245:0.367:5")
    ap.add_argument("--refine", type=int, default=2)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--batch", default="1", help="responses a worker marches together "
                    "(on a GPU side by side on streams), e.g. 1,8: every worker count with "
                    "every batch size")
    ap.add_argument("--partition", default=None, help="FlowSolver.PARTITION_AXES in this "
                    "process (one worker): axes ('', 'xyz', ...) or 'auto' (the default rule)")
    ap.add_argument("--first-guess", default=None, help="the case's time.first_guess, "
                    "comma-separated to run each ('quadratic,old level': the default of 0.6.1 "
                    "beside 0.6.0's)")
    args = ap.parse_args(argv)

    import os

    import warp as wp

    from aerowarp.case import load_case
    from aerowarp.device import init_warp
    from aerowarp.flutter import flutter_sweep
    init_warp()
    if args.partition is not None:
        from aerowarp.solver import FlowSolver
        FlowSolver.PARTITION_AXES = None if args.partition == "auto" else args.partition
    import dataclasses
    base = load_case(args.case)
    guesses = args.first_guess.split(",") if args.first_guess else [base.time.first_guess]
    values = values_of(args.values)
    dev = wp.get_device(args.device)
    print(f"aerowarp flutter point: {Path(args.case).name}, {args.variable} "
          f"{values[0]:g} .. {values[-1]:g} ({len(values)} values), {args.refine} refinements; "
          f"device {args.device} ({dev.name}), {os.cpu_count()}-core host")
    rows = []
    for guess, jobs, batch in ((g, int(w), int(b)) for g in guesses
                               for w in args.workers.split(",") for b in args.batch.split(",")):
        case = dataclasses.replace(base, time=dataclasses.replace(base.time,
                                                                  first_guess=guess))
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            r = flutter_sweep(case, args.variable, values, jobs=jobs, refine=args.refine,
                              device=args.device, out_dir=out, resume=False,
                              log=lambda *a: None, batch=batch)
            wall = time.perf_counter() - t0
        fp = r.flutter[0]
        each = [p.get("wall_seconds", float("nan")) for p in r.points]
        rows.append((guess, jobs, batch, wall, len(r.points), float(np.median(each)),
                     fp.value, fp.frequency))
        print(f"  first guess {guess}, {jobs} worker(s), batch {batch}: {wall:7.1f} s, "
              f"{len(r.points)} "
              f"responses (median {np.median(each):.1f} s each), {args.variable} at "
              f"flutter {fp.value if fp.value is not None else float('nan'):.5f}, k_f "
              f"{fp.frequency if fp.frequency is not None else float('nan'):.4f}",
              flush=True)
    print()
    print("| first guess | workers | batch | wall (s) | responses | one response or batch "
          "(s, median) | flutter point | k_f |")
    print("|---|---|---|---|---|---|---|---|")
    for guess, jobs, batch, wall, n, each, v, k in rows:
        print(f"| {guess} | {jobs} | {batch} | {wall:.1f} | {n} | {each:.1f} | "
              f"{'none' if v is None else f'{v:.5f}'} | {'n/a' if k is None else f'{k:.4f}'} |")
    for row in rows[1:]:
        print(f"speed-up of {row[0]}, {row[1]} worker(s), batch {row[2]} over {rows[0][0]}, "
              f"{rows[0][1]} worker(s), batch {rows[0][2]}: {rows[0][3] / row[3]:.2f}")


if __name__ == "__main__":
    main()

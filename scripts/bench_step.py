"""Benchmark of one flow-solver iteration (a time step with no extra sub-iteration).

Physics: the 3-D TSP AF iteration of aerowarp.solver on the paper's rectangular
wing (aspect ratio 5, 6 % parabolic arc, M = 0.875, ames coefficients) on the
paper's 82 x 50 x 40 grid (cases/rectangular_wing_ar5.toml) and on a ~4M-point
refinement of it, started from a partly converged steady state so the
transonic switch is live.

    python scripts/bench_step.py [--devices cpu,cuda:0] [--small-only] [--huge]
    python scripts/bench_step.py --aeroelastic [--devices ...]
    python scripts/bench_step.py --batch 1,8,32 [--devices ...]

On the CPU the lane march (aerowarp/kernels/march.py) is timed beside the point kernels;
on a GPU "thomas lines" (0.5.2's form: L_xi stored by the residual pass, rows read ahead
in chunks of 8, the residual uncapped; the baseline) beside "auto partition" (the
default: partitioned sweeps where fewer than 8192 lines, the residual pass capped at 80
registers), register caps of 64 to 96, L_xi formed from phi in the x-sweep,
unchunked lines and chunks of 4 and 16, z-lines in place, the y/z rows formed ahead,
parallel cyclic reduction, the partition method (a thread a segment of 4, 8 or 16
rows), float32 lines and the residual march with one or two k-lanes a thread
(``--forms`` picks some).
``--batch``: coupled steps of B members marched together (a stream a member on a GPU),
us per case-step and per case-iteration.

Prints ns per grid point per iteration, split by kernel (FlowSolver.iteration_launches,
the list iterate() runs, each timed inside a graph of its own: no launch cost), for each
device; also the whole iteration replayed from a
captured graph (a CUDA graph, or Warp's CPU graph: no Python launch cost). Baseline in
the same run: a plain device copy of one field (the memory-bandwidth floor of touching
every point once); then the iteration's launches counted, and one launch of a one-thread
kernel and one field's copy each timed inside a graph (the per-launch latency and the
bandwidth yardstick without the host's launch: their sum over the launches is what the
iteration's shape costs before any arithmetic).
Cost: about two minutes on the 2-core CPU.

``--aeroelastic``: a coupled time step (aerowarp.aeroelastic: predicted q, q' to the
device, the flow step with its generalized-force reduction kernels, n numbers back,
the linear-acceleration correction) against the flow step alone (the same captured
graph without the force kernels and host traffic), both with a fixed count of
sub-iterations, full span, five plate modes. Budget: 1.1x. About a minute on the CPU.
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

import warp as wp

from aerowarp.case import parse_case
from aerowarp.device import available_devices, init_warp
from aerowarp.grid import build_grid
from aerowarp.kernels import timestep as KT
from aerowarp.solver import FlowSolver
from bench_tridiag import best_time  # the same timing rule in both benchmarks

ROOT = Path(__file__).resolve().parents[1]


def case_text(refine: float, max_stretch: float | None = None) -> str:
    text = (ROOT / "cases" / "rectangular_wing_ar5.toml").read_text()
    if max_stretch is not None:
        text = text.replace("[grid]", f"[grid]\nmax_stretch = {max_stretch}")
    if refine == 1.0:
        return text
    def scale(key, f, cast):
        nonlocal text
        m = re.search(rf"^{key} = (.*)$", text, re.M)
        text = text.replace(m.group(0), f"{key} = {cast(float(m.group(1)) * f)}")
    scale("points_on_chord", refine, lambda v: int(round(v)))
    scale("points_on_semispan", refine, lambda v: int(round(v)))
    scale("edge_spacing", 1 / refine, float)
    scale("plane_spacing", 1 / refine, float)
    scale("tip_spacing", 1 / refine, float)
    return text


BODY = """
[body]
kind = "ogive_cylinder"
length = 6.0
radius = 0.25
nose_length = 1.5
x_nose = -2.5
"""


def wing_body_text() -> str:
    """The paper case's wing on a cylinder (radius 0.25 c): panels from the body side."""
    text = case_text(1.0).replace("semispan = 2.5", "semispan = 2.25\nroot_y = 0.25")
    return (text.replace("tip_spacing = 0.15", "tip_spacing = 0.06")
            .replace("points_on_semispan = 14", "points_on_semispan = 22") + BODY)


def kernels_of(s: FlowSolver):
    """The launches of one iteration: FlowSolver's own list (the same arrays, the same order)."""
    return s.iteration_launches


def in_graph_times(s: FlowSolver, reps: int):
    """Seconds of each launch of an iteration as it runs inside a graph: each captured
    REPEATS times on its own and replayed (a single timed launch on a GPU is mostly the
    host's launch and wait, tens of us, which a graph does not pay). The state is put
    back after each (repeated updates would drift it)."""
    dev = s.device
    repeats = 20 if wp.get_device(dev).is_cuda else 1
    saved = s.save_state()
    rhs = wp.clone(s.rhs)
    out = []
    for name, fn in kernels_of(s):
        fn()
        with wp.ScopedCapture(device=dev) as cap:
            for _ in range(repeats):
                fn()
        out.append((name, best_time(lambda: wp.capture_launch(cap.graph), reps, dev) / repeats))
        s.load_state(saved)
        wp.copy(s.rhs, rhs)
    return out


def launch_floor(s: FlowSolver, reps: int, repeats: int = 20) -> dict:
    """What an iteration's structure costs before any arithmetic: its launches counted
    (kernels and device copies of one iterate()), the seconds of one launch of a one-thread
    kernel and of one field's copy, each replayed ``repeats`` times from a graph (the
    per-node latency and the in-graph bandwidth yardstick)."""
    dev = s.device
    count = [0]
    originals = wp.launch, wp.launch_tiled, wp.copy

    def counted(f):
        def call(*a, **k):
            count[0] += 1
            return f(*a, **k)
        return call
    saved = s.save_state()
    wp.launch, wp.launch_tiled, wp.copy = (counted(f) for f in originals)
    try:
        for _, fn in kernels_of(s):
            fn()
    finally:
        wp.launch, wp.launch_tiled, wp.copy = originals
    s.load_state(saved)
    flag = wp.zeros(1, dtype=wp.int32, device=dev)

    def graph_time(fn):
        fn()
        with wp.ScopedCapture(device=dev) as cap:
            for _ in range(repeats):
                fn()
        return best_time(lambda: wp.capture_launch(cap.graph), reps, dev) / repeats
    empty = graph_time(lambda: wp.launch(KT.set_flag_kernel, dim=1, inputs=[flag, 1], device=dev))
    copy = graph_time(lambda: wp.copy(s.scratch, s.rhs))
    return dict(launches=count[0], empty=empty, copy=copy)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--devices", default=None)
    ap.add_argument("--small-only", action="store_true")
    ap.add_argument("--huge", action="store_true", help="add a ~16.8M-point grid (386 x 236 x "
                    "184; a GPU's, hours on the CPU)")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--aeroelastic", action="store_true", help="only the coupled step against "
                    "the flow step (budget 1.1x)")
    ap.add_argument("--body", action="store_true", help="only the wing-body against the same "
                    "grid without the body (the 1.3x budget of the fuselage issue)")
    ap.add_argument("--batch", default=None, help="only coupled steps of batches of these "
                    "sizes marched together (e.g. 1,8,32): us per case-step and per "
                    "case-iteration")
    ap.add_argument("--forms", default=None, help="only these forms, comma-separated (e.g. "
                    "'thomas lines,lane march 1'; the first is the baseline)")
    ap.add_argument("--lane-march", type=int, default=None, help="lanes a thread of the "
                    "residual march for --batch and --aeroelastic (1 on a GPU: a thread an "
                    "x-line; default: FlowSolver.LANE_MARCH)")
    ap.add_argument("--partition", default=None, help="FlowSolver.PARTITION_AXES for --batch "
                    "and --aeroelastic: axes ('', 'xyz', ...) or 'auto' (the default rule)")
    ap.add_argument("--residual-registers", type=int, default=None, help="FlowSolver."
                    "RESIDUAL_MAX_REGISTERS for --batch and --aeroelastic (a register cap of "
                    "the fused residual pass on CUDA)")
    ap.add_argument("--ncu-target", action="store_true", help="only a profiler's target: the "
                    "~4.3M grid's solver, 20 steady iterations then 2 more, launched one by "
                    "one (no graphs), on the first device given")
    args = ap.parse_args()
    if args.ncu_target:
        return ncu_target(args.devices.split(",")[0] if args.devices else "cuda:0")
    if args.lane_march is not None and (args.batch or args.aeroelastic):
        FlowSolver.LANE_MARCH = args.lane_march   # (the kernel table has its own forms)
    if args.partition is not None:
        FlowSolver.PARTITION_AXES = None if args.partition == "auto" else args.partition
    if args.residual_registers is not None:
        FlowSolver.RESIDUAL_MAX_REGISTERS = args.residual_registers
    init_warp()
    devices = args.devices.split(",") if args.devices else available_devices()
    # ~4M: the paper case refined 3x near the wing with gentler stretching (1.06)
    grids = [("paper 82x50x40", 1.0, None)] + ([] if args.small_only else
                                                [("~4.3M points", 3.0, 1.06)])
    if args.huge:   # ~16.8M: 5x the paper case near the wing, stretching 1.04
        grids.append(("~16.8M points", 5.0, 1.04))
    print(f"warp {wp.__version__}, float64, ns per grid point per iteration (best of {args.reps})")
    if args.body:
        return body_cost(devices, args.reps)
    if args.aeroelastic:
        return aeroelastic_cost(devices, args.reps)
    if args.batch:
        return batch_cost(devices, [int(b) for b in args.batch.split(",")], args.reps,
                          partition_given=args.partition is not None)
    for dev in devices:
        print(f"\ndevice {dev}: {wp.get_device(dev).name}")
        # the CPU's lane march (kernels/march.py) beside its baseline, the point kernels
        # and on a GPU the Thomas lines (a thread a line) beside parallel cyclic reduction
        forms = ([("point kernels", dict(lane_march=False)), ("lane march", dict(lane_march=True))]
                 if not wp.get_device(dev).is_cuda else
                 [("thomas lines", dict(pcr_axes="", partition_axes="",
                                        residual_max_registers=0)),
                  ("auto partition", dict()),   # the default: partitioned where lines are few
                  ("pcr x", dict(pcr_axes="x", partition_axes="")),
                  ("pcr xyz", dict(pcr_axes="xyz", partition_axes="")),
                  ("float32 lines", dict(pcr_axes="", partition_axes="",
                                         line_precision="float32")),
                  ("pcr xyz float32", dict(pcr_axes="xyz", line_precision="float32")),
                  # the residual march with a thread an x-line (every face once) or two,
                  # or a segment of its rows (the lines as by default)
                  ("lane march 1", dict(lane_march=1, partition_axes="", march_rows=0)),
                  ("lane march 2", dict(lane_march=2, partition_axes="", march_rows=0)),
                  ("march rows 8", dict(lane_march=1, march_rows=8)),
                  ("march rows 16", dict(lane_march=1, march_rows=16)),
                  ("march rows 32", dict(lane_march=1, march_rows=32)),
                  ("march rows 16 lanes 2", dict(lane_march=2, march_rows=16)),
                  ("march rows 16 lanes 4", dict(lane_march=4, march_rows=16)),
                  ("march rows 8 lanes 4", dict(lane_march=4, march_rows=8)),
                  ("march rows 32 lanes 2", dict(lane_march=2, march_rows=32)),
                  ("march rows 16 cap 128", dict(lane_march=1, march_rows=16,
                                                 march_max_registers=128)),
                  # the line solves' rows read ahead of the recurrence (default
                  # LinePlan.GPU_CHUNK), none or others; z-lines in place (no transposes)
                  ("x on the fly", dict(x_diagonals="on the fly", partition_axes="")),
                  ("unchunked lines", dict(line_chunk=0, partition_axes="")),
                  ("chunk 4", dict(line_chunk=4, partition_axes="")),
                  ("chunk 16", dict(line_chunk=16, partition_axes="")),
                  ("z in place", dict(z_transposed=False, partition_axes="")),
                  # y/z rows formed with each chunk's loads; lines by the partition method
                  # (a thread a segment of 8, 4 or 16 rows)
                  ("form ahead", dict(line_form_ahead=True, partition_axes="")),
                  ("partition xyz", dict(partition_axes="xyz")),
                  ("partition xyz 4", dict(partition_axes="xyz", partition_rows=4)),
                  ("partition xyz 16", dict(partition_axes="xyz", partition_rows=16)),
                  ("partition xyz 6", dict(partition_axes="xyz", partition_rows=6)),
                  ("partition xyz 12", dict(partition_axes="xyz", partition_rows=12)),
                  # z-lines partitioned in place: no transposes (a warp's threads read
                  # neighbouring segments of its lines)
                  ("partition xyz z in place", dict(partition_axes="xyz", z_transposed=False)),
                  ("partition x", dict(partition_axes="x")),
                  ("partition yz", dict(partition_axes="yz")),
                  ("partition x + ahead", dict(partition_axes="x", line_form_ahead=True)),
                  # the fused residual pass with its registers capped (occupancy)
                  ("residual regs 64", dict(residual_max_registers=64)),
                  ("residual regs 80", dict(residual_max_registers=80)),
                  ("residual regs 96", dict(residual_max_registers=96)),
                  ("residual uncapped", dict(residual_max_registers=0))])
        if args.forms:
            wanted = [f.strip() for f in args.forms.split(",")]
            unknown = set(wanted) - {f for f, _ in forms}
            if unknown:
                raise SystemExit(f"--forms: unknown {sorted(unknown)}; "
                                 f"known: {[f for f, _ in forms]}")
            forms = sorted((f for f in forms if f[0] in wanted), key=lambda f: wanted.index(f[0]))
        for gname, refine, stretch in grids:
            case = parse_case(case_text(refine, stretch), "bench.toml")
            grid = build_grid(case)
            n = grid.size
            print(f"{gname}: grid {grid.shape[0]} x {grid.shape[1]} x {grid.shape[2]} = {n:,} points")
            replay = {}
            for form, kw in forms:
                s = FlowSolver(case, grid, device=dev, **kw)
                s.steady(max_iterations=60, tolerance=1e-30, check_every=60)
                rows = [(name, t / n * 1e9) for name, t in in_graph_times(s, args.reps)]
                total = sum(t for _, t in rows)
                whole = best_time(s.iterate, args.reps, dev) / n * 1e9
                copy = best_time(lambda: wp.copy(s.scratch, s.rhs), args.reps, dev) / n * 1e9
                print(f" {form}" + (f" ({s.lane_width} k-lanes a thread)" if s.lane_width else ""))
                for name, t in rows:
                    print(f"  {name:22s} {t:9.3f}  {100 * t / total:5.1f} %")
                print(f"  {'sum of kernels':22s} {total:9.3f}")
                print(f"  {'iterate()':22s} {whole:9.3f}   (Python launches included)")
                # the same iteration replayed from a captured graph (CUDA graph, or Warp's
                # CPU graph)
                with wp.ScopedCapture(device=dev) as cap:
                    s.iterate()
                graph = best_time(lambda: wp.capture_launch(cap.graph), args.reps, dev) / n * 1e9
                replay[form] = graph
                print(f"  {'graph replay':22s} {graph:9.3f}   ({graph * n * 1e-3:.1f} us per "
                      f"iteration, {graph / copy:.0f} field copies)")
                print(f"  {'copy baseline':22s} {copy:9.3f}   (one field, wp.copy)")
                floor = launch_floor(s, args.reps)
                print(f"  {'launches':22s} {floor['launches']:9d}   (kernels and copies of an "
                      f"iteration)")
                print(f"  {'launch in a graph':22s} {floor['empty'] * 1e6:9.2f}   us (a one-thread "
                      f"kernel; x {floor['launches']}: {floor['empty'] * floor['launches'] * 1e6:.1f}"
                      f" us)")
                print(f"  {'copy in a graph':22s} {floor['copy'] / n * 1e9:9.3f}   ns/point "
                      f"({floor['copy'] * 1e6:.2f} us a field; the iteration: "
                      f"{graph * 1e-9 * n / floor['copy']:.1f} of them)")
            base = next(iter(replay))
            for form, t in list(replay.items())[1:]:
                print(f" graph replay: {base} {replay[base]:.3f}, {form} {t:.3f} ns/point: "
                      f"{replay[base] / t:.2f} times faster")


def ncu_target(dev):
    """What a profiler (ncu -k ... --launch-skip 120) looks at: iterations of the ~4.3M
    grid launched kernel by kernel."""
    init_warp()
    case = parse_case(case_text(3.0, 1.06), "bench.toml")
    s = FlowSolver(case, build_grid(case), device=dev, graphs=False)
    s.steady(max_iterations=20, tolerance=1e-30, check_every=20)
    for _ in range(2):
        s.iterate()
    wp.synchronize_device(dev)
    print(f"ncu target: {s.shape} on {dev}, launches of an iteration: "
          f"{[n for n, _ in s.iteration_launches]}")


def body_cost(devices, reps):
    """iterate() on the wing-body grid with the body, and on the same grid without it."""
    import dataclasses
    case = parse_case(wing_body_text(), "wing_body_bench.toml")
    grid = build_grid(case)
    bare = dataclasses.replace(case, body=None)  # same grid and wing, no fuselage
    for dev in devices:
        print(f"\ndevice {dev}: {wp.get_device(dev).name}")
        print(f"wing on a cylinder: grid {grid.shape[0]} x {grid.shape[1]} x {grid.shape[2]} = "
              f"{grid.size:,} points")
        times = {}
        for name, c in (("without body", bare), ("with body", case)):
            s = FlowSolver(c, grid, device=dev)
            s.steady(max_iterations=60, tolerance=1e-30, check_every=60)
            times[name] = best_time(s.iterate, reps, dev) / grid.size * 1e9
            if s.body_points is not None:
                print(f"  body points {s.body_points.counts}")
                rows = [(n, best_time(fn, reps, dev) / grid.size * 1e9) for n, fn in kernels_of(s)]
                for n, t in rows:
                    print(f"    {n:14s} {t:9.3f}")
        for name, t in times.items():
            print(f"  iterate() {name:13s} {t:9.3f}")
        print(f"  ratio with / without  {times['with body'] / times['without body']:.3f}  "
              "(budget 1.3)")


PLATE = """
[wing]
chord_length = 0.5
[structure]
source = "plate"
symmetry = "symmetric"
n_modes = 5
[structure.plate]
youngs_modulus = 7.0e10
density = 2700.0
thickness = 0.01
n_chord = 4
n_span = 8
"""


def aeroelastic_cost(devices, reps, subiterations: int = 12):
    """ns per point of a coupled step against the flow step, the same sub-iterations: the
    structure stepped on the device (the whole coupled step one graph, the host looking
    in every CHUNK steps, as march() runs it; and step() one at a time, a look each
    step) and by the NumPy integrator between two flow steps (the baseline, 0.3.0's
    step)."""
    import warnings

    import numpy as np

    from aerowarp.aeroelastic import CHUNK, FarFieldTooCoarseWarning, from_case
    warnings.simplefilter("ignore", FarFieldTooCoarseWarning)   # a timing, not a result
    text = case_text(1.0).replace("[flow]", "[flow]\nvelocity = 250.0\ndensity = 0.4")
    text = text.replace('span = "half"', 'span = "full"') + PLATE
    case = parse_case(text, "bench_aeroelastic.toml")
    grid = build_grid(case)
    n = grid.size
    for dev in devices:
        print(f"\ndevice {dev}: {wp.get_device(dev).name}")
        print(f"paper grid, full span: {grid.shape[0]} x {grid.shape[1]} x {grid.shape[2]} = "
              f"{n:,} points, 5 plate modes, {subiterations} sub-iterations a step")
        coupled = {}
        for on_device in (True, False):
            flow = FlowSolver(case, grid, device=dev)
            flow.steady(max_iterations=60, tolerance=1e-30, check_every=60)
            ae, cs, _ = from_case(case, flow, structure_on_device=on_device)
            flow.set_time_step(ae.dt, subiterations=subiterations)
            coupled[on_device] = ae
        # the flow step alone: the same solver with the same shapes, no force hooks
        base = FlowSolver(case, grid, device=dev)
        base.steady(max_iterations=60, tolerance=1e-30, check_every=60)
        base.set_motion_shapes(np.asarray(flow.shape_h.numpy()), np.asarray(flow.shape_hx.numpy()))
        base.set_time_step(ae.dt, subiterations=subiterations)
        dev_ae, host_ae = coupled[True], coupled[False]

        def chunk():
            dev_ae.launch_chunk(CHUNK)
            dev_ae.finish_chunk(CHUNK)
        for _ in range(3):      # warm-up: launch, capture, replay
            base.step()
            host_ae.step()
            dev_ae.step()
        t_flow = best_time(base.step, reps, dev) / n * 1e9
        rows = [("coupled step, structure on the device, march (a look each "
                 f"{CHUNK} steps)", best_time(chunk, reps, dev) / n * 1e9 / CHUNK),
                ("coupled step, structure on the device, step() (a look each step)",
                 best_time(dev_ae.step, reps, dev) / n * 1e9),
                ("coupled step, NumPy structure between flow steps (baseline)",
                 best_time(host_ae.step, reps, dev) / n * 1e9)]
        print(f"  {'flow step (graph)':70s} {t_flow:9.3f} ns/point")
        for name, t in rows:
            print(f"  {name:70s} {t:9.3f} ns/point   ratio {t / t_flow:.3f} (budget 1.1)")


def batch_cost(devices, sizes, reps, subiterations: int = 12, steps: int = 5,
               partition_given: bool = False):
    """Coupled steps of B independent members marched together (aerowarp.aeroelastic.
    march_together: on CUDA a stream a member, every member's step queued before any is
    waited for), the paper grid full span with five plate modes, a fixed count of
    sub-iterations; each member a different speed."""
    import time
    import warnings

    from aerowarp.aeroelastic import (AeroelasticHistory, FarFieldTooCoarseWarning, from_case,
                                      march_together)
    from aerowarp.flutter import BATCH_PARTITION_AXES
    warnings.simplefilter("ignore", FarFieldTooCoarseWarning)   # a timing, not a result
    base = case_text(1.0).replace('span = "half"', 'span = "full"') + PLATE
    grid = build_grid(parse_case(base.replace("[flow]", "[flow]\nvelocity = 250.0\n"
                                              "density = 0.4"), "bench_batch.toml"))
    n = grid.size
    for dev in devices:
        print(f"\ndevice {dev}: {wp.get_device(dev).name}")
        print(f"paper grid, full span: {grid.shape[0]} x {grid.shape[1]} x {grid.shape[2]} = "
              f"{n:,} points, 5 plate modes, {subiterations} sub-iterations a step, "
              f"{steps} steps timed (best of {reps})")
        print(f"  {'batch':>5s} {'ms a batch step':>16s} {'us a case-step':>15s} "
              f"{'us a case-iteration':>20s} {'ns a point-iteration':>21s}")
        first = None
        for b in sizes:
            members, hist = [], []
            for m in range(b):
                text = base.replace("[flow]", f"[flow]\nvelocity = {240.0 + m:.1f}\n"
                                    "density = 0.4")
                case = parse_case(text, f"bench_batch_{m}.toml")
                # a batch's members as aerowarp.flutter builds them (no partitioned
                # sweeps), a batch of 1 as a lone solver; --partition: both given
                part = (FlowSolver.PARTITION_AXES if partition_given or b == 1
                        else BATCH_PARTITION_AXES)
                flow = FlowSolver(case, grid, device=dev, partition_axes=part)
                flow.steady(max_iterations=60, tolerance=1e-30, check_every=60)
                ae, _, _ = from_case(case, flow)
                flow.set_time_step(ae.dt, subiterations=subiterations)
                members.append(ae)
                hist.append(AeroelasticHistory.empty(steps * (reps + 2) + 2, ae.n))
            streams = ([wp.Stream(dev) for _ in range(b)] if wp.get_device(dev).is_cuda
                       else None)
            march_together(members, [2] * b, hist, streams)   # warm-up: launch, capture
            best = float("inf")
            for _ in range(reps):
                wp.synchronize_device(dev)
                t0 = time.perf_counter()
                march_together(members, [steps] * b, hist, streams)
                wp.synchronize_device(dev)
                best = min(best, (time.perf_counter() - t0) / steps)
            per_case = best / b
            first = first or per_case
            print(f"  {b:5d} {best * 1e3:16.3f} {per_case * 1e6:15.1f} "
                  f"{per_case / subiterations * 1e6:20.2f} "
                  f"{per_case / subiterations / n * 1e9:21.4f}   "
                  f"({first / per_case:.1f}x the batch of {sizes[0]} a case)")
            del members, hist


if __name__ == "__main__":
    main()

"""The ``aerowarp`` command."""
from __future__ import annotations

import argparse
import platform
import sys
from pathlib import Path

from . import __version__


def _device_option(parser):
    parser.add_argument("--device", default="cpu", metavar="auto|cpu|cuda[:n]",
                        help="Warp device for the kernels (default: cpu)")


def cmd_info(args) -> int:
    import matplotlib
    import numpy
    import scipy
    import warp as wp

    from .device import available_devices, resolve_device

    device = resolve_device(args.device)
    print(f"aerowarp   {__version__}")
    print(f"python     {platform.python_version()} ({sys.executable})")
    print(f"warp       {wp.__version__}")
    print(f"numpy      {numpy.__version__}")
    print(f"scipy      {scipy.__version__}")
    print(f"matplotlib {matplotlib.__version__}")
    print("devices:")
    for alias in available_devices():
        d = wp.get_device(alias)
        extra = ""
        if d.is_cuda:
            extra = f"  sm_{d.arch}  {d.total_memory / 2**30:.1f} GiB"
        print(f"  {alias:8s} {d.name}{extra}")
    print(f"selected   {device}  (--device {args.device})")
    print(f"kernel cache {wp.config.kernel_cache_dir}")
    for alias in available_devices():
        done, total = kernels_compiled(alias)
        print(f"  {alias}: {done} of {total} kernel modules of this release compiled"
              + ("" if done == total else " (the first run compiles the rest, seconds to a "
                 "minute or two)"))
    return 0


KERNEL_MODULES = ("body", "cut", "farfield", "loads", "modal", "motion", "residual", "sweeps",
                  "timestep")


def kernels_compiled(alias: str) -> tuple:
    """(compiled, total) of aerowarp's fixed kernel modules in Warp's cache for a device
    (the line-solve and lane kernels, made per shape and width, are compiled on first
    use and not counted)."""
    import importlib
    import os

    import warp as wp
    d = wp.get_device(alias)
    block_dim = 1 if d.is_cpu else 256      # Warp's default: a module hash per block size
    done = 0
    for name in KERNEL_MODULES:
        importlib.import_module(f"aerowarp.kernels.{name}")
        m = wp.get_module(f"aerowarp.kernels.{name}")
        folder = os.path.join(wp.config.kernel_cache_dir,
                              m.get_module_identifier(block_dim=block_dim))
        files = os.listdir(folder) if os.path.isdir(folder) else []
        want = (lambda f: f.endswith(".o")) if d.is_cpu else \
            (lambda f: f".sm{d.arch}" in f and f.endswith((".cubin", ".ptx")))
        done += any(want(f) for f in files)
    return done, len(KERNEL_MODULES)


def cmd_grid(args) -> int:
    from .case import load_case
    from .device import resolve_device
    from .grid import build_grid
    from .plots import plot_grid

    resolve_device(args.device)  # refuse a bad --device before any work
    case = load_case(args.case)
    grid = build_grid(case)
    print(f"case {case.case.name} ({args.case})")
    print(grid.report())
    out = Path(args.out) if args.out else Path(case.output.directory) / f"{case.case.name}_grid.png"
    plot_grid(grid, out, title=case.case.name)
    print(f"wrote {out}")
    return 0


def cmd_run(args) -> int:
    from .case import is_aeroelastic, load_case
    from .device import resolve_device
    from .run import restart_case, run_case

    device = resolve_device(args.device)
    if args.restart:
        if args.case:
            raise SystemExit("aerowarp run: give a CASE or --restart DIR, not both")
        case, ck = restart_case(args.restart)
        case = _with_vtk(case, args.vtk)
        out = Path(args.restart)
        summary = run_case(case, out, device=device, progress=not args.quiet, restart=ck)
    else:
        if not args.case:
            raise SystemExit("aerowarp run: give a CASE file (or --restart DIR)")
        case = _with_vtk(load_case(args.case), args.vtk)
        out = Path(args.out) if args.out else Path(case.output.directory) / case.case.name
        if case.structure.source != "none" and case.motion.kind == "none" and \
                not is_aeroelastic(case):
            print(f"case {case.case.name}: a [structure] but no free stream in [flow]: the "
                  "steady flow only (give dynamic_pressure and speed_of_sound, altitude, "
                  "velocity and density, or speed_index for a coupled response; or sweep one "
                  "with `aerowarp flutter`)")
        summary = run_case(case, out, device=device, progress=not args.quiet)
    _print_run(case, summary, out, device)
    return 0


def _with_vtk(case, vtk: bool):
    if not vtk:
        return case
    import dataclasses
    return dataclasses.replace(case, output=dataclasses.replace(case.output, vtk=True))


def _print_run(case, summary, out, device) -> None:
    st = summary.get("steady")
    if st is None:
        st = {"iterations": 0, "converged": True, "final_residual": 0.0, "CL": None}
    def fmt(v):  # no "-0.00000" for a load that is zero to round-off
        return f"{v if abs(v) >= 5e-6 else 0.0:.5f}"
    loads = "" if st["CL"] is None else f", steady CL {fmt(st['CL'])}, CM {fmt(st['CM'])}"
    print(f"case {case.case.name}: steady {st['iterations']} iterations, "
          f"{'converged' if st['converged'] else 'NOT converged'} "
          f"(max |R| {st['final_residual']:.2e}){loads}")
    if "body" in summary:
        b = summary["body"]
        print(f"body: normal force {b['normal_force']:.5f} {b['normal_force_units']}, "
              f"CN on the largest section {b['CN_on_max_section']:.5f}")
    if "forced" in summary:
        f = summary["forced"]
        steps = (f"{f['steps_per_cycle']} steps a cycle, {f['subiterations_per_step']:.1f} "
                 f"sub-iterations a step" if f["scheme"] == "dual" else
                 f"{f['steps_per_cycle']} steps a cycle, non-iterated AF")
        if case.body_alone:
            print(f"forced {f['kind']} k = {f['reduced_frequency']:g} ({steps})")
        else:
            print(f"forced {f['kind']} k = {f['reduced_frequency']:g} ({steps}): first harmonic "
                  f"|CL| {f['CL_magnitude']:.4f} {f['units']} at {f['CL_phase_deg']:.2f} deg, "
                  f"|CM| {f['CM_magnitude']:.4f} at {f['CM_phase_deg']:.2f} deg")
    if "aeroelastic" in summary:
        a = summary["aeroelastic"]
        print(f"aeroelastic: {a['steps']} steps of dt {a['dt']:.4g} ({a['coupling']} coupling, "
              f"{a['steps_per_period_highest_mode']:.0f} steps a period of the highest mode, "
              f"{a['subiterations_per_step']:.1f} sub-iterations a step)")
        for m in a["modes"]:
            if m.get("damping_ratio") is not None:
                print(f"  {m['name']:<24} omega c/U {m['frequency']:.5f} "
                      f"({m['frequency_hz']:.4g} Hz), zeta {m['damping_ratio']:+.5f} "
                      f"(log decrement {_fmt_opt(m.get('log_decrement_damping_ratio'))})")
        ld = a["least_damped"]
        if ld is not None:
            where = f" (strongest in {ld['strongest_in']})" if ld.get("strongest_in") else ""
            print(f"  least damped: zeta {ld['damping_ratio']:+.5f} at omega c/U "
                  f"{ld['frequency']:.5f}{where}: "
                  f"{'FLUTTER (growing)' if ld['flutter'] else 'stable'}"
                  f"; fit residual {a['identification']['fit_residual']:.2e}")
    print(f"wrote {out}/ ({', '.join(summary.get('files', []))}, figures) in "
          f"{summary['wall_seconds']:.1f} s on {device}")


def _fmt_opt(v):
    return "n/a" if v is None else f"{v:+.5f}"


def _values(text: str):
    """'a,b,c' or 'start:stop:count' (inclusive, evenly spaced)."""
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise SystemExit(f"aerowarp flutter: --values {text!r}: write start:stop:count")
        import numpy as np
        return list(np.linspace(float(parts[0]), float(parts[1]), int(parts[2])))
    return [float(v) for v in text.split(",") if v.strip()]


def cmd_flutter(args) -> int:
    import time

    from .case import load_case
    from .device import resolve_device
    from .flutter import flutter_sweep
    from .outputs import write_flutter

    from .case import free_stream_way
    device = resolve_device(args.device)
    case = load_case(args.case)
    if args.variable is None:
        args.variable = free_stream_way(case.flow)
        if args.variable is None:
            raise SystemExit(f"aerowarp flutter: {args.case} gives no free stream in [flow]; "
                             "name the sweep with --variable (dynamic_pressure, altitude, "
                             "velocity or speed_index)")
    values = _values(args.values)
    machs = [float(m) for m in args.mach.split(",")] if args.mach else None
    out = Path(args.out) if args.out else Path(case.output.directory) / f"{case.case.name}_flutter"
    t0 = time.time()
    sweep = flutter_sweep(case, args.variable, values, machs=machs, jobs=args.jobs,
                          scheduler=args.scheduler, refine=args.refine, device=str(device),
                          out_dir=out, resume=not args.fresh, batch=args.batch)
    write_flutter(out, case, sweep, time.time() - t0)
    for f in sweep.flutter:
        if f.value is None:
            print(f"M {f.mach:g}: no flutter crossing in {args.variable} {min(values):g} to "
                  f"{max(values):g} (every least-damped zeta has one sign: widen the sweep)")
            continue
        extra = "" if f.speed_index is None else f", speed index {f.speed_index:.5f}"
        if f.frequency_ratio is not None:
            extra += f", omega_f / omega_alpha {f.frequency_ratio:.4f}"
        q = "" if f.dynamic_pressure is None else f", q_f {f.dynamic_pressure:.6g} Pa"
        print(f"M {f.mach:g}: flutter at {args.variable} {f.value:.6g}{q}, U_f "
              f"{f.velocity:.5g} m/s, omega_f {f.frequency_rad_per_s:.5g} rad/s, k_f (omega c/U) "
              f"{f.frequency:.5f}{extra} (bracket {f.bracket[0]:g} to {f.bracket[1]:g}, "
              f"{f.refined} secant refinements)")
    print(f"wrote {out}/ (flutter.json, flutter.csv, vg.png, histories) in "
          f"{time.time() - t0:.1f} s")
    return 0


def cmd_modes(args) -> int:
    from .case import load_case
    from .plots import plot_modes
    from .structure import save_modes
    from .structure.from_case import modal_model_from_case

    case = load_case(args.case)
    model = modal_model_from_case(case)
    out = Path(args.out) if args.out else Path(case.output.directory) / case.case.name
    out.mkdir(parents=True, exist_ok=True)
    print(f"case {case.case.name}: {model.source}")
    print(model.summary())
    save_modes(model, out / "modes.npz")
    plot_modes(model, out / "modes.png", title=f"{case.case.name}: {case.structure.symmetry} modes")
    print(f"wrote {out / 'modes.npz'} and {out / 'modes.png'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="aerowarp", description="Full-span transonic "
                                     "small-perturbation aeroelasticity on Warp kernels.")
    parser.add_argument("--version", action="version", version=f"aerowarp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("info", help="versions, devices and the kernel cache")
    _device_option(p)
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("grid", help="build the grid of a case: quality report and PNG")
    p.add_argument("case", help="TOML case file")
    p.add_argument("--out", help="PNG path (default: OUTPUT_DIR/NAME_grid.png)")
    _device_option(p)
    p.set_defaults(func=cmd_grid)
    p = sub.add_parser("run", help="steady march, then the case's prescribed motion or its "
                       "coupled aeroelastic response; write results")
    p.add_argument("case", nargs="?", help="TOML case file")
    p.add_argument("--out", help="output folder (default: OUTPUT_DIR/NAME)")
    p.add_argument("--restart", metavar="DIR", help="continue the aeroelastic run whose "
                   "checkpoint.npz is in DIR (bit for bit)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--vtk", action="store_true", help="also write ParaView files into "
                   "OUT/vtk (output.vtk = true; output.vtk_every sets the snapshots of a "
                   "forced or aeroelastic run)")
    _device_option(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("flutter", help="responses along a sweep of the free stream, their "
                       "damping and the flutter point (in parallel on Dask)")
    p.add_argument("case", help="TOML case file with a [structure]")
    p.add_argument("--variable", default=None,
                   choices=("speed_index", "dynamic_pressure", "altitude", "velocity"),
                   help="the swept free-stream quantity (default: the one the case's [flow] "
                   "gives)")
    p.add_argument("--values", required=True, help="'a,b,c' or 'start:stop:count', in the "
                   "case's units (flow.units)")
    p.add_argument("--mach", help="Mach numbers 'm1,m2,...' (default: the case's)")
    p.add_argument("--refine", type=int, default=1, help="secant refinements of each flutter "
                   "point (default 1)")
    p.add_argument("--jobs", type=int, default=None, help="local worker processes (default: one "
                   "per core; 1: serially in this process)")
    p.add_argument("--batch", type=int, default=None, help="responses a worker marches "
                   "together, side by side on one GPU (default: as many as a third of the "
                   "GPU's free memory holds, at most 32; 1 on the CPU)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786) "
                   "to send the responses to instead")
    p.add_argument("--out", help="output folder (default: OUTPUT_DIR/NAME_flutter)")
    p.add_argument("--fresh", action="store_true", help="run every response again (default: "
                   "responses of the same case kept in the output folder from an earlier or "
                   "interrupted sweep are taken from there)")
    _device_option(p)
    p.set_defaults(func=cmd_flutter)
    p = sub.add_parser("modes", help="the case's structural modes: table, modes.npz and "
                       "contour plots (modes.png)")
    p.add_argument("case", help="TOML case file")
    p.add_argument("--out", help="output folder (default: OUTPUT_DIR/NAME)")
    p.set_defaults(func=cmd_modes)
    return parser


def main(argv=None) -> int:
    from .case import CaseError
    from .device import DeviceError
    from .flutter import FlutterError
    from .grid import GridError
    from .run import RunError
    from .structure import ModalModelError

    import warnings

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"aerowarp: warning: {message}", file=sys.stderr)

    args = build_parser().parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = show
            return args.func(args)
    except (CaseError, GridError, DeviceError, RunError, ModalModelError, FlutterError) as exc:
        print(f"aerowarp: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

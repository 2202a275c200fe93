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
    return 0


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
    from .case import load_case
    from .device import resolve_device
    from .run import run_case

    device = resolve_device(args.device)
    case = load_case(args.case)
    out = Path(args.out) if args.out else Path(case.output.directory) / case.case.name
    summary = run_case(case, out, device=device, progress=not args.quiet)
    st = summary["steady"]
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
    print(f"wrote {out}/ ({', '.join(summary['files'])}, figures) in "
          f"{summary['wall_seconds']:.1f} s on {device}")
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
    p = sub.add_parser("run", help="steady march and the case's prescribed motion; write results")
    p.add_argument("case", help="TOML case file")
    p.add_argument("--out", help="output folder (default: OUTPUT_DIR/NAME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    _device_option(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("modes", help="the case's structural modes: table, modes.npz and "
                       "contour plots (modes.png)")
    p.add_argument("case", help="TOML case file")
    p.add_argument("--out", help="output folder (default: OUTPUT_DIR/NAME)")
    p.set_defaults(func=cmd_modes)
    return parser


def main(argv=None) -> int:
    from .case import CaseError
    from .device import DeviceError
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
    except (CaseError, GridError, DeviceError, RunError, ModalModelError) as exc:
        print(f"aerowarp: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

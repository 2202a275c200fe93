"""Registers and spills of the flow solver's GPU kernels, with no GPU.

What it shows: how many registers a thread of each CUDA kernel of an iteration takes
and how many bytes it spills to local memory, on a chosen architecture (sm_90, the
H100/H200, by default). Registers bound how many threads an SM holds (65 536 a
streaming multiprocessor: 128 a thread leave 16 warps of its 64), and so how much memory
latency the point kernels hide; the line solves' chunks of rows read ahead live in
registers too. Warp compiles each module ahead of time to PTX (``compile_aot_module``,
its own NVRTC: no driver needed); the CUDA toolkit's ``ptxas -v`` assembles it and
reports. Needs ``ptxas`` on PATH or ``--ptxas``; the PTX version Warp writes is lowered
to the one ptxas reads when it is older.

    python scripts/kernel_resources.py [--arch 90] [--chunks 4,8] [--ptxas PATH]

Cost: about a minute (compilation), CPU only.
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import warp as wp

ENTRY = re.compile(r"Compiling entry function '(?:wp_)?(\w+?)_[0-9a-f]{8}_cuda_kernel_forward'"
                   r".*?(\d+) bytes spill stores.*?Used (\d+) registers", re.S)


def kernels(chunks):
    """(label, kernel) of the solver's GPU iteration: the point kernels (the fused
    residual pass also with its registers capped), each chunked line solve with its
    coefficient source (L_xi from phi among them), the partition method's kernels (8
    segments), the lane march."""
    from aerowarp.kernels import cut as KC
    from aerowarp.kernels import farfield as KF
    from aerowarp.kernels import march as KM
    from aerowarp.kernels import residual as KR
    from aerowarp.kernels import sweeps as KS
    from aerowarp.kernels import timestep as KT
    from aerowarp.kernels import tridiag as T
    f64 = wp.float64
    out = [("theta", KT.theta_kernel), ("residual", KR.residual_kernel),
           ("residual + x-diagonals", KR.residual_x_diagonals_kernel),
           ("residual + x-diag., cap 80", KR.residual_x_diagonals_capped(80)),
           ("residual + x-diag., cap 64", KR.residual_x_diagonals_capped(64)),
           ("update + downstream", KT.update_downstream_kernel),
           ("downstream", KF.downstream_kernel), ("wake (82 x-points)", KC.make_wake_kernel(82)),
           ("lane march, 1 lane", KM.make_residual_march(1)),
           ("lane march, 1 lane, 16 rows", KM.make_residual_march(1, 16)),
           ("lane march, 1 lane, 16 r., cap 128", KM.make_residual_march(1, 16, 128)),
           ("lane march, 1 lane, 16 r., cap 96", KM.make_residual_march(1, 16, 96)),
           ("lane march, 2 lanes, 16 rows", KM.make_residual_march(2, 16))]
    sources = [("x stored", T.stored_source), ("y", KS.y_sweep_source),
               ("z transposed", KS.z_sweep_source_transposed), ("x from phi", KS.x_sweep_source)]
    for name, src in sources:
        if src is not KS.x_sweep_source:   # (that source goes with chunked plans only)
            out.append((f"{name} lines, plain", T.make_line_solver(f64, 1, "inner", False, src)))
        for p in chunks:
            out.append((f"{name} lines, chunk {p}", T.make_chunked_line_solver(f64, p, "inner", src)))
        if src is not KS.x_sweep_source:   # the partition method's three kernels
            for part, k in zip(("segment", "reduced", "combine"),
                               T.make_partition_kernels(f64, 8, src)):
                out.append((f"{name} partition, {part}", k))
    return out


def ptxas_report(ptxas: str, ptx: Path, arch: int) -> dict:
    text = ptx.read_text()
    for _ in range(2):
        run = subprocess.run([ptxas, f"-arch=sm_{arch}", "-v", str(ptx), "-o", str(ptx) + ".cubin"],
                             capture_output=True, text=True)
        old = re.search(r"Unsupported \.version (\S+); current version is '(\S+)'", run.stderr)
        if not old:
            break
        text = text.replace(f".version {old.group(1)}", f".version {old.group(2)}", 1)
        ptx.write_text(text)
    if run.returncode:
        raise SystemExit(f"ptxas failed on {ptx.name}:\n{run.stderr[-2000:]}")
    return {m.group(1): (int(m.group(3)), int(m.group(2))) for m in ENTRY.finditer(run.stderr)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--arch", type=int, default=90, help="SM architecture (90: H100, H200)")
    ap.add_argument("--chunks", default="4,8", help="rows read ahead by the line solves")
    ap.add_argument("--ptxas", default=shutil.which("ptxas"))
    args = ap.parse_args()
    if not args.ptxas:
        raise SystemExit("ptxas not found: install the CUDA toolkit or give --ptxas PATH")
    wp.config.quiet = True
    wp.init()
    chunks = [int(c) for c in args.chunks.split(",")]
    table = kernels(chunks)
    with tempfile.TemporaryDirectory() as tmp:
        reports = {}
        for label, k in table:
            key = k.module.name
            if key not in reports:
                paths = wp.compile_aot_module(k.module, arch=args.arch, module_dir=tmp,
                                              use_ptx=True)
                reports[key] = {}
                for p in paths:
                    reports[key].update(ptxas_report(args.ptxas, Path(p), args.arch))
        print(f"warp {wp.__version__}, sm_{args.arch}, float64: registers a thread, bytes "
              f"spilled; warps an SM can hold (65 536 registers, at most 64)")
        print(f"{'kernel':34s} {'registers':>9s} {'spill B':>8s} {'warps/SM':>9s}")
        for label, k in table:
            found = [v for name, v in reports[k.module.name].items() if name.startswith(k.key)]
            if not found:
                print(f"{label:34s} {'?':>9s}")
                continue
            regs, spill = found[0]
            warps = min(64, 65536 // (32 * (-(-regs // 8) * 8)))
            print(f"{label:34s} {regs:9d} {spill:8d} {warps:9d}")


if __name__ == "__main__":
    main()

"""A flutter sweep: the typical section's flutter speed against Mach number, in parallel.

Physics: Hodges & Pierce's typical section (examples/section_flutter_point.py) on the
linear small-disturbance equation at several Mach numbers; at each one steady flow
and coupled responses at a bracket of flutter speed indices, then secant refinements,
the responses run in parallel worker processes (dask.distributed: one a core, or
--jobs N; --batch B marches B responses side by side on one GPU). The flutter speed
stays nearly flat to M 0.3 and falls beyond (2.170, 2.172, 2.150, 2.138 at M 0.1, 0.3,
0.5, 0.6 here: the linear equation has no transonic dip); at M 0.1 the point is
Theodorsen's (U_F / (b omega_alpha) 2.1839). With `--out` it writes
what `aerowarp flutter` writes there: flutter.json, flutter.csv, vg.png, boundary.png.

    python examples/flutter_boundary.py [--coarse] [--jobs 2] [--device cpu] [--out DIR]

Expected cost on the 2-core CPU with two workers: about 40 s (--coarse: 20 s).
"""
from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import aerowarp as aw
from aerowarp.problems import typical_section

MU = 20.0


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--coarse", action="store_true", help="a coarse grid, two Mach numbers")
    ap.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    ap.add_argument("--batch", type=int, default=None)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--out", default=None, help="folder of flutter.json, vg.png, boundary.png")
    args = ap.parse_args(argv)
    machs = [0.1, 0.5] if args.coarse else [0.1, 0.3, 0.5, 0.6]
    case = typical_section(0.46, points=16 if args.coarse else 24, far_spacing=0.9)
    values = [1.6 / math.sqrt(MU), 2.3 / math.sqrt(MU)]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        sweep = aw.flutter_sweep(case, "speed_index", values, machs=machs, jobs=args.jobs,
                                 refine=2, device=args.device, out_dir=out, batch=args.batch,
                                 log=lambda *a: None)
        if args.out:   # what `aerowarp flutter` writes, the figures included
            import dataclasses

            from aerowarp.outputs import write_flutter
            shown = dataclasses.replace(case, output=dataclasses.replace(case.output,
                                                                         figures=True))
            write_flutter(out, shown, sweep, 0.0)
    result = {}
    print(" M     V_I at flutter   U_F / (b omega_alpha)   omega_F / omega_alpha")
    for fp in sweep.flutter:
        speed = fp.speed_index * math.sqrt(MU)
        omega = fp.frequency * speed / 2.0
        print(f" {fp.mach:.2f}  {fp.speed_index:14.4f}   {speed:21.4f}   {omega:21.4f}")
        result[fp.mach] = (speed, omega)
    return result


if __name__ == "__main__":
    main()

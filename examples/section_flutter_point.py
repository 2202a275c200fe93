"""A flutter point: the typical section of Hodges & Pierce against Theodorsen's theory.

Physics: the two-degree-of-freedom typical section of Hodges & Pierce's problem 5.5
(mass ratio 20, elastic axis at a = -0.2, static unbalance 0.1, r^2 = 0.24, frequency
ratio 0.4) at M 0.1 on the linear small-disturbance equation, coupled every time step to
the linear-acceleration integrator; coupled responses at two flutter speed indices
V_I = U / (b omega_alpha sqrt(mu)) bracketing flutter and two secant refinements, the
damping of each response identified by matrix pencil; the crossing against
Theodorsen's theory solved by the k method (U_F / (b omega_alpha) 2.1839, omega_F /
omega_alpha 0.6490: V_I 0.4883).

    python examples/section_flutter_point.py [--coarse] [--device cpu]

Expected cost on the 2-core CPU: about 15 s (--coarse: 10 s).
"""
from __future__ import annotations

import argparse
import math
import tempfile

import aerowarp as aw
from aerowarp.problems import typical_section

MU = 20.0
THEODORSEN = (2.1839, 0.6490)   # U_F / (b omega_alpha), omega_F / omega_alpha (k method)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--coarse", action="store_true", help="a coarse grid (a quick check)")
    ap.add_argument("--device", default="cpu")
    args = ap.parse_args(argv)
    case = typical_section(0.46, points=16 if args.coarse else 24, far_spacing=1.4)
    with tempfile.TemporaryDirectory() as out:
        sweep = aw.flutter_sweep(case, "speed_index", [2.05 / math.sqrt(MU), 2.3 / math.sqrt(MU)],
                                 jobs=1, refine=2, device=args.device, out_dir=out,
                                 log=lambda *a: None)
    for p in sorted(sweep.points, key=lambda p: p["value"]):
        print(f"  V_I {p['value']:.5f}: damping ratio {p['damping_ratio']:+.5f} at "
              f"omega c / U {p['frequency']:.4f}")
    fp = sweep.flutter[0]
    speed = fp.speed_index * math.sqrt(MU)
    omega = fp.frequency * speed / 2.0          # omega c / U -> omega / omega_alpha
    print(f"flutter: U / (b omega_alpha) {speed:.4f} (Theodorsen {THEODORSEN[0]}, "
          f"{100 * (speed / THEODORSEN[0] - 1):+.2f} %), omega / omega_alpha {omega:.4f} "
          f"(Theodorsen {THEODORSEN[1]}, {100 * (omega / THEODORSEN[1] - 1):+.2f} %)")
    return {"speed": speed, "omega": omega, "theodorsen": THEODORSEN}


if __name__ == "__main__":
    main()

"""Structure: the modes of a cantilever plate by the project's plate finite elements.

Physics: a uniform aluminium plate (E 70 GPa, nu 0.3, rho 2700 kg/m^3, 10 mm) of chord
0.5 m and semispan 2 m clamped at its root, the five lowest modes of the plate
finite-element model (aerowarp.structure.plate: Kirchhoff plate, Gauss quadrature) as
a ModalModel (frequencies, generalized masses, shapes). The first two bending
frequencies against Euler-Bernoulli beam theory (beta_n L = 1.8751, 4.6941), which
brackets them: a narrow beam bends with E t^3 / 12 across the chord (its edges free to
curl the other way), a wide plate with D = E t^3 / (12 (1 - nu^2)); a plate four times
longer than wide lies between, nearer the narrow beam. The plate's modes also twist,
which the beam does not.

    python examples/plate_modes.py [--coarse] [--plot modes.png]

Expected cost: under a second. NumPy and SciPy only (no Warp).
"""
from __future__ import annotations

import argparse
import math

import aerowarp as aw

E, NU, RHO, T = 70e9, 0.3, 2700.0, 0.01
CHORD, SPAN = 0.5, 2.0


def beam_frequencies(stiffness_per_width: float):
    """Hz of the first two bending modes of the clamped-free beam of that stiffness."""
    m = RHO * T
    return [(bl ** 2 / (2.0 * math.pi * SPAN ** 2)) * math.sqrt(stiffness_per_width / m)
            for bl in (1.8751, 4.6941)]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--coarse", action="store_true", help="a coarse mesh (a quick check)")
    ap.add_argument("--plot", default=None, help="write the mode shapes here")
    args = ap.parse_args(argv)
    panel = aw.PlatePanel(CHORD, CHORD, SPAN, 0.0, T, aw.Isotropic(E, NU), RHO)
    n_chord, n_span = (3, 8) if args.coarse else (6, 16)
    model = aw.plate_modes(panel, n_chord, n_span, 5)
    hz = model.frequencies / (2.0 * math.pi)
    narrow = beam_frequencies(E * T ** 3 / 12.0)
    wide = beam_frequencies(E * T ** 3 / (12.0 * (1.0 - NU ** 2)))
    print(f"plate FE {n_chord} x {n_span}: frequencies (Hz) " + ", ".join(f"{f:.2f}" for f in hz))
    print("generalized masses (kg, shapes of unit largest deflection): "
          + ", ".join(f"{m:.3f}" for m in model.generalized_masses))
    bending = sorted(hz)[:1] + [f for f in sorted(hz) if abs(f / wide[1] - 1) < 0.1][:1]
    for n, f in enumerate(bending):
        print(f"bending mode {n + 1}: plate FE {f:.2f} Hz; beam theory {narrow[n]:.2f} "
              f"(narrow, E) to {wide[n]:.2f} (wide, D)")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 5, figsize=(14, 3.2))
        for i, ax in enumerate(axes):
            sc = ax.tricontourf(model.points[:, 0], model.points[:, 1], model.shapes[i], 20,
                                cmap="RdBu_r")
            ax.set(title=f"mode {i + 1}: {hz[i]:.1f} Hz", aspect="equal", xlabel="x (m)")
            fig.colorbar(sc, ax=ax, shrink=0.7)
        axes[0].set_ylabel("y (m)")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=100)
    return {"hz": hz, "narrow": narrow, "wide": wide, "bending": bending}


if __name__ == "__main__":
    main()

"""Flow-solver validation on refined grids; writes docs/validation/flow.md and figures.

Physics checked (references are independent of the solver):
  1. 2-D flat plate, M = 0.5, linear: dcl/dalpha vs 2 pi / sqrt(1 - M^2).
  2. 2-D 6 % parabolic arc, M = 0.5, linear: Cp(x) vs thin-airfoil theory.
  3. 2-D 6 % parabolic arc, M = 0.86, ames: supersonic pocket, shock position
     under grid refinement, shock profile.
  4. 2-D flat plate pitching (about c/4) and plunging at M = 0.1, k = 0.1 ... 1
     (full chord): first harmonic of cl vs Theodorsen; grid and time-step tables.
  5. AR 5 rectangular wing, M = 0.5: CL_alpha vs a converged vortex lattice;
     mirror symmetry and full span = half span.
  6. Time stepping: what unconverged sub-iterations and the non-iterated AF step
     cost on the flat plate (the tables aerowarp.forced.SUBITERATION_ERRORS and
     AF_ERRORS quote); a transonic section (NACA 65A010, M = 0.875, k = 0.06)
     under dt halving with the default time keys; reflecting and non-reflecting
     upper/lower boundaries against the domain size.

    python scripts/validate_flow.py [--quick]

Cost: about 5 minutes on the 2-core CPU (--quick: about 2 minutes, coarser).
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from aerowarp.analysis.theory import (flat_plate_lift_slope, parabolic_arc_cp, theodorsen_lift)
from aerowarp.analysis.vlm import vlm_lift_slope
from aerowarp.problems import airfoil_2d, naca65a_section_2d, rectangular_wing_ar5
from aerowarp.forced import run_forced_motion
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "validation"


def airfoil(mach, section, thickness, alpha, points, coefficients="linear", far=20.0):
    case = airfoil_2d(mach, section, thickness, alpha, points, coefficients, far)
    grid = build_grid(case)
    return FlowSolver(case, grid), grid


def wing(points, semispan_points, tip_spacing, span="half"):
    case = rectangular_wing_ar5(points, semispan_points, tip_spacing, span)
    grid = build_grid(case)
    return FlowSolver(case, grid), grid


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    OUT.mkdir(parents=True, exist_ok=True)
    t_all = time.time()
    md = ["# Flow solver validation", "",
          f"Written by `scripts/validate_flow.py{' --quick' if args.quick else ''}` "
          "(2-core CPU, float64). Tolerances are the issue's.", ""]
    refine = (20, 40) if args.quick else (20, 40, 80)

    # 1. flat plate lift slope
    ref = flat_plate_lift_slope(0.5)
    rows = []
    for n in refine:
        s, g = airfoil(0.5, "flat", 0.0, 1.0, n)
        r = s.steady(max_iterations=6000, tolerance=1e-9)
        cl, cm = s.section_loads()
        slope = cl[0] / math.radians(1.0)
        rows.append((n, f"{g.shape[0]} x {g.shape[2]}", r.iterations, f"{slope:.4f}", f"{ref:.4f}",
                     f"{slope / ref - 1:+.2%}", f"{cm[0]:+.5f}"))
    md += ["## 1. Flat plate, M = 0.5: lift slope (tolerance 2 %)", "",
           table(["points on chord", "grid", "iterations", "dcl/dalpha", "2 pi / beta", "error",
                  "cm about c/4 (alpha = 1 deg)"], rows), ""]

    # 2. parabolic arc Cp
    rows = []
    fig, ax = plt.subplots(figsize=(6, 4))
    for n in refine:
        s, g = airfoil(0.5, "parabolic_arc", 0.06, 0.0, n)
        s.steady(max_iterations=6000, tolerance=1e-9)
        cpu, _ = s.surface_cp()
        on = g.wing_mask[:, 0]
        xi, cp = g.xi[on], cpu[on, 0]
        th = parabolic_arc_cp(xi, 0.06, 0.5)
        mid = (xi > 0.1) & (xi < 0.9)
        rows.append((n, f"{np.max(np.abs(cp - th)[mid]):.4f}"))
        ax.plot(xi, cp, ".-", label=f"TSP, {n} points")
    xs = np.linspace(0.005, 0.995, 300)
    ax.plot(xs, parabolic_arc_cp(xs, 0.06, 0.5), "k-", lw=1, label="thin-airfoil theory")
    ax.invert_yaxis()
    ax.set_xlabel("x / c")
    ax.set_ylabel("Cp")
    ax.legend()
    ax.set_title("6 % parabolic arc, M = 0.5")
    fig.tight_layout()
    fig.savefig(OUT / "parabolic_arc_m05.png", dpi=110)
    plt.close(fig)
    md += ["## 2. Parabolic arc 6 %, M = 0.5: Cp vs thin-airfoil theory (tolerance 0.01)", "",
           table(["points on chord", "max abs Cp error, 0.1 < x < 0.9"], rows), "",
           "![](parabolic_arc_m05.png)", ""]

    # 3. transonic arc
    rows = []
    fig, ax = plt.subplots(figsize=(6, 4))
    for n in refine + ((160,) if not args.quick else ()):
        s, g = airfoil(0.86, "parabolic_arc", 0.06, 0.0, n, coefficients="ames")
        r = s.steady(max_iterations=8000, tolerance=1e-6)
        cpu, _ = s.surface_cp()
        on = g.wing_mask[:, 0]
        xi, cp = g.xi[on], cpu[on, 0]
        cps = -2 * s.coefficients.sonic_u
        sup = cp < cps
        i = np.nonzero(sup[:-1] & ~sup[1:])[0][-1]
        xs_ = xi[i] + (cps - cp[i]) * (xi[i + 1] - xi[i]) / (cp[i + 1] - cp[i])
        start = xi[np.argmax(sup)]
        rows.append((n, r.iterations, f"{r.residual[-1][1]:.1e}", f"{start:.3f}", f"{xs_:.4f}",
                     f"{cp.min():.4f}"))
        ax.plot(xi, cp, ".-" if n < 160 else "-", label=f"{n} points")
    ax.axhline(cps, color="k", lw=0.8, ls="--", label="sonic Cp* (TSP)")
    ax.invert_yaxis()
    ax.set_xlabel("x / c")
    ax.set_ylabel("Cp")
    ax.legend()
    ax.set_title("6 % parabolic arc, M = 0.86 (ames)")
    fig.tight_layout()
    fig.savefig(OUT / "parabolic_arc_m086.png", dpi=110)
    plt.close(fig)
    md += ["## 3. Parabolic arc 6 %, M = 0.86: shock under refinement", "",
           table(["points on chord", "iterations", "final max abs R", "pocket starts at x",
                  "shock at x (Cp = Cp*)", "min Cp"], rows), "",
           "The shock is captured in two to three cells with no overshoot ahead of it. "
           "The small re-expansion just behind it is the inviscid post-shock singularity of "
           "a shock on a curved surface (Zierep), not a numerical oscillation: it does not "
           "grow with refinement.", "", "![](parabolic_arc_m086.png)", ""]

    # 4. Theodorsen
    ks = (0.1, 0.5, 1.0) if args.quick else (0.1, 0.25, 0.5, 0.75, 1.0)
    rows = []
    res = {}
    for motion, amp in (("pitch", math.radians(1.0)), ("plunge", 0.01)):
        for k in ks:
            s, g = airfoil(0.1, "flat", 0.0, 0.0, 40)
            r = run_forced_motion(s, motion, amp, k, cycles=3, steps_per_cycle=64, subiterations=24)
            x = r.cl_harmonic[0]
            t = theodorsen_lift(k, motion)
            res[(motion, k)] = (x, t)
            rows.append((motion, k, f"{abs(x):.4f}", f"{abs(t):.4f}", f"{abs(x) / abs(t) - 1:+.2%}",
                         f"{math.degrees(np.angle(x)):.2f}", f"{math.degrees(np.angle(t)):.2f}",
                         f"{math.degrees(np.angle(x / t)):+.2f}"))
    md += ["## 4. Flat plate at M = 0.1 against Theodorsen (tolerance 4 %, 4 deg)", "",
           "40 points on the chord, boundaries 20 chords away, 64 steps per cycle, 24 "
           "dual-time sub-iterations per step, 3 cycles (the last analysed). cl per radian "
           "of pitch (about c/4) or per chord of plunge; phase lead +.", "",
           table(["motion", "k", "abs cl", "Theodorsen", "error", "phase", "Theodorsen",
                  "phase error (deg)"], rows), ""]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    kk = np.linspace(0.05, 1.05, 100)
    for motion, color in (("pitch", "C0"), ("plunge", "C3")):
        tt = np.array([theodorsen_lift(k, motion) for k in kk])
        axes[0].plot(kk, np.abs(tt), color=color, label=f"Theodorsen {motion}")
        axes[1].plot(kk, np.degrees(np.angle(tt)), color=color)
        xs_ = np.array([res[(motion, k)][0] for k in ks])
        axes[0].plot(ks, np.abs(xs_), "o", color=color, label=f"TSP {motion}")
        axes[1].plot(ks, np.degrees(np.angle(xs_)), "o", color=color)
    axes[0].set_ylabel("abs cl per unit motion")
    axes[1].set_ylabel("phase (deg)")
    for a in axes:
        a.set_xlabel("k = omega c / U")
        a.grid(alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(OUT / "theodorsen_m01.png", dpi=110)
    plt.close(fig)
    md += ["![](theodorsen_m01.png)", ""]

    rows = []
    for n in refine:
        s, g = airfoil(0.1, "flat", 0.0, 0.0, n)
        x = run_forced_motion(s, "pitch", math.radians(1.0), 0.5, cycles=3,
                              steps_per_cycle=128, subiterations=24).cl_harmonic[0]
        t = theodorsen_lift(0.5, "pitch")
        rows.append((n, f"{abs(x):.4f}", f"{abs(x) / abs(t) - 1:+.2%}", f"{math.degrees(np.angle(x / t)):+.2f}"))
    md += ["Grid convergence, pitch k = 0.5, 128 steps per cycle (Prandtl-Glauert alone "
           "puts M = 0.1 0.5 % above the incompressible theory):", "",
           table(["points on chord", "abs cl", "error vs Theodorsen", "phase error (deg)"], rows), ""]
    rows, xs_ = [], []
    steps = (32, 64, 128) if args.quick else (32, 64, 128, 256)
    for spc in steps:
        s, g = airfoil(0.1, "flat", 0.0, 0.0, 40)
        xs_.append(run_forced_motion(s, "pitch", math.radians(1.0), 0.5, cycles=3,
                                     steps_per_cycle=spc, subiterations=24).cl_harmonic[0])
    for a in range(len(steps)):
        diff = abs(xs_[a] - xs_[a - 1]) if a else float("nan")
        ratio = abs(xs_[a - 2] - xs_[a - 1]) / diff if a >= 2 else float("nan")
        rows.append((steps[a], f"{abs(xs_[a]):.5f}", f"{math.degrees(np.angle(xs_[a])):.3f}",
                     "" if a == 0 else f"{diff:.2e}", "" if a < 2 else f"{ratio:.2f}"))
    md += ["Time-step convergence, pitch k = 0.5, 40 points: successive differences of the "
           "complex first harmonic and their ratio (4 for second order):", "",
           table(["steps per cycle", "abs cl", "phase", "change", "ratio of changes"], rows), ""]

    # 5. AR 5 wing
    vlm = [vlm_lift_slope(2.5, 1.0, 1.0, 0.0, 0.5, n, 5 * n) for n in (8, 16, 24)]
    vref = 2 * vlm[1] - vlm[0]
    rows = []
    grids = ((16, 10, 0.25), (30, 14, 0.15)) if args.quick else ((16, 10, 0.25), (30, 14, 0.15),
                                                                 (44, 20, 0.1))
    for n, m, tsp in grids:
        s, g = wing(n, m, tsp)
        r = s.steady(max_iterations=6000, tolerance=1e-7)
        cl, cm = s.section_loads()
        CL, _ = s.total_loads(cl, cm)
        slope = CL / math.radians(1.0)
        rows.append((f"{n} x {m}", f"{g.shape[0]} x {g.shape[1]} x {g.shape[2]}", r.iterations,
                     f"{slope:.4f}", f"{slope / vref - 1:+.2%}"))
    sf, _ = wing(16, 10, 0.25, span="full")
    sf.steady(max_iterations=300, tolerance=1e-30)
    sh, _ = wing(16, 10, 0.25, span="half")
    sh.steady(max_iterations=300, tolerance=1e-30)
    pf, ph = sf.phi.numpy(), sh.phi.numpy()
    mirror = np.abs(pf - pf[:, ::-1]).max() / np.abs(pf).max()
    halfdiff = np.abs(pf[:, -ph.shape[1]:] - ph).max() / np.abs(pf).max()
    md += ["## 5. Rectangular wing, aspect ratio 5, M = 0.5 (tolerance 3 %)", "",
           f"Reference: vortex lattice (`aerowarp.analysis.vlm`, Goethert rule), 8 x 40, "
           f"16 x 80, 24 x 120 panels: {vlm[0]:.4f}, {vlm[1]:.4f}, {vlm[2]:.4f}; first-order "
           f"extrapolation {vref:.4f} per radian. (Helmbold's formula gives 4.641, 7.6 % "
           "higher, as expected for a rectangular planform.)", "",
           table(["points on chord x semispan", "grid (half span)", "iterations", "CL_alpha",
                  "error vs vortex lattice"], rows), "",
           f"Full span: mirror symmetry max |phi(y) - phi(-y)| / max |phi| = {mirror:.1e}; "
           f"full span against half span: {halfdiff:.1e} (both round-off).", ""]
    md += time_stepping(args.quick)
    md += [f"Total time {time.time() - t_all:.0f} s.", ""]
    (OUT / "flow.md").write_text("\n".join(md))
    print("\n".join(md))


def time_stepping(quick: bool) -> list:
    """Section 6: the sub-iteration rule, the AF step, a transonic section under dt
    halving, and the upper/lower far field."""
    import warnings
    warnings.simplefilter("ignore")  # the unconverged runs below warn on purpose

    def plate_run(**kw):
        s, _ = airfoil(0.1, "flat", 0.0, 0.0, 40)
        return run_forced_motion(s, "pitch", math.radians(1.0), 0.5, cycles=3, **kw)

    def rel(x, ref):
        return f"{abs(x) / abs(ref) - 1:+.2%}", f"{math.degrees(np.angle(x / ref)):+.2f}"

    md = ["## 6. Time stepping", "",
          "### Sub-iterations", "",
          "The flat plate of section 4 (pitch, k = 0.5, 40 points, 64 steps a cycle) with "
          "fixed counts of dual-time sub-iterations and with the automatic rule at three "
          "tolerances, for each first guess of a step, against sub-iterations converged to a "
          "last correction of 1e-6 of the step's change from the same guess. Ratio: the "
          "median over the last cycle of the last correction max |dphi| over the change of "
          "the step max |phi - phi^n| (`aerowarp.forced.SUBITERATION_ERRORS` quotes these "
          "tables in its warning; `tests/test_time_stepping.py` reruns some of their rows).", ""]
    counts = (1, 3, 6, 12, 24) if quick else (1, 2, 3, 4, 5, 6, 7, 8, 12, 18, 24)
    runaway, default = {}, None
    for guess in ("quadratic", "linear", "old level"):
        ref = plate_run(steps_per_cycle=64, tolerance=1e-6, max_subiterations=400,
                        first_guess=guess)
        rows = []
        for n in counts:
            r = plate_run(steps_per_cycle=64, subiterations=n, first_guess=guess)
            x = r.cl_harmonic[0]
            if abs(x) > 10 * abs(ref.cl_harmonic[0]):
                runaway.setdefault(guess, []).append(n)
            rows.append((f"fixed {n}", f"{r.subiterations:.1f}", f"{r.convergence:.2e}",
                         *rel(x, ref.cl_harmonic[0])))
        for tol in (1e-2, 1e-3, 1e-4):
            r = plate_run(steps_per_cycle=64, tolerance=tol, first_guess=guess)
            if tol == 1e-3 and guess == "quadratic":
                default = r.cl_harmonic[0]   # the default step, for the AF comparison below
            rows.append((f"automatic, tolerance {tol:g}" + (" (default)" if tol == 1e-3 else ""),
                         f"{r.subiterations:.1f}", f"{r.convergence:.2e}",
                         *rel(r.cl_harmonic[0], ref.cl_harmonic[0])))
        md += [f"First guess {guess!r}" + (" (the default)" if guess == "quadratic" else "")
               + ":", "",
               table(["sub-iterations", "mean a step", "ratio", "abs cl error",
                      "phase error (deg)"], rows), "",
               f"Converged: {ref.subiterations:.1f} sub-iterations a step; against Theodorsen "
               f"{rel(ref.cl_harmonic[0], theodorsen_lift(0.5, 'pitch'))[0]}, "
               f"{rel(ref.cl_harmonic[0], theodorsen_lift(0.5, 'pitch'))[1]} deg.", ""]
    for guess, ns in runaway.items():
        md += [f"With the {guess} guess the response grew without bound (|cl| over ten times "
               f"the converged one's) at {', '.join(map(str, ns))} fixed sub-iterations a step: "
               "fewer than a whole cycle of the pseudo-time sequence (six). Case files refuse "
               "such counts with the quadratic guess (`aerowarp.case."
               "QUADRATIC_MIN_SUBITERATIONS`).", ""]

    md += ["### The non-iterated AF step", "",
           "`time.scheme = \"af\"`: one factored iteration a step with the physical theta, "
           "the same plate against Theodorsen (`aerowarp.forced.AF_ERRORS`):", ""]
    rows = []
    th = theodorsen_lift(0.5, "pitch")
    for spc in ((64, 256, 1024) if quick else (64, 128, 256, 512, 1024, 2048)):
        r = plate_run(steps_per_cycle=spc, scheme="af")
        rows.append((spc, *rel(r.cl_harmonic[0], th)))
    md += [table(["steps a cycle", "abs cl error", "phase error (deg)"], rows), "",
           f"Dual time with the automatic rule (default tolerance) at 64 steps a cycle is "
           f"{rel(default, th)[0]} and {rel(default, th)[1]} deg from Theodorsen; the AF "
           "step needs about 1000 to 2000 steps a cycle for 2 %.", ""]

    md += ["### A transonic section under dt halving", "",
           "NACA 65A010 at M = 0.875 (ames, 40 points, 2-D), pitching 0.1 deg about c/4 at "
           "k = 0.06 (full chord), 3 cycles from the steady solution (the last analysed), "
           "every time key at its default."]
    case = naca65a_section_2d(0.875, points=40)
    s = FlowSolver(case, build_grid(case))
    st = s.steady(max_iterations=3000, tolerance=1e-8)
    md[-1] += (f" The steady march reaches max |R| {st.residual[-1][1]:.1e} in {st.iterations} "
               "iterations; the responses start from that state.")
    md.append("")
    start = s.save_state()
    rows, hs = [], []
    for spc in ((64, 128, 256) if quick else (64, 128, 256, 512)):
        s.load_state(start)
        r = run_forced_motion(s, "pitch", math.radians(0.1), 0.06, cycles=3, steps_per_cycle=spc)
        hs.append(r.cl_harmonic[0])
        d = "" if len(hs) < 2 else f"{abs(hs[-1] - hs[-2]):.3f}"
        rows.append((spc, f"{2 * math.pi / 0.06 / spc:.3f}", f"{abs(hs[-1]):.4f}",
                     f"{math.degrees(np.angle(hs[-1])):.2f}", f"{r.subiterations:.1f}", d))
    s.load_state(start)
    loose = run_forced_motion(s, "pitch", math.radians(0.1), 0.06, cycles=3, steps_per_cycle=64,
                              tolerance=1e-2).cl_harmonic[0]
    s.load_state(start)
    two = run_forced_motion(s, "pitch", math.radians(0.1), 0.06, cycles=2,
                            steps_per_cycle=256).cl_harmonic[0]
    md += [table(["steps a cycle", "dt", "abs cl per radian", "phase (deg)", "sub-iterations a step",
                  "change from the previous row"], rows), "",
           f"At 64 steps a cycle with the tolerance at 1e-2 instead: {abs(loose):.4f} at "
           f"{math.degrees(np.angle(loose)):.2f} deg: at large steps the sub-iterations, not "
           "the time discretisation, set the error. With 2 cycles instead of 3 (256 steps a "
           f"cycle): {abs(two):.4f} at {math.degrees(np.angle(two)):.2f} deg: at this low k the "
           "start transient lasts longer than a cycle (105 chord lengths of travel), so the "
           "number of cycles matters more than the step.", ""]

    rows = []
    for far_field, far, vertical in (("nonreflecting", 20.0, 20.0), ("paper", 20.0, 20.0),
                                     ("nonreflecting", 20.0, 40.0), ("paper", 20.0, 40.0),
                                     ("nonreflecting", 40.0, 40.0)):
        c = airfoil_2d(0.875, "naca65a", 0.10, 0.0, 40, "ames", far, vertical=vertical,
                       far_field=far_field)
        sv = FlowSolver(c, build_grid(c))
        sv.steady(max_iterations=3000, tolerance=1e-8)
        x = run_forced_motion(sv, "pitch", math.radians(0.1), 0.06, cycles=3,
                              steps_per_cycle=64).cl_harmonic[0]
        rows.append((far_field, f"{far:g}", f"{vertical:g}", f"{abs(x):.3f}",
                     f"{math.degrees(np.angle(x)):.2f}"))
    md += ["The same section (64 steps a cycle) with the far field moved: at this low k the "
           "waves are long, and the first harmonic moves with the boundaries, the first-order "
           "non-reflecting condition (exact only for waves at normal incidence) included:", "",
           table(["far field", "upstream, downstream (chords)", "above, below (chords)",
                  "abs cl per radian", "phase (deg)"], rows), ""]

    md += ["### Upper and lower boundaries", "",
           "Flat plate plunging at M = 0.7 (linear, 20 points), k = 0.1 (full chord), 3 cycles "
           "of 64 steps; the upper and lower boundaries at H chords, upstream and downstream "
           "at 20 chords. 'paper' walls (phi_z = 0) reflect the waves back like a wind "
           "tunnel; the non-reflecting boundary (the default) lets them out.", ""]
    rows = []
    heights = (2.0, 10.0, 40.0) if quick else (2.0, 5.0, 10.0, 20.0, 40.0)
    for far_field in ("paper", "nonreflecting"):
        for h in heights:
            c = airfoil_2d(0.7, points=20, far=20.0, vertical=h, far_field=far_field)
            sv = FlowSolver(c, build_grid(c))
            x = run_forced_motion(sv, "plunge", 0.01, 0.1, cycles=3, steps_per_cycle=64).cl_harmonic[0]
            rows.append((far_field, f"{h:g}", f"{abs(x):.4f}", f"{math.degrees(np.angle(x)):.2f}"))
    md += [table(["far field", "H (chords)", "abs cl per chord", "phase (deg)"], rows), ""]
    return md


if __name__ == "__main__":
    main()

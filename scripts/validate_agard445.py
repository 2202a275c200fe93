"""Validation on the AGARD 445.6 weakened wing (model 3 in air); writes
docs/validation/agard445.md from its parts.

Physics: the 3-D TSP flow over the 45-deg swept, 4 %-thick wall-mounted wing (half span,
a symmetry plane at the root), coupled every step to its four modes (the public mode
file, or a plate finite-element model of the same wing), flutter where the least-damped
mode's damping crosses zero in a sweep of the speed index V_I = U / (b_s omega_alpha
sqrt(mu)) at each test point's Mach number and density (cases/agard445_6/).

Parts (``--parts``, the others kept from their last run):
  modes       the file's and the plate's frequencies against the measured ones, masses
  slope       lift-curve slope of the planform as a flat plate at M 0.5 against a
              converged vortex lattice (aerowarp.analysis.vlm), half and full span
  gaf         generalized aerodynamic forces of modes 1-2 at k = 0.1 and 0.3 (M 0.499)
  boundary    the flutter boundary at the seven Mach numbers, file and plate modes
  convergence the boundary's sensitivity at M 0.901 and 0.960: grid, far field, time step,
              sub-iterations

    python scripts/validate_agard445.py [--parts modes,slope,gaf] [--device cuda:0]
        [--jobs 2] [--machs 0.901,0.96]

Cost: modes, slope and gaf about 5 minutes on the 2-core CPU. A flutter search runs the
bracket's responses (default 0.7, 1.0, 1.3 times the measured speed index; one more
beyond an end without a crossing) and two secant refinements, each response 1221 steps
on the 114 000-point half-span grid, about 4.5 minutes on one core of this CPU; --jobs N
runs N searches at once (each one process). The seven-point boundary of the file modes
takes about an hour on the 2 cores. The page gives each search's wall time and device.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases" / "agard445_6"
DOC = ROOT / "docs" / "validation" / "agard445.md"
PART_DIR = ROOT / "docs" / "validation" / "agard445_parts"
FIG = ROOT / "docs" / "validation" / "figures"
OUT = Path("/tmp/aerowarp_validate_agard445")

# Yates (NASA TM-100492, 1987) Table II: flutter speed index and omega_f / omega_alpha
MEASURED = {0.499: (0.4459, 0.5353), 0.678: (0.4174, 0.4722), 0.901: (0.3700, 0.4225),
            0.954: (0.3059, 0.3807), 0.960: (0.3076, 0.3648), 1.072: (0.3201, 0.3623),
            1.141: (0.4031, 0.4593)}
MEASURED_HZ = (9.60, 38.10, 50.70, 98.50)     # ground vibration test, modes 1-4
BRACKET = (0.7, 1.0, 1.3)                      # sweep points, times the measured V_I
EXTEND, EXTEND_FACTOR = 3, 1.3                 # responses beyond a bracket without a crossing


def describe_device(device: str) -> str:
    import warp as wp
    d = wp.get_device(device)
    return f"{device} ({d.name})"


def case_path(mach: float) -> Path:
    return CASES / (f"mach_{mach:.3f}".replace(".", "") + ".toml")


def with_plate_modes(case):
    """The case with the plate finite-element modes of plate_mach_0901.toml."""
    from aerowarp.case import load_case
    plate = load_case(CASES / "plate_mach_0901.toml").structure
    st = dataclasses.replace(plate, speed_index=case.structure.speed_index,
                             initial_q_dot=case.structure.initial_q_dot)
    return dataclasses.replace(case, structure=st)


# ------------------------------------------------------------------ modes
def modes(lines, args):
    from aerowarp.case import load_case
    from aerowarp.structure.from_case import modal_model_from_case
    file_case = load_case(case_path(0.901))
    plate_case = load_case(CASES / "plate_mach_0901.toml")
    f_file = modal_model_from_case(file_case).frequencies / (2 * math.pi)
    f_plate = modal_model_from_case(plate_case).frequencies / (2 * math.pi)
    lines += ["## 1. The modes", "",
              "The public mode file (four modes of the FE model Yates used; its generalized "
              "masses 0.08333 slug ft^2, the unit found in aerowarp/data/agard445/README.md) "
              "and aerowarp's own plate model of the same wing "
              "(`cases/agard445_6/plate_mach_0901.toml`: 10 x 12 Bogner-Fox-Schmit elements, "
              "laminated mahogany as the README quotes it, the fibres along the quarter-chord "
              "line (assumed), as thick as the 65A004 section everywhere, no tuning), against "
              "the ground vibration test (Yates, TM-100492):", "",
              "| mode | measured (Hz) | mode file (Hz) | error | plate (Hz) | error |",
              "|---|---|---|---|---|---|"]
    for i, name in enumerate(("1st bending", "1st torsion", "2nd bending", "2nd torsion")):
        lines.append(f"| {i + 1} {name} | {MEASURED_HZ[i]:.2f} | {f_file[i]:.3f} | "
                     f"{100 * (f_file[i] / MEASURED_HZ[i] - 1):+.1f} % | {f_plate[i]:.3f} | "
                     f"{100 * (f_plate[i] / MEASURED_HZ[i] - 1):+.1f} % |")
    mass = plate_mass_kg(plate_case)
    from aerowarp.units import SLUG
    panel = 0.1279 * SLUG
    lines += ["", f"The plate's panel is {mass:.3f} kg against the {panel:.3f} kg (0.1279 slug) "
              "the test's mass ratios imply (mu rho V_cone at all seven points): "
              f"{100 * (1 - mass / panel):.1f} % light, with the section's own thickness and "
              "the quoted density.", ""]


def plate_mass_kg(case, n=400):
    """rho times the volume of the section-thick panel (midpoint rule, n x n)."""
    from aerowarp.structure.from_case import _SectionThickness, _scales
    from aerowarp.units import SLUG_PER_FT3
    length = _scales(case)[0]
    w, p = case.wing.right, case.structure.plate
    t = _SectionThickness(w, length, p.min_thickness_ratio)
    u = (np.arange(n) + 0.5) / n
    eta, xi = np.meshgrid(u, u, indexing="ij")
    s = eta * w.semispan
    c = w.chord(s)
    thick = t((w.x_le(s) + xi * c) * length, s * length)
    volume = np.sum(thick * c * length) * w.semispan * length / n / n
    return float(volume * p.density * SLUG_PER_FT3)


# ------------------------------------------------------------------ slope
def flat_plate_case(span, points, semispan_points, mach=0.5):
    from aerowarp.case import load_case
    case = load_case(case_path(0.499))
    w = dataclasses.replace(case.wing.right, section="flat", thickness=0.0)
    return dataclasses.replace(
        case, wing=dataclasses.replace(case.wing, right=w),
        flow=dataclasses.replace(case.flow, mach=mach, alpha_deg=1.0, coefficients="linear",
                                 speed_index=None, density=None),
        grid=dataclasses.replace(case.grid, span=span, points_on_chord=points,
                                 points_on_semispan=semispan_points, edge_spacing=0.6 / points,
                                 tip_spacing=0.068 * 16 / semispan_points,
                                 plane_spacing=0.04 * 30 / points),
        structure=dataclasses.replace(case.structure, source="none", speed_index=None,
                                      initial_q_dot=[]))


def slope(lines, args):
    from aerowarp.analysis.vlm import vlm_lift_slope
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    w_semi, taper = 30.0 / 21.996, 14.496 / 21.996
    vlm = [(n, m, vlm_lift_slope(w_semi, 1.0, taper, 46.72, 0.5, n, m))
           for n, m in ((8, 40), (16, 80), (24, 120), (32, 160))]
    limit = 4.0 * vlm[3][2] - 3.0 * vlm[2][2]     # first order in 1/N: Richardson
    lines += ["## 2. Lift-curve slope at M 0.5", "",
              "The planform as a flat plate at 1 deg, M 0.5, linear TSP, against a vortex "
              "lattice with the Prandtl-Glauert (Goethert) rule (aerowarp.analysis.vlm: "
              "horseshoes on the quarter-chord lines, cosine spanwise spacing; per radian, "
              "on the planform area):", "",
              "| vortex lattice (chord x span panels) | CL_alpha |", "|---|---|"]
    lines += [f"| {n} x {m} | {s:.4f} |" for n, m, s in vlm]
    lines += [f"| extrapolated (first order in 1/N, 24 and 32) | {limit:.4f} |", "",
              "| TSP grid (span, points on chord x semispan) | points | iterations | "
              "CL_alpha | against the lattice |", "|---|---|---|---|---|"]
    for span, p, s in (("half", 20, 11), ("half", 30, 16), ("half", 45, 24), ("half", 60, 32),
                       ("full", 30, 16)):
        case = flat_plate_case(span, p, s)
        g = build_grid(case)
        solver = FlowSolver(case, g, device=args.device)
        r = solver.steady(max_iterations=8000, tolerance=1e-7)
        cl, cm = solver.section_loads()
        CL, _ = solver.total_loads(cl, cm)
        a = CL / math.radians(1.0)
        lines.append(f"| {span}, {p} x {s} | {g.size} | {r.iterations}"
                     f"{'' if r.converged else ' (not converged)'} | {a:.4f} | "
                     f"{100 * (a / limit - 1):+.2f} % |")
        print(f"  slope {span} {p}x{s}: {a:.4f}", flush=True)
    lines.append("")


# ------------------------------------------------------------------ gaf
def scaled_grid(grid, f):
    """The case's grid with f times the points (and 1/f the edge spacings) on the panel."""
    return dataclasses.replace(grid, points_on_chord=int(round(30 * f)),
                               points_on_semispan=int(round(16 * f)), edge_spacing=0.02 / f,
                               tip_spacing=0.068 / f, plane_spacing=0.04 / f)


def steady_gaf(case, device, amp=1e-3):
    """{j: [Q_1j, Q_2j]} at k = 0: the steady flow about the wing held in mode j (amp of
    its file amplitude) less the flow at rest, Q_ij = sum h_i Delta Cp_j dA."""
    from aerowarp.aeroelastic import free_stream, mode_shapes_on_grid
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    from aerowarp.structure.from_case import structure_from_case
    case = dataclasses.replace(case, structure=dataclasses.replace(case.structure,
                                                                   initial_q_dot=[]))
    g = build_grid(case)
    solver = FlowSolver(case, g, device=device)
    solver.steady()
    base = solver.state.numpy()
    cp_up, cp_lo = solver.surface_cp()
    dcp0 = cp_lo - cp_up
    cs = structure_from_case(case, free_stream(case))
    h, hx = mode_shapes_on_grid(cs.model, g, cs.length_per_chord)
    area = solver.point_areas() * g.wing_mask
    n = h.shape[0]
    solver.set_motion_shapes(h, hx)
    out = {}
    for j in (0, 1):
        q = np.zeros(n)
        q[j] = amp
        solver.state.load_numpy({**base, "q": q, "q_dot": np.zeros(n)})
        solver.update_tangency()
        res = solver.steady()
        if not res.converged:
            raise RuntimeError(f"steady flow held in mode {j + 1}: not converged")
        cp_up, cp_lo = solver.surface_cp()
        dcp = (cp_lo - cp_up - dcp0) / amp
        out[j] = [float(np.sum(h[i] * dcp * area)) for i in (0, 1)]
    return out


def gaf(lines, args):
    from aerowarp.aeroelastic import mode_shapes_on_grid
    from aerowarp.case import load_case
    from aerowarp.forced import run_forced_motion
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    from aerowarp.structure.from_case import structure_from_case
    from aerowarp.aeroelastic import free_stream
    from aerowarp.analysis.vlm import vlm_steady_loading
    from aerowarp.structure.spline import interpolate_modes
    case = load_case(case_path(0.499))
    case = dataclasses.replace(case, structure=dataclasses.replace(case.structure,
                                                                   initial_q_dot=[]))
    g = build_grid(case)
    solver = FlowSolver(case, g, device=args.device)
    steady = solver.steady()
    cs = structure_from_case(case, free_stream(case))
    h, hx = mode_shapes_on_grid(cs.model, g, cs.length_per_chord)
    area = solver.point_areas() * g.wing_mask
    base = solver.state.numpy()
    b_over_c = 0.5    # b_s / c: k on the root semichord, the reduced frequency per chord 2k
    rows = []
    for k in (0.1, 0.3):
        for j in (0, 1):
            solver.state.load_numpy({**base, "q": np.zeros(1), "q_dot": np.zeros(1)})
            solver.start_from_rest()
            r = run_forced_motion(solver, "mode", 1e-3, k / b_over_c, cycles=3,
                                  steps_per_cycle=64, mode_shape=(h[j], hx[j]))
            dcp = r.cp_harmonic[1] - r.cp_harmonic[0]
            rows.append((k, j, [complex(np.sum(h[i] * dcp * area)) for i in (0, 1)]))
            print(f"  gaf k {k} mode {j + 1}: {rows[-1][2]}", flush=True)
    lines += ["## 3. Generalized aerodynamic forces at M 0.499", "",
              "The case at the first test point (65A004, the paper's TSP coefficients, half "
              f"span, steady flow {steady.iterations} iterations), each of modes 1 and 2 "
              "driven harmonically (1e-3 of its file amplitude, 3 cycles of 64 steps, the last "
              "analysed); Q_ij = sum h_i Delta Cp_j dA (per unit q_j, reference chords^2, one "
              "panel), k = omega b_s / U on the root semichord:", "",
              "| k | driven mode j | Q_1j | Q_2j |", "|---|---|---|---|"]
    for k, j, q in rows:
        lines.append(f"| {k:g} | {j + 1} | {q[0].real:+.5f} {q[0].imag:+.5f}i | "
                     f"{q[1].real:+.5f} {q[1].imag:+.5f}i |")
    lines.append("")
    # k -> 0: the steady flow about the wing held in mode j (a fresh solver: the forced
    # runs leave their motion set), on the case; as a linear flat plate on three grids
    q0 = steady_gaf(case, args.device)
    plate = {}
    for f in (1.0, 1.5, 2.0):
        c = dataclasses.replace(case, flow=dataclasses.replace(case.flow, coefficients="linear"),
                                wing=dataclasses.replace(case.wing, right=dataclasses.replace(
                                    case.wing.right, section="flat", thickness=0.0)),
                                grid=scaled_grid(case.grid, f))
        plate[f] = steady_gaf(c, args.device)
        print(f"  gaf k 0, flat plate, grid x{f:g}: {plate[f]}", flush=True)
    lpc = cs.length_per_chord
    pl = case.wing.right
    semi, tip = pl.semispan / pl.root_chord, pl.tip_chord / pl.root_chord
    lattices = (8, 24), (16, 48), (32, 96)
    vlm = {}
    for nc, ns in lattices:
        def slope(x, y, j):
            _, hxj, _ = interpolate_modes(cs.model, np.column_stack([x, y]) * lpc)
            return hxj[j]
        for j in (0, 1):
            x, y, a, d = vlm_steady_loading(semi, 1.0, tip, lambda x, y: slope(x, y, j),
                                            pl.sweep_le_deg, case.flow.mach, nc, ns)
            hv, _, _ = interpolate_modes(cs.model, np.column_stack([x, y]) * lpc)
            vlm[nc, j] = [float(np.sum(hv[i] / lpc * d * a)) for i in (0, 1)]
    lines += ["", "k -> 0: the steady flow about the wing held in mode j (1e-3 of its file "
              "amplitude, less the flow at rest), Q_ij as above: the case (65A004, the paper's "
              "coefficients), and a flat plate with the linear TSP on the case's grid (30 x 16 "
              "points on the panel) and on grids 1.5 and 2 times finer in every direction "
              "(first-order extrapolation from the two finest: Q = 4 Q(x2) - 3 Q(x1.5)), "
              "against a vortex lattice of the planform (aerowarp.analysis.vlm, "
              "`vlm_steady_loading`: the mode's slope as normalwash, the Goethert rule for "
              f"M {case.flow.mach:g}, h_i at each bound vortex; chordwise x spanwise panels "
              "per half, extrapolated in 1/N from the two finest):", "",
              "| model | Q_11 | Q_21 | Q_12 | Q_22 |", "|---|---|---|---|---|"]

    def row(name, q, ref=None):
        cells = []
        for j, i in ((0, 0), (0, 1), (1, 0), (1, 1)):
            v = q[j][i]
            cells.append(f"{v:+.4f}" + ("" if ref is None else
                                         f" ({100 * (v / ref[j][i] - 1):+.1f} %)"))
        return f"| {name} | " + " | ".join(cells) + " |"

    ext_vlm = {j: [2.0 * vlm[32, j][i] - vlm[16, j][i] for i in (0, 1)] for j in (0, 1)}
    ext_tsp = {j: [4.0 * plate[2.0][j][i] - 3.0 * plate[1.5][j][i] for i in (0, 1)]
               for j in (0, 1)}
    for nc, ns in lattices:
        lines.append(row(f"lattice {nc} x {ns}", {j: vlm[nc, j] for j in (0, 1)}))
    lines.append(row("lattice, extrapolated", ext_vlm))
    for f in (1.0, 1.5, 2.0):
        lines.append(row(f"TSP flat plate, linear, grid x{f:g}", plate[f], ext_vlm))
    lines.append(row("TSP flat plate, extrapolated", ext_tsp, ext_vlm))
    lines.append(row("TSP, the case (65A004, paper's coefficients), grid x1", q0, ext_vlm))
    lines += ["", "Percentages against the extrapolated lattice. The TSP's forces converge to "
              "the lattice's at first order in the spacing; the torsion-weighted ones "
              "(Q_21, Q_22) carry the largest error on the case's grid."]
    lines.append("")


# ------------------------------------------------------------------ flutter
RESULTS = ROOT / "docs" / "validation" / "agard445_results.json"
STUDIES = {
    "1.5x grid": lambda c: dataclasses.replace(c, grid=scaled_grid(c.grid, 1.5)),
    "60 points on the chord": lambda c: dataclasses.replace(c, grid=dataclasses.replace(
        c.grid, points_on_chord=60, edge_spacing=0.01, plane_spacing=0.02)),
    # the downstream boundary stays where the case has it (4 chords near M 1: the cases'
    # heads say why); its own row says what it does at M 0.901
    "far field 14 chords": lambda c: dataclasses.replace(c, grid=dataclasses.replace(
        c.grid, vertical=14.0, upstream=20.0, beyond_tip=8.0)),
    "downstream 4 chords": lambda c: dataclasses.replace(c, grid=dataclasses.replace(
        c.grid, downstream=4.0)),
    "64 steps a period, 8 periods": lambda c: dataclasses.replace(c, time=dataclasses.replace(
        c.time, steps_per_cycle=64, steps=0)),      # the automatic length: 8 periods
    "8 periods": lambda c: dataclasses.replace(c, time=dataclasses.replace(
        c.time, steps=2 * c.time.steps)),
    "sub-iteration tolerance 1e-4": lambda c: dataclasses.replace(c, time=dataclasses.replace(
        c.time, subiteration_tolerance=1e-4, max_subiterations=192)),
}


def load_results() -> dict:
    return json.loads(RESULTS.read_text()) if RESULTS.exists() else {}


def record(key: str, row: dict) -> None:
    """RESULTS[key] = row, under a lock: searches in parallel processes write one file."""
    import fcntl
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    with open(RESULTS.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        results = load_results()
        results[key] = row
        tmp = RESULTS.with_suffix(".tmp")
        tmp.write_text(json.dumps(results, indent=1))
        tmp.replace(RESULTS)


def _worker_init(results, device):
    global RESULTS
    RESULTS = results
    from aerowarp.device import init_warp
    init_warp()


def run_searches(specs, args):
    """The searches ``specs`` ((model, mach, study) each), those not in RESULTS yet: one
    after the other, the responses of each in ``args.jobs`` processes (``--jobs 1`` or a
    single search), or the searches themselves in ``args.jobs`` processes, each serial
    (the better use of the cores: a search's refinements run one at a time)."""
    done = load_results()
    todo = [s for s in specs if args.force or f"{s[0]}|{s[1]:g}|{s[2]}" not in done]
    if args.jobs == 1 or len(todo) <= 1:
        for spec in todo:
            run_search(*spec, args)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    one = argparse.Namespace(**{**vars(args), "jobs": 1})
    n = min(args.jobs, len(todo))
    print(f"{len(todo)} searches in {n} processes", flush=True)
    with ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_worker_init, initargs=(RESULTS, args.device)) as ex:
        for f in [ex.submit(run_search, *spec, one) for spec in todo]:
            f.result()


def run_search(model, mach, study, args):
    """One speed-index search, kept in RESULTS (written after each, so a run cut short
    keeps what it finished); skipped when RESULTS has it."""
    from aerowarp.case import load_case
    from aerowarp.flutter import flutter_sweep
    from aerowarp.run import RunInterrupted
    key = f"{model}|{mach:g}|{study}"
    results = load_results()
    if key in results and not args.force:
        return results[key]
    tag = f"[{model} M {mach:g} {study}]"
    case = load_case(case_path(mach))
    if model == "plate":
        case = with_plate_modes(case)
    if study != "case":
        case = STUDIES[study](case)
    if args.steps:   # a smoke test of the pipeline, not a flutter point
        case = dataclasses.replace(case, time=dataclasses.replace(case.time, steps=args.steps))
    v_meas = MEASURED[mach][0]
    logged = []

    def log(line):
        print(f"{tag} {line}", flush=True)
        logged.append(line)
    t0 = time.time()
    values = [v_meas * f for f in args.bracket]
    first = None   # the lines of the first sweep: its kept responses are an earlier run's
    try:
        for attempt in range(EXTEND + 1):
            sw = flutter_sweep(case, "speed_index", values, jobs=args.jobs, refine=2,
                               device=args.device, resume=attempt > 0 or not args.force,
                               out_dir=args.work / key.replace("|", "_").replace(" ", "_"),
                               log=log)
            first = len(logged) if first is None else first
            zeta = [p["damping_ratio"] for p in sw.points if p["damping_ratio"] is not None]
            if sw.flutter[0].value is not None or not zeta:
                break
            # no crossing in the bracket: one more response beyond its end, the way the
            # damping falls (the responses done are taken from the folder)
            if min(zeta) > 0:
                values = sorted(values) + [max(values) * EXTEND_FACTOR]
            elif max(zeta) < 0:
                values = [min(values) / EXTEND_FACTOR] + sorted(values)
            else:
                break
            log(f"no crossing in {min(values):.4g} to {max(values):.4g}: the bracket extended")
    except RunInterrupted:     # stopped by a signal: nothing recorded, the finished
        raise                  # responses stay in the folder for the next run
    except Exception as exc:   # kept as a result: the page says what failed, the rest runs
        row = dict(model=model, mach=mach, study=study, speed_index=None,
                   frequency_ratio=None, responses=0, refined=0, seconds=time.time() - t0,
                   device=describe_device(args.device), error=f"{type(exc).__name__}: {exc}")
        record(key, row)
        print(f"  {key}: FAILED {row['error']}", flush=True)
        return row
    fp = sw.flutter[0]
    from aerowarp import __version__
    row = dict(model=model, mach=mach, study=study, aerowarp=__version__,
               speed_index=fp.speed_index,
               frequency_ratio=fp.frequency_ratio, responses=len(sw.points),
               refined=fp.refined, seconds=time.time() - t0, device=describe_device(args.device),
               bracket=list(args.bracket),
               kept_points=sum("(kept from point_" in x for x in logged[:first]),
               response_seconds=sum(p.get("wall_seconds", 0.0) for p in sw.points),
               steady=sw.steady,
               points=[dict(value=p["value"], damping_ratio=p["damping_ratio"],
                            frequency=p.get("frequency")) for p in sw.points])
    record(key, row)
    print(f"  {key}: V_I {fp.speed_index} omega_f/omega_a {fp.frequency_ratio} "
          f"({row['seconds']:.0f} s)", flush=True)
    return row


def short_device(row) -> str:
    """'H100', 'CPU' or both, for a table's column."""
    d = row["device"]
    names = [n for n in ("H100", "H200") if n in d] + (["CPU"] if "cpu" in d else [])
    return " + ".join(names) or d


def bracket(row) -> str:
    """'a - b': the search's nearest stable and unstable responses around its crossing
    (the speed index lies between; its error is at most their distance)."""
    pts = sorted((p for p in row.get("points", []) if p["damping_ratio"] is not None),
                 key=lambda p: p["value"])
    v = row["speed_index"]
    lo = [p["value"] for p in pts if p["value"] <= v and p["damping_ratio"] > 0]
    hi = [p["value"] for p in pts if p["value"] >= v and p["damping_ratio"] <= 0]
    return f"{lo[-1]:.4f} - {hi[0]:.4f}" if lo and hi else ""


def earlier_table(earlier, base, title: str) -> list:
    """Lines of a table of earlier searches against the current rows ``base`` ((model,
    mach) -> row); 'change': the current V_I against the earlier one. Empty if none."""
    pairs = [(r, base.get((r["model"], r["mach"]))) for r in
             sorted(earlier, key=lambda r: (r["model"], r["mach"]))]
    pairs = [(r, b) for r, b in pairs if b is not None and b["speed_index"] is not None
             and r["speed_index"] is not None]
    if not pairs:
        return []
    out = ["", f"{title}:", "",
           "| Mach | modes | V_I, earlier | above | change | omega_f/omega_a, earlier | above "
           "| bracket, earlier | seconds, earlier | device, release |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r, b in pairs:
        out.append(f"| {r['mach']:g} | {r['model']} | {r['speed_index']:.4f} | "
                   f"{b['speed_index']:.4f} | "
                   f"{100 * (b['speed_index'] / r['speed_index'] - 1):+.2f} % | "
                   f"{r['frequency_ratio']:.4f} | {b['frequency_ratio']:.4f} | {bracket(r)} | "
                   f"{r['seconds']:.0f} | {short_device(r)}, {r.get('aerowarp', '0.1.0')} |")
    return out


def boundary(lines, args):
    machs = args.machs or sorted(MEASURED)
    if not args.report_only:
        run_searches([(model, m, "case") for model in args.models.split(",") for m in machs],
                     args)
    res = load_results()
    rows = [r for r in res.values() if r["study"] == "case"]
    rows.sort(key=lambda r: (r["model"], r["mach"]))
    devices = sorted({r["device"] for r in rows})
    brackets = sorted({", ".join(f"{b:g}" for b in r.get("bracket", BRACKET)) for r in rows})
    lines += ["## 4. The flutter boundary", "",
              f"Each search: responses at ({'; '.join(brackets) or '0.7, 1.0, 1.3'}) times the "
              "measured speed index (the bracket only; nothing is fitted to it), then two "
              "refinements of the zero crossing of the flutter branch's damping (the least-damped "
              "mode of the unstable response, read on that branch at the stable one); "
              "'bracket': the stable and unstable responses nearest the crossing; "
              "each response from the steady flow with a kick of the first mode (q_1' = 0.001 "
              "per tau), the case's time step and length (cases/agard445_6/), automatic "
              f"sub-iterations. Device: {', '.join(devices) or 'none yet'}. 'seconds': the "
              "search's wall time; in brackets the responses taken from an earlier run of "
              "the same case (the search folder's point files; '-': not counted, the rows "
              "whose count took the kept steady flow too). 'release': the aerowarp version "
              "that ran the search (0.1.0 held the grid's shearing at the tip values "
              "outboard of the tips; 0.1.1 blends it over a chord, which moves the k -> 0 "
              "forces of modes 1 and 2 at M 0.499 by 0.34 % at most: docs/flow-solver.md, "
              "'Left').", "",
              "| Mach | measured V_I | measured omega_f/omega_a | modes | V_I | error | "
              "omega_f/omega_a | error | bracket | responses (kept) | seconds | device, release |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        v, w = MEASURED[r["mach"]]
        if r.get("error"):
            lines.append(f"| {r['mach']:g} | {v:.4f} | {w:.4f} | {r['model']} | failed: "
                         f"{r['error'][:120]} | | | | | | {r['seconds']:.0f} | "
                         f"{short_device(r)}, {r.get('aerowarp', '0.1.0')} |")
            continue
        if r["speed_index"] is None:
            lines.append(f"| {r['mach']:g} | {v:.4f} | {w:.4f} | {r['model']} | none in the "
                         f"bracket | | | | | {r['responses']} | {r['seconds']:.0f} | "
                         f"{short_device(r)}, {r.get('aerowarp', '0.1.0')} |")
            continue
        lines.append(f"| {r['mach']:g} | {v:.4f} | {w:.4f} | {r['model']} | "
                     f"{r['speed_index']:.4f} | {100 * (r['speed_index'] / v - 1):+.1f} % | "
                     f"{r['frequency_ratio']:.4f} | {100 * (r['frequency_ratio'] / w - 1):+.1f} % "
                     f"| {bracket(r)} "
                     f"| {r['responses']} ({r.get('kept_points', '-')}) | {r['seconds']:.0f} | "
                     f"{short_device(r)}, {r.get('aerowarp', '0.1.0')} |")
    for r in rows:
        if r.get("note"):
            lines += ["", f"M {r['mach']:g}, {r['model']} modes: {r['note']}."]
    base = {(r["model"], r["mach"]): r for r in rows}
    lines += earlier_table(
        [r for r in res.values() if r["study"] == "case on the CPU"], base,
        "The same searches on the 2-core CPU (earlier runs; their release in the row) "
        "against the rows above")
    lines += earlier_table(
        [r for r in res.values() if r["study"] == "case, 0.1.1"], base,
        "The same searches by release 0.1.1 (kept in the results file). Its wide brackets "
        "come from the refinement its GPU searches used: it interpolated between the "
        "bracket's ends, kept the far unstable end where the damping drops steeply, and "
        "crept toward the crossing; the search now takes the stable side's secant "
        "(docs/aeroelastic.md, 'The flutter point')")
    above = [100 * (r["speed_index"] / MEASURED[r["mach"]][0] - 1) for r in rows
             if r["mach"] > 1.0 and r["speed_index"]]
    if above:
        lines += ["", f"Above M 1 the speed index is {min(above):.0f} to {max(above):.0f} % "
                  "above the experiment with either model. docs/aeroelastic.md ('AGARD "
                  "445.6') says what was checked, and why the inviscid model is the likeliest "
                  "cause."]
    missing = [m for m in sorted(MEASURED) if not any(r["mach"] == m for r in rows)]
    if missing:
        lines += ["", "No search yet at M " + ", ".join(f"{m:g}" for m in missing) +
                  " (docs/aeroelastic.md, 'Left', says why)."]
    lines.append("")
    if rows and not args.steps:
        figure(rows)
        lines += ["![](figures/agard445_boundary.png)", ""]


def figure(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.5, 7), sharex=True)
    ms = sorted(MEASURED)
    a1.plot(ms, [MEASURED[m][0] for m in ms], "ks", label="experiment (Yates 1987)")
    a2.plot(ms, [MEASURED[m][1] for m in ms], "ks")
    for model, style in (("file", "o-"), ("plate", "^--")):
        r = sorted((x for x in rows if x["model"] == model and x["speed_index"] is not None),
                   key=lambda x: x["mach"])
        if r:
            err = []
            for x in r:   # the bracket: the nearest stable and unstable responses
                b = bracket(x)
                lo, hi = (float(t) for t in b.split(" - ")) if b else (x["speed_index"],) * 2
                err.append((x["speed_index"] - lo, hi - x["speed_index"]))
            a1.errorbar([x["mach"] for x in r], [x["speed_index"] for x in r],
                        yerr=np.array(err).T, fmt=style, capsize=3,
                        label=f"aerowarp, {model} modes (bar: bracket)")
            a2.plot([x["mach"] for x in r], [x["frequency_ratio"] for x in r], style)
    a1.set_ylabel("flutter speed index V_I")
    a2.set_ylabel("omega_f / omega_alpha")
    a2.set_xlabel("Mach")
    a1.legend()
    fig.suptitle("AGARD 445.6 weakened wing: flutter boundary")
    FIG.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIG / "agard445_boundary.png", dpi=110)
    plt.close(fig)


def convergence(lines, args):
    machs = args.machs or (0.901, 0.960)
    if not args.report_only:
        studies = args.studies.split(",") if args.studies else list(STUDIES)
        from aerowarp.case import load_case
        base = {m: load_case(case_path(m)) for m in machs}
        # a study that leaves a case as it is (downstream 4 chords at M 0.96) is its row
        run_searches([("file", m, study) for m in machs for study in ("case", *studies)
                      if study == "case" or STUDIES[study](base[m]) != base[m]], args)
    res = load_results()
    lines += ["## 5. Convergence of the flutter point", "",
              "The case: 30 x 16 points on the panel, boundaries 7 chords above and below "
              "(far cells capped at 0.5 chord), 10 local chords upstream, 10 downstream (4 at "
              "M 0.96, whose steady march diverges otherwise), 32 steps a period of mode 4 and 4 periods of "
              "mode 1 (1221 steps), sub-iteration tolerance 1e-3 (file modes). Each row "
              "changes one setting.", "",
              "| Mach | setting | V_I | change | omega_f/omega_a | change | responses | seconds "
              "| device, release |",
              "|---|---|---|---|---|---|---|---|---|"]
    for m in (0.901, 0.960):
        current = res.get(f"file|{m:g}|case")
        if current is None:
            continue
        found = {s_: res[f"file|{m:g}|{s_}"] for s_ in STUDIES if f"file|{m:g}|{s_}" in res}

        def case_of(release):
            """The case as run by ``release`` (a study is measured against its own code)."""
            if current.get("aerowarp", "0.1.0") == release:
                return current
            return res.get(f"file|{m:g}|case, {release}", current)
        releases = [r.get("aerowarp", "0.1.0") for r in found.values() if not r.get("baseline")]
        shown = case_of(max(set(releases), key=releases.count)) if releases else current
        lines.append(f"| {m:g} | the case | {shown['speed_index']:.4f} | | "
                     f"{shown['frequency_ratio']:.4f} | | {shown['responses']} | "
                     f"{shown['seconds']:.0f} | {shown['device']}, "
                     f"{shown.get('aerowarp', '0.1.0')} |")
        for study, r in found.items():
            b = res.get(r.get("baseline"))   # a row run beside another baseline
            if b is not None and b["speed_index"] is not None:
                study = f"{study} (against {b['device']}, {b.get('aerowarp', '0.1.0')}: " \
                        f"V_I {b['speed_index']:.4f})"
            else:
                b = case_of(r.get("aerowarp", "0.1.0"))
                if b is not shown:
                    study = f"{study} (against the case by {b.get('aerowarp', '0.1.0')}: " \
                            f"V_I {b['speed_index']:.4f})"
            tail = f"{r['device']}, {r.get('aerowarp', '0.1.0')}"
            if r["speed_index"] is None or b["speed_index"] is None:
                lines.append(f"| {m:g} | {study} | none | | | | {r['responses']} | "
                             f"{r['seconds']:.0f} | {tail} |")
                continue
            lines.append(f"| {m:g} | {study} | {r['speed_index']:.4f} | "
                         f"{100 * (r['speed_index'] / b['speed_index'] - 1):+.2f} % | "
                         f"{r['frequency_ratio']:.4f} | "
                         f"{100 * (r['frequency_ratio'] / b['frequency_ratio'] - 1):+.2f} % | "
                         f"{r['responses']} | {r['seconds']:.0f} | {tail} |")
    lines.append("")


PARTS = {"modes": modes, "slope": slope, "gaf": gaf, "boundary": boundary,
         "convergence": convergence}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--parts", default="modes,slope,gaf")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--jobs", type=int, default=2, help="flutter parts: processes (the "
                    "searches in parallel, each serial; one search: its responses)")
    ap.add_argument("--machs", type=lambda s: [float(x) for x in s.split(",")], default=None)
    ap.add_argument("--bracket", type=lambda s: [float(x) for x in s.split(",")],
                    default=list(BRACKET), help="flutter parts: the sweep's first speed "
                    "indices, times the measured one (default 0.7,1.0,1.3)")
    ap.add_argument("--studies", default=None, help="convergence: the settings to change, "
                    f"comma-separated (default all: {', '.join(STUDIES)})")
    ap.add_argument("--models", default="file,plate", help="boundary: 'file', 'plate' or both")
    ap.add_argument("--force", action="store_true", help="rerun searches already in the "
                    "results file (docs/validation/agard445_results.json)")
    ap.add_argument("--report-only", action="store_true", help="flutter parts: tables and "
                    "figure from the results file, no runs")
    ap.add_argument("--steps", type=int, default=0, help="smoke test: this many steps a "
                    "response (with --results elsewhere)")
    ap.add_argument("--work", type=Path, default=OUT, help="the searches' folders: histories "
                    "and finished responses, taken from there when a search runs again "
                    f"(default {OUT})")
    ap.add_argument("--results", type=Path, default=None, help="results file (default "
                    "docs/validation/agard445_results.json)")
    args = ap.parse_args()
    global RESULTS
    if args.results:
        RESULTS = args.results
    from aerowarp.device import init_warp
    init_warp()
    PART_DIR.mkdir(parents=True, exist_ok=True)
    args.work.mkdir(parents=True, exist_ok=True)
    for i, (name, fn) in enumerate(PARTS.items()):
        if name not in args.parts.split(","):
            continue
        t0 = time.time()
        print(f"{i + 1}. {name}", flush=True)
        lines = []
        fn(lines, args)
        if args.report_only and name in ("boundary", "convergence"):
            lines.append("*Tables from the results file (docs/validation/agard445_results."
                         "json); each search's wall time is in its row.*")
        else:
            lines.append(f"*Section run time: {(time.time() - t0) / 60:.1f} minutes on "
                         f"{args.device}.*")
        if args.steps:
            print("\n".join(lines))     # a smoke test writes no page
            continue
        (PART_DIR / f"{i + 1:02d}_{name}.md").write_text("\n".join(lines) + "\n")
    if args.steps:
        return 0
    head = ["# Validation: AGARD 445.6 weakened wing (model 3 in air)", "",
            "Written by `python scripts/validate_agard445.py` (parts rerun with `--parts`). "
            "The experiment: Yates, NASA TM-100492 (1987), Table II. float64.", ""]
    body = [p.read_text() for p in sorted(PART_DIR.glob("*.md"))]
    DOC.write_text("\n".join(head) + "\n" + "\n".join(body))
    print(f"wrote {DOC}")


if __name__ == "__main__":
    sys.exit(main())

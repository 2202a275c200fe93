"""Guruswamy & Tu's study of modal symmetry (../shared/paper/), reproduced and carried to
flutter boundaries; writes docs/paper/README.md (or docs/paper/quick/ with --quick) and its
figures.

Physics: the 3-D unsteady TSP flow over full-span wing-body configurations (the paper's
coefficients, the body condition on the Cartesian grid), coupled every time step to the
plate finite-element modes of the wing panels (body rigid), mirrored to symmetric or
antisymmetric full-span sets:
  rae        Figs. 3-4: the grid and the steady body pressures of the RAE wing-body
             (Wing A on a stand-in body: cases/paper/rae_wing_body.toml)
  cylinder   Fig. 5: unsteady pressures of a rectangular wing in pitch, on a cylinder and
             wall-mounted
  modes      Figs. 7-8: symmetric and antisymmetric modes of the rectangular wing-body
  loads      Figs. 9-10: spanwise lift and moment (magnitude, phase) of the first twisting
             mode, symmetric against antisymmetric, k = 0.2, M 0.795 to 0.905
  boundary   the flutter dynamic pressure at the five Mach numbers, both symmetries; the
             responses of Figs. 11-14 are the searches' responses at the paper's pressures
  fighter    Figs. 15-17: the YF-17-class wing-body at M 0.90, 30 000 ft: modes, responses
             and flutter points, both symmetries
  store      beyond the paper: a tip store on the right wing only (asymmetric modes of two
             panels), its flutter point at M 0.875 against the clean wing's

    python scripts/reproduce_paper.py --quick          # coarse grids: what to run first
    python scripts/reproduce_paper.py [--parts loads,boundary] [--device cuda:0] [--jobs 4]

Cost: --quick about 20 minutes on a 2-core CPU (grids of about 50 000 points, 8 steps a
period of the highest mode with 6 sub-iterations a step). The full study (the paper's
82 x 50 x 48-class grids, 16 steps a period with automatic sub-iterations, the loads also on
a grid 1.5 times finer) takes hours on the CPU; the page gives each part's wall time.
Parts not asked for keep their last results (results.json beside the page).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from aerowarp import __version__

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases" / "paper"
PARTS = ("rae", "cylinder", "modes", "loads", "boundary", "fighter", "store")
MACHS = (0.795, 0.836, 0.851, 0.875, 0.905)
PAPER_Q = {0.795: 1.28, 0.875: 1.40, 0.905: 1.10}     # psi, Figs. 11-13
# The paper: the antisymmetric flutter dynamic pressure below the symmetric one by 4.8 %
# at M 0.795 and by under 2 % at 0.875, the switch (antisymmetric higher) at 0.905.
PAPER_ANTISYM = {0.795: "-4.8 %", 0.875: "under -2 %", 0.905: "higher (switch)"}
# First responses of a search, times the paper's pressure at that Mach number (the paper's
# own pressure first: Figs. 11-14). The assumed plate's flutter lies well above the paper's
# pressures (its first twisting frequency falls towards the bending one with q), so the
# bracket is wide and grows by EXTEND, EXTENSIONS times, beyond an end without a crossing.
BRACKET = (1.0, 2.0, 3.0)
EXTEND, EXTENSIONS = 1.5, 3
K_LOADS = 0.2                   # the paper's reduced frequency of Figs. 9-10 (full chord)


@dataclasses.dataclass(frozen=True)
class Level:
    """Grids and time steps of one run of the study."""
    name: str
    grid: dict            # overrides per configuration ('rect', 'fighter', 'rae', 'cyl')
    steps_per_cycle: int  # a period of the highest mode
    subiterations: int    # 0: automatic
    periods: float        # response length, periods of the lowest mode
    refine: int
    forced_steps: int     # steps a cycle of the forced motions
    forced_cycles: int
    loads_grids: tuple    # grids of Figs. 9-10


COARSE = dict(points_on_chord=16, edge_spacing=0.04, upstream=5.0, downstream=5.0,
              vertical=5.0, beyond_tip=3.0, max_stretch=1.3)
QUICK = Level("quick", {"rect": dict(COARSE, points_on_semispan=10, tip_spacing=0.14,
                                     plane_spacing=0.1),
                        "fighter": dict(COARSE, points_on_semispan=8, tip_spacing=0.1,
                                        plane_spacing=0.08, beyond_tip=2.0),
                        "rae": dict(COARSE, points_on_semispan=10, tip_spacing=0.1,
                                    plane_spacing=0.08),
                        "cyl": dict(COARSE, points_on_semispan=12, tip_spacing=0.08,
                                    plane_spacing=0.06)},
              8, 6, 2.0, 2, 32, 2, ("quick",))
FULL = Level("full", {"rect": {}, "fighter": {}, "rae": {}, "cyl": {}}, 16, 0, 3.0, 2, 64, 3,
             ("paper", "fine"))
FINE = dict(points_on_chord=45, edge_spacing=0.0133, points_on_semispan=18, tip_spacing=0.093,
            plane_spacing=0.04)


def log(*a):
    print(*a, flush=True)


def q_reference(mach: float) -> float:
    """The paper's dynamic pressure near flutter (psi): its Figs. 11-13, interpolated at the
    two Mach numbers of Fig. 14 it does not state."""
    m = sorted(PAPER_Q)
    return float(np.interp(mach, m, [PAPER_Q[k] for k in m]))


# ------------------------------------------------------------------ cases
def load(name):
    from aerowarp.case import load_case
    return load_case(CASES / f"{name}.toml")


def with_grid(case, overrides):
    return dataclasses.replace(case, grid=dataclasses.replace(case.grid, **overrides))


def with_structure(case, **kw):
    return dataclasses.replace(case, structure=dataclasses.replace(case.structure, **kw))


def with_time(case, level: Level, periods: float | None = None):
    """The level's time step and a response of ``periods`` (default ``level.periods``)
    periods of mode 1."""
    from aerowarp.structure.from_case import modal_model_from_case
    f = modal_model_from_case(case).frequencies
    periods = level.periods if periods is None else periods
    steps = int(math.ceil(periods * f.max() / f.min() * level.steps_per_cycle))
    return dataclasses.replace(case, time=dataclasses.replace(
        case.time, steps_per_cycle=level.steps_per_cycle, subiterations=level.subiterations,
        steps=steps))


def rect_case(level: Level, symmetry="symmetric", grid="level", name="rectangular_wing_body"):
    case = load(name)
    if grid == "fine":
        case = with_grid(case, FINE)
    elif grid != "paper":
        case = with_grid(case, level.grid["rect"])
    if name == "rectangular_wing_body":
        case = with_structure(case, symmetry=symmetry)
    return with_time(case, level)


def device_name(device):
    import warp as wp
    return f"{device} ({wp.get_device(device).name})"


# ------------------------------------------------------------------ figures
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def stations(grid, root_y=0.0):
    """Wing stations (j) outboard of the body (|y| > root_y, chords), their y and strip
    widths (chords)."""
    from aerowarp.loads import span_weights
    j = np.nonzero(grid.span_mask & (np.abs(grid.y) > root_y))[0]
    return j, grid.y[j], span_weights(grid)[j] / grid.chord[j]


# ------------------------------------------------------------------ parts
def part_rae(res, args, level, figs):
    """Figs. 3-4: the grid and the steady body pressures of the RAE wing-body."""
    from aerowarp.grid import build_grid
    from aerowarp.loads import section_loads, total_loads
    from aerowarp.plots import plot_grid
    from aerowarp.solver import FlowSolver
    case = load("rae_wing_body")
    if level.name == "quick":
        case = with_grid(case, level.grid["rae"])
    g = build_grid(case)
    plot_grid(g, figs / "fig3_rae_grid.png", title="RAE wing-body (stand-in body): grid")
    s = FlowSolver(case, g, device=args.device)
    r = s.steady(case.time.steady_steps, case.time.steady_tolerance)
    body = s.body_surface()
    cpu, cpl = s.surface_cp()
    cl, cm = section_loads(g, cpu, cpl, 0.25)
    CL, CM = total_loads(g, cl, cm)
    L = case.body.length
    xs = (body.x - case.body.x_nose) / L
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    table = {}
    for a, lab in ((90, "top"), (0, "side"), (-90, "bottom")):
        cp = body.cp_generator(a)
        ax[0].plot(xs, cp, label=f"{lab} ({a} deg)")
        table[lab] = cp
    ax[0].invert_yaxis()
    ax[0].set(xlabel="x / body length", ylabel="Cp", title=f"body pressures, M {case.flow.mach}, "
              f"alpha {case.flow.alpha_deg} deg")
    ax[0].axvspan(0.48, 0.48 + 1.0 / L, color="0.9", label="root chord (the side "
                  "generator runs along the wing root)")
    ax[0].legend()
    j, y, _ = stations(g, case.wing.right.root_y / case.reference_chord)
    for part in (y < 0, y > 0):
        ax[1].plot(y[part], cl[j][part], "o-", color="C0")
    ax[1].set(xlabel="y / c", ylabel="section cl", title=f"wing loading, CL {CL:.4f}")
    fig.tight_layout()
    fig.savefig(figs / "fig4_rae_body_cp.png", dpi=110)
    plt.close(fig)
    on = np.isfinite(table["top"])
    res["rae"] = {"grid": list(g.shape), "iterations": r.iterations, "converged": r.converged,
                  "residual": r.residual[-1][1] if r.residual else None, "CL": float(CL),
                  "cp_top_min": float(np.nanmin(table["top"])),
                  "x_cp_top_min": float(xs[on][np.nanargmin(table["top"][on])]),
                  "cp_bottom_max": float(np.nanmax(table["bottom"]))}


def part_cylinder(res, args, level, figs):
    """Fig. 5: unsteady pressures of the rectangular wing pitching at k 0.2, M 0.7, on a
    cylinder and wall-mounted, at the same fraction of the exposed semispan."""
    from aerowarp.case import load_case
    from aerowarp.forced import run_forced_motion
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    out, plt = {}, _plt()
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for name, style in (("rectangular_wing_cylinder_pitch", "-"),
                        ("rectangular_wing_alone_pitch", "--")):
        case = load_case(ROOT / "cases" / f"{name}.toml")
        if level.name == "quick":
            case = with_grid(case, level.grid["cyl"])
        g = build_grid(case)
        s = FlowSolver(case, g, device=args.device)
        s.steady(case.time.steady_steps, case.time.steady_tolerance)
        m = case.motion
        r = run_forced_motion(s, "pitch", math.radians(m.amplitude), m.reduced_frequency,
                              cycles=level.forced_cycles, steps_per_cycle=level.forced_steps,
                              subiterations=0, pitch_axis=m.pitch_axis,   # automatic, as
                              moment_axis=m.pitch_axis)                   # the loads part
        p = case.wing.right
        frac = 0.5
        yt = (p.root_y + frac * p.semispan) / case.reference_chord
        jj = int(np.argmin(np.abs(g.y - yt)))
        dcp = (r.cp_harmonic[1] - r.cp_harmonic[0])[:, jj]
        on = (g.xi > 0) & (g.xi < 1)
        x = g.xi[on]
        lab = "wing-cylinder" if "cylinder" in name else "wing alone"
        ax[0].plot(x, dcp[on].real, style, label=lab)
        ax[1].plot(x, dcp[on].imag, style, label=lab)
        out[lab] = {"grid": list(g.shape), "station_fraction": float(
            (abs(g.y[jj]) * case.reference_chord - p.root_y) / p.semispan),
            "cl": [float(r.cl_harmonic[jj].real), float(r.cl_harmonic[jj].imag)],
            "cm": [float(r.cm_harmonic[jj].real), float(r.cm_harmonic[jj].imag)]}
    for a, t in zip(ax, ("real", "imaginary")):
        a.set(xlabel="x / c", ylabel=f"Delta Cp per radian, {t} part",
              title="pitch about c/4, k 0.2, M 0.7, half the exposed semispan")
        a.legend()
    fig.tight_layout()
    fig.savefig(figs / "fig5_unsteady_cp.png", dpi=110)
    plt.close(fig)
    res["cylinder"] = out


def part_modes(res, args, level, figs):
    """Figs. 7-8: the symmetric and antisymmetric modes (and the fighter's, Fig. 16)."""
    from aerowarp.plots import plot_modes
    from aerowarp.structure.from_case import modal_model_from_case
    out = {}
    for key, case, fig in (("symmetric", rect_case(level, "symmetric"), "fig7_modes_symmetric"),
                           ("antisymmetric", rect_case(level, "antisymmetric"),
                            "fig8_modes_antisymmetric"),
                           ("fighter", load("fighter_wing_body"), "fig16_fighter_modes"),
                           ("store", load("rectangular_wing_body_store"), "store_modes")):
        m = modal_model_from_case(case)
        plot_modes(m, figs / f"{fig}.png", title=f"{case.case.name}: {key} modes")
        out[key] = {"hz": [float(f) for f in m.frequencies / (2 * np.pi)],
                    "generalized_masses": [float(x) for x in m.generalized_masses],
                    "names": list(m.names)}
    res["modes"] = out


def forced_loads(case, level, device):
    """Spanwise first harmonics of cl and cm (about c/4), per unit q/c, of the first twisting
    mode (mode 2 of the plate: bending, twisting, ...) at k = 0.2, of the symmetric and the
    antisymmetric set, both from the same steady flow."""
    from aerowarp.aeroelastic import mode_shapes_on_grid
    from aerowarp.forced import run_forced_motion
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    from aerowarp.structure.from_case import model_length_per_chord, modal_model_from_case
    g = build_grid(case)
    s = FlowSolver(case, g, device=device)
    st = s.steady(case.time.steady_steps, case.time.steady_tolerance)
    base = s.save_state()
    lpc = model_length_per_chord(case)
    j, y, w = stations(g, case.wing.right.root_y / case.reference_chord)
    side = np.sign(y)    # the antisymmetric mode moves the left panel the other way
    out = {}
    for sym in ("symmetric", "antisymmetric"):
        model = modal_model_from_case(with_structure(case, symmetry=sym))
        h, hx = mode_shapes_on_grid(model, g, lpc)
        twist = 1
        s.state.assign(base)
        s.start_from_rest()
        amplitude = 0.002 * lpc          # q: 0.2 % of the chord of largest deflection
        r = run_forced_motion(s, "mode", amplitude, K_LOADS, cycles=level.forced_cycles,
                              steps_per_cycle=level.forced_steps, subiterations=0,
                              mode_shape=(h[twist], hx[twist]), moment_axis=0.25)
        per = lpc * (side if sym == "antisymmetric" else 1.0)   # per unit local q / c
        out[sym] = {"grid": list(g.shape), "steady_iterations": st.iterations,
                    "steady_converged": st.converged, "mode": model.names[twist],
                    "y": y.tolist(), "w": w.tolist(),
                    "cl": [[c.real, c.imag] for c in r.cl_harmonic[j] * per],
                    "cm": [[c.real, c.imag] for c in r.cm_harmonic[j] * per]}
    return out


def _cx(a):
    a = np.asarray(a)
    return a[:, 0] + 1j * a[:, 1]


def span_fraction_higher(sym, anti, w):
    """Fraction of the span where the symmetric magnitude exceeds the antisymmetric."""
    w = np.asarray(w)
    return float(np.sum(w * (np.abs(sym) > np.abs(anti))) / np.sum(w))


def part_loads(res, args, level, figs):
    """Figs. 9-10 on each of the level's grids."""
    out = {}
    for gname in level.loads_grids:     # one process: the runs share its compiled kernels
        for m in MACHS:
            case = rect_case(level, grid="level" if gname == "quick" else gname)
            case = dataclasses.replace(case, flow=dataclasses.replace(case.flow, mach=m))
            t0 = time.time()
            r = forced_loads(case, level, args.device)
            r["seconds"] = time.time() - t0
            log(f"  loads {gname} M {m}: {r['seconds']:.0f} s")
            out.setdefault(gname, {})[f"{m:g}"] = r
    plt = _plt()
    color = {"symmetric": "C0", "antisymmetric": "C1"}
    for gname, per_m in out.items():
        for what, fig_no in (("cl", 9), ("cm", 10)):
            fig, ax = plt.subplots(2, len(MACHS), figsize=(3.2 * len(MACHS), 6), sharex=True)
            for i, m in enumerate(MACHS):
                d = per_m[f"{m:g}"]
                y = np.asarray(d["symmetric"]["y"])
                for sym, style in (("symmetric", "-"), ("antisymmetric", "--")):
                    c = _cx(d[sym][what])
                    for part in (y < 0, y > 0):        # each panel its own line
                        ax[0, i].plot(y[part], np.abs(c[part]), style, color=color[sym],
                                      label=sym if part[-1] else None)
                        ax[1, i].plot(y[part], np.degrees(np.angle(c[part])) % 360.0, style,
                                      color=color[sym])
                ax[0, i].set_title(f"M {m}")
                ax[1, i].set_xlabel("y / c")
            ax[0, 0].set_ylabel(f"|{what}| per unit local q/c")
            ax[1, 0].set_ylabel(f"phase of {what} (deg)")
            ax[0, 0].legend(fontsize=8)
            fig.suptitle(f"Fig. {fig_no}: first twisting mode, k 0.2, grid {gname} "
                         f"{tuple(per_m[f'{MACHS[0]:g}']['symmetric']['grid'])}")
            fig.tight_layout()
            fig.savefig(figs / f"fig{fig_no}_{what}_{gname}.png", dpi=100)
            plt.close(fig)
        for m in MACHS:
            d = per_m[f"{m:g}"]
            w = d["symmetric"]["w"]
            for what in ("cl", "cm"):
                s, a = _cx(d["symmetric"][what]), _cx(d["antisymmetric"][what])
                d[f"{what}_sym_higher"] = span_fraction_higher(s, a, w)
                d[f"{what}_max_difference"] = float(np.max(np.abs(np.abs(s) - np.abs(a)))
                                                    / np.max(np.abs(s)))
    res["loads"] = out


# ------------------------------------------------------------------ flutter searches
class Cluster:
    """One local Dask cluster that every search of the study shares."""

    def __init__(self, jobs):
        self.jobs = jobs
        self.cluster = self.client = None
        if jobs > 1:     # one client for all the searches' threads (Client is thread-safe)
            from dask.distributed import Client, LocalCluster
            self.cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                        dashboard_address=":0")
            self.client = Client(self.cluster)

    @property
    def address(self):
        return None if self.cluster is None else self.cluster.scheduler_address

    def close(self):
        if self.cluster is not None:
            self.client.close()
            self.cluster.close()


def search(case, values, mach, out, cluster, device, refine, tag):
    """A flutter search of ``case`` over the dynamic pressure at ``mach``: ``values`` first,
    EXTEND up to EXTENSIONS times beyond an end without a crossing, then ``refine``
    refinements."""
    from aerowarp.flutter import flutter_sweep
    t0 = time.time()
    vals = sorted(values)
    quiet = lambda *a: None   # noqa: E731
    kw = dict(machs=[mach], device=device, out_dir=out, log=quiet,
              jobs=1 if cluster.client is None else None, client=cluster.client)
    sw = flutter_sweep(case, "dynamic_pressure", vals, refine=0, **kw)
    for _ in range(EXTENSIONS):
        if sw.flutter[0].value is not None:
            break
        z = [p["damping_ratio"] for p in sorted(sw.points, key=lambda p: p["value"])]
        if all(d is not None and d > 0 for d in z):
            vals = vals + [vals[-1] * EXTEND]
        elif all(d is not None and d <= 0 for d in z):
            vals = [vals[0] / EXTEND] + vals
        else:
            break
        sw = flutter_sweep(case, "dynamic_pressure", vals, refine=0, **kw)
    if refine and sw.flutter[0].value is not None:
        sw = flutter_sweep(case, "dynamic_pressure", vals, refine=refine, **kw)
    fp = sw.flutter[0]
    pts = sorted(sw.points, key=lambda p: p["value"])
    log(f"  {tag}: q_f {fp.value if fp.value is None else round(fp.value, 4)} psi "
        f"({len(pts)} responses, {time.time() - t0:.0f} s)")
    return {"q_flutter": fp.value, "k_flutter": fp.frequency, "hz_flutter":
            None if fp.frequency_rad_per_s is None else fp.frequency_rad_per_s / (2 * math.pi),
            "bracket": list(fp.bracket), "refined": fp.refined, "seconds": time.time() - t0,
            "steady": sw.steady,
            "points": [dict({k: p.get(k) for k in ("value", "damping_ratio", "frequency",
                                                  "steps", "wall_seconds")},
                            poles=[{k: q[k] for k in ("frequency", "damping_ratio",
                                                      "amplitude")}
                                   for q in p.get("poles") or [] if q["frequency"] > 0])
                       for p in pts],
            "responses": {f"{p['value']:.6g}": {"t": (np.asarray(p["history"]["tau"])
                                                      * p["seconds_per_tau"]).tolist(),
                                                "q": np.asarray(p["history"]["q"]).tolist()}
                          for p in pts if "history" in p}}


def run_searches(jobs_list, cluster, args, level):
    """Run the searches of ``jobs_list`` [(tag, case, values, mach, out)] side by side on the
    shared cluster (threads here; the responses run on its workers)."""
    n = max(1, len(jobs_list)) if cluster.address else 1
    with ThreadPoolExecutor(n) as pool:
        futures = {tag: pool.submit(search, case, values, mach, out, cluster, args.device,
                                    level.refine, tag)
                   for tag, case, values, mach, out in jobs_list}
        return {tag: f.result() for tag, f in futures.items()}


def part_boundary(res, args, level, figs, cluster, work):
    jobs = []
    for sym in ("symmetric", "antisymmetric"):
        case = rect_case(level, sym)
        for m in args.boundary_machs:
            values = [round(b * q_reference(m), 4) for b in BRACKET]
            jobs.append((f"{sym} M {m}", case, values, m, work / f"{sym}_M{m:g}"))
    t0 = time.time()
    out = run_searches(jobs, cluster, args, level)
    ms = list(args.boundary_machs)
    res["boundary"] = {"searches": out, "seconds": time.time() - t0, "machs": ms,
                       "grid": list(build_shape(rect_case(level))),
                       "steps": rect_case(level).time.steps}
    boundary_figure(res, figs)
    response_figures(out, figs, ms)


def boundary_figure(res, figs):
    """q_f against Mach, both symmetries, each point's bracket as its error bar."""
    b = res["boundary"]
    ms = b.get("machs", MACHS)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for sym, mk, dx in (("symmetric", "o-", -0.001), ("antisymmetric", "s--", 0.001)):
        rs = [b["searches"][f"{sym} M {m}"] for m in ms]
        q = np.array([np.nan if r["q_flutter"] is None else r["q_flutter"] for r in rs])
        lo = np.array([r["bracket"][0] if r["bracket"] else np.nan for r in rs])
        hi = np.array([r["bracket"][1] if r["bracket"] else np.nan for r in rs])
        ax.errorbar(np.array(ms) + dx, q, yerr=[q - lo, hi - q], fmt=mk, capsize=3,
                    label=f"{sym} (bar: the bracket)")
    ax.plot(list(PAPER_Q), list(PAPER_Q.values()), "k^", mfc="none",
            label="the paper's responses (near its flutter)")
    ax.set(xlabel="Mach", ylabel="flutter dynamic pressure (psi)",
           title="rectangular wing-body: flutter boundary")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(figs / "flutter_boundary.png", dpi=110)
    plt.close(fig)


def build_shape(case):
    from aerowarp.grid import build_grid
    return build_grid(case).shape


def _response_at(search_result, q):
    r = search_result["responses"]
    key = min(r, key=lambda k: abs(float(k) - q))
    return float(key), r[key]


def response_figures(out, figs, ms=MACHS):
    """Figs. 11-13 (modes 1-3 at the paper's pressures) and Fig. 14 (mode 2, five Machs)."""
    plt = _plt()
    for no, m in zip((11, 12, 13), sorted(PAPER_Q)):
        if m not in ms:
            continue
        fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
        for sym, style in (("symmetric", "-"), ("antisymmetric", "--")):
            qv, r = _response_at(out[f"{sym} M {m}"], PAPER_Q[m])
            t, q = np.asarray(r["t"]), np.asarray(r["q"])
            for i in range(3):
                ax[i].plot(t, q[:, i] / (q[0, i] if q[0, i] else 1.0), style,
                           label=f"{sym} (q {qv:.3g} psi)")
                ax[i].set_ylabel(f"q{i + 1} / q{i + 1}(0)" if q[0, i] else f"q{i + 1}")
        ax[0].legend(fontsize=8)
        ax[-1].set_xlabel("t (s)")
        fig.suptitle(f"Fig. {no}: responses at M {m}, q {PAPER_Q[m]} psi")
        fig.tight_layout()
        fig.savefig(figs / f"fig{no}_responses_M{m:g}.png", dpi=100)
        plt.close(fig)
    fig, ax = plt.subplots(len(ms), 1, figsize=(7, 2 * len(ms) + 1), sharex=True,
                           squeeze=False)
    ax = ax[:, 0]
    for i, m in enumerate(ms):
        for sym, style in (("symmetric", "-"), ("antisymmetric", "--")):
            qv, r = _response_at(out[f"{sym} M {m}"], q_reference(m))
            q = np.asarray(r["q"])
            ax[i].plot(r["t"], q[:, 1] / q[0, 1], style, label=sym)
        ax[i].set_ylabel(f"M {m}\nq2/q2(0)")
        ax[i].text(0.99, 0.9, f"q {q_reference(m):.3g} psi", transform=ax[i].transAxes,
                   ha="right", va="top", fontsize=8)
    ax[0].legend(fontsize=8)
    ax[-1].set_xlabel("t (s)")
    fig.suptitle("Fig. 14: second mode (twisting), five Mach numbers")
    fig.tight_layout()
    fig.savefig(figs / "fig14_mode2.png", dpi=100)
    plt.close(fig)


def fighter_sweep_case(level, sym):
    from ambiance import Atmosphere
    case = load("fighter_wing_body")
    if level.name == "quick":
        case = with_grid(case, level.grid["fighter"])
    case = with_structure(case, symmetry=sym)
    atm = Atmosphere(case.flow.altitude * 0.3048)
    a = float(atm.speed_of_sound[0]) / 0.3048
    rho = float(atm.density[0]) / 515.378818
    q = 0.5 * rho * (case.flow.mach * a) ** 2 / 144.0      # psi
    case = dataclasses.replace(case, flow=dataclasses.replace(
        case.flow, altitude=None, speed_of_sound=a, dynamic_pressure=q))
    # its modes lie closer together (3.9 to 1 against 17.5 to 1): twice the periods of mode 1
    return with_time(case, level, 2 * level.periods), q, rho, a


def part_fighter(res, args, level, figs, cluster, work):
    from aerowarp.grid import build_grid
    from aerowarp.plots import plot_grid
    jobs, facts = [], {}
    for sym in ("symmetric", "antisymmetric"):
        case, q, rho, a = fighter_sweep_case(level, sym)
        facts = {"q_30kft_psi": q, "rho_slug_ft3": rho, "a_ft_s": a,
                 "grid": list(build_shape(case)), "steps": case.time.steps}
        jobs.append((f"fighter {sym}", case, [q, 1.6 * q, 2.56 * q], case.flow.mach,
                     work / f"fighter_{sym}"))
    plot_grid(build_grid(jobs[0][1]), figs / "fig15_fighter_grid.png",
              title="YF-17-class wing-body: grid")
    t0 = time.time()
    out = run_searches(jobs, cluster, args, level)
    res["fighter"] = dict(facts, searches=out, seconds=time.time() - t0)
    plt = _plt()
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for sym, style in (("symmetric", "-"), ("antisymmetric", "--")):
        qv, r = _response_at(out[f"fighter {sym}"], facts["q_30kft_psi"])
        q = np.asarray(r["q"])
        for i in range(2):
            ax[i].plot(r["t"], q[:, i] / (q[0, 0]), style, label=sym)
            ax[i].set_ylabel(f"q{i + 1} / q1(0)")
    ax[0].legend()
    ax[-1].set_xlabel("t (s)")
    fig.suptitle(f"Fig. 17: fighter, M 0.90, 30 000 ft (q {facts['q_30kft_psi']:.3g} psi)")
    fig.tight_layout()
    fig.savefig(figs / "fig17_fighter_responses.png", dpi=100)
    plt.close(fig)


def part_store(res, args, level, figs, cluster, work):
    m = 0.875
    case = rect_case(level, name="rectangular_wing_body_store")
    values = [round(b * q_reference(m), 4) for b in BRACKET]
    t0 = time.time()
    out = run_searches([("store M 0.875", case, values, m, work / "store_M0.875")], cluster,
                       args, level)
    res["store"] = dict(out["store M 0.875"], seconds=time.time() - t0, mach=m)


# ------------------------------------------------------------------ the page
def identified_damping(search_result, q, channel=None):
    """(damping ratio, omega c / U) identified in the response nearest ``q``: of its least-
    damped mode, or with ``channel`` (0-based) of the pole strongest in that generalized
    coordinate (the paper's Figs. 11-14 compare the modes' responses one by one)."""
    p = min(search_result["points"], key=lambda p: abs(p["value"] - q))
    if channel is None:
        return p["damping_ratio"], p["frequency"]
    poles = p.get("poles") or []
    if not poles:
        return None, None
    best = max(poles, key=lambda r: r["amplitude"][channel])
    return best["damping_ratio"], best["frequency"]


def unconverged(search_result) -> str:
    """'' when the search's steady flow converged, else what it ended at."""
    bad = [f"max |R| {f['final_residual']:.2g} after {f['iterations']} iterations"
           for f in (search_result.get("steady") or {}).values() if not f.get("converged")]
    return f" (steady flow NOT converged: {', '.join(bad)})" if bad else ""


def bracket(search_result):
    b = search_result.get("bracket") or []
    return f"{b[0]:.3g} - {b[1]:.3g}" if len(b) == 2 else "none"


def beyond(search_result):
    """The damping ratio of the bracket's unstable end, None without a crossing."""
    b = search_result.get("bracket") or []
    if len(b) != 2:
        return None
    p = min(search_result["points"], key=lambda p: abs(p["value"] - b[1]))
    return p["damping_ratio"]


def fmt(v, f="{:.4g}"):
    return "n/a" if v is None else f.format(v)


def _agree(ok):
    return "n/a" if ok is None else ("agrees" if ok else "DIFFERS")


def statements(res):
    """The paper's statements, ours beside them, and whether they agree."""
    rows = []
    if "loads" in res:
        g = next(iter(res["loads"]))
        d = res["loads"][g]
        small = max(d[f"{m:g}"]["cl_max_difference"] for m in MACHS[:4])
        jump = d["0.905"]["cl_max_difference"]
        rows.append(("Figs. 9-10: small sym/antisym differences from M 0.795 to 0.875, "
                     "dramatic ones at 0.905",
                     f"largest |cl| difference {100 * small:.0f} % up to 0.875, "
                     f"{100 * jump:.0f} % at 0.905 (grid {g})", _agree(jump > 1.5 * small)))
        h875, h905 = d["0.875"], d["0.905"]
        rows.append(("Fig. 9: at M 0.875 the symmetric lift higher over ~100 % of the span",
                     f"{100 * h875['cl_sym_higher']:.0f} %",
                     _agree(h875["cl_sym_higher"] > 0.85)))
        rows.append(("Fig. 10: at M 0.875 the symmetric moment higher over ~100 % of the span",
                     f"{100 * h875['cm_sym_higher']:.0f} %",
                     _agree(h875["cm_sym_higher"] > 0.85)))
        rows.append(("Fig. 9: at M 0.905 the symmetric lift higher over only ~50 % of the span",
                     f"{100 * h905['cl_sym_higher']:.0f} %",
                     _agree(0.3 <= h905["cl_sym_higher"] <= 0.7)))
        rows.append(("Fig. 10: at M 0.905 the symmetric moment higher over only ~20 % of the "
                     "span", f"{100 * h905['cm_sym_higher']:.0f} %",
                     _agree(h905["cm_sym_higher"] <= 0.4)))
    if "boundary" in res:
        s = res["boundary"]["searches"]
        ms = res["boundary"].get("machs", MACHS)

        def z(sym, m):     # the second mode's (the twisting one's) pole: Figs. 11-14
            return identified_damping(s[f"{sym} M {m}"], q_reference(m), channel=1)[0]

        def qf(sym, m):
            return s[f"{sym} M {m}"]["q_flutter"]

        figs_rows = ((0.795, "Fig. 11: M 0.795, q 1.28 psi: the antisymmetric responses "
                      "significantly less damped (here: mode 2's pole)", lambda zs, za: za < zs),
                     (0.875, "Fig. 12: M 0.875, q 1.40 psi: the damping nearly equal",
                      lambda zs, za: abs(za - zs) <= 0.25 * max(abs(zs), abs(za), 1e-4)),
                     (0.905, "Fig. 13: M 0.905, q 1.1 psi: the switch, antisymmetric more "
                      "damped", lambda zs, za: za > zs))
        for m, text, test in figs_rows:
            if m not in ms:
                continue
            zs, za = z("symmetric", m), z("antisymmetric", m)
            rows.append((text, f"zeta {fmt(zs, '{:+.4f}')} sym, {fmt(za, '{:+.4f}')} antisym",
                         _agree(None if zs is None or za is None else test(zs, za))))
        for m, want in ((0.795, "4.8 % lower"), (0.875, "under 2 % lower"),
                        (0.905, "higher")):
            if m not in ms:
                continue
            a, b = qf("symmetric", m), qf("antisymmetric", m)
            d = None if a is None or b is None else 100 * (b / a - 1)
            ok = None if d is None else ({0.795: d < 0, 0.875: -2.0 <= d <= 0.0,
                                          0.905: d > 0}[m])
            rows.append((f"flutter at M {m}: antisymmetric q_f {want} than symmetric",
                         f"{fmt(d, '{:+.1f} %')} ({fmt(b)} against {fmt(a)} psi)", _agree(ok)))
    if "fighter" in res:
        f = res["fighter"]["searches"]
        q = res["fighter"]["q_30kft_psi"]
        zs = identified_damping(f["fighter symmetric"], q, channel=0)[0]   # Fig. 17: mode 1
        za = identified_damping(f["fighter antisymmetric"], q, channel=0)[0]
        warn = unconverged(f["fighter symmetric"]) or unconverged(f["fighter antisymmetric"])
        rows.append(("Fig. 17: the fighter at M 0.90, 30 000 ft: the symmetric response less "
                     "damped", f"zeta {fmt(zs, '{:+.4f}')} sym, {fmt(za, '{:+.4f}')} antisym"
                     + (" (on an unconverged steady flow)" if warn else ""),
                     _agree(None if zs is None or za is None else zs < za)))
        a, b = f["fighter symmetric"]["q_flutter"], f["fighter antisymmetric"]["q_flutter"]
        rows.append(("the fighter: a lower flutter speed for the symmetric modes",
                     f"q_f {fmt(a)} psi sym, {fmt(b)} psi antisym"
                     + (" (on an unconverged steady flow)" if warn else ""),
                     _agree(None if a is None or b is None else a < b)))
    if not rows:
        return []
    out = ["## The paper's statements against ours", "",
           "| the paper | aerowarp | |", "|---|---|---|"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    out += ["", "What counts as agreeing (thresholds read from the paper's words): "
            "'dramatic' differences at 0.905 more than 1.5 times the largest below it; "
            "'nearly 100 %' above 85 %; 'about 50 %' 30 to 70 %; 'about 20 %' at most 40 %; "
            "'nearly equal' damping within 25 % of the larger; the flutter rows by the sign "
            "of the difference (and within 0 to -2 % at 0.875).",
            "", "Where a row DIFFERS, the likeliest reasons are the assumed structure and "
            "body (\"What was assumed\"): the paper's structure (its Ref. 13) and RAE body "
            "are not public, and the symmetric/antisymmetric differences come from the flow "
            "near the body and the modes' coupling, both of which they set.", ""]
    return out


def write_page(res, doc, level, args):
    ran = {}   # the release that ran each part (results from before 0.2.0 say none: 0.1.2)
    for p, v in res.get("_times", {}).items():
        ran.setdefault(v.get("version", "0.1.2"), []).append(p)
    if len(ran) > 1:
        rel = "; ".join(f"{v}: {', '.join(ps)}" for v, ps in sorted(ran.items()))
        rel = f"aerowarp releases by part, {rel}"
    else:
        rel = f"aerowarp {next(iter(ran), __version__)}"
    L = [f"# Guruswamy & Tu's modal-symmetry study, reproduced ({level.name} run)", "",
         "Every figure and number below is written by `python scripts/reproduce_paper.py"
         f"{' --quick' if level.name == 'quick' else ''}` ({rel}); each "
         "section names the part (`--parts`) that makes it. The paper: Guruswamy & Tu, "
         "\"Effects of modal symmetry on transonic aeroelastic characteristics of wing-body "
         "configurations\" (ATRAN3S / XTRAN3S-Ames).", ""]
    if level.name == "quick":
        L += ["This is the QUICK run: coarse grids (about 50 000 points), 8 steps a period of "
              "the highest mode and 6 sub-iterations a step. It shows the study's shape in "
              "minutes; its numbers are not converged. The full study is docs/paper/README.md.",
              ""]
    missing = [p for p in PARTS if p not in res]
    if missing:
        L += [f"**Not run in this {level.name} run yet:** {', '.join(missing)} "
              f"(`--parts {','.join(missing)}`)"
              + ("; the quick run's are in docs/paper/quick/README.md." if level.name == "full"
                 else "."), ""]
    L += statements(res)
    L += ["## What was assumed", "",
          "The paper's configurations are only partly public; every assumption is in the "
          "case files (`cases/paper/`) and here:", "",
          "- **The RAE body** (AGARD-AR-138 case B4, body B2): its dimensions and the measured "
          "pressures are not public here. Stand-in: a tangent-ogive nose (30 % of the length) on "
          "a cylinder, 5.74 root chords long, fineness 10, the wing's root leading edge at 48 % "
          "of the length, tabulated (`kind = \"table\"`); `kind = \"rae\"` is refused with a "
          "message pointing to it. RAE 101 9 % is replaced by NACA 0009; M 0.80, 1 deg (at M 0.90 the fixed steady sequence of releases before 0.2.0 diverged, max residual 20 to 50; the adaptive march of 0.2.0 converges it, 1e-8 in 1600 iterations, CL 0.1234, not rerun here).",
          "- **The rectangular wing-body structure**: the paper's comes from its Ref. 13 "
          "(Doggett, Rainey & Morgan, NASA TM X-79, 1959), whose properties are not public "
          "here. Assumed: a uniform aluminium plate insert of 1.75 % of the chord (a 1-ft "
          "chord), chosen before any flutter run so that the typical-section estimate "
          "q_f = V_I^2 w_a^2 m / (2 pi) with V_I = 0.40 (m the panel's mass a unit span, w_a "
          "the plate's first twisting frequency) lands near the paper's 1.3 psi. The tunnel: "
          "air at a speed of sound of 1040 ft/s; the dynamic pressure varies the density.",
          "- **The fighter**: YF-17 span 35 ft and length 56 ft, quarter-chord sweep 20 deg, "
          "the F/A-18's taper 0.35 and 65A005 root section are public; the area 350 ft^2, "
          "the fuselage (radius 2.5 ft) and the structure (an equivalent plate, 1.4 % of the "
          "local chord, whose first bending is 5.0 Hz and first torsion 15.9 Hz, the panel "
          "43 slug, 1370 lb, with its fuel; three modes) are assumed. The paper's Fig. 16 "
          "frequencies are not in its text.",
          "- **Initial conditions**: the paper starts each response from unit values of the "
          "first two generalized coordinates, in a normalisation it does not give; here each "
          "is 1 % of the chord of largest deflection (0.003 m, the plate modes being "
          "normalised to a largest deflection of 1 m), held steady and released.", ""]
    if "rae" in res:
        r = res["rae"]
        L += ["## Figs. 3-4: the RAE wing-body, steady (`--parts rae`)", "",
              "![grid](fig3_rae_grid.png)", "", "![body Cp](fig4_rae_body_cp.png)", "",
              "The paper (Fig. 4): computed body pressures agree well with the measured ones. "
              "The measured values are not public here, so there is no experiment to compare "
              f"with. Ours, on the stand-in body: grid {tuple(r['grid'])}, "
              f"{r['iterations']} iterations to max |R| {fmt(r['residual'], '{:.1e}')} "
              f"({'converged' if r['converged'] else 'NOT converged'}); CL {r['CL']:.4f}; "
              f"the top generator's lowest Cp {r['cp_top_min']:.3f} at x/L "
              f"{r['x_cp_top_min']:.3f} (the root chord spans x/L 0.48 to 0.65).", ""]
    if "cylinder" in res:
        c = res["cylinder"]
        a, b = c["wing-cylinder"], c["wing alone"]
        ca, cb = complex(*a["cl"]), complex(*b["cl"])
        L += ["## Fig. 5: unsteady pressures, wing-cylinder against wing alone "
              "(`--parts cylinder`)", "", "![unsteady Cp](fig5_unsteady_cp.png)", "",
              "The paper: the wing-cylinder's unsteady pressures compare reasonably well with "
              "the wall-mounted wing's. Ours (M 0.7, pitch 0.5 deg about c/4, k 0.2, the "
              "station at half the exposed semispan): section lift per radian "
              f"|cl| {abs(ca):.3f} at {math.degrees(math.atan2(ca.imag, ca.real)):+.1f} deg on "
              f"the cylinder against {abs(cb):.3f} at "
              f"{math.degrees(math.atan2(cb.imag, cb.real)):+.1f} deg alone "
              f"({100 * (abs(ca) / abs(cb) - 1):+.1f} %).", ""]
    if "modes" in res:
        mo = res["modes"]
        L += ["## Figs. 7-8 and 16: modes (`--parts modes`)", "",
              "![symmetric](fig7_modes_symmetric.png)", "",
              "![antisymmetric](fig8_modes_antisymmetric.png)", "",
              "| set | frequencies (Hz) | generalized masses (kg m^2 / m^2 of the shape) |",
              "|---|---|---|"]
        for k in ("symmetric", "antisymmetric", "fighter", "store"):
            L.append(f"| {k} | {', '.join(f'{f:.2f}' for f in mo[k]['hz'])} | "
                     f"{', '.join(f'{x:.4g}' for x in mo[k]['generalized_masses'])} |")
        L += ["", "The rigid body uncouples the panels, so the symmetric and antisymmetric "
              "sets have the same frequencies (the paper's Figs. 7-8 likewise).", ""]
    if "loads" in res:
        L += ["## Figs. 9-10: unsteady lift and moment of the first twisting mode "
              "(`--parts loads`)", ""]
        for gname, per_m in res["loads"].items():
            L += [f"![lift {gname}](fig9_cl_{gname}.png)", "",
                  f"![moment {gname}](fig10_cm_{gname}.png)", "",
                  f"Grid {gname} {tuple(per_m[f'{MACHS[0]:g}']['symmetric']['grid'])}. "
                  "'sym higher': the fraction of the wing's span where the symmetric mode's "
                  "magnitude exceeds the antisymmetric one's; 'largest difference': of the "
                  "magnitudes, per the symmetric one's largest.", "",
                  "| M | cl: sym higher | cl: largest difference | cm: sym higher | "
                  "cm: largest difference |", "|---|---|---|---|---|"]
            for m in MACHS:
                d = per_m[f"{m:g}"]
                L.append(f"| {m} | {100 * d['cl_sym_higher']:.0f} % | "
                         f"{100 * d['cl_max_difference']:.1f} % | "
                         f"{100 * d['cm_sym_higher']:.0f} % | "
                         f"{100 * d['cm_max_difference']:.1f} % |")
            L.append("")
        L += ["The paper: small symmetric/antisymmetric differences from M 0.795 to 0.875; at "
              "0.875 the symmetric magnitudes higher over nearly 100 % of the span; at 0.905 "
              "higher over only about 50 % (lift) and 20 % (moment).", ""]
    if "boundary" in res:
        b = res["boundary"]
        s = b["searches"]
        ms = b.get("machs", MACHS)
        L += ["## The flutter boundary, symmetric against antisymmetric (`--parts boundary`)",
              "", "![boundary](flutter_boundary.png)", "",
              f"Grid {tuple(b['grid'])}, {b['steps']} steps a response; each search "
              f"starts at {', '.join(f'{x:g}' for x in BRACKET)} times the paper's pressure "
              f"(interpolated at M 0.836 and 0.851), extends by {EXTEND} up to {EXTENSIONS} times "
              f"beyond an end without a crossing, and refines "
              f"{max(v.get('refined', 0) for v in s.values())} times; {b['seconds'] / 60:.1f} minutes "
              "in all.", "",
              "k_f = omega_f c / U; 'beyond': the damping ratio of the first unstable response "
              "of the bracket (a value near zero marks a mild, slowly growing instability).", "",
              "| M | q_f symmetric (psi) | bracket | k_f | beyond | q_f antisymmetric (psi) | "
              "bracket | k_f | beyond | antisym - sym | the paper |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
        for m in ms:
            a, c = s[f"symmetric M {m}"], s[f"antisymmetric M {m}"]
            d = (None if a["q_flutter"] is None or c["q_flutter"] is None
                 else 100 * (c["q_flutter"] / a["q_flutter"] - 1))
            L.append(f"| {m} | {fmt(a['q_flutter'])} | {bracket(a)} | "
                     f"{fmt(a['k_flutter'], '{:.3f}')} | {fmt(beyond(a), '{:+.4f}')} | "
                     f"{fmt(c['q_flutter'])} | {bracket(c)} | "
                     f"{fmt(c['k_flutter'], '{:.3f}')} | {fmt(beyond(c), '{:+.4f}')} | "
                     f"{fmt(d, '{:+.1f} %')} | {PAPER_ANTISYM.get(m, '')} |")
        mild = [f"{sym} at M {m}" for m in ms for sym in ("symmetric", "antisymmetric")
                if beyond(s[f"{sym} M {m}"]) is not None
                and abs(beyond(s[f"{sym} M {m}"])) < 0.002]
        if mild:
            L += ["", f"Nearly neutral crossings ({', '.join(mild)}): the mode that changes "
                  "sign there is within 0.002 of zero damping over the bracket and beyond "
                  "(at M 0.905, antisymmetric, it is mode 3, the second bending, at k 0.41: "
                  "|zeta| < 0.0005 from 1.1 to 3.3 psi in the quick run), a slowly growing "
                  "oscillation rather than the bending-torsion flutter of the other rows, "
                  "and the most sensitive to the grid and the time step."]
        bad = [f"{k}{unconverged(v)}" for k, v in s.items() if unconverged(v)]
        L += ["", "Every search's steady flow converged to max |R| < 1e-8." if not bad else
              "Steady flows that did not converge: " + "; ".join(bad) + "."]
        L += ["", "## Figs. 11-14: responses at the paper's dynamic pressures "
              "(from the searches above)", ""]
        for no, m in zip((11, 12, 13), sorted(PAPER_Q)):
            if m in ms:
                L += [f"![Fig. {no}](fig{no}_responses_M{m:g}.png)", ""]
        L += ["![Fig. 14](fig14_mode2.png)", "",
              "The damping ratio of the pole strongest in the second (twisting) mode's "
              "response, the one Fig. 14 shows, identified by matrix pencil "
              "(aerowarp.analysis.damping):", "",
              "| M | q (psi) | zeta symmetric | zeta antisymmetric | less damped | "
              "the paper |", "|---|---|---|---|---|---|"]
        paper = {0.795: "antisymmetric (much)", 0.875: "nearly equal",
                 0.905: "symmetric (the switch)"}
        for m in ms:
            zs, _ = identified_damping(s[f"symmetric M {m}"], q_reference(m), channel=1)
            za, _ = identified_damping(s[f"antisymmetric M {m}"], q_reference(m), channel=1)
            less = ("n/a" if zs is None or za is None else
                    "symmetric" if zs < za else "antisymmetric")
            L.append(f"| {m} | {q_reference(m):.3g} | {fmt(zs, '{:+.4f}')} | "
                     f"{fmt(za, '{:+.4f}')} | {less} | {paper.get(m, '')} |")
        L.append("")
    if "fighter" in res:
        f = res["fighter"]
        s = f["searches"]
        zs, _ = identified_damping(s["fighter symmetric"], f["q_30kft_psi"], channel=0)
        za, _ = identified_damping(s["fighter antisymmetric"], f["q_30kft_psi"], channel=0)
        L += ["## Figs. 15-17: the fighter wing-body, M 0.90, 30 000 ft (`--parts fighter`)",
              "", "![grid](fig15_fighter_grid.png)", "", "![modes](fig16_fighter_modes.png)",
              "", "![responses](fig17_fighter_responses.png)", "",
              f"30 000 ft (ambiance, ICAO): density {f['rho_slug_ft3']:.4e} slug/ft^3, speed "
              f"of sound {f['a_ft_s']:.1f} ft/s, q {f['q_30kft_psi']:.3f} psi. Grid "
              f"{tuple(f['grid'])}, {f['steps']} steps a response.", "",
              "| modes | zeta of mode 1 at 30 000 ft | q_f (psi) | q_f / q(30 000 ft) | k_f |",
              "|---|---|---|---|---|",
              f"| symmetric | {fmt(zs, '{:+.4f}')} | {fmt(s['fighter symmetric']['q_flutter'])} "
              f"| {fmt(None if s['fighter symmetric']['q_flutter'] is None else s['fighter symmetric']['q_flutter'] / f['q_30kft_psi'], '{:.2f}')} "
              f"| {fmt(s['fighter symmetric']['k_flutter'], '{:.3f}')} |",
              f"| antisymmetric | {fmt(za, '{:+.4f}')} | "
              f"{fmt(s['fighter antisymmetric']['q_flutter'])} | "
              f"{fmt(None if s['fighter antisymmetric']['q_flutter'] is None else s['fighter antisymmetric']['q_flutter'] / f['q_30kft_psi'], '{:.2f}')} "
              f"| {fmt(s['fighter antisymmetric']['k_flutter'], '{:.3f}')} |", "",
              "The paper: the symmetric response is less damped than the antisymmetric "
              "one, a lower flutter speed for the symmetric modes.", ""]
        for sym in ("symmetric", "antisymmetric"):
            w = unconverged(s[f"fighter {sym}"])
            if w:
                L += [f"**The {sym} responses start from a steady flow that did not converge**"
                      f"{w}: at M 0.90 the march about this tapered wing-body is slow (its "
                      "sheared far field bounds the pseudo-time step; docs/flow-solver.md, "
                      "'Steady convergence'); the case's steady_steps (12 000 from 0.2.0) "
                      "lets it reach 1e-8. Run this part again before trusting these "
                      "numbers.", ""]
    if "store" in res and "symmetric M 0.875" in res.get("boundary", {}).get("searches", {}):
        st = res["store"]
        s = res["boundary"]["searches"]
        L += ["## Beyond the paper: a store on one wing (`--parts store`)", "",
              "A point mass of a quarter of the panel's mass at the right tip's quarter chord; "
              "the modes of two independent panels (`symmetry = \"asymmetric\"`, ten modes).",
              "", "| M 0.875 | q_f (psi) | k_f |", "|---|---|---|",
              f"| clean, symmetric | {fmt(s['symmetric M 0.875']['q_flutter'])} | "
              f"{fmt(s['symmetric M 0.875']['k_flutter'], '{:.3f}')} |",
              f"| clean, antisymmetric | {fmt(s['antisymmetric M 0.875']['q_flutter'])} | "
              f"{fmt(s['antisymmetric M 0.875']['k_flutter'], '{:.3f}')} |",
              f"| store on the right wing | {fmt(st['q_flutter'])} | "
              f"{fmt(st['k_flutter'], '{:.3f}')} |", "",
              "Its steady flow" + (unconverged(st) or " converged to max |R| < 1e-8") + ".",
              ""]
    if level.name == "full":
        L += ["## The full study's cost", ""] + full_cost_lines(res) + [""]
    L += ["## Wall times", "", "| part | wall time | device | where |", "|---|---|---|---|"]
    for k, v in res.get("_times", {}).items():
        L.append(f"| {k} | {minutes(v['seconds'])} | {v['device']} | {v['jobs']} "
                 f"worker(s), {v['host']} |")
    L.append("")
    doc.write_text("\n".join(L))


def minutes(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


# Measured costs: the whole study once on an H100 with 0.2.0 (docs/paper/results.json of
# that run); the whole study on the 2-core CPU part by part (0.3.0 and the 0.4.0 tree; the
# fighter part with 0.3.0 in the session before).
CPU_COSTS = ("On the 2-core CPU with two workers the whole full study took 2.5 hours, "
             "measured part by part: rae 10 s, cylinder 1.6 min, modes 2 s, loads 36.4 min, "
             "boundary 85.2 min (51 responses, two at once), fighter 12.9 min (release 0.3.0), "
             "store 13.7 min (releases 0.3.0 and 0.4.0; the machine also ran tests during "
             "the loads and the boundary, so these are upper figures). It gave the H100 "
             "run's numbers: the ten flutter dynamic pressures and the store's to 1.7e-11, "
             "the loads to 5e-12. Release 0.1.2 took 4.5 to 5 hours (a response on the "
             "92 x 50 x 50 grid 331 s with one other run on the two cores); 0.3.0's "
             "iteration is three times faster on the CPU (the lane march: "
             "docs/flow-solver.md).")
GPU_WHOLE_RUN = ("The whole study ran once on one H100 (16-core host, 8 workers sharing the "
                 "GPU, release 0.2.0) in 5.5 minutes: rae 2 s, cylinder 2 s, modes 2 s, loads "
                 "36 s, boundary 3.7 min, fighter 36 s, store 32 s. Its fighter started from "
                 "steady flows stopped at 6000 iterations (max |R| 3.3e-7 and 1.2e-6); rerun "
                 "on the CPU from converged ones (0.3.0, 12 000 allowed: 9130 and 10 260 "
                 "iterations) it gave the same flutter points to five digits.")


def full_cost_lines(res) -> list:
    """The cost paragraph of the full page: this run's wall times by part (their sum when
    every part ran on one device), the responses each search took, and the CPU estimate."""
    times = res.get("_times", {})
    out = []
    devices = {v["device"] for v in times.values()}
    if not (set(PARTS) <= set(times) and len(devices) == 1):
        out.append(GPU_WHOLE_RUN)
    if set(PARTS) <= set(times) and len(devices) == 1:
        total = sum(v["seconds"] for v in times.values())
        jobs = max(v["jobs"] for v in times.values())
        host = next(iter(times.values()))["host"]
        out.append(f"This run: the whole full study in {minutes(total)} on "
                   f"{next(iter(devices))} ({jobs} workers sharing it, {host}; the sum of "
                   "the parts' wall times below).")
    counts = []
    for part in ("boundary", "fighter"):
        s = res.get(part, {}).get("searches", {})
        pts = [p for v in s.values() for p in v.get("points", [])]
        if pts:
            w = [p["wall_seconds"] for p in pts]
            counts.append(f"{len(pts)} responses for the {part} ({min(w):.0f} to "
                          f"{max(w):.0f} s each, {times.get(part, {}).get('jobs', 1)} at once)")
    if res.get("store", {}).get("points"):
        counts.append(f"{len(res['store']['points'])} for the store")
    if counts:
        out.append("The searches took " + ", ".join(counts) + ".")
    out.append(CPU_COSTS)
    return [" ".join(out)]


def without_histories(res):
    """``res`` without the responses' time histories (the figures have them)."""
    def strip(d):
        if isinstance(d, dict):
            return {k: strip(v) for k, v in d.items() if k != "responses"}
        return d
    return strip(res)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="coarse grids: the study in minutes")
    ap.add_argument("--parts", default=",".join(PARTS), help=f"of {', '.join(PARTS)}")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="worker processes of the flutter searches (default: the cores)")
    ap.add_argument("--work", default=None, help="folder of the searches' kept responses "
                    "(default /tmp/aerowarp_paper[_quick]); a search run again takes them up")
    ap.add_argument("--page", action="store_true", help="only write the page again from "
                    "results.json (and the boundary figure)")
    ap.add_argument("--machs", default=None, help="Mach numbers of the boundary part, "
                    f"of {', '.join(map(str, MACHS))} (default: all five)")
    ap.add_argument("--grids", default=None, help="grids of the loads part (full study: "
                    "'paper,fine', the default)")
    ap.add_argument("--doc", default=None, help="folder of the page, its figures and "
                    "results.json (default docs/paper, or docs/paper/quick with --quick)")
    args = ap.parse_args(argv)
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    bad = [p for p in parts if p not in PARTS]
    if bad:
        ap.error(f"--parts: unknown {', '.join(bad)}; choose from {', '.join(PARTS)}")
    level = QUICK if args.quick else FULL
    if args.grids:
        grids = tuple(g.strip() for g in args.grids.split(","))
        allowed = level.loads_grids
        if not set(grids) <= set(allowed):
            ap.error(f"--grids {args.grids}: choose from {', '.join(allowed)}")
        level = dataclasses.replace(level, loads_grids=grids)
    args.boundary_machs = MACHS
    if args.machs:
        try:
            ms = tuple(float(m) for m in args.machs.split(","))
        except ValueError:
            ms = ()
        if not ms or not set(ms) <= set(MACHS):
            ap.error(f"--machs {args.machs}: choose from {', '.join(map(str, MACHS))}")
        args.boundary_machs = ms
    doc_dir = Path(args.doc) if args.doc else ROOT / "docs" / "paper" / (
        "quick" if args.quick else "")
    figs = doc_dir
    figs.mkdir(parents=True, exist_ok=True)
    work = Path(args.work or f"/tmp/aerowarp_paper{'_quick' if args.quick else ''}")
    work.mkdir(parents=True, exist_ok=True)
    store = doc_dir / "results.json"
    res = json.loads(store.read_text()) if store.exists() else {}
    res.setdefault("_times", {})
    cluster = None
    if args.page:
        if "boundary" in res:
            boundary_figure(res, figs)
        write_page(res, doc_dir / "README.md", level, args)
        log(f"wrote {doc_dir / 'README.md'}")
        return 0
    try:
        for p in parts:
            t0 = time.time()
            log(f"part {p} ({level.name})")
            if p in ("boundary", "fighter", "store"):
                if cluster is None:
                    cluster = Cluster(args.jobs)
                globals()[f"part_{p}"](res, args, level, figs, cluster, work)
            else:
                globals()[f"part_{p}"](res, args, level, figs)
            res["_times"][p] = {"seconds": time.time() - t0, "device": device_name(args.device),
                                "version": __version__,
                                "jobs": args.jobs if p in ("boundary", "fighter", "store")
                                else 1, "host": f"{os.cpu_count()}-core host"}
            store.write_text(json.dumps(without_histories(res), indent=1))  # every part
            write_page(res, doc_dir / "README.md", level, args)
            log(f"  {p}: {(time.time() - t0) / 60:.1f} min")
    finally:
        if cluster is not None:
            cluster.close()
    log(f"wrote {doc_dir / 'README.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

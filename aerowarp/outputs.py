"""Result files of a run (at the edge: nothing in a step imports this).

Every file says which state it holds: ``steady`` (the converged steady flow),
``harmonic`` (the first harmonic of the last cycle of a prescribed motion, complex,
per unit motion amplitude: per radian of pitch, per chord of plunge) or the state
at the end of the run (``final_state.npz``, every time level: a restart). Files are
written whole (temporary file, then rename, :mod:`aerowarp.io`).
"""
from __future__ import annotations

import math

import numpy as np

from . import __version__
from . import loads as L
from .io import write_csv, write_json, write_npz
from .units import length_to_si

__all__ = ["summary", "write_run", "write_state", "FILES", "aeroelastic_summary",
           "write_aeroelastic"]

# name -> what it holds (also written into summary.json)
FILES = {
    "summary.json": "run facts; steady and (with a motion) harmonic totals",
    "surface.npz": "wing surface: steady Cp (cp_*_steady), steady phi, and with a motion the "
                   "first-harmonic Cp per unit motion (cp_*_harmonic, complex)",
    "surface.csv": "one row per wing point: steady Cp (and harmonic Delta Cp with a motion)",
    "sections.csv": "one row per wing station: steady cl, cm (and their first harmonics)",
    "convergence.csv": "steady march: iteration, max |R|, Gamma at the trailing edge",
    "history.csv": "prescribed motion: tau, q, CL, CM at every step; aeroelastic: tau, t (s), "
                   "q_i, dq_i/dtau, F_i = generalized force / (q_inf c^3), CL, CM at every step",
    "checkpoint.npz": "aeroelastic: flow and structure state and the history so far (every "
                      "output.checkpoint_every steps; `aerowarp run --restart DIR`)",
    "body_surface.csv": "steady body Cp on the top, side and bottom generators, normal force",
    "final_state.npz": "the flow state at the end of the run (every time level; a restart)",
    "vtk/": "ParaView files (output.vtk): the field .vts, the wing and body .vtu, run.pvd "
            "the series in tau",
}


def _complex_pair(z):
    return float(abs(z)), float(math.degrees(np.angle(z)))


def summary(case, solver, steady, forced) -> dict:
    grid = solver.grid
    st = steady.result
    out = {
        "aerowarp_version": __version__,
        "case": case.case.name,
        "case_file": case.path,
        "device": solver.device,
        "mach": case.flow.mach,
        "alpha_deg": case.flow.alpha_deg,
        "coefficients": case.flow.coefficients,
        "far_field": case.grid.far_field,
        "grid_shape": list(grid.shape),
        "steady": {"state": "steady", "iterations": st.iterations, "converged": st.converged,
                   "final_residual": st.residual[-1][1] if st.residual else None,
                   "CL": steady.CL, "CM": steady.CM, "moment_axis": case.motion.pitch_axis},
    }
    from .case import is_aeroelastic
    if is_aeroelastic(case) and case.structure.start == "held":
        out["steady"]["state"] = ("steady, the wing held at its initial displacement "
                                  "(structure.initial_q; structure.start = 'held')")
        out["steady"]["held_at_q"] = list(case.structure.initial_q)
    if forced is not None:
        m = case.motion
        ts = forced.time_step
        f = {"state": "first harmonic of the last cycle, per unit motion amplitude",
             "kind": m.kind, "reduced_frequency": m.reduced_frequency, "amplitude": m.amplitude,
             "units": "per radian" if m.kind == "pitch" else "per chord",
             "steps_per_cycle": forced.steps_per_cycle, "dt": ts.dt, "cycles": m.cycles,
             "scheme": ts.scheme, "subiteration_tolerance": ts.tolerance,
             "first_guess": ts.first_guess, "subiterations_per_step": forced.subiterations,
             "subiteration_ratio": forced.convergence}
        if not case.body_alone:
            CLh, CMh = L.total_loads(grid, forced.cl_harmonic, forced.cm_harmonic)
            f["CL_magnitude"], f["CL_phase_deg"] = _complex_pair(CLh)
            f["CM_magnitude"], f["CM_phase_deg"] = _complex_pair(CMh)
        out["forced"] = f
    if steady.body is not None:
        bs = steady.body
        normal = bs.normal_force()
        on = bs.radius > 0
        s_max = math.pi * float(bs.radius.max()) ** 2
        n_end = float(normal[on][-1]) if on.any() else 0.0
        out["body"] = {
            "state": "steady",
            "normal_force": n_end,
            "normal_force_units": "per q c^2 (c: reference chord, body length for a body alone)",
            "CN_on_max_section": n_end / s_max if on.any() else 0.0,
            "max_section_area": s_max,
            "points": solver.body_points.counts,
        }
    from .case import is_aeroelastic
    skip = ({"history.csv"} if forced is None and not is_aeroelastic(case) else set()) | \
        ({"body_surface.csv"} if case.body is None else set()) | \
        ({"checkpoint.npz"} if not is_aeroelastic(case) else set()) | \
        ({"vtk/"} if not case.output.vtk else set())
    out["files"] = {n: d for n, d in FILES.items() if n not in skip}
    return out


def write_state(path, state, where: str) -> None:
    """A :class:`aerowarp.solver.FlowState` as an NPZ file (arrays by name, and where)."""
    write_npz(path, where=where, **state.numpy())


def write_run(out, case, solver, steady, forced, summary_dict) -> None:
    grid = solver.grid
    x, wing = grid.x, grid.wing_mask
    cpu, cpl = steady.cp_upper, steady.cp_lower
    arrays = dict(xi=grid.xi, y=grid.y, z=grid.z, x=x, wing_mask=wing, cp_upper_steady=cpu,
                  cp_lower_steady=cpl, phi_steady=steady.phi)
    if forced is not None:
        arrays.update(cp_upper_harmonic=forced.cp_harmonic[0],
                      cp_lower_harmonic=forced.cp_harmonic[1])
    write_npz(out / "surface.npz", **arrays)
    ii, jj = np.nonzero(wing)
    header = ["i", "j", "x", "y", "xi", "cp_upper_steady", "cp_lower_steady", "delta_cp_steady"]
    rows = [[int(i), int(j), float(x[i, j]), float(grid.y[j]), float(grid.xi[i]),
             float(cpu[i, j]), float(cpl[i, j]), float(cpl[i, j] - cpu[i, j])]
            for i, j in zip(ii, jj)]
    if forced is not None:
        header += ["delta_cp_harmonic_magnitude", "delta_cp_harmonic_phase_deg"]
        dh = forced.cp_harmonic[1] - forced.cp_harmonic[0]
        for r, i, j in zip(rows, ii, jj):
            r += list(_complex_pair(dh[i, j]))
    write_csv(out / "surface.csv", header, rows)

    stations = np.nonzero(grid.span_mask)[0]
    header = ["y", "chord", "cl_steady", "cm_steady"]
    rows = [[float(grid.y[j]), float(grid.chord[j]), float(steady.cl[j]), float(steady.cm[j])]
            for j in stations]
    if forced is not None:
        header += ["cl_harmonic_magnitude", "cl_harmonic_phase_deg", "cm_harmonic_magnitude",
                   "cm_harmonic_phase_deg"]
        for r, j in zip(rows, stations):
            r += [*_complex_pair(forced.cl_harmonic[j]), *_complex_pair(forced.cm_harmonic[j])]
    write_csv(out / "sections.csv", header, rows)

    st = steady.result
    write_csv(out / "convergence.csv", ["iteration", "max_residual", "circulation_te"],
              [(it, r, gm) for (it, r), (_, gm) in zip(st.residual, st.circulation)])
    if forced is not None:
        if case.body_alone:
            write_csv(out / "history.csv", ["tau", "q"],
                      [(float(t), float(q)) for t, q in zip(forced.tau, forced.q)])
        else:
            CL, CM = L.total_loads(grid, forced.cl, forced.cm)
            write_csv(out / "history.csv", ["tau", "q", "CL", "CM"],
                      [(float(t), float(q), float(a), float(b))
                       for t, q, a, b in zip(forced.tau, forced.q, CL, CM)])
    if steady.body is not None:
        bs = steady.body
        normal = bs.normal_force()
        cps = bs.cp_map((90, 0, -90))
        ok = (bs.radius > 0) & np.all(np.isfinite(cps), axis=0)
        write_csv(out / "body_surface.csv", ["x", "radius", "cp_top", "cp_side", "cp_bottom",
                                             "normal_force_forward_of_x"],
                  [(float(bs.x[i]), float(bs.radius[i]), *map(float, cps[:, i]), float(normal[i]))
                   for i in np.nonzero(ok)[0]])
    write_state(out / "final_state.npz", solver.state,
                f"end of the run, tau = {solver.tau:.6g}, step {solver.steps_taken}")
    if case.output.figures:
        from .plots import plot_body_cp, plot_run
        if not case.body_alone:
            plot_run(out, grid, steady, forced, title=case.case.name)
        if steady.body is not None:
            plot_body_cp(steady.body, out / "body_cp.png",
                         title=f"{case.case.name}: body surface Cp, steady")
    write_json(out / "summary.json", summary_dict)


def aeroelastic_summary(case, ae, cs, free, history, ident) -> dict:
    """The aeroelastic block of summary.json: the free stream, the time step, the
    structural equations and each mode's identified frequency and damping."""
    eq = cs.equations
    ts = eq.time_scale
    wv = eq.in_vacuo_frequencies()
    names = list(eq.names)
    modes = []
    for row in ident["modes"]:
        r = dict(row)
        if r.get("frequency") is not None:
            r["frequency_rad_per_s"] = r["frequency"] / ts
            r["frequency_hz"] = r["frequency"] / ts / (2 * math.pi)
            r["reduced_frequency"] = r["frequency"]
        modes.append(r)
    ld = ident.get("least_damped")
    out = {
        "state": "coupled response from the steady flow",
        "coupling": ae.coupling,
        "start": ae.start_kind,
        "moment_axis": ae.moment_axis,
        "moment_axis_meaning": "x (chords) of history.csv's CM: a section's elastic axis, "
                               "else motion.pitch_axis",
        "dt": ae.dt, "dt_seconds": ae.dt * ts,
        "scheme": ae.flow.time_step.scheme,
        "subiteration_tolerance": ae.flow.time_step.tolerance,
        "first_guess": ae.flow.time_step.first_guess,
        "steps": int(history.rows - 1),
        "steps_per_period_highest_mode": ae.steps_per_period(),
        "free_stream": {"mach": free.mach, "velocity_m_s": free.velocity,
                        "density_kg_m3": None if not math.isfinite(free.density) else free.density,
                        "dynamic_pressure_pa": None if not math.isfinite(free.density) else
                        free.dynamic_pressure, "speed_of_sound_m_s": free.speed_of_sound},
        "seconds_per_tau": ts,
        "mode_names": names,
        "in_vacuo_reduced_frequencies": [float(w) for w in wv],
        "mass": eq.mass.tolist(), "damping": eq.damping.tolist(), "stiffness": eq.stiffness.tolist(),
        "force": eq.force.tolist(),
        "frequency_units": "reduced_frequency = omega c / U (rad per tau); also rad/s and Hz",
        "identification": {"method": "matrix pencil of all q_i after the start-up; log "
                           "decrement per q_i as a cross-check",
                           "skip_fraction": ident["skip_fraction"],
                           "fit_residual": ident["residual"],
                           "warnings": ident.get("warnings", [])},
        "modes": modes,
        "least_damped": None if ld is None else dict(
            ld, frequency_rad_per_s=ld["frequency"] / ts, flutter=ld["damping_ratio"] < 0.0),
        "stopped_early": ae.stopped,
        "subiterations_per_step": float(np.mean(history.subiterations[1:history.rows]))
        if history.rows > 1 else 0.0,
    }
    from .aeroelastic import speed_index_reference
    ref = speed_index_reference(case)
    if ref is not None:    # V_I = U / (b omega_alpha sqrt(mu)), U = c / ts
        b, omega, mu = ref
        u = length_to_si(case.wing.chord_length, case.flow.units) / ts
        out["speed_index"] = u / (b * omega * math.sqrt(mu))
        out["velocity_over_b_omega_alpha"] = u / (b * omega)
    return out


def write_history(path, history, seconds_per_tau: float, names) -> None:
    h = history.trimmed()
    n = h.q.shape[1]
    header = (["step", "tau", "t"] + [f"q{i + 1}" for i in range(n)]
              + [f"q{i + 1}_dot" for i in range(n)] + [f"F{i + 1}" for i in range(n)]
              + ["CL", "CM"])
    rows = [[k, float(h.tau[k]), float(h.tau[k] * seconds_per_tau), *map(float, h.q[k]),
             *map(float, h.q_dot[k]), *map(float, h.force[k]), float(h.CL[k]), float(h.CM[k])]
            for k in range(h.rows)]
    write_csv(path, header, rows)


def write_aeroelastic(out, case, ae, cs, history, summary_dict) -> None:
    """history.csv, the response figure and summary.json of an aeroelastic run."""
    write_history(out / "history.csv", history, cs.equations.time_scale, cs.equations.names)
    write_state(out / "final_state.npz", ae.flow.state,
                f"end of the run, tau = {ae.flow.tau:.6g}, step {ae.flow.steps_taken}")
    if case.output.figures:
        from .plots import plot_response
        plot_response(out / "response.png", history, cs.equations, summary_dict["aeroelastic"],
                      title=case.case.name)
    write_json(out / "summary.json", summary_dict)


def write_flutter(out, case, sweep, wall_seconds: float) -> dict:
    """flutter.json (every response and the flutter point of each Mach), flutter.csv (one
    row a response) and the V-g figure (vg.png; with several Mach numbers boundary.png)."""
    import dataclasses as dc
    doc = {"aerowarp_version": __version__, "case": case.case.name, "case_file": case.path,
           "variable": sweep.variable, "variable_meaning": sweep.meaning,
           "units": f"flow.units = {case.flow.units!r} for the sweep variable; velocity m/s, "
                    "density kg/m^3, dynamic pressure Pa, frequency omega c / U (full chord) "
                    "and rad/s",
           "damping": "the least-damped identified mode's damping ratio zeta (negative: "
                      "growing, beyond flutter)",
           "steady": sweep.steady, "flutter": [dc.asdict(f) for f in sweep.flutter],
           "points": [{k: v for k, v in p.items() if k != "history"}
                      for p in sweep.points], "wall_seconds": wall_seconds}
    write_json(out / "flutter.json", doc)
    names = next((p["names"] for p in sweep.points if p.get("names")), [])
    header = ["mach", sweep.variable, "velocity", "density", "dynamic_pressure",
              "least_damped_zeta", "least_damped_omega_c_over_U", "least_damped_rad_s"]
    for nm in names:
        header += [f"{nm}_zeta", f"{nm}_omega_c_over_U"]
    rows = []
    for p in sorted(sweep.points, key=lambda p: (p["mach"], p["value"])):
        r = [p["mach"], p["value"], p["velocity"], p["density"], p["dynamic_pressure"],
             p["damping_ratio"], p["frequency"], p["frequency_rad_per_s"]]
        for m in p["modes"] or [{}] * len(names):
            r += [m.get("damping_ratio"), m.get("frequency")]
        rows.append(["" if v is None else v for v in r])
    write_csv(out / "flutter.csv", header, rows)
    if case.output.figures:
        from .plots import plot_flutter
        plot_flutter(out, sweep, title=case.case.name)
    return doc

"""Time stepping as a user meets it: the Cp read-out at the current level, the history
started from rest, defaults that are time-accurate, warnings for too few sub-iterations,
a stable transonic step at low reduced frequency, non-finite runs stopped, captured
steps equal to launched ones.

References: Theodorsen (NACA Report 496) for the flat plate; second-order backward
differences written out in NumPy for phi_t; the solver's own time-converged runs for
the dt-halving table (a convergence order, not a pinned value).
"""
import math
import warnings

import numpy as np
import pytest
import warp as wp

from aerowarp import loads as L
from aerowarp.analysis.theory import theodorsen_lift
from aerowarp.case import CaseError, load_case, parse_case
from aerowarp.forced import run_forced_motion
from aerowarp.grid import build_grid
from aerowarp.problems import airfoil_2d, naca65a_section_2d
from aerowarp.solver import BDF2, FlowSolver, NonFiniteFlowError

from conftest import ROOT


def plate(device="cpu", points=20, mach=0.1, **kw):
    case = airfoil_2d(mach, "flat", 0.0, 0.0, points)
    return FlowSolver(case, build_grid(case), device=device, **kw)


def test_surface_cp_is_taken_at_the_current_level(device):
    """After steps of a prescribed plunge, surface_cp() holds -2 (phi_x + phi_t) with phi_t
    the second-order backward difference of the last three levels, as the test records
    them itself; and the loads recorded in the step integrate that same Cp."""
    s = plate(device, graphs=False)
    s.set_motion_shapes(*s.rigid_shapes("plunge"))
    dt, k = 0.2, 1.0
    s.set_time_step(dt, subiterations=12)
    levels = [s.phi.numpy().copy()]
    hist = wp.zeros((8, 1, 2), dtype=wp.float64, device=s.device)
    for n in range(8):
        t = dt * (n + 1)
        s.q.assign([0.01 * math.sin(k * t)])
        s.q_dot.assign([0.01 * k * math.cos(k * t)])
        s.step()
        s.record_loads(hist, n)
        levels.append(s.phi.numpy().copy())
    cpu, cpl = s.surface_cp()
    g = s.grid
    ku = g.k_upper
    a = BDF2["a"]
    phi_t = (a[0] * levels[-1] + a[1] * levels[-2] + a[2] * levels[-3]) / dt
    # Cp with phi_t = 0 from the same kernel, then the difference is -2 phi_t
    s.set_time_weights({"a": (0.0, 0.0, 0.0), "b": (0.0, 0.0, 0.0, 0.0)}, 1.0)
    cpu0, cpl0 = s.surface_cp()
    on = g.wing_mask
    assert np.abs(phi_t[:, 0, ku][on[:, 0]]).max() > 1e-4  # a real time derivative
    np.testing.assert_allclose((cpu - cpu0)[on], -2 * phi_t[:, :, ku][on], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose((cpl - cpl0)[on], -2 * phi_t[:, :, ku - 1][on], rtol=1e-10, atol=1e-13)
    cl, _ = L.section_loads(g, cpu, cpl)
    assert hist.numpy()[-1, 0, 0] == pytest.approx(cl[0], rel=1e-12)


def test_surface_cp_returns_new_arrays():
    s = plate()
    a, _ = s.surface_cp()
    a[:] = 7.0
    b, _ = s.surface_cp()
    assert not np.any(b == 7.0)


def test_steady_state_is_the_rest_state_of_a_time_march():
    """After steady(), every earlier time level equals the steady solution, so a step
    with no motion leaves a converged steady flow where it is (the old march started
    from zero history: an impulsive start)."""
    case = naca65a_section_2d(0.7, thickness=0.06, points=24)
    s = FlowSolver(case, build_grid(case))
    assert s.steady(max_iterations=3000, tolerance=1e-6).converged
    phi0 = s.phi.numpy().copy()
    for a in (s.phi_n, s.phi_n1, s.phi_n2):
        np.testing.assert_array_equal(a.numpy(), phi0)
    start = s.save_state()
    s.set_time_step(0.5)
    s.step()
    assert np.abs(s.phi.numpy() - phi0).max() < 1e-3 * np.abs(phi0).max()
    # the old start: the same step from a zero history moves the flow by its own size
    s.load_state(start)
    for a in (s.phi_n, s.phi_n1, s.phi_n2):
        a.zero_()
    s.step()
    assert np.abs(s.phi.numpy() - phi0).max() > 0.1 * np.abs(phi0).max()


def test_shipped_plate_case_with_default_time_keys_matches_theodorsen(tmp_path):
    """cases/validation/plate_pitch_m01.toml leaves every [time] key at its default; the
    run's first harmonic is within 3 % and 3 deg of Theodorsen (the issue's bound)."""
    import json

    from aerowarp.cli import main
    path = ROOT / "cases" / "validation" / "plate_pitch_m01.toml"
    assert "[time]" not in path.read_text()
    assert main(["run", str(path), "--out", str(tmp_path), "--quiet"]) == 0
    f = json.loads((tmp_path / "summary.json").read_text())["forced"]
    ref = theodorsen_lift(0.5, "pitch", 0.25)
    assert f["CL_magnitude"] == pytest.approx(abs(ref), rel=0.03)
    assert abs(f["CL_phase_deg"] - math.degrees(np.angle(ref))) < 3.0
    assert f["steps_per_cycle"] == 64 and f["scheme"] == "dual"
    # the step's settings behind the numbers are recorded: the defaults here
    assert (f["subiteration_tolerance"], f["first_guess"]) == (1e-3, "quadratic")


@pytest.mark.parametrize("guess,count", [("quadratic", 6), ("linear", 4), ("old level", 6),
                                         ("old level", 12)])
def test_subiteration_error_table_holds_on_the_plate(guess, count):
    """The rows of forced.SUBITERATION_ERRORS that the under-iteration warning quotes,
    rerun (docs/validation/flow.md, section 6: the flat plate at M 0.1, k 0.5, 40 points,
    64 steps a cycle, against sub-iterations converged from the same first guess): the
    ratio of the last correction and the error of |cl| and of its phase as tabulated."""
    from aerowarp.forced import SUBITERATION_ERRORS

    def run(**kw):
        return run_forced_motion(plate(points=40), "pitch", math.radians(1.0), 0.5, cycles=3,
                                 steps_per_cycle=64, first_guess=guess, **kw)
    ref = run(tolerance=1e-6, max_subiterations=400)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the unconverged run warns: that is the point
        r = run(subiterations=count)
    x, xr = r.cl_harmonic[0], ref.cl_harmonic[0]
    row = min(SUBITERATION_ERRORS[guess], key=lambda row: abs(math.log(row[0] / r.convergence)))
    assert r.convergence == pytest.approx(row[0], rel=0.05)
    assert abs(x) / abs(xr) - 1 == pytest.approx(row[1], rel=0.05, abs=1e-5)
    assert math.degrees(np.angle(x / xr)) == pytest.approx(row[2], rel=0.05, abs=2e-3)


def test_too_few_subiterations_warn_with_the_tabulated_error():
    """Three sub-iterations from the old level: the warning quotes the table's error at
    the run's ratio (low and late), and the AF step's warning its own table."""
    from aerowarp.forced import SUBITERATION_ERRORS, _interpolate
    with pytest.warns(UserWarning, match="sub-iterations a step the last correction") as rec:
        r = run_forced_motion(plate(), "pitch", math.radians(1.0), 0.5, cycles=1,
                              steps_per_cycle=32, subiterations=3, first_guess="old level")
    mag, ph = _interpolate(SUBITERATION_ERRORS["old level"], r.convergence)
    text = str(rec[0].message)
    assert f"{abs(100 * mag):.2g} % low" in text and f"{abs(ph):.2g} deg late" in text
    with pytest.warns(UserWarning, match="non-iterated step") as rec:
        run_forced_motion(plate(), "pitch", math.radians(1.0), 0.5, cycles=1,
                          steps_per_cycle=32, scheme="af")
    assert "% low" in str(rec[0].message) and "deg late" in str(rec[0].message)


def test_quadratic_guess_below_a_whole_cycle_runs_away_and_is_flagged():
    """Three fixed sub-iterations from the quadratic guess on the table's plate: set_time_step
    warns before the run, the response grows without bound (its |cl| over 100 times the
    converged one's within three cycles), and the end-of-run warning says so; case files
    refuse the count."""
    with pytest.warns(UserWarning, match="grew without bound") as rec:
        r = run_forced_motion(plate(points=40), "pitch", math.radians(1.0), 0.5, cycles=3,
                              steps_per_cycle=64, subiterations=3)
    ref = run_forced_motion(plate(points=40), "pitch", math.radians(1.0), 0.5, cycles=3,
                            steps_per_cycle=64)
    assert abs(r.cl_harmonic[0]) > 100 * abs(ref.cl_harmonic[0])
    texts = [str(w.message) for w in rec]
    assert any("quadratic first guess's response grew without bound" in m for m in texts)
    base = ("[flow]\nmach = 0.5\n[wing.right]\ntip_chord = 1.0\nsemispan = 2.0\n"
            "[motion]\nkind = \"pitch\"\namplitude = 1.0\nreduced_frequency = 0.2\n")
    with pytest.raises(CaseError, match="time.subiterations = 5: with time.first_guess = "
                       "'quadratic' \\(the default\\) take 0 \\(automatic\\) or at least 6"):
        parse_case(base + "[time]\nsubiterations = 5\n")
    assert parse_case(base + "[time]\nsubiterations = 5\nfirst_guess = \"old level\"\n"
                      ).time.subiterations == 5
    assert parse_case(base + "[time]\nsubiterations = 6\n").time.subiterations == 6


def test_converged_default_run_draws_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run_forced_motion(plate(), "pitch", math.radians(1.0), 0.5, cycles=1, steps_per_cycle=32)


def test_time_keys_in_case_files():
    base = """[flow]\nmach = 0.5\n[wing.right]\ntip_chord = 1.0\nsemispan = 2.0\n"""
    motion = """[motion]\nkind = "pitch"\namplitude = 1.0\nreduced_frequency = 0.2\n"""
    c = parse_case(base)
    assert c.grid.far_field == "nonreflecting" and c.time.subiterations == 0
    assert c.time.dt is None and c.time.steps_per_cycle is None
    with pytest.raises(CaseError, match="time.steps_per_cycle = 32: give either time.dt or"):
        parse_case(base + motion + "[time]\ndt = 0.1\nsteps_per_cycle = 32\n")
    with pytest.raises(CaseError, match="needs a prescribed \\[motion\\]"):
        parse_case(base + "[time]\nsteps_per_cycle = 32\n")
    with pytest.raises(CaseError, match="time.subiterations = 4: must be 0 with time.scheme = 'af'"):
        parse_case(base + motion + "[time]\nscheme = \"af\"\nsubiterations = 4\n")


def test_case_defaults_are_the_solvers():
    from aerowarp.solver import TimeStep
    c = parse_case("[flow]\nmach = 0.5\n[wing.right]\ntip_chord = 1.0\nsemispan = 2.0\n")
    assert c.time.subiteration_tolerance == TimeStep.tolerance
    assert c.time.max_subiterations == TimeStep.max_subiterations


def test_shipped_motion_cases_state_their_steps_per_cycle():
    """Every shipped case with a prescribed motion takes 32 to 256 steps a cycle through
    time.steps_per_cycle or the default (the pitch cases once gave dt for 480 steps a cycle
    while their comments said 48)."""
    from aerowarp.run import steps_per_cycle
    cases = [load_case(p) for p in sorted((ROOT / "cases").rglob("*.toml"))]
    moving = [c for c in cases if c.motion.kind != "none"]
    assert len(moving) >= 3
    for c in moving:
        assert c.time.dt is None, c.path
        assert 32 <= steps_per_cycle(c) <= 256, c.path


def test_non_finite_forced_run_raises_from_python(monkeypatch):
    """run_forced_motion stops on a non-finite flow with the CLI's message (it once
    returned NaN harmonics without a word); its state is the last finite one."""
    s = plate()
    original = FlowSolver.step
    count = {"n": 0}

    def failing(self):
        original(self)
        count["n"] += 1
        if count["n"] == 11:
            self.phi.assign(np.full(self.shape, np.nan))

    monkeypatch.setattr(FlowSolver, "step", failing)
    with pytest.raises(NonFiniteFlowError, match="went non-finite between steps 8 and 16") as info:
        run_forced_motion(s, "pitch", math.radians(1.0), 0.5, cycles=1, steps_per_cycle=32)
    assert "hint" in str(info.value) and info.value.step == 8
    assert np.all(np.isfinite(info.value.state.phi.numpy()))


def test_captured_forced_run_equals_the_launched_one(device):
    """The same forced run with every step replayed from a captured graph and with every
    kernel launched from Python: the same loads to round-off (the automatic sub-iteration
    loop runs on the device in the graph, on the host otherwise)."""
    out = []
    for graphs in (True, False):
        s = plate(device, graphs=graphs)
        r = run_forced_motion(s, "plunge", 0.01, 1.0, cycles=1, steps_per_cycle=24)
        out.append((r.cl, r.cp_harmonic, s.steps_taken, r.subiterations))
    (cl_g, cp_g, n_g, sub_g), (cl_l, cp_l, n_l, sub_l) = out
    assert n_g == n_l == 24 and sub_g == sub_l
    np.testing.assert_allclose(cl_g, cl_l, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(cp_g, cp_l, rtol=1e-12, atol=1e-14)


def test_state_copy_restarts_a_run_exactly():
    """FlowState: a snapshot taken after the steady march restarts a forced run that gives
    the same response as the first one (a flutter sweep's restart from one steady state)."""
    case = naca65a_section_2d(0.8, points=20)
    s = FlowSolver(case, build_grid(case))
    s.steady(max_iterations=500, tolerance=1e-9)
    start = s.save_state()
    a = run_forced_motion(s, "pitch", math.radians(0.2), 0.2, cycles=1, steps_per_cycle=16)
    s.load_state(start)
    b = run_forced_motion(s, "pitch", math.radians(0.2), 0.2, cycles=1, steps_per_cycle=16)
    np.testing.assert_array_equal(a.cl, b.cl)


@pytest.fixture(scope="module")
def transonic_section_harmonics():
    """NACA 65A010 at M 0.875 (ames, 2-D, 40 points) pitching 0.1 deg at k = 0.06 (full
    chord; the issue's case) at 64, 128 and 256 steps a cycle (dt 1.64, 0.82, 0.41),
    every time key at its default, from one steady state."""
    case = naca65a_section_2d(0.875, points=40)
    s = FlowSolver(case, build_grid(case))
    s.steady(max_iterations=3000, tolerance=1e-8)
    start = s.save_state()
    out = {}
    for spc in (64, 128, 256):
        s.load_state(start)
        r = run_forced_motion(s, "pitch", math.radians(0.1), 0.06, cycles=2, steps_per_cycle=spc)
        out[spc] = r.cl_harmonic[0]
    return out


def test_transonic_section_is_stable_at_large_steps_and_converges_in_dt(transonic_section_harmonics):
    """The M 0.875 section at dt 1.64 (it once reached |cl| 1e40 on its first step: the
    time levels started at zero, an impulsive start) agrees with dt 0.41 within 1 % and
    1 deg, and the differences shrink as dt halves (the dt-halving table is in
    docs/validation/flow.md)."""
    h = transonic_section_harmonics
    assert all(np.isfinite(v) for v in h.values())
    d64, d128 = abs(h[64] - h[256]), abs(h[128] - h[256])
    assert d128 < d64
    assert d64 < 0.01 * abs(h[256])
    assert abs(math.degrees(np.angle(h[64] / h[256]))) < 1.0
    assert 15.0 < abs(h[256]) < 30.0  # transonic: above the linear 2 pi / beta = 13.0


def test_final_state_file_restarts_a_run(tmp_path):
    """final_state.npz (outputs.write_state) read back with FlowState.load_numpy into a
    new solver: the next step is the same as the original solver's."""
    from aerowarp.outputs import write_state
    s = plate()
    s.set_motion_shapes(*s.rigid_shapes("plunge"))
    s.set_time_step(0.3, subiterations=6)
    for n in range(3):
        s.q.assign([0.01 * math.sin(0.3 * (n + 1))])
        s.step()
    write_state(tmp_path / "final_state.npz", s.state, "test")
    t = plate()
    t.set_motion_shapes(*t.rigid_shapes("plunge"))
    t.set_time_step(0.3, subiterations=6)
    t.state.load_numpy(np.load(tmp_path / "final_state.npz"))
    for solver in (s, t):
        solver.q.assign([0.01 * math.sin(1.2)])
        solver.step()
    assert t.steps_taken == s.steps_taken == 4
    np.testing.assert_array_equal(t.phi.numpy(), s.phi.numpy())


@pytest.mark.parametrize("guess,weights", [("old level", (1, 0, 0)), ("linear", (2, -1, 0)),
                                           ("quadratic", (3, -3, 1))])
def test_a_step_starts_from_its_first_guess(device, guess, weights):
    """begin_step shifts the levels (n-2 <- n-1 <- n <- current) and starts the new level
    from the extrapolation of the three it had, phi and Gamma alike (weights written out
    here); the AF step always from the old level."""
    s = plate(device, graphs=False)
    rng = np.random.default_rng(8)
    st = s.state
    levels = [rng.standard_normal(s.shape) for _ in range(3)]
    gams = [rng.standard_normal(s.shape[:2]) for _ in range(3)]
    for scheme, w in (("dual", weights), ("af", (1, 0, 0))):
        for a, v in zip((st.phi, st.phi_n, st.phi_n1), levels):
            a.assign(v)
        for a, v in zip((st.gam, st.gam_n, st.gam_n1), gams):
            a.assign(v)
        s.set_time_step(0.1, scheme, first_guess=guess)
        s.begin_step()
        np.testing.assert_array_equal(st.phi_n.numpy(), levels[0])
        np.testing.assert_array_equal(st.phi_n1.numpy(), levels[1])
        np.testing.assert_array_equal(st.phi_n2.numpy(), levels[2])
        np.testing.assert_array_equal(st.gam_n.numpy(), gams[0])
        np.testing.assert_array_equal(st.gam_n1.numpy(), gams[1])
        np.testing.assert_allclose(st.phi.numpy(), sum(c * v for c, v in zip(w, levels)),
                                   rtol=0, atol=1e-14)
        np.testing.assert_allclose(st.gam.numpy(), sum(c * v for c, v in zip(w, gams)),
                                   rtol=0, atol=1e-14)


def test_quadratic_first_guess_takes_fewer_sub_iterations_to_a_closer_answer():
    """A transonic section pitching (NACA 65A006 at M 0.8, k 0.4, automatic
    sub-iterations at the default 1e-3): started from the quadratic extrapolation of the
    levels, a step takes fewer sub-iterations than started from the old level, and its
    lift history lies nearer the history converged to 1e-7 (the same discrete
    equations: the independent reference)."""
    case = naca65a_section_2d(0.8, thickness=0.06, points=24)
    grid = build_grid(case)
    runs = {}
    for name, guess, tol in (("reference", "quadratic", 1e-7), ("old level", "old level", 1e-3),
                             ("quadratic", "quadratic", 1e-3)):
        s = FlowSolver(case, grid)
        assert s.steady(max_iterations=3000, tolerance=1e-6).converged
        s.start_from_rest()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            runs[name] = run_forced_motion(s, "pitch", math.radians(0.5), 0.4, cycles=2,
                                           steps_per_cycle=32, tolerance=tol,
                                           max_subiterations=400, first_guess=guess)
    ref = runs["reference"].cl[:, 0]
    err = {n: np.abs(runs[n].cl[:, 0] - ref).max() / np.abs(ref - ref.mean()).max()
           for n in ("old level", "quadratic")}
    subs = {n: runs[n].subiterations for n in err}
    assert subs["quadratic"] < 0.85 * subs["old level"], subs
    assert err["quadratic"] < err["old level"], err
    assert err["old level"] < 2e-2    # both near the converged history at 1e-3


def test_quadratic_minimum_is_one_cycle_of_the_pseudo_time_sequence():
    """case.QUADRATIC_MIN_SUBITERATIONS is a whole cycle of the solver's sequence."""
    from aerowarp.case import QUADRATIC_MIN_SUBITERATIONS
    from aerowarp.solver import FlowSolver
    assert QUADRATIC_MIN_SUBITERATIONS == FlowSolver.STEADY_COUNT


def test_steady_march_puts_a_flagged_time_step_back_without_warning_again():
    """set_time_step warns once for 3 fixed sub-iterations from the quadratic guess; a
    steady march afterwards puts that step back (the same TimeStep) with no second warning."""
    s = plate()
    with pytest.warns(UserWarning, match="grew without bound"):
        ts = s.set_time_step(0.1, subiterations=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s.steady(max_iterations=20, tolerance=1e-30)
    assert s.time_step == ts

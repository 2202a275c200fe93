"""The coupled aeroelastic stepper: its equations against their dimensional form, free
vibration in vacuum, free-stream inputs, restarts, time-step and coupling checks."""
import dataclasses
import math
import time
import warnings

import numpy as np
import pytest

from aerowarp.aeroelastic import FarFieldTooCoarseWarning, StepTooCoarseWarning, free_stream
from aerowarp.analysis.damping import identify_response
from aerowarp.case import parse_case
from aerowarp.flow import FreeStream
from aerowarp.problems import plate_wing, typical_section
from aerowarp.run import read_checkpoint, run_case
from aerowarp.structure import LinearAcceleration, ModalModel
from aerowarp.structure.equations import StructuralEquations
from aerowarp.structure.integrator import apparent_frequency_ratio
from aerowarp.structure.section import TypicalSection

HP = dict(mass_ratio=20.0, elastic_axis=-0.2, static_unbalance=0.1,
          radius_of_gyration_squared=0.24)


def _forces(n, steps, seed=1):
    rng = np.random.default_rng(seed)
    t = np.arange(steps + 1)
    return np.stack([np.sin(0.07 * (i + 1) * t + rng.uniform(0, 6)) * rng.uniform(0.5, 2)
                     for i in range(n)], axis=1)


def test_modal_equations_in_tau_integrate_as_the_dimensional_ones():
    # M_i q.. + 2 zeta M_i w q. + M_i w^2 q = q_inf c^3 Q in seconds against the tau form
    model = ModalModel(frequencies=[40.0, 150.0], generalized_masses=[0.8, 0.3],
                       damping_ratios=[0.02, 0.0], points=[[0.0, 0.0], [1.0, 1.0]],
                       shapes=[[0.0, 1.0], [0.0, 0.5]])
    U, rho, c = 180.0, 0.7, 0.45
    eq = StructuralEquations.from_modal(model, U, rho, c)
    Q = _forces(2, 400)
    dtau = 0.05
    tau_form = LinearAcceleration(eq.mass, eq.damping, eq.stiffness, dtau, q0=[0.01, 0.0],
                                  qdot0=[0.0, 0.02], F0=eq.force @ Q[0])
    qinf = 0.5 * rho * U ** 2
    ts = c / U
    Md, Kd = np.diag(model.generalized_masses), np.diag(model.generalized_masses * model.frequencies ** 2)
    Gd = np.diag(2 * model.damping_ratios * model.generalized_masses * model.frequencies)
    seconds = LinearAcceleration(Md, Gd, Kd, dtau * ts, q0=[0.01, 0.0],
                                 qdot0=np.array([0.0, 0.02]) / ts, F0=qinf * c ** 3 * Q[0])
    for k in range(1, Q.shape[0]):
        a = tau_form.correct(eq.force @ Q[k])
        b = seconds.correct(qinf * c ** 3 * Q[k])
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(tau_form.qdot, seconds.qdot * ts, rtol=1e-10, atol=1e-14)


def test_section_equations_in_tau_integrate_as_the_classical_dimensional_ones():
    # m w.. - S a.. + k_h w = q c cl,  -S w.. + I a.. + k_a a = q c^2 cm_ea (w up +), with
    # mu = m / (pi rho b^2), S = m b x_alpha, I = m b^2 r^2: Bisplinghoff, Ashley & Halfman 9-6
    sec = TypicalSection(**HP, frequency_plunge=30.0, frequency_pitch=75.0,
                         damping_ratios=(0.01, 0.03))
    U, rho, c = 60.0, 1.1, 0.3
    b = c / 2
    m = sec.mass_ratio * math.pi * rho * b ** 2
    S, I = m * b * sec.static_unbalance, m * b ** 2 * sec.radius_of_gyration_squared
    Md = np.array([[m, -S], [-S, I]])
    Kd = np.diag([m * 30.0 ** 2, I * 75.0 ** 2])
    Gd = np.diag([2 * 0.01 * m * 30.0, 2 * 0.03 * I * 75.0])
    eq = StructuralEquations.from_section(sec, U, c)
    ts = c / U
    dtau = 0.04
    Q = _forces(2, 300, seed=3)   # (cl, cm_ea)
    qinf = 0.5 * rho * U ** 2
    F = lambda k: qinf * np.array([c * Q[k, 0], c * c * Q[k, 1]])  # noqa: E731
    tau_form = LinearAcceleration(eq.mass, eq.damping, eq.stiffness, dtau, q0=[0.002, 0.01],
                                  F0=eq.force @ Q[0])
    seconds = LinearAcceleration(Md, Gd, Kd, dtau * ts, q0=[0.002 * c, 0.01], F0=F(0))
    for k in range(1, Q.shape[0]):
        a = tau_form.correct(eq.force @ Q[k])
        w = seconds.correct(F(k))
        np.testing.assert_allclose(a, [w[0] / c, w[1]], rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("way", ["dynamic_pressure", "altitude", "velocity"])
def test_free_stream_ways_give_the_same_equations(way):
    fs = FreeStream.from_altitude(0.8, 3000.0)
    base = """
[flow]
mach = 0.8
{flow}
[wing]
chord_length = 0.5
[wing.right]
tip_chord = 0.6
semispan = 2.0
[structure]
source = "plate"
n_modes = 2
[structure.plate]
youngs_modulus = 7.0e10
density = 2700.0
thickness = 0.004
n_chord = 3
n_span = 4
"""
    flows = {"dynamic_pressure": f"dynamic_pressure = {fs.dynamic_pressure!r}\n"
                                 f"speed_of_sound = {fs.speed_of_sound!r}",
             "altitude": "altitude = 3000.0",
             "velocity": f"velocity = {fs.velocity!r}\ndensity = {fs.density!r}"}
    from aerowarp.structure.from_case import modal_model_from_case, structure_from_case
    case = parse_case(base.format(flow=flows[way]))
    got = structure_from_case(case, free_stream(case)).equations
    # the tau form written out (docs/aeroelastic.md) from the 1976 atmosphere's U, rho at
    # 3 km, chord 0.5 m and the plate's SI modes
    model = modal_model_from_case(case)
    c, U, rho = 0.5, fs.velocity, fs.density
    np.testing.assert_allclose(np.diag(got.stiffness), (model.frequencies * c / U) ** 2,
                               rtol=1e-12)
    np.testing.assert_allclose(np.diag(got.force), rho * c ** 5 / (2 * model.generalized_masses),
                               rtol=1e-12)
    assert got.time_scale == pytest.approx(c / U, rel=1e-12)


def test_speed_index_and_velocity_give_the_same_response(tmp_path):
    # U = FSI b omega_alpha sqrt(mu) with b = c/2 = 0.5 m, omega_alpha = 34 rad/s
    fsi = 0.45
    u = fsi * 0.5 * 34.0 * math.sqrt(20.0)
    a = typical_section(fsi, points=16, steps=60)
    b = typical_section(fsi, points=16, steps=60)
    b = dataclasses.replace(b, flow=dataclasses.replace(b.flow, speed_index=None, velocity=u,
                                                        density=1.2))
    ha = run_case(a, tmp_path / "a", progress=False)["aeroelastic"]
    hb = run_case(b, tmp_path / "b", progress=False)["aeroelastic"]
    assert hb["seconds_per_tau"] == pytest.approx(1.0 / u, rel=1e-14)
    qa = np.loadtxt(tmp_path / "a" / "history.csv", delimiter=",", skiprows=1)
    qb = np.loadtxt(tmp_path / "b" / "history.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(qa, qb, rtol=1e-9, atol=1e-13)
    assert ha["speed_index"] == pytest.approx(fsi, rel=1e-12)
    assert hb["free_stream"]["dynamic_pressure_pa"] == pytest.approx(0.6 * u * u, rel=1e-12)


def test_free_vibration_in_vacuum_keeps_the_coupled_frequencies(device, tmp_path):
    """q_inf -> 0 (mu = 1e9): the response is the structure's own, at the coupled in-vacuo
    frequencies (eig(K, M)) times the linear acceleration method's apparent-frequency
    ratio, undamped (|zeta| < 1e-3)."""
    case = typical_section(0.5 / math.sqrt(1e9) * math.sqrt(20.0), mass_ratio=1e9,
                           points=16, initial_q=(0.01, 1.0), steps_per_cycle=48)
    case = dataclasses.replace(case, time=dataclasses.replace(case.time, steps=0))
    out = run_case(case, tmp_path, device=device, progress=False)["aeroelastic"]
    M, K = np.array(out["mass"]), np.array(out["stiffness"])
    w = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    w_bar = w * apparent_frequency_ratio(w * out["dt"])
    h = np.loadtxt(tmp_path / "history.csv", delimiter=",", skiprows=1)
    ident = identify_response(h[:, 1], h[:, 3:5], order=4)
    poles = sorted(p["frequency"] for p in ident["poles"] if p["frequency"] > 0)
    np.testing.assert_allclose(poles, w_bar, rtol=2e-5)
    assert all(abs(p["damping_ratio"]) < 1e-3 for p in ident["poles"] if p["frequency"] > 0)


def test_restart_continues_bit_for_bit(device, tmp_path):
    """2N steps in one go equal N steps, a checkpoint, a restart and N more. The summary's
    wall time is each run's own (measured around it), the restart's added to the first."""
    n = 25
    case = typical_section(0.48, points=16, steps=2 * n)
    case = dataclasses.replace(case, output=dataclasses.replace(case.output, checkpoint_every=n))
    t0 = time.time()
    once = run_case(case, tmp_path / "once", device=device, progress=False)
    t1 = time.time()
    first = run_case(case, tmp_path / "twice", device=device, progress=False, stop_after=n)
    t2 = time.time()
    ck = read_checkpoint(tmp_path / "twice")
    assert ck["history_q"].shape[0] == n + 1
    both = run_case(case, tmp_path / "twice", device=device, progress=False, restart=ck)
    t3 = time.time()
    assert 0.0 < once["wall_seconds"] <= t1 - t0
    assert 0.0 < first["wall_seconds"] <= t2 - t1
    assert first["wall_seconds"] < both["wall_seconds"] <= first["wall_seconds"] + (t3 - t2)
    a = read_checkpoint(tmp_path / "once")
    b = read_checkpoint(tmp_path / "twice")
    for k in ("history_q", "history_q_dot", "history_force", "history_CL", "flow_phi",
              "flow_gam", "structure_q", "structure_qddot"):
        assert np.array_equal(a[k], b[k]), k
    assert (tmp_path / "twice" / "history.csv").read_text() == \
        (tmp_path / "once" / "history.csv").read_text()


def test_coarse_time_step_warns(tmp_path):
    case = typical_section(0.45, points=16, steps=4, steps_per_cycle=20)
    with pytest.warns(StepTooCoarseWarning, match="20.0 steps a period"):
        run_case(case, tmp_path, progress=False)


ISOGAI_A = dict(mass_ratio=60.0, elastic_axis=-2.0, static_unbalance=1.8,
                radius_of_gyration_squared=3.48, frequency_ratio=1.0)


def test_far_field_too_coarse_for_the_highest_mode_warns(tmp_path):
    """Isogai's case A at M 0.5, speed index 0.8: the high coupled mode (classical
    in-vacuo eigenproblem, written here) sends pressure waves of 2 pi / (M omega c/U)
    chords; cells wider than an eighth of that draw the warning with the cap to set."""
    mu, xa, r2 = 60.0, 1.8, 3.48
    w2 = np.linalg.eigvals(np.linalg.solve([[1.0, xa], [xa, r2]], np.diag([1.0, r2])))
    w_hi = np.sqrt(w2.real.max()) * 2.0 / (0.8 * np.sqrt(mu))  # omega c / U
    cap = float(2.0 * np.pi / (0.5 * w_hi) / 8)
    case = typical_section(0.8, mach=0.5, points=16, steps=2, **ISOGAI_A)
    with pytest.warns(FarFieldTooCoarseWarning, match=f"far_spacing <= {cap:.3g}"):
        run_case(case, tmp_path / "coarse", progress=False)
    fine = typical_section(0.8, mach=0.5, points=16, steps=2, far_spacing=float(0.99 * cap),
                           **ISOGAI_A)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FarFieldTooCoarseWarning)
        run_case(fine, tmp_path / "capped", progress=False)


def test_half_span_grid_refuses_antisymmetric_modes():
    from aerowarp.case import CaseError
    with pytest.raises(CaseError, match="structure.symmetry.*symmetric modes only"):
        parse_case("""
[flow]
mach = 0.5
[wing.right]
tip_chord = 1.0
semispan = 2.0
[grid]
span = "half"
[structure]
source = "plate"
symmetry = "antisymmetric"
[structure.plate]
youngs_modulus = 7.0e10
density = 2700.0
thickness = 0.004
""")


def test_symmetric_modes_respond_alike_on_full_and_half_span(tmp_path):
    for span in ("full", "half"):
        run_case(plate_wing(span, "symmetric"), tmp_path / span, progress=False)
    full = np.loadtxt(tmp_path / "full" / "history.csv", delimiter=",", skiprows=1)
    half = np.loadtxt(tmp_path / "half" / "history.csv", delimiter=",", skiprows=1)
    assert np.abs(full[:, 7:9]).max() > 1e-4          # the forces are not zero
    np.testing.assert_allclose(full, half, rtol=1e-9, atol=1e-12)


def test_antisymmetric_modes_give_an_antisymmetric_flow(tmp_path):
    run_case(plate_wing("full", "antisymmetric"), tmp_path, progress=False)
    with np.load(tmp_path / "final_state.npz") as d:
        phi = d["phi"]
    assert np.abs(phi).max() > 1e-5
    np.testing.assert_allclose(phi, -phi[:, ::-1, :], rtol=0, atol=1e-12 * np.abs(phi).max())
    h = np.loadtxt(tmp_path / "history.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(h[:, -2], 0.0, atol=1e-12)   # no net lift


@pytest.mark.parametrize("start", ["held", "impulsive"])
def test_held_start_releases_the_wing_from_its_steady_flow(start, tmp_path):
    """'held': the response starts from the steady flow about the wing held at 1 deg, whose
    lift is the flat plate's 2 pi alpha / beta (within 3 % on this grid), and the lift moves
    by the apparent-mass jump of the released acceleration only (under 10 %); 'impulsive':
    the undeformed wing's flow (no lift), the 1 deg applied at once, whose noncirculatory
    impulse overshoots the steady lift in the first step."""
    case = typical_section(0.45, points=16, steps=8)
    case = dataclasses.replace(case, structure=dataclasses.replace(case.structure, start=start))
    summary = run_case(case, tmp_path, progress=False)
    h = np.loadtxt(tmp_path / "history.csv", delimiter=",", skiprows=1)
    cl0, cl1 = h[0, -2], h[1, -2]
    # the files say which state they hold: the steady flow is that of the held wing, and
    # history's CM is about the elastic axis, x = (1 + a) / 2 = 0.4, as the section's F2
    assert ("held" in summary["steady"]["state"]) == (start == "held")
    assert summary["aeroelastic"]["moment_axis"] == pytest.approx(0.4)
    np.testing.assert_allclose(h[:, -1], h[:, 8], rtol=1e-9, atol=1e-12)
    slope = 2 * math.pi / math.sqrt(1 - 0.1 ** 2) * math.radians(1.0)
    if start == "held":
        assert cl0 == pytest.approx(slope, rel=0.03)
        assert abs(cl1 - cl0) < 0.1 * cl0
    else:
        assert cl0 == 0.0
        assert cl1 > 1.2 * slope


def test_structural_damping_of_each_mode_is_identified_in_vacuum(tmp_path):
    """Uncoupled section (x_alpha = 0) in vacuum with zeta = 0.03 (plunge), 0.01 (pitch):
    each coordinate decays at its own damping ratio and frequency (sqrt(1 - zeta^2) w)."""
    case = typical_section(0.5 * math.sqrt(20.0) / math.sqrt(1e9), mass_ratio=1e9,
                           static_unbalance=0.0, points=16, initial_q=(0.01, 1.0))
    case = dataclasses.replace(case, structure=dataclasses.replace(
        case.structure, damping_ratios=[0.03, 0.01]))
    a = run_case(case, tmp_path, progress=False)["aeroelastic"]
    w = np.sqrt(np.diag(np.array(a["stiffness"])) / np.diag(np.array(a["mass"])))
    for m, zeta, wn in zip(a["modes"], (0.03, 0.01), w):
        assert m["damping_ratio"] == pytest.approx(zeta, rel=0.01)
        assert m["frequency"] == pytest.approx(wn * math.sqrt(1 - zeta ** 2), rel=2e-3)
        assert m["log_decrement_damping_ratio"] == pytest.approx(zeta, rel=0.02)


def test_initial_velocity_starts_a_free_vibration_of_amplitude_v_over_omega(tmp_path):
    """Uncoupled section in vacuum started by dq1/dtau = 0.01 alone: q1 = (v0 / w) sin(w tau)
    with w the plunge frequency (its amplitude within the integrator's 0.1 %), q2 stays 0."""
    case = typical_section(0.5 * math.sqrt(20.0) / math.sqrt(1e9), mass_ratio=1e9,
                           static_unbalance=0.0, points=16, initial_q=(0.0, 0.0), steps=400)
    case = dataclasses.replace(case, structure=dataclasses.replace(case.structure,
                                                                   initial_q_dot=[0.01, 0.0]))
    a = run_case(case, tmp_path, progress=False)["aeroelastic"]
    w = math.sqrt(a["stiffness"][0][0] / a["mass"][0][0])
    h = np.loadtxt(tmp_path / "history.csv", delimiter=",", skiprows=1)
    assert h[0, 5] == pytest.approx(0.01)                      # q1_dot at tau = 0
    assert np.abs(h[:, 3]).max() == pytest.approx(0.01 / w, rel=1e-3)
    assert np.abs(h[:, 4]).max() < 1e-6 * np.abs(h[:, 3]).max()


def test_strongly_coupled_step_agrees_with_the_predictor_near_flutter(tmp_path):
    """At the Hodges & Pierce flutter point the structure re-solved inside the
    sub-iterations changes the damping by under 2e-3 against the predictor (measured 9e-4
    at 24 points, docs/aeroelastic.md); the strong step iterates more; the paper's lagged
    order is further off (first order in dt)."""
    zeta, subs = {}, {}
    for coupling in ("predictor", "strong", "lagged"):
        case = typical_section(0.4864, points=16, coupling=coupling)
        a = run_case(case, tmp_path / coupling, progress=False)["aeroelastic"]
        zeta[coupling] = a["least_damped"]["damping_ratio"]
        subs[coupling] = a["subiterations_per_step"]
    assert abs(zeta["strong"] - zeta["predictor"]) < 2e-3
    assert subs["strong"] > subs["predictor"]
    assert abs(zeta["lagged"] - zeta["strong"]) > 2 * abs(zeta["predictor"] - zeta["strong"])


@pytest.mark.parametrize("coupling", ["predictor", "lagged"])
def test_the_structure_stepped_on_the_device_is_the_numpy_integrator(device, coupling):
    """The whole coupled step as one graph (the structure's step as matrix products in
    the flow step's hooks, the host looking in every CHUNK steps) against the NumPy
    integrator between two flow steps: 70 steps of the plate wing (three chunks, the
    last short), the same history to round-off; march() and step() alike."""
    from aerowarp.aeroelastic import CHUNK, AeroelasticHistory, from_case
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    case = plate_wing("full", "symmetric", steps=70)
    case = dataclasses.replace(case, structure=dataclasses.replace(case.structure,
                                                                   coupling=coupling))
    grid = build_grid(case)
    runs = {}
    for on_device in (True, False):
        flow = FlowSolver(case, grid, device=device)
        flow.steady()
        ae, _, _ = from_case(case, flow, structure_on_device=on_device)
        assert ae.on_device == on_device
        h = AeroelasticHistory.empty(70, ae.n)
        ae.record(h)
        ae.march(60, h)
        for _ in range(10):         # single steps: the history is the march's own record
            Q, CL, CM = ae.step()
            ae.record(h, (Q, CL, CM))
        runs[on_device] = h.trimmed(), ae.integrator.get_state()
    (a, sa), (b, sb) = runs[True], runs[False]
    assert a.q.shape == b.q.shape == (71, 2) and 60 > 2 * CHUNK - 10
    assert np.abs(b.q[-1]).max() > 0.1 * np.abs(b.q[0]).max()     # still moving
    for key in ("tau", "q", "q_dot", "force", "CL", "CM"):
        x, y = getattr(b, key), getattr(a, key)
        np.testing.assert_allclose(y, x, rtol=1e-9, atol=1e-11 * np.abs(x).max(), err_msg=key)
    for key in ("q", "qdot", "qddot"):
        np.testing.assert_allclose(sa[key], sb[key], rtol=1e-9,
                                   atol=1e-11 * np.abs(sb[key]).max(), err_msg=key)
    assert sa["steps"] == sb["steps"] == 70 and sa["time"] == sb["time"]


def test_a_diverging_response_stops_at_the_same_step_either_way():
    """The section far above flutter (speed index 1.0, twice its flutter speed): with the
    structure on the device the host sees the slope only every CHUNK steps, yet the
    record stops at the same step, with the same message, as the NumPy path, and the
    state left (flow and structure: what the checkpoint and the last snapshot take) is
    that step's, not the end of the chunk."""
    from aerowarp.aeroelastic import AeroelasticHistory, from_case
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    case = typical_section(1.0, points=16, steps=600)
    grid = build_grid(case)
    out = {}
    for on_device in (True, False):
        flow = FlowSolver(case, grid)
        flow.steady()
        ae, _, _ = from_case(case, flow, structure_on_device=on_device)
        h = AeroelasticHistory.empty(600, ae.n)
        ae.record(h)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ae.march(600, h)
        out[on_device] = (h.trimmed(), ae.stopped, ae.integrator.get_state(),
                          flow.phi.numpy().copy(), flow.steps_taken)
    (a, why_a, sa, pa, na), (b, why_b, sb, pb, nb) = out[True], out[False]
    assert why_b is not None and why_a == why_b
    assert 2 < b.q.shape[0] < 600 and a.q.shape == b.q.shape
    assert (b.q.shape[0] - 1) % 32 != 0          # the stop falls inside a chunk
    np.testing.assert_allclose(a.q, b.q, rtol=1e-9, atol=1e-11 * np.abs(b.q).max())
    assert na == nb == b.q.shape[0] - 1 and sa["steps"] == sb["steps"] == nb
    assert sa["time"] == sb["time"] == b.tau[-1]
    for key in ("q", "qdot", "qddot"):
        np.testing.assert_allclose(sa[key], sb[key], rtol=1e-9,
                                   atol=1e-11 * np.abs(sb[key]).max(), err_msg=key)
    np.testing.assert_allclose(pa, pb, rtol=1e-9, atol=1e-11 * np.abs(pb).max())

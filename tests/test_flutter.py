"""Flutter sweeps: the incompressible typical section against Theodorsen's theory, the
parallel sweep against the serial one, the crossing search."""
import math

import numpy as np
import pytest

from aerowarp.flutter import FlutterError, find_crossing, flutter_sweep
from aerowarp.problems import typical_section
from flutter_theory import HODGES_PIERCE_5_5, flutter_point


def test_crossing_of_a_linear_damping_is_exact():
    v = [1.0, 2.0, 3.0, 4.0]
    z = [0.3 - 0.1 * x for x in v]
    value, i = find_crossing(v, z)
    assert value == pytest.approx(3.0, abs=1e-12) and i in (1, 2)
    assert find_crossing(v, [0.1, 0.2, 0.3, 0.4]) == (None, None)


def test_hodges_pierce_section_flutters_where_theodorsen_says(tmp_path):
    """Hodges & Pierce problem 5.5 at M 0.1 (linear TSP), 24 points on the chord, the
    default time step: flutter speed U_F / (b omega_alpha) and frequency within 2 % of
    Theodorsen's theory solved by the k method in tests/flutter_theory.py (2.1839,
    0.6490; the finer settings of docs/validation/aeroelastic.md come closer)."""
    speed, omega, _ = flutter_point(**HODGES_PIERCE_5_5)
    case = typical_section(0.46, points=24)
    mu = 20.0
    sweep = flutter_sweep(case, "speed_index", [2.05 / math.sqrt(mu), 2.3 / math.sqrt(mu)],
                          jobs=1, refine=2, out_dir=tmp_path, log=lambda *a: None)
    fp = sweep.flutter[0]
    assert fp.refined == 2 and len(sweep.points) == 4
    v_f = fp.speed_index * math.sqrt(mu)
    w_f = fp.frequency * v_f / 2.0          # omega c / U -> omega / omega_alpha
    assert v_f == pytest.approx(speed, rel=0.02)
    assert w_f == pytest.approx(omega, rel=0.02)
    # the refined point sits on the crossing: its damping is small
    last = sweep.points[-1]
    assert abs(last["damping_ratio"]) < 2e-3


def test_parallel_sweep_equals_the_serial_one(tmp_path, monkeypatch):
    """Two Mach numbers (two steady flows shared with the workers; they were once scattered
    under the same keys, so a response could start from the other Mach's flow)."""
    case = typical_section(0.45, points=16, steps=120)
    values = [0.42, 0.5]
    machs = [0.1, 0.5]
    a = flutter_sweep(case, "speed_index", values, machs=machs, jobs=1,
                      out_dir=tmp_path / "serial", log=lambda *a: None)
    b = flutter_sweep(case, "speed_index", values, machs=machs, jobs=2,
                      out_dir=tmp_path / "dask", log=lambda *a: None)
    assert len(a.points) == len(b.points) == 4
    for p in sorted(tmp_path.joinpath("serial").glob("history_*.csv")):
        assert p.read_bytes() == (tmp_path / "dask" / p.name).read_bytes(), p.name
    for p, q in zip(sorted(a.points, key=lambda p: (p["mach"], p["value"])),
                    sorted(b.points, key=lambda p: (p["mach"], p["value"]))):
        assert p["damping_ratio"] == q["damping_ratio"]
        assert p["frequency"] == q["frequency"]
    assert len({p["worker_pid"] for p in b.points}) >= 1
    # an existing cluster by its address (a user's own Dask cluster): the same numbers
    from dask.distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=":0") as cluster:
        c = flutter_sweep(case, "speed_index", values, machs=machs,
                          scheduler=cluster.scheduler_address, out_dir=tmp_path / "cluster",
                          log=lambda *a: None)
        # workers that run other aerowarp code (another release, or the source edited since
        # this process imported it) are refused before any case goes to them
        import aerowarp.flutter as F
        monkeypatch.setattr(F, "_SOURCE", "0" * 16)
        with pytest.raises(F.FlutterError, match="runs aerowarp .* this process .*source "
                           "0000000000000000"):
            flutter_sweep(case, "speed_index", values, machs=machs,
                          scheduler=cluster.scheduler_address, out_dir=tmp_path / "other",
                          log=lambda *a: None)
    key = lambda p: (p["mach"], p["value"])   # noqa: E731
    assert [p["damping_ratio"] for p in sorted(c.points, key=key)] == \
        [p["damping_ratio"] for p in sorted(a.points, key=key)]
    # the two Mach numbers' responses differ (else the test could not see a mix-up)
    z = [p["damping_ratio"] for p in sorted(a.points, key=key)]
    assert abs(z[0] - z[2]) > 1e-3 * abs(z[0])


def test_a_sweep_run_again_takes_the_responses_it_kept(tmp_path):
    """A sweep cut short and run again loses only the responses under way: those finished
    are taken from the folder, the same numbers; a changed case runs afresh. The steady
    flow of the Mach number is kept too, and taken while what it depends on is unchanged
    (the record length is not; the steady march's tolerance is)."""
    import dataclasses
    case = typical_section(0.45, points=16, steps=120)
    values = [0.42, 0.5]
    a = flutter_sweep(case, "speed_index", values, jobs=1, out_dir=tmp_path, log=lambda *a: None)
    kept = sorted(tmp_path.glob("point_*.pkl"))
    assert len(kept) == 2
    kept[1].unlink()                       # as if the sweep had been killed in its 2nd point
    lines = []
    b = flutter_sweep(case, "speed_index", values, jobs=1, out_dir=tmp_path, log=lines.append)
    assert sum("kept from point_" in s for s in lines) == 1
    assert sum("kept from steady_" in s for s in lines) == 1
    assert [p["damping_ratio"] for p in b.points] == [p["damping_ratio"] for p in a.points]
    longer = dataclasses.replace(case, time=dataclasses.replace(case.time, steps=130))
    lines.clear()
    c = flutter_sweep(longer, "speed_index", values, jobs=1, out_dir=tmp_path, log=lines.append)
    assert not any("kept from point_" in s for s in lines)
    assert sum("kept from steady_" in s for s in lines) == 1
    assert all(p["steps"] == 130 for p in c.points)
    tighter = dataclasses.replace(case, time=dataclasses.replace(case.time,
                                                                 steady_tolerance=1e-9))
    lines.clear()
    t = flutter_sweep(tighter, "speed_index", values[:2], jobs=1, out_dir=tmp_path,
                      log=lines.append)
    assert not any("kept from" in s for s in lines)
    # marched to its own tolerance, though this process's solver was built for the first
    (ta,), (tt,) = a.steady.values(), t.steady.values()
    assert tt["final_residual"] < 1e-9 < ta["final_residual"] or \
        tt["iterations"] > ta["iterations"]
    lines.clear()
    flutter_sweep(case, "speed_index", values, jobs=1, out_dir=tmp_path, log=lines.append,
                  resume=False)
    assert not any("kept from" in s for s in lines)


def test_a_sweep_stopped_by_a_signal_stops_and_keeps_no_half_response(tmp_path, monkeypatch):
    """SIGINT or SIGTERM in a response (here as if it came at the first step) stops the
    sweep with the signal's message; the cut response is not kept as a point (a sweep run
    again runs it whole)."""
    from aerowarp import run as run_module

    class Caught(run_module._Signals):
        def __enter__(self):
            super().__enter__()
            self.caught = "SIGTERM"
            return self
    monkeypatch.setattr(run_module, "_Signals", Caught)
    case = typical_section(0.45, points=16, steps=40)
    with pytest.raises(run_module.RunInterrupted, match="stopped by SIGTERM"):
        flutter_sweep(case, "speed_index", [0.42, 0.5], jobs=1, out_dir=tmp_path,
                      log=lambda *a: None)
    assert not list(tmp_path.glob("point_*.pkl"))


@pytest.mark.parametrize("variable, message", [
    ("dynamic_pressure", "speed_of_sound"),
    ("mass", "sweep variable must be one of"),
])
def test_bad_sweeps_are_refused_before_any_work(tmp_path, variable, message):
    case = typical_section(0.45, points=16)
    with pytest.raises(FlutterError, match=message):
        flutter_sweep(case, variable, [1.0, 2.0], jobs=1, out_dir=tmp_path, log=lambda *a: None)


def test_a_response_that_diverged_too_fast_to_fit_counts_as_unstable():
    """A march stopped on divergence leaves a short record that the pencil may read as
    decaying: the sweep must still see it as unstable (zeta -1), and a growing record
    keeps its own negative damping."""
    from aerowarp.flutter import _identify
    tau = np.linspace(0.0, 30.0, 300)
    decaying = np.exp(-0.1 * tau) * np.cos(tau)
    p = {"history": {"tau": tau, "q": np.stack([decaying, 0.5 * decaying], axis=1)},
         "names": ["a", "b"], "seconds_per_tau": 0.01, "stopped_early": "the response diverged",
         "warnings": []}
    _identify(p)
    # exp(-sigma t) cos(w t): zeta = sigma / sqrt(sigma^2 + w^2)
    assert p["identified_damping_ratio"] == pytest.approx(0.1 / math.sqrt(1.01), rel=1e-6)
    assert p["damping_ratio"] == -1.0
    assert any("diverged" in w for w in p["warnings"])
    v, _ = find_crossing([1.0, 2.0], [0.05, p["damping_ratio"]])
    assert 1.0 < v < 2.0
    growing = np.exp(0.05 * tau) * np.cos(tau)
    p = {"history": {"tau": tau, "q": np.stack([growing, growing], axis=1)}, "names": ["a", "b"],
         "seconds_per_tau": 0.01, "stopped_early": "the response diverged", "warnings": []}
    _identify(p)
    assert p["damping_ratio"] == pytest.approx(-0.05 / math.sqrt(1.0025), rel=1e-6)


def test_sweep_warns_up_front_when_its_fastest_waves_outrun_the_far_cells(tmp_path):
    """Isogai's case A at M 0.5 swept from speed index 0.4: there the high mode's waves are
    2 pi / (M omega c / U) = 3.6 chords long (omega = 5.34 omega_alpha in vacuo), and
    the default far cells (3.3 chords) reflect them; the sweep says so before it runs,
    with the cap to set (an eighth of the wavelength)."""
    from aerowarp.aeroelastic import FarFieldTooCoarseWarning
    case = typical_section(0.4, mach=0.5, points=16, steps=2, mass_ratio=60.0,
                           elastic_axis=-2.0, static_unbalance=1.8,
                           radius_of_gyration_squared=3.48, frequency_ratio=1.0)
    w2 = np.linalg.eigvals(np.linalg.solve([[1.0, 1.8], [1.8, 3.48]], np.diag([1.0, 3.48])))
    w_hi = np.sqrt(w2.real.max()) * 2.0 / (0.4 * math.sqrt(60.0))   # omega c / U at 0.4
    cap = 2.0 * math.pi / (0.5 * w_hi) / 8.0
    with pytest.warns(FarFieldTooCoarseWarning, match=f"far_spacing <= {cap:.3g}"):
        flutter_sweep(case, "speed_index", [0.4, 0.8], jobs=1, out_dir=tmp_path, log=print)


def test_crossing_reads_the_stable_end_on_the_unstable_branch():
    """A stable point whose least-damped pole is another mode (the high one, +0.01) and an
    unstable one on the low branch (-0.01): the crossing interpolates the low branch's
    damping (+0.03 at the stable point), three quarters of the way, not the envelope's
    half way; the frequency is the low branch's."""
    from aerowarp.flutter import _flutter_point
    case = typical_section(0.5)
    def pole(w, z, amp):
        return dict(frequency=w, damping_ratio=z, amplitude=[amp, amp])
    ts = 0.01     # seconds per tau: rad/s = (omega c / U) / ts
    a = dict(value=0.4, damping_ratio=0.01, frequency=3.0, frequency_rad_per_s=300.0,
             seconds_per_tau=ts, poles=[pole(0.5, 0.03, 1.0), pole(3.0, 0.01, 0.1)])
    b = dict(value=0.6, damping_ratio=-0.01, frequency=0.4, frequency_rad_per_s=45.0,
             seconds_per_tau=ts, poles=[pole(0.45, -0.01, 1.0)])
    fp = _flutter_point(case, "speed_index", 0.1, [a, b], 0)
    assert fp.value == pytest.approx(0.4 + 0.2 * 0.75, rel=1e-12)
    assert fp.frequency == pytest.approx(0.5 + 0.75 * (0.4 - 0.5), rel=1e-12)
    # without a pole on that branch at the stable end: the bracket's middle (here also
    # the envelope's half way), at the unstable end's frequency; the refinement bisects
    from aerowarp.flutter import next_refinement
    a["poles"] = [pole(3.0, 0.01, 1.0)]
    a["damping_ratio"] = 0.002          # the other mode nearly neutral: still the middle
    fp = _flutter_point(case, "speed_index", 0.1, [a, b], 0)
    assert fp.value == pytest.approx(0.5) and fp.frequency == pytest.approx(0.4)
    assert next_refinement(case, "speed_index", 0.1, [a, b]) == pytest.approx(0.5)


def test_branch_is_read_from_the_unstable_ends_strongest_growing_pole():
    """The unstable end's least-damped pole is weak (-0.37 at 0.139, 1 % of the amplitude)
    beside the growing pole its record is made of (-0.13 at 0.152); the stable end's branch
    (0.224, +0.05) is within BRANCH_RATIO of 0.152 but not of 0.139. The crossing takes it
    (+0.05 to -0.37 of the least-damped: 0.05 / 0.42 of the way), not the stable end's
    least-damped other mode (+0.0045 at 1.27: 1 % of the way). Numbers of
    cases/paper/rectangular_wing_body at M 0.795, antisymmetric (quick grid)."""
    from aerowarp.flutter import BRANCH_RATIO, _flutter_point
    case = typical_section(0.5)
    ts = 0.01
    def pole(w, z, amp):
        return dict(frequency=w, damping_ratio=z, amplitude=[amp, amp])
    a = dict(value=2.59, damping_ratio=0.0045, frequency=1.274, frequency_rad_per_s=127.4,
             seconds_per_tau=ts, poles=[pole(0.224, 0.051, 1.8e-3), pole(1.274, 0.0045, 1e-6),
                                        pole(0.073, 0.225, 3.5e-4)])
    b = dict(value=3.84, damping_ratio=-0.3745, frequency=0.139, frequency_rad_per_s=13.9,
             seconds_per_tau=ts, poles=[pole(0.152, -0.129, 1.23e-2), pole(0.139, -0.3745,
                                                                            1.17e-4)])
    assert 0.224 / 0.139 > BRANCH_RATIO > 0.224 / 0.152
    fp = _flutter_point(case, "speed_index", 0.1, [a, b], 0)
    assert fp.value == pytest.approx(2.59 + 1.25 * 0.051 / (0.051 + 0.3745), rel=1e-12)


def test_refinement_takes_the_stable_sides_secant_when_the_damping_drops_steeply():
    """Stable responses at 0.30 (+0.004) and 0.31 (+0.002) on the flutter branch, the
    unstable one far past flutter (0.40, -0.13): the next response goes where the stable
    side's secant crosses zero (0.32), not to the bracket's interpolation (0.3114), which
    would keep the far end and creep; without two stable points on the branch, the
    interpolation."""
    from aerowarp.flutter import _flutter_point, next_refinement
    case = typical_section(0.5)
    ts = 0.01
    def resp(v, z, w):
        return dict(value=v, damping_ratio=z, frequency=w, frequency_rad_per_s=w / ts,
                    seconds_per_tau=ts, poles=[dict(frequency=w, damping_ratio=z,
                                                    amplitude=[1.0, 1.0])])
    pts = [resp(0.30, 0.004, 0.16), resp(0.31, 0.002, 0.159), resp(0.40, -0.13, 0.17)]
    assert next_refinement(case, "speed_index", 0.1, pts) == pytest.approx(0.32, rel=1e-12)
    regula = 0.31 + 0.09 * 0.002 / 0.132
    assert _flutter_point(case, "speed_index", 0.1, pts, 0).value == \
        pytest.approx(regula, rel=1e-12)
    # the lower point on another branch (frequency 3x): no secant
    pts[0] = resp(0.30, 0.004, 0.48)
    assert next_refinement(case, "speed_index", 0.1, pts) == pytest.approx(regula, rel=1e-12)
    # damping rising toward the crossing: the secant would leave the bracket
    pts[0] = resp(0.30, 0.001, 0.16)
    assert next_refinement(case, "speed_index", 0.1, pts) == pytest.approx(regula, rel=1e-12)

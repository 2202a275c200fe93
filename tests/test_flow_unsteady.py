"""Unsteady 2-D flat plate against Theodorsen's theory, and the time-step order.

Reference: Theodorsen, NACA Report 496 (1935), lift of a flat plate pitching
about the quarter chord or plunging, incompressible (aerowarp.analysis.theory);
here M = 0.1 with the linear coefficient set (Prandtl-Glauert raises the steady
lift by 0.5 %). Issue tolerance: magnitude within 4 %, phase within 4 deg.
Grid: 40 points on the chord, boundaries 20 chords away, 64 steps per cycle,
automatic dual-time sub-iterations (the default; the grid, step and sub-iteration
tables are in docs/validation/flow.md).
"""
import math

import numpy as np
import pytest

from aerowarp.analysis.theory import theodorsen_lift
from aerowarp.problems import airfoil_2d
from aerowarp.forced import run_forced_motion
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver


def plate(points=40, device="cpu"):
    return FlowSolver(case := airfoil_2d(0.1, "flat", 0.0, 0.0, points), build_grid(case),
                      device=device)


THEODORSEN = [
    # motion, k (full chord), amplitude
    ("pitch", 0.1, math.radians(1.0)),
    ("pitch", 0.5, math.radians(1.0)),
    ("pitch", 1.0, math.radians(1.0)),
    ("plunge", 0.5, 0.01),
]


@pytest.mark.parametrize("motion,k,amplitude", THEODORSEN)
def test_flat_plate_matches_theodorsen(motion, k, amplitude, device):
    r = run_forced_motion(plate(device=device), motion, amplitude, k, cycles=3, steps_per_cycle=64)
    got = r.cl_harmonic[0]
    ref = theodorsen_lift(k, motion, pitch_axis=0.25)
    assert abs(got) == pytest.approx(abs(ref), rel=0.04), f"|cl| {abs(got):.4f} vs {abs(ref):.4f}"
    dphase = math.degrees(np.angle(got / ref))
    assert abs(dphase) < 4.0, f"phase off by {dphase:.2f} deg"


@pytest.mark.filterwarnings("ignore:with 24 sub-iterations")  # fixed counts on purpose
def test_halving_the_time_step_cuts_the_error_about_fourfold():
    """Second-order backward differences: successive differences of the first
    harmonic at 32, 64, 128 steps per cycle shrink by about 4 (k = 0.5 pitch)."""
    x = []
    for spc in (32, 64, 128):
        r = run_forced_motion(plate(20), "pitch", math.radians(1.0), 0.5, cycles=2,
                              steps_per_cycle=spc, subiterations=24)
        x.append(r.cl_harmonic[0])
    ratio = abs(x[0] - x[1]) / abs(x[1] - x[2])
    assert 3.0 < ratio < 5.5, f"error ratio {ratio:.2f}"


@pytest.mark.filterwarnings("ignore:with 6 sub-iterations")  # an identity at any convergence
def test_cp_harmonics_integrate_to_the_lift_harmonic():
    r = run_forced_motion(plate(20), "plunge", 0.01, 1.0, cycles=1, steps_per_cycle=32,
                          subiterations=6)
    s_grid = build_grid(plate(20).case)
    edges = np.r_[s_grid.xi[0], 0.5 * (s_grid.xi[1:] + s_grid.xi[:-1]), s_grid.xi[-1]]
    width = np.clip(edges[1:], 0, 1) - np.clip(edges[:-1], 0, 1)
    on = s_grid.wing_mask[:, 0]
    dcp = r.cp_harmonic[1, :, 0] - r.cp_harmonic[0, :, 0]
    assert np.sum(dcp[on] * width[on]) == pytest.approx(r.cl_harmonic[0], rel=1e-10)


def test_nonreflecting_far_field_reduces_boundary_reflection():
    """Plunge at M = 0.7 with the upper/lower boundaries 2 chords away: against the same
    run with boundaries 40 chords away, 'nonreflecting' (phi_z -+ M phi_t = 0) errs by less
    than half of 'paper' (phi_z = 0) over the first 4 time units (measured: 4.2e-3 against
    2.4e-2 of a peak cl of 0.139)."""
    import warp as wp

    def run(vertical, far_field, n=80, dt=0.05):
        case = airfoil_2d(0.7, points=20, far=10.0, vertical=vertical, far_field=far_field)
        s = FlowSolver(case, build_grid(case))
        s.set_motion_shapes(*s.rigid_shapes("plunge"))
        hist = wp.zeros((n, 1, 2), dtype=wp.float64, device=s.device)
        s.set_time_step(dt, subiterations=6)
        for step in range(n):
            t = (step + 1) * dt
            s.q.assign(np.array([0.01 * np.sin(2 * t)]))
            s.q_dot.assign(np.array([0.02 * np.cos(2 * t)]))
            s.step()
            s.record_loads(hist, step)
        return hist.numpy()[:, 0, 0]

    far = run(40.0, "paper")
    err_paper = np.abs(run(2.0, "paper") - far).max()
    err_nonreflecting = np.abs(run(2.0, "nonreflecting") - far).max()
    assert err_nonreflecting < 0.5 * err_paper, (err_nonreflecting, err_paper)

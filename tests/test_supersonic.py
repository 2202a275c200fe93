"""Supersonic free streams (AGARD 445.6 at M 1.072 and 1.141): the boundaries.

Undisturbed inflow (phi = 0 upstream), outflow by the upwind x operator (the
downstream row's phi_x + phi_t = 0 does not reach back into supersonic points), and
upper and lower boundaries that let the Mach waves out: phi_z -+ (M phi_t + beta phi_x)
= 0 (aerowarp/kernels/farfield.py). A 2-D flat plate, linear TSP, 40 points on the chord.

References: Ackeret's lift slope 4 / sqrt(M^2 - 1); linear supersonic theory of the
oscillating plate (Garrick & Rubinow, NACA Report 846, 1946), evaluated by
aerowarp.analysis.theory.supersonic_lift, checked here against its two limits.
"""
import math

import numpy as np
import pytest

from aerowarp.analysis.theory import supersonic_lift
from aerowarp.forced import run_forced_motion
from aerowarp.grid import build_grid
from aerowarp.problems import airfoil_2d
from aerowarp.solver import FlowSolver


def plate(mach, alpha_deg=0.0, points=40, vertical=0.5, far_field="nonreflecting",
          device="cpu"):
    case = airfoil_2d(mach, "flat", 0.0, alpha_deg, points, "linear", 20.0, vertical=vertical,
                      far_field=far_field)
    return FlowSolver(case, build_grid(case), device=device)


def steady_cl(solver):
    result = solver.steady(max_iterations=6000, tolerance=1e-10)
    assert result.converged
    cl, _ = solver.section_loads()
    return float(np.ravel(cl)[0])


@pytest.mark.parametrize("mach", [1.141, 1.2])
def test_steady_lift_slope_is_ackerets(mach, device):
    """Boundaries half a chord above and below the plate: the Mach waves from the
    leading edge would come back onto it at 2 x 0.5 x beta chords if reflected."""
    slope = steady_cl(plate(mach, 1.0, device=device)) / math.radians(1.0)
    assert slope == pytest.approx(4.0 / math.sqrt(mach * mach - 1.0), rel=0.02)


def test_walls_at_the_same_place_reflect_the_mach_waves():
    """The same domain with zero-flux walls ('paper'): the reflected waves load the plate,
    70 % too much lift; the non-reflecting condition, not the domain, gives Ackeret's."""
    cl = steady_cl(plate(1.2, 1.0, far_field="paper"))
    assert cl / math.radians(1.0) > 1.3 * 4.0 / math.sqrt(1.2 ** 2 - 1.0)


def test_supersonic_theory_reference_limits():
    """k -> 0: Ackeret; M = 10: piston theory cl = (4 / M)(1 + i k (1/2 - x_p)) alpha,
    to its order 1/M^2."""
    assert supersonic_lift(1e-8, 1.2, "pitch") == pytest.approx(4.0 / math.sqrt(0.44), rel=1e-6)
    piston = 4.0 / 10.0 * (1.0 + 0.5j * 0.25)
    assert abs(supersonic_lift(0.5, 10.0, "pitch") - piston) < 0.02 * abs(piston)
    assert abs(supersonic_lift(0.5, 10.0, "plunge") - 4.0 / 10.0 * (-0.5j)) < 0.02 * 0.2


@pytest.mark.parametrize("motion,amplitude", [("pitch", math.radians(1.0)), ("plunge", 0.01)])
def test_oscillating_plate_matches_linear_supersonic_theory(motion, amplitude, device):
    """M 1.2, k = omega c / U = 0.5, pitch about the quarter chord or plunge, 64 steps a
    cycle: |cl| within 4 % and its phase within 1 deg (the error is the upwind scheme's,
    first order: -2.7, -1.6, -1.1 % in pitch on 40, 80, 160 points)."""
    r = run_forced_motion(plate(1.2, vertical=2.0, device=device), motion, amplitude, 0.5,
                          cycles=3, steps_per_cycle=64)
    got, ref = complex(r.cl_harmonic[0]), supersonic_lift(0.5, 1.2, motion)
    assert abs(got) == pytest.approx(abs(ref), rel=0.04), f"|cl| {abs(got):.4f} vs {abs(ref):.4f}"
    assert abs(math.degrees(np.angle(got / ref))) < 1.0


def test_oscillating_plate_converges_on_the_grid():
    errors = []
    for points in (40, 80):
        r = run_forced_motion(plate(1.2, points=points, vertical=2.0), "pitch",
                              math.radians(1.0), 0.5, cycles=3, steps_per_cycle=64)
        errors.append(abs(complex(r.cl_harmonic[0]) / supersonic_lift(0.5, 1.2, "pitch") - 1.0))
    assert errors[1] < 0.7 * errors[0]


def test_near_sonic_supersonic_section_converges(device):
    """The NACA 65A004 at M 1.141 with the paper's coefficients (AGARD 445.6's last test
    point, in 2-D): a subsonic pocket behind the detached bow wave, where f' = E + 2 F u
    is near 0. The pseudo-time x-damping must act there; with its switch at f' < E / 2
    (E < 0 here) it skipped the pocket and the march went non-finite at iteration 110.
    Now the discrete equation is met to 1e-9 (5 880 iterations on this grid, the blocks
    mixed below max |R| 1e-3; 10 360 unmixed)."""
    case = airfoil_2d(1.141, "naca65a", 0.04, 0.0, 40, "ames", 5.0, far_field="nonreflecting")
    s = FlowSolver(case, build_grid(case), device=device)
    result = s.steady(max_iterations=14000, tolerance=1e-9)
    assert result.converged, f"max |R| {result.residual[-1][1]:.2e} after {result.iterations}"
    # a subsonic pocket was there to be crossed: f' > 0 on the surface behind the nose
    cp_up, _ = s.surface_cp()
    u = -0.5 * np.ravel(cp_up)
    assert np.any(s.coefficients.E + 2.0 * s.coefficients.F * u > 0.0)


def test_late_mixing_of_the_supersonic_march_keeps_its_flow():
    """The supersonic march's fixed sequence, its blocks Anderson-mixed once max |R| <
    1e-3 (FlowSolver.SUPERSONIC_MIX_BELOW), against the same march unmixed, on the
    near-sonic section above: the same discrete solution (both to max |R| 1e-9), in
    under 0.7 of the iterations (measured 5 880 against 10 360)."""
    case = airfoil_2d(1.141, "naca65a", 0.04, 0.0, 40, "ames", 5.0, far_field="nonreflecting")
    grid = build_grid(case)
    runs = {}
    for below in (1e-3, 0.0):
        s = type("Solver", (FlowSolver,), {"SUPERSONIC_MIX_BELOW": below})(case, grid)
        r = s.steady(max_iterations=14000, tolerance=1e-9)
        assert r.converged and (r.mixed > 0) == (below > 0)
        runs[below] = (r.iterations, s.phi.numpy().copy())
    (n_mixed, phi_mixed), (n_plain, phi_plain) = runs[1e-3], runs[0.0]
    assert n_mixed < 0.7 * n_plain
    assert np.abs(phi_mixed - phi_plain).max() < 1e-6 * np.abs(phi_plain).max()

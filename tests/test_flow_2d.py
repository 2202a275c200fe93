"""2-D steady flow against linear thin-airfoil theory (small grids; the validation
script repeats these on finer grids).

References: Prandtl-Glauert thin-airfoil theory (aerowarp.analysis.theory):
flat plate dcl/dalpha = 2 pi / sqrt(1 - M^2); parabolic arc Cp(x) in closed form.
"""
import math

import numpy as np
import pytest

from aerowarp.analysis.theory import flat_plate_lift_slope, parabolic_arc_cp
from aerowarp.problems import airfoil_2d
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver

from conftest import DEVICES


def airfoil_case(section, thickness, alpha_deg, mach=0.5, points=40, far=20.0):
    return airfoil_2d(mach, section, thickness, alpha_deg, points, far=far)


@pytest.fixture(scope="module", params=DEVICES)
def parabolic_arc(request):
    case = airfoil_case("parabolic_arc", 0.06, 0.0)
    grid = build_grid(case)
    s = FlowSolver(case, grid, device=request.param)
    result = s.steady(max_iterations=3000, tolerance=1e-5)
    return s, grid, result


def test_parabolic_arc_cp_matches_thin_airfoil_theory(parabolic_arc):
    s, grid, result = parabolic_arc
    assert result.converged, result.residual[-3:]
    cpu, cpl = s.surface_cp()
    on = grid.wing_mask[:, 0]
    xi = grid.xi[on]
    ref = parabolic_arc_cp(xi, 0.06, 0.5)
    mid = (xi > 0.1) & (xi < 0.9)
    err = np.max(np.abs(cpu[on, 0][mid] - ref[mid]))
    assert err < 0.01, f"max |Cp - thin airfoil| = {err:.4f} on 0.1 < x < 0.9"


def test_symmetric_airfoil_gives_symmetric_flow_and_no_lift(parabolic_arc):
    s, grid, _ = parabolic_arc
    cpu, cpl = s.surface_cp()
    np.testing.assert_allclose(cpu, cpl, atol=1e-12)
    phi = s.phi.numpy()
    np.testing.assert_allclose(phi, phi[:, :, ::-1], atol=1e-12)  # phi(x, -z) = phi(x, z)
    cl, _ = s.section_loads()
    assert abs(cl[0]) < 1e-10


def test_flat_plate_lift_slope_m05(device):
    alpha = 1.0
    case = airfoil_case("flat", 0.0, alpha)
    s = FlowSolver(case, build_grid(case), device=device)
    s.steady(max_iterations=3000, tolerance=1e-4)
    cl, cm = s.section_loads(x_axis=0.25)
    slope = cl[0] / math.radians(alpha)
    ref = flat_plate_lift_slope(0.5)
    assert slope == pytest.approx(ref, rel=0.02), f"dcl/dalpha {slope:.4f} vs {ref:.4f}"
    # thin-airfoil theory: the flat plate's centre of pressure is the quarter chord
    assert abs(cm[0]) < 0.01 * abs(cl[0])
    # Kutta-Joukowski in TSP scaling: cl = 2 Gamma / c, a second, independent read-out
    assert cl[0] == pytest.approx(2.0 * s.gam_te.numpy()[0], rel=0.01)


def transonic_arc(points):
    case = airfoil_2d(0.86, "parabolic_arc", 0.06, 0.0, points, coefficients="ames")
    grid = build_grid(case)
    s = FlowSolver(case, grid)
    s.steady(max_iterations=6000, tolerance=1e-6)
    cpu, cpl = s.surface_cp()
    on = grid.wing_mask[:, 0]
    return grid.xi[on], cpu[on, 0], -2.0 * s.coefficients.sonic_u


def shock_position(xi, cp, cp_sonic):
    """Where Cp rises through the sonic value, supersonic to subsonic (last crossing)."""
    sup = cp < cp_sonic
    i = np.nonzero(sup[:-1] & ~sup[1:])[0][-1]
    return xi[i] + (cp_sonic - cp[i]) * (xi[i + 1] - xi[i]) / (cp[i + 1] - cp[i]), i


def test_transonic_arc_has_a_shock_closed_pocket_that_converges():
    """6 % parabolic arc at M = 0.86 (ames coefficients): a supersonic pocket on the
    chord closed by a shock; the shock moves by less than 0.015 c from 20 to 40 points
    on the chord (0.682 -> 0.669; 0.666 at 80 and 160 in docs/flow-solver.md) and is
    captured in a few cells with no overshoot ahead of it."""
    shocks = []
    for points in (20, 40):
        xi, cp, cps = transonic_arc(points)
        assert np.any(cp < cps) and cp[0] > cps and cp[-1] > cps  # a closed pocket
        xs, i = shock_position(xi, cp, cps)
        shocks.append(xs)
        assert 0.55 < xs < 0.8
        # compression across the shock is monotone: no oscillation at the jump
        jump = cp[i - 1:i + 3]
        assert np.all(np.diff(jump) > 0), jump
    assert abs(shocks[1] - shocks[0]) < 0.015

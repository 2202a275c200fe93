"""Rigid motion of a wing-body through the body condition g_tau + g_x + phi.grad g = 0.

A configuration pitched by a static angle (Z_x = -q on the body axis and
dh/dx = -q on the wing) is, in linear TSP, the same boundary condition as the
same incidence on the free stream; a constant plunge rate Z_tau = w is the same
as an incidence of -w (the body rises into still air). The iterations see the same
face fluxes up to round-off, so the potentials agree to round-off after any
number of iterations: a check of the motion terms of the body kernel, exact.
"""
import math

import numpy as np
import pytest

from aerowarp.case import CaseError, parse_case
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver

WING_BODY = """
[flow]
mach = 0.6
alpha_deg = {alpha}
coefficients = "ames"
[wing.right]
root_y = 0.25
tip_chord = 0.6
semispan = 1.5
sweep_le_deg = 20.0
section = "parabolic_arc"
thickness = 0.05
[body]
kind = "ogive_cylinder"
length = 4.0
radius = 0.25
nose_length = 1.0
x_nose = -1.5
[grid]
points_on_chord = 10
edge_spacing = 0.05
plane_spacing = 0.06
upstream = 4
downstream = 4
vertical = 4
points_on_semispan = 8
tip_spacing = 0.12
beyond_tip = 3
max_stretch = 1.3
"""


def _solver(alpha, device):
    case = parse_case(WING_BODY.format(alpha=alpha), "wing_body.toml")
    return FlowSolver(case, build_grid(case), device=device)


@pytest.mark.parametrize("motion", ["pitch", "plunge"])
def test_rigid_motion_equals_incidence(device, motion):
    a_deg = 1.5
    a = math.radians(a_deg)
    ref = _solver(a_deg, device)
    moved = _solver(0.0, device)
    h, hx = moved.rigid_shapes(motion, pitch_axis=0.25)
    moved.set_motion_shapes(h, hx)
    if motion == "pitch":   # static nose-up pitch by a: Z_x = -a
        moved.q.assign([a])
    else:                   # constant plunge rate: Z_tau = -a, i.e. sinking at a
        moved.q_dot.assign([-a])
    moved.update_tangency()
    assert np.abs(moved.tsp_grid.body_w.numpy()[moved.body_points.boundary.any(axis=2)]).min() > 0
    for s in (ref, moved):
        s.steady(max_iterations=60, tolerance=1e-30)
    p_ref, p_mov = ref.phi.numpy(), moved.phi.numpy()
    assert np.abs(p_ref).max() > 1e-3
    np.testing.assert_allclose(p_mov, p_ref, rtol=0, atol=1e-12 * np.abs(p_ref).max())


def test_body_alone_case_has_no_wing_points():
    case = parse_case("""
[flow]
mach = 0.5
[body]
kind = "ellipsoid"
length = 8.0
radius = 0.5
[grid]
span = "half"
points_on_chord = 12
edge_spacing = 0.04
tip_spacing = 0.02
plane_spacing = 0.02
upstream = 2
downstream = 2
vertical = 2
beyond_tip = 2
max_stretch = 1.3
""", "ellipsoid.toml")
    assert case.body_alone and case.reference_chord == 8.0
    g = build_grid(case)
    assert g.wing_mask.sum() == 0 and g.wake_mask.sum() == 0
    # uniform planes and stations across the body (1.5 radii = 0.09375 body lengths)
    assert np.allclose(np.diff(g.z[(g.z > 0) & (g.z < 0.09)]), 0.02)
    assert np.allclose(np.diff(g.y[g.y < 0.09]), np.diff(g.y[g.y < 0.09])[0])
    with pytest.raises(CaseError, match="a case needs a \\[wing\\], a \\[body\\] or both"):
        parse_case("[flow]\nmach = 0.5\n", "empty.toml")


def test_body_thinner_than_the_grid_is_refused():
    from aerowarp.grid import GridError
    from aerowarp.problems import body_alone
    case = body_alone(cells_per_radius=0.4, points=20, far=1.0, max_stretch=1.3)
    with pytest.raises(GridError, match="no grid point lies inside the body"):
        FlowSolver(case, build_grid(case))


def test_unsteady_body_read_out_includes_phi_t():
    """The body surface read-out at an instant of a time march: its Cp differs from the
    steady read-out of the same potential by -2 phi_t, phi_t the second-order backward
    difference of the levels the test records itself (the run's outputs once left phi_t
    out of the body's Cp)."""
    from aerowarp.problems import body_alone
    from aerowarp.solver import BDF2
    case = body_alone(alpha_deg=2.0, cells_per_radius=4.0, points=16, far=1.0, max_stretch=1.3)
    s = FlowSolver(case, build_grid(case))
    s.steady(max_iterations=20, tolerance=1e-30)  # not converged: the flow moves in time
    dt = 0.05
    s.set_time_step(dt, subiterations=6)
    levels = [s.phi.numpy().copy()]
    for _ in range(3):
        s.step()
        levels.append(s.phi.numpy().copy())
    a = BDF2["a"]
    phi_t = (a[0] * levels[-1] + a[1] * levels[-2] + a[2] * levels[-3]) / dt
    np.testing.assert_allclose(s.phi_t(), phi_t, rtol=1e-12, atol=1e-15)
    unsteady, steady = s.body_surface(unsteady=True), s.body_surface()
    expected = steady.cp_generator(90) - 2.0 * steady.generator(90, unsteady.phi_t)
    ok = np.isfinite(expected)
    assert ok.sum() > 5 and np.abs(steady.generator(90, unsteady.phi_t)[ok]).max() > 1e-6
    np.testing.assert_allclose(unsteady.cp_generator(90)[ok], expected[ok], rtol=1e-12, atol=1e-14)

"""The adaptive steady march (FlowSolver.steady's default) against the fixed sequence.

Both solve the same discrete equation R = 0, so the fixed pseudo-time sequence (theta
1e-4 to 10, the default until 0.2) is the independent reference: the adaptive march
must reach the same phi (to the level its tolerance leaves) and CL, faster where the
far field's smooth error is what limits the fixed sequence (an untapered wing), and
must put the state back and cut theta when a theta is too large for the grid (the
shipped RAE wing-body, tapered and swept, on a coarser grid, started at theta_max 1e3).
"""
import re
from pathlib import Path

import numpy as np
import pytest

from aerowarp.case import parse_case
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver


def wing(mach, taper, sweep, alpha):
    return parse_case(f"""
[flow]
mach = {mach}
alpha_deg = {alpha}
coefficients = "ames"
[wing.right]
tip_chord = {taper}
semispan = 2.5
sweep_le_deg = {sweep}
section = "parabolic_arc"
thickness = 0.06
[grid]
span = "half"
points_on_chord = 16
edge_spacing = 0.03
plane_spacing = 0.04
upstream = 8
downstream = 8
vertical = 8
points_on_semispan = 8
tip_spacing = 0.2
beyond_tip = 4
max_stretch = 1.25
""", "march.toml")


def rae_coarse():
    """cases/paper/rae_wing_body.toml (M 0.80, 1 deg) on a 60 x 38 x 54 grid."""
    text = (Path(__file__).parents[1] / "cases" / "paper" / "rae_wing_body.toml").read_text()
    for key, value in (("points_on_chord", 16), ("points_on_semispan", 8),
                       ("edge_spacing", 0.03), ("tip_spacing", 0.15)):
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
    return parse_case(text, "rae_coarse.toml")


def march(case, grid, fixed=False, theta_start=None):
    s = FlowSolver(case, grid)
    if theta_start is not None:
        s.MARCH_THETA_START = theta_start
    r = s.steady(max_iterations=8000, tolerance=1e-8,
                 parameters=FlowSolver.adi_parameters() if fixed else None)
    assert r.converged, f"max |R| {r.residual[-1][1]:.2e} after {r.iterations}"
    return r, s.phi.numpy().copy(), s.total_loads(*s.section_loads())[0]


# (name, case, theta_max to start from, most adaptive/fixed iterations, phi tolerance)
CASES = [
    # untapered AR 5, M 0.875, a shock: fixed 3520 iterations, adaptive 510 (far-field mode)
    ("rectangular transonic", wing(0.875, 1.0, 0.0, 0.0), None, 0.25, 1e-6),
    # the RAE wing-body from theta_max 1e3: diverges at once, cut to 16-31 (fixed 790
    # iterations, this start 1090: the recovery costs at most as much again)
    ("rae wing-body from 1e3", rae_coarse(), 1e3, 2.0, 1e-6),
]


@pytest.mark.parametrize("name, case, theta_start, ratio, tol", CASES, ids=[c[0] for c in CASES])
def test_adaptive_march_reaches_the_fixed_sequence_solution(name, case, theta_start, ratio, tol):
    grid = build_grid(case)
    ref, phi_ref, cl_ref = march(case, grid, fixed=True)
    got, phi, cl = march(case, grid, theta_start=theta_start)
    print(f"{name}: fixed {ref.iterations} iterations, adaptive {got.iterations}, "
          f"theta_max {got.theta_max}")
    scale = np.abs(phi_ref).max()
    assert np.abs(phi - phi_ref).max() < tol * scale
    assert abs(cl - cl_ref) < 1e-6 * max(abs(cl_ref), 1e-3)
    assert got.iterations <= ratio * ref.iterations
    if theta_start is not None:   # the start was too large: cut at least twice, put back
        thetas = [t for _, t in got.theta_max]
        assert sum(b < a for a, b in zip(thetas, thetas[1:])) >= 2
        assert max(thetas[1:]) < theta_start


def test_adaptive_march_floor_is_the_grid_stiffness():
    """theta_min = 2.5 / max(1/(c dxi^2), c/dy^2, c/dz^2) on the finest cells."""
    case = wing(0.875, 1.0, 0.0, 0.0)
    g = build_grid(case)
    s = FlowSolver(case, g)
    lam = max(1.0 / np.diff(g.xi).min() ** 2, 1.0 / np.diff(g.y).min() ** 2,
              1.0 / np.diff(g.z).min() ** 2)
    assert s.march_theta_min == pytest.approx(2.5 / lam, rel=1e-12)

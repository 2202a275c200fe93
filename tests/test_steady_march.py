"""The adaptive steady march (FlowSolver.steady's default) against the fixed sequence.

Both solve the same discrete equation R = 0, so the fixed pseudo-time sequence (theta
1e-4 to 10, the default until 0.2) is the independent reference: the adaptive march
must reach the same phi (to the level its tolerance leaves) and CL, faster where the
far field's smooth error is what limits the fixed sequence (an untapered wing), and
must put the state back and cut theta when a theta is too large for the grid (the
shipped RAE wing-body, tapered and swept, on a coarser grid, started at theta_max 1e3).
The low end of the sequence (march_theta_min, from the finest cells) is what lets the
slender body alone converge in tests/test_body_flow.py (at 1e-3 it crept to max |R| 0.18
in 4000 iterations).
"""
import re
from pathlib import Path

import numpy as np
import pytest

from aerowarp.case import parse_case
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver


CASES_DIR = Path(__file__).parents[1] / "cases"


def coarsened(name, **grid):
    """A shipped case with the [grid] keys ``grid`` put in (replaced or added)."""
    text = (CASES_DIR / name).read_text()
    for key, value in grid.items():
        value = f'"{value}"' if isinstance(value, str) else value
        text, n = re.subn(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
        if n == 0:
            text = text.replace("[grid]\n", f"[grid]\n{key} = {value}\n", 1)
    return parse_case(text, f"coarse_{Path(name).name}")


def ar5_coarse():
    """cases/rectangular_wing_ar5.toml (M 0.875, a shock) on a 54 x 17 x 36 half span."""
    return coarsened("rectangular_wing_ar5.toml", span="half", points_on_chord=16,
                     edge_spacing=0.03, upstream=8.0, downstream=8.0, vertical=8.0,
                     points_on_semispan=8, tip_spacing=0.2, max_stretch=1.25)


def rae_coarse():
    """cases/paper/rae_wing_body.toml (M 0.80, 1 deg) on a 60 x 38 x 54 grid."""
    return coarsened("paper/rae_wing_body.toml", points_on_chord=16, points_on_semispan=8,
                     edge_spacing=0.03, tip_spacing=0.15)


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
    # untapered AR 5, M 0.875, a shock: fixed 3520 iterations, adaptive 570 (far-field mode)
    ("rectangular transonic", ar5_coarse(), None, 0.25, 1e-6),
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

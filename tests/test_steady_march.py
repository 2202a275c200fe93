"""The adaptive steady march (FlowSolver.steady's default) against the fixed sequence.

Both solve the same discrete equation R = 0, so the fixed pseudo-time sequence (theta
1e-4 to 10, the default until 0.2) is the independent reference: the adaptive march
must reach the same phi (to the level its tolerance leaves) and CL, faster where the
far field's smooth error is what limits the fixed sequence (an untapered wing), and
must put the state back and cut theta when a theta is too large for the grid (the
shipped RAE wing-body, tapered and swept, on a coarser grid, started at theta_max 1e3
with 0.5.0's sweep order). Anderson mixing of its blocks is compared with 0.6.1's march
without it.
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
from aerowarp.problems import naca65a_section_2d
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


# max |R| both marches reach: their difference is then the slow (far-field) mode left at
# that level, about max |R| / its decay rate (at 1e-8: 1.1e-6 of max |phi| on the AR 5
# wing with the z-x-y sweeps, 4.9e-7 with z-y-x)
TOLERANCE = 1e-9


def march(case, grid, fixed=False, theta_start=None, order=FlowSolver.SWEEP_ORDER, **settings):
    """One march; ``settings``: FlowSolver class attributes (MARCH_*) changed for it."""
    s = type("Solver", (FlowSolver,), {"SWEEP_ORDER": order, **settings})(case, grid)
    if theta_start is not None:
        s.MARCH_THETA_START = theta_start
    r = s.steady(max_iterations=8000, tolerance=TOLERANCE,
                 parameters=FlowSolver.adi_parameters() if fixed else None)
    assert r.converged, f"max |R| {r.residual[-1][1]:.2e} after {r.iterations}"
    return r, s.phi.numpy().copy(), s.total_loads(*s.section_loads())[0]


ZXY, ZYX = (2, 0, 1), (2, 1, 0)   # the sweep order (0.5.1 on) and 0.5.0's
RAE = rae_coarse()
_FIXED = {}   # the fixed-sequence reference of each case object (one march for both RAE rows)


def fixed_reference(case, grid):
    """The fixed sequence's solution (the default sweep order: the converged phi does not
    depend on the order)."""
    if id(case) not in _FIXED:
        _FIXED[id(case)] = march(case, grid, fixed=True)
    return _FIXED[id(case)]

# 0.6.1's march: no Anderson mixing, theta_max grown from 10 (doubled after 3 good checks)
UNMIXED = dict(MARCH_ANDERSON=0, MARCH_THETA_START=10.0, MARCH_THETA_MAX=1e4,
               MARCH_GROW_AFTER=3)

# (name, case, theta_max to start from, sweep order, FlowSolver settings, most
#  adaptive/fixed iterations, phi tolerance, whether the start is too large)
CASES = [
    # untapered AR 5, M 0.875, a shock: fixed 3480 iterations, mixed 150 (0.6.1's 350)
    ("rectangular transonic", ar5_coarse(), None, ZXY, {}, 0.1, 1e-6, False),
    # the RAE wing-body (tapered, swept): fixed 940, mixed 250
    ("rae wing-body", RAE, None, ZXY, {}, 0.5, 1e-6, False),
    # from theta_max 1e3: stable with the z-x-y sweeps, never cut (280)
    ("rae wing-body from 1e3", RAE, 1e3, ZXY, {}, 0.5, 1e-6, False),
    # the same with 0.5.0's z-y-x sweeps, where theta 1e3 diverges at once on this grid:
    # the march must put the state back and cut theta (to 16 in three cuts, grown back
    # and cut again: 500)
    ("rae from 1e3, z-y-x sweeps", RAE, 1e3, ZYX, {}, 1.0, 1e-6, True),
    # 0.6.1's march (690: theta_max raised to 5120; with the downstream condition of
    # 0.5.2 it was cut once to 2000 when started at 1e3)
    ("rae wing-body, unmixed", RAE, None, ZXY, UNMIXED, 1.0, 1e-6, False),
]


@pytest.mark.parametrize("name, case, theta_start, order, settings, ratio, tol, too_large",
                         CASES, ids=[c[0] for c in CASES])
def test_adaptive_march_reaches_the_fixed_sequence_solution(name, case, theta_start, order,
                                                            settings, ratio, tol, too_large):
    grid = build_grid(case)
    ref, phi_ref, cl_ref = fixed_reference(case, grid)
    got, phi, cl = march(case, grid, theta_start=theta_start, order=order, **settings)
    print(f"{name}: fixed {ref.iterations} iterations, adaptive {got.iterations}, "
          f"theta_max {got.theta_max}, {got.mixed} blocks mixed")
    scale = np.abs(phi_ref).max()
    assert np.abs(phi - phi_ref).max() < tol * scale
    assert abs(cl - cl_ref) < 1e-6 * max(abs(cl_ref), 1e-3)
    assert got.iterations <= ratio * ref.iterations
    thetas = [t for _, t in got.theta_max]
    cuts = sum(b < a for a, b in zip(thetas, thetas[1:]))
    if too_large:   # cut at least twice, put back
        assert cuts >= 2
        assert max(thetas[1:]) < theta_start
    elif settings.get("MARCH_GROW_AFTER"):   # a stable start is raised
        assert max(thetas) > thetas[0]
    else:   # a stable start is kept, never cut
        assert cuts == 0
    assert (got.mixed > 0) == bool(settings.get("MARCH_ANDERSON", FlowSolver.MARCH_ANDERSON))


# Anderson mixing of the march's blocks (docs/flow-solver.md, "Anderson mixing") at least
# halves the iterations of 0.6.1's march on both grids (measured: AR 5 150 against 350,
# RAE 250 against 690), to the same flow (the rows above)
@pytest.mark.parametrize("case", [ar5_coarse(), RAE], ids=["rectangular transonic", "rae"])
def test_mixing_halves_the_march(case):
    grid = build_grid(case)
    mixed, phi_m, _ = march(case, grid)
    plain, phi_p, _ = march(case, grid, **UNMIXED)
    assert mixed.iterations <= 0.5 * plain.iterations
    assert np.abs(phi_m - phi_p).max() < 1e-6 * np.abs(phi_p).max()


def test_theta_grows_back_after_the_start_transient():
    """The NACA 65A010 at M 0.875 in 2-D (a strong shock forms from the free stream): the
    start's transient diverges at theta_max 160 and the march is cut. Grown back after
    the cuts (at most to the start), it reaches max |R| 1e-9 in 1000 iterations, against
    2000 for 0.6.1's unmixed march from 10 (to 1e-8: 890, and 3480 when never grown,
    cut to the floor). The flow is the unmixed march's."""
    case = naca65a_section_2d(0.875, points=40)
    grid = build_grid(case)
    mixed, phi, _ = march(case, grid)
    thetas = [t for _, t in mixed.theta_max]
    assert any(b < a for a, b in zip(thetas, thetas[1:]))   # cut in the transient
    assert any(b > a for a, b in zip(thetas, thetas[1:]))   # and grown back
    assert max(thetas) <= FlowSolver.MARCH_THETA_START
    assert mixed.iterations <= 1200
    plain, phi_plain, _ = march(case, grid, **UNMIXED)
    assert mixed.iterations < 0.7 * plain.iterations
    assert np.abs(phi - phi_plain).max() < 1e-6 * np.abs(phi_plain).max()


def test_mixed_march_on_every_device(device):
    """The mixed march (its inner products summed by atomics on a GPU, in another order)
    reaches the fixed sequence's flow on the CPU on every device."""
    case = ar5_coarse()
    grid = build_grid(case)
    ref, phi_ref, cl_ref = fixed_reference(case, grid)
    s = FlowSolver(case, grid, device=device)
    got = s.steady(max_iterations=2000, tolerance=TOLERANCE)
    assert got.converged and got.mixed > 0
    assert got.iterations <= 0.1 * ref.iterations
    assert np.abs(s.phi.numpy() - phi_ref).max() < 1e-6 * np.abs(phi_ref).max()


def sheared_flat_wing():
    """An AGARD 445.6-like planform unswept (taper 0.66, so xi_y = -xi c'/c fans out
    and falls to 0 over the tip blends and changes sign at the root), flat plate at zero
    incidence, linear equation at M 0.96, on a coarse 54 x 38 x 34 full span: the
    iteration is homogeneous (no forcing), so phi decays exactly when it is stable."""
    text = (CASES_DIR / "agard445_6.toml").read_text()
    for key, value in dict(sweep_le_deg="0.0", section='"flat"', thickness="0.0",
                           points_on_chord=12, points_on_semispan=8, edge_spacing=0.05,
                           tip_spacing=0.15, plane_spacing=0.08).items():
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
    return parse_case(text.replace("mach = 0.96", 'mach = 0.96\ncoefficients = "linear"'),
                      "sheared_flat_wing")


# (sweep order, bounds of phi's growth per iteration at theta 1000); measured 0.99065 and
# 2.62008. The spectral radii of the 2-D model of these modes on this grid
# (scripts/sweep_order_model.py --coarse --unswept --thetas 1000): 0.99999 and 2.62008.
# With the downstream condition lagged (0.5.1) z-y-x grew from theta ~3 (1.23833 at 20);
# solved in the x-sweep (0.5.2), z-y-x is stable to theta 100 and grows at 1000
SWEEP_ORDERS = [(ZXY, 0.0, 1.0), (ZYX, 1.1, np.inf)]


@pytest.mark.parametrize("order, low, high", SWEEP_ORDERS, ids=["z-x-y", "z-y-x"])
def test_sweep_order_on_a_sheared_grid(order, low, high):
    """Modes uniform in z see only L_xi and L_eta; whose coefficients do not commute on
    a sheared grid (L_xi's vary with the station). Solved y then x they grow at theta
    1000; x then y they decay (the pseudo-time iteration's stability, a bound 1)."""
    from aerowarp.solver import STEADY
    case = sheared_flat_wing()
    s = type("Solver", (FlowSolver,), {"SWEEP_ORDER": order})(case, build_grid(case),
                                                                graphs=False)
    nx, ny, nz = s.shape
    f = np.random.default_rng(3).standard_normal((nx, ny))
    f[0] = 0.0           # phi = 0 upstream
    f[-1] = f[-2]        # phi_x = 0 downstream
    s.phi.assign(np.repeat(f[:, :, None], nz, axis=2))
    s.set_time_weights(STEADY, 1.0, 0.0, pseudo=[1000.0])
    amp = []
    for _ in range(10):
        for _ in range(20):
            s.iterate()
        amp.append(np.abs(s.phi.numpy()).max())
    rate = (amp[-1] / amp[-3]) ** (1 / 40)
    print(f"{order}: growth per iteration {rate:.4f}")
    assert low < rate < high


def flat_rectangular_wing():
    """cases/rectangular_wing_ar5.toml as a flat plate at zero incidence, linear equation
    at M 0.7, on a coarse half span: R is linear and unforced, so phi is its own error,
    and a phi = f(x) uniform in y and z stays so (no y or z flux, no jump at the cut)."""
    text = (CASES_DIR / "rectangular_wing_ar5.toml").read_text()
    for key, value in dict(section='"flat"', thickness="0.0", points_on_chord=12,
                           points_on_semispan=8, tip_spacing=0.3, edge_spacing=0.05,
                           plane_spacing=0.08).items():
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
    text = text.replace("mach = 0.875", "mach = 0.7").replace('"ames"', '"linear"')
    return parse_case(text.replace("[grid]\n", '[grid]\nspan = "half"\n'), "flat_ar5")


# (DOWNSTREAM_ROW, the decay of phi = f(x) an iteration at theta 1e8, its bounds)
DOWNSTREAM_ROWS = [("lagged", "analytic"), ("implicit", 1e-4)]


@pytest.mark.parametrize("row, bound", DOWNSTREAM_ROWS, ids=[r for r, _ in DOWNSTREAM_ROWS])
def test_downstream_condition_in_the_x_sweep(row, bound):
    """The smooth error phi = f(x) (uniform in y and z: it sees L_xi alone) at a theta so
    large that the x-sweep solves E phi_xx = 0 along each line. With the downstream
    condition phi_x = 0 imposed only after the iteration (an identity row: phi held at
    x_N in the sweep) the line solve gives the straight line through (x_0, 0) and
    (x_N, p), and the condition then moves p to its value at x_{N-1}: phi decays by
    exactly (x_{N-1} - x_0) / (x_N - x_0) an iteration, the far field's slow mode. With
    the condition a row of L_xi it is gone in one iteration."""
    from aerowarp.solver import STEADY
    case = flat_rectangular_wing()
    grid = build_grid(case)
    s = type("Solver", (FlowSolver,), {"DOWNSTREAM_ROW": row})(case, grid, graphs=False)
    nx, ny, nz = s.shape
    x = grid.x[:, 0]
    f = np.sin(np.pi * (x - x[0]) / (x[-1] - x[0]))   # phi = 0 upstream
    f[-1] = f[-2]                                    # phi_x = 0 downstream
    s.phi.assign(np.broadcast_to(f[:, None, None], s.shape).copy())
    s.set_time_weights(STEADY, 1.0, 0.0, pseudo=[1e8])
    amp = []
    for _ in range(8):
        s.iterate()
        amp.append(np.abs(s.phi.numpy()).max())
    rate = amp[-1] / amp[-2]
    print(f"{row}: max|phi| {amp}, decay an iteration {rate:.6f}")
    if bound == "analytic":
        expected = (x[-2] - x[0]) / (x[-1] - x[0])
        assert abs(rate - expected) < 1e-6, (rate, expected)
    else:
        assert amp[0] < bound * np.abs(f).max()

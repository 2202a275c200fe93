"""Bodies of revolution alone against slender-body theory (accuracy, grid refinement).

Reference (linear slender-body theory, Ward 1955; Ashley & Landahl 1965, sec. 6.3),
for a body of section area S(x) = pi R(x)^2, 0 < x < L, at Mach M (beta^2 = 1 - M^2):
    phi(x, r) = S'(x)/(2 pi) ln(beta r / 2) - 1/(4 pi) int_0^L S''(xi) sgn(x - xi) ln|x - xi| dxi
    Cp(x) = -2 phi_x(x, R) - R'(x)^2                                    (zero incidence)
    N(x) = -int_0^x oint Cp n_z ds dx = 2 alpha S(x)                     (incidence alpha)
    Cp_top - Cp_bottom = -8 alpha R'(x)                                  (its pressure)
The zero-incidence Cp is evaluated in closed form for a parabolic-arc body by
:func:`aerowarp.analysis.theory.parabolic_arc_body_cp`. The normal-force slope on the
base area is 2 per radian for a body ending in a cylinder (the one used here).

The theory is itself an expansion in the slenderness: at fineness 10 it differs
from the converged TSP solution by about 5 % of the peak Cp in the middle (the
difference falls fourfold from fineness 10 to 20, docs/validation/body.md), so the
Cp test uses fineness 20.
"""
import math

import numpy as np
import pytest

from aerowarp.analysis.theory import parabolic_arc_body_cp
from aerowarp.grid import build_grid
from aerowarp.problems import body_alone
from aerowarp.solver import FlowSolver

# small far field and quick stretching: the test grids, not the validation ones
TEST_GRID = dict(points=30, far=2.0, max_stretch=1.25)


def _steady(case, tol):
    s = FlowSolver(case, build_grid(case))
    r = s.steady(max_iterations=4000, tolerance=tol, check_every=50)
    assert r.converged
    return s


@pytest.fixture(scope="module")
def parabolic_arc_bodies():
    """Fineness 20 at M = 0.5, zero incidence, on 4 and 6 cells per maximum radius."""
    return {cpr: _steady(body_alone(fineness=20.0, cells_per_radius=cpr,
                                     **TEST_GRID), 1e-7).body_surface()
            for cpr in (4.0, 6.0)}


def _cp_error(bs, angle):
    """max |Cp - Cp_SBT| over the middle 80 % of the length, per max |Cp_SBT| there."""
    ref = parabolic_arc_body_cp(bs.x, 1.0, 0.025, 0.5)
    middle = (bs.x > 0.1) & (bs.x < 0.9)
    cp = bs.cp_generator(angle)
    assert np.all(np.isfinite(cp[middle]))
    return np.max(np.abs(cp[middle] - ref[middle])) / np.max(np.abs(ref[middle]))


@pytest.mark.parametrize("angle", [90, 0, -90])  # top, side, bottom generators
def test_slender_body_cp_within_10_percent_and_converging(parabolic_arc_bodies, angle):
    coarse = _cp_error(parabolic_arc_bodies[4.0], angle)
    fine = _cp_error(parabolic_arc_bodies[6.0], angle)
    print(f"generator {angle:+d} deg: Cp error 4 cells/R {coarse:.3f}, 6 cells/R {fine:.3f}")
    assert fine < 0.10
    assert fine < 0.75 * coarse  # refining across the body reduces the error


def test_axisymmetric_body_reads_the_same_on_every_generator(parabolic_arc_bodies):
    """Zero incidence: the surface read-out is axisymmetric up to the staircase."""
    bs = parabolic_arc_bodies[6.0]
    mid = (bs.x > 0.1) & (bs.x < 0.9)
    top, side = bs.cp_generator(90)[mid], bs.cp_generator(0)[mid]
    np.testing.assert_allclose(bs.cp_generator(-90)[mid], top, rtol=0, atol=1e-12)
    assert np.max(np.abs(side - top)) < 0.05 * np.max(np.abs(top))


def test_ogive_cylinder_normal_force_slope():
    """N(x) / (2 alpha S(x)) = 1 (slender-body theory) along the nose and on the cylinder
    up to two diameters behind the nose: there it is the slope per 2 per radian on
    the base area. Fineness 10, tangent-ogive nose of 0.3 L, M = 0.5, 1 deg."""
    alpha = math.radians(1.0)
    s = _steady(body_alone("ogive_cylinder", fineness=10.0, alpha_deg=1.0, cells_per_radius=5.0,
                           **TEST_GRID), 1e-7)
    bs = s.body_surface()
    n = bs.normal_force()
    ratio = n / (2 * alpha * math.pi * np.maximum(bs.radius, 1e-30) ** 2)
    cylinder = (bs.x > 0.3) & (bs.x < 0.5)      # two diameters (0.2 L) of the cylinder
    nose = (bs.x > 0.1) & (bs.x <= 0.3)
    print("N / (2 alpha S):", np.round(ratio[nose | cylinder], 3))
    assert np.all(np.abs(ratio[cylinder] - 1.0) < 0.10)
    assert np.all(np.abs(ratio[nose] - 1.0) < 0.10)
    # surface Cp linear in alpha: -4 alpha R' sin(theta) (the cross term of the source
    # and crossflow velocities cancels -2 alpha phi_z), so top - bottom = -8 alpha R'
    # on the nose, 0 on the cylinder
    dcp = bs.cp_generator(90) - bs.cp_generator(-90)
    ref = -8.0 * alpha * bs.slope
    sel = (bs.x > 0.03) & (bs.x < 0.5)
    print("Cp top - bottom:", np.round(dcp[sel], 4), "SBT:", np.round(ref[sel], 4))
    assert np.max(np.abs(dcp[sel] - ref[sel])) < 0.10 * np.max(np.abs(ref[sel]))


def test_wing_on_a_cylinder_against_the_wing_alone():
    """Flat rectangular panels of 2.25 chords on a cylinder of radius 0.25 c (tau = R / s
    = 0.1) and the same panels alone, joined at their roots. Slender-body theory
    (Pitts, Nielsen & Kaattari, NACA Report 1307): panel lift in the presence of the
    body / panel lift alone = K_W(B) = 1.077. The body's upwash (alpha R^2 / y^2 for
    a cylinder) dies outboard: the difference is largest at the root."""
    from aerowarp.analysis.theory import wing_body_lift_ratio
    from aerowarp.problems import rectangular_wing_on_cylinder
    loads = {}
    for name, root_y in (("body", 0.25), ("exposed", 0.0)):
        s = _steady(rectangular_wing_on_cylinder(name, mach=0.5), 1e-7)
        on = np.nonzero(s.grid.span_mask)[0]
        cl, _ = s.section_loads()
        eta = (s.grid.y[on] - root_y) / 2.25
        width = s.span_weights()[on]  # strip areas (chord 1)
        loads[name] = (eta, cl[on], width)
    (eb, cb, wb), (ea, ca, wa) = loads["body"], loads["exposed"]
    ratio = np.sum(cb * wb) / np.sum(ca * wa)
    k_wb = wing_body_lift_ratio(0.25 / 2.5)
    print(f"panel lift ratio {ratio:.4f}, K_W(B) {k_wb:.4f}")
    assert abs(ratio - k_wb) < 0.03 * k_wb
    excess = cb / np.interp(eb, ea, ca) - 1.0
    assert excess[0] > 2.0 * excess[-1] > 0.0  # the body's influence is largest at the root

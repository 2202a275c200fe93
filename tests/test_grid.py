"""Grid generator: monotone, bounded stretching, edges midway, mirror symmetry, metrics."""
from pathlib import Path

import numpy as np
import pytest

from aerowarp.case import load_case, parse_case
from aerowarp.grid import GridError, build_grid, clustered_unit, geometric_offsets, stretch_ratio
from aerowarp.geometry.planform import TIP_BLEND

CASES = Path(__file__).resolve().parents[1] / "cases"
SHIPPED = sorted(CASES.glob("*.toml"))

SWEPT_TAPERED = """
[flow]
mach = 0.8
[wing.right]
root_chord = 1.0
tip_chord = 0.4
semispan = 2.0
sweep_le_deg = 35.0
section = "naca4"
thickness = 0.1
[wing.left]
root_chord = 1.0
tip_chord = 0.6
semispan = 1.6
sweep_le_deg = 20.0
section = "naca4"
thickness = 0.1
[grid]
points_on_chord = 20
edge_spacing = 0.03
points_on_semispan = 12
tip_spacing = 0.1
"""


@pytest.fixture(scope="module", params=SHIPPED + ["swept_tapered"], ids=lambda p: getattr(p, "stem", p))
def grid(request):
    if request.param == "swept_tapered":
        return build_grid(parse_case(SWEPT_TAPERED, "swept_tapered.toml"))
    return build_grid(load_case(request.param))


def test_coordinates_monotone(grid):
    for coords in (grid.xi, grid.y, grid.z):
        assert np.all(np.diff(coords) > 0)
    assert np.all(np.diff(grid.x, axis=0) > 0)  # physical x too, at every station


def test_stretching_bounded(grid):
    for coords in (grid.xi, grid.y, grid.z):
        assert stretch_ratio(coords) <= 1.2 + 1e-12


def test_mean_plane_and_edges_midway(grid):
    k = grid.k_upper
    assert grid.z[k - 1] == pytest.approx(-grid.z[k], abs=1e-15)
    i_le = np.searchsorted(grid.xi, 0.0)
    i_te = np.searchsorted(grid.xi, 1.0)
    assert grid.xi[i_le - 1] == pytest.approx(-grid.xi[i_le], abs=1e-14)
    assert grid.xi[i_te] - 1.0 == pytest.approx(1.0 - grid.xi[i_te - 1], abs=1e-14)
    for p in (grid.planform.right,) if grid.span == "half" else grid.planform.panels:
        tip = abs(p.tip_y)
        yy = np.abs(grid.y[np.sign(grid.y) == p.side])
        j = np.searchsorted(np.sort(yy), tip)
        ys = np.sort(yy)
        assert ys[j] - tip == pytest.approx(tip - ys[j - 1], abs=1e-12)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_far_boundaries_where_the_case_puts_them(path):
    case = load_case(path)
    g = build_grid(case)
    spec = case.grid
    assert g.xi[0] == pytest.approx(-spec.upstream, rel=1e-12)
    assert g.xi[-1] == pytest.approx(1.0 + spec.downstream, rel=1e-12)
    assert g.z[-1] == pytest.approx(spec.vertical, rel=1e-12)
    assert g.y[-1] == pytest.approx(g.planform.right.tip_y + spec.beyond_tip, rel=1e-12)


def test_mirror_symmetry_of_symmetric_configuration():
    g = build_grid(load_case(CASES / "rectangular_wing_ar5.toml"))
    np.testing.assert_array_equal(g.y, -g.y[::-1])
    np.testing.assert_array_equal(g.x, g.x[:, ::-1])
    np.testing.assert_array_equal(g.z, -g.z[::-1])
    g2 = build_grid(load_case(CASES / "agard445_6.toml"))  # swept: mirror of x_LE(y) too
    np.testing.assert_array_equal(g2.y, -g2.y[::-1])
    np.testing.assert_array_equal(g2.x, g2.x[:, ::-1])
    np.testing.assert_array_equal(g2.xi_y, -g2.xi_y[:, ::-1])


def test_asymmetric_panels_are_not_mirrored():
    g = build_grid(parse_case(SWEPT_TAPERED))
    assert not np.allclose(g.y, -g.y[::-1])
    q = g.quality()
    assert q["wing_points"]["right"] == (20, 12) and q["wing_points"]["left"] == (20, 12)


def test_paper_grid_size():
    """The shipped rectangular-wing case reproduces the paper's 82 x 50 x 40 grid."""
    g = build_grid(load_case(CASES / "rectangular_wing_ar5.toml"))
    assert g.shape == (82, 50, 40)


def test_shearing_metrics_match_finite_differences():
    """xi(x, y) = (x - x_LE(y)) / c(y): analytic xi_x, xi_y against central differences."""
    g = build_grid(parse_case(SWEPT_TAPERED))
    pf = g.planform
    h = 1e-6

    def xi_of(x, y):
        x_le, c, _, _ = pf.shear(y)
        return (x - x_le) / c

    X = g.x
    Y = np.broadcast_to(g.y[None, :], X.shape)
    fd_x = (xi_of(X + h, Y) - xi_of(X - h, Y)) / (2 * h)
    fd_y = (xi_of(X, Y + h) - xi_of(X, Y - h)) / (2 * h)
    np.testing.assert_allclose(fd_x, np.broadcast_to(g.xi_x[None, :], X.shape), rtol=1e-8)
    np.testing.assert_allclose(fd_y, g.xi_y, rtol=1e-6, atol=1e-7)
    # xi of the grid points is the grid's own xi
    np.testing.assert_allclose(xi_of(X, Y), np.broadcast_to(g.xi[:, None], X.shape), atol=1e-12)
    # sheared on the panels, Cartesian (xi_y = 0) beyond the tips' blend
    on = pf.on_wing_span(g.y)
    assert np.all(np.abs(g.xi_y[:, on]).max(axis=0) > 0.1)
    tip = max(abs(pf.right.tip_y), abs(pf.left.tip_y))
    assert np.all(g.xi_y[:, np.abs(g.y) > tip + TIP_BLEND] == 0.0)
    # the shearing's slopes are continuous across a tip (no jump of xi_y there)
    for p in pf.panels:
        _, _, dx_in, dc_in = pf.shear(np.array([p.tip_y - 1e-9 * p.side]))
        _, _, dx_out, dc_out = pf.shear(np.array([p.tip_y + 1e-9 * p.side]))
        assert abs(dx_in[0]) > 0.1
        np.testing.assert_allclose([dx_out[0], dc_out[0]], [dx_in[0], dc_in[0]], atol=1e-8)


def test_wing_points_follow_the_planform():
    g = build_grid(parse_case(SWEPT_TAPERED))
    X = g.x
    mask = g.wing_mask
    for p in g.planform.panels:
        j = g.span_points(p)
        s = np.abs(g.y[j]) - p.root_y
        x_le = p.root_x_le + p.tan_sweep * s
        c = p.root_chord + (p.tip_chord - p.root_chord) * s / p.semispan
        inside = (X[:, j] > x_le) & (X[:, j] < x_le + c)
        np.testing.assert_array_equal(mask[:, j], inside)


def test_clustered_points_and_geometric_runs():
    u = clustered_unit(30, 0.01, 1.2)
    assert u[0] == pytest.approx(0.005) and 1.0 - u[-1] == pytest.approx(0.005)
    assert stretch_ratio(np.r_[-u[0], u, 2 - u[-1]]) <= 1.2
    d = geometric_offsets(0.02, 10.0, 1.2)
    assert d[-1] == 10.0 and stretch_ratio(np.r_[0.0, -0.02, -0.02 - d][::-1]) <= 1.2 + 1e-9


BODY = """
[flow]
mach = 0.8
[wing.right]
root_y = 0.3
tip_chord = 0.5
semispan = 2.0
sweep_le_deg = 30.0
[body]
kind = "ellipsoid"
length = 4.0
radius = 0.3
x_nose = -1.5
[grid]
points_on_chord = 20
edge_spacing = 0.03
points_on_semispan = 12
tip_spacing = 0.1
"""


@pytest.mark.parametrize("span", ["full", "half"])
def test_body_centre_region(span):
    """Inboard of the roots: Cartesian (xi_y = 0), roots midway, y = 0 midway, stations kept."""
    text = BODY
    if span == "half":
        text = text.replace("[grid]", "[grid]\nspan = 'half'")
    g = build_grid(parse_case(text))
    inboard = np.abs(g.y) < 0.3
    assert inboard.sum() >= (3 if span == "half" else 6)
    assert np.all(g.xi_y[:, inboard] == 0.0)
    ys = g.y[g.y > 0]
    j = np.searchsorted(ys, 0.3)
    assert ys[j] - 0.3 == pytest.approx(0.3 - ys[j - 1], abs=1e-12)
    if span == "full":
        np.testing.assert_array_equal(g.y, -g.y[::-1])
    else:
        assert g.y[0] > 0 and stretch_ratio(np.r_[-g.y[0], g.y]) <= 1.2 + 1e-12
    assert stretch_ratio(g.y) <= 1.2 + 1e-12


def test_infeasible_stretching_is_refused():
    bad = SWEPT_TAPERED.replace("edge_spacing = 0.03", "edge_spacing = 0.0005")
    with pytest.raises(GridError, match="grid.edge_spacing"):
        build_grid(parse_case(bad))


def test_custom_stretch_limit_is_kept():
    loose = SWEPT_TAPERED + "max_stretch = 1.35\n"
    g = build_grid(parse_case(loose))
    assert max(stretch_ratio(c) for c in (g.xi, g.y, g.z)) <= 1.35 + 1e-12
    assert g.size < build_grid(parse_case(SWEPT_TAPERED)).size


@pytest.mark.parametrize("cap", [0.3, 0.5, 1.5])
def test_far_cells_capped_and_boundaries_kept(cap):
    """grid.far_spacing: the outer x and z cells grow at max_stretch up to the cap, then
    stay even, and the boundaries stay where the case puts them."""
    g = build_grid(parse_case(SWEPT_TAPERED + f"far_spacing = {cap}\n"))
    free = build_grid(parse_case(SWEPT_TAPERED))
    for c, f in ((g.z, free.z), (g.xi, free.xi)):
        assert np.max(np.diff(c)) <= cap * (1 + 1e-9) < np.max(np.diff(f))
        assert (c[0], c[-1]) == pytest.approx((f[0], f[-1]), abs=1e-12)
        assert stretch_ratio(c) <= 1.2 + 1e-9
    np.testing.assert_array_equal(g.y, free.y)  # the spanwise stations are not capped
    d = geometric_offsets(0.02, 10.0, 1.2, max_cell=cap)
    assert d[-1] == 10.0 and np.max(np.diff(d)) <= cap * (1 + 1e-9)


def test_far_cap_narrower_than_the_first_cell_is_refused():
    with pytest.raises(GridError, match="grid.far_spacing = 0.01 is not wider"):
        build_grid(parse_case(SWEPT_TAPERED + "far_spacing = 0.01\n"))


def test_tip_blend_keeps_the_chord_of_a_strongly_tapered_panel_positive():
    """Beyond the tip the shearing settles at s = semispan + blend / 2; the blend shortens
    on a panel whose chord would fall below half the tip chord there (taper 0.8 per chord,
    tip chord 0.2: blend 0.25, chord 0.1 far outboard), and keeps TIP_BLEND otherwise."""
    from aerowarp.geometry.planform import PanelShape
    steep = PanelShape(side=1, root_chord=1.0, tip_chord=0.2, semispan=1.0, tan_sweep=0.5,
                       root_x_le=0.0, root_y=0.0)
    assert steep.blend == pytest.approx(0.25)
    far = steep.s(np.array([5.0]))[0]
    assert far == pytest.approx(1.125)
    assert steep.root_chord + (steep.tip_chord - steep.root_chord) * far == pytest.approx(0.1)
    mild = PanelShape(side=-1, root_chord=1.0, tip_chord=0.66, semispan=1.36, tan_sweep=1.06,
                      root_x_le=0.0, root_y=0.0)
    assert mild.blend == TIP_BLEND
    assert mild.s(np.array([-5.0]))[0] == pytest.approx(1.36 + TIP_BLEND / 2)


@pytest.mark.parametrize("mirror", [False, True], ids=["full span", "symmetry plane"])
def test_central_difference_reciprocals(mirror):
    """metrics.central_reciprocals (the kernels multiply by these instead of dividing):
    1 / (c_{i+1} - c_{i-1}) inside, one-sided at the ends, 1 / (c_1 + c_0) at a symmetry
    plane (the mirror of point 0 at -c_0), 1 for a single point."""
    from aerowarp.metrics import central_reciprocals
    c = np.cumsum(np.random.default_rng(3).uniform(0.1, 1.0, 9))
    got = central_reciprocals(c, mirror=mirror)
    span = np.r_[c[1] + c[0] if mirror else c[1] - c[0], c[2:] - c[:-2], c[-1] - c[-2]]
    np.testing.assert_allclose(got * span, 1.0, rtol=1e-15)
    assert central_reciprocals([0.3]).tolist() == [1.0]

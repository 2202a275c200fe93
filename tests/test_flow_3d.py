"""Full-span 3-D flow: mirror symmetry, full span = half span, antisymmetric motion.

These are exact properties of the discrete scheme (round-off tolerances), so a
coarse grid and a few iterations are enough.
"""
import numpy as np
import pytest
import warp as wp

from aerowarp.case import parse_case
from aerowarp.grid import build_grid
from aerowarp.solver import FlowSolver


def wing(span="full", section="flat", alpha=1.0, sweep=0.0, taper=1.0):
    thickness = 0.0 if section == "flat" else 0.06
    case = parse_case(f"""
[flow]
mach = 0.5
alpha_deg = {alpha}
coefficients = "ames"
[wing.right]
tip_chord = {taper}
semispan = 2.5
sweep_le_deg = {sweep}
section = "{section}"
thickness = {thickness}
[grid]
span = "{span}"
points_on_chord = 10
edge_spacing = 0.05
plane_spacing = 0.05
upstream = 6
downstream = 6
vertical = 6
points_on_semispan = 6
tip_spacing = 0.4
beyond_tip = 4
max_stretch = 1.3
""", f"wing_{span}.toml")
    return FlowSolver(case, build_grid(case))


@pytest.fixture(scope="module")
def full_and_half():
    out = {}
    for span in ("full", "half"):
        s = wing(span, sweep=30.0, taper=0.5)
        s.steady(max_iterations=120, tolerance=1e-30)
        out[span] = s
    return out


def test_symmetric_configuration_gives_mirror_symmetric_solution(full_and_half):
    s = full_and_half["full"]
    phi = s.phi.numpy()
    assert np.abs(phi).max() > 1e-3
    np.testing.assert_allclose(phi, phi[:, ::-1, :], rtol=0, atol=1e-13 * np.abs(phi).max())
    cl, _ = s.section_loads()
    np.testing.assert_allclose(cl, cl[::-1], atol=1e-13)


def test_full_span_equals_half_span(full_and_half):
    full, half = full_and_half["full"].phi.numpy(), full_and_half["half"].phi.numpy()
    n = half.shape[1]
    np.testing.assert_array_equal(full_and_half["full"].grid.y[-n:], full_and_half["half"].grid.y)
    np.testing.assert_allclose(full[:, -n:, :], half, rtol=0, atol=1e-13 * np.abs(full).max())


def test_antisymmetric_motion_gives_antisymmetric_loads():
    """A roll mode h = y on a symmetric wing at zero incidence: cl(-y) = -cl(y)."""
    s = wing("full", section="parabolic_arc", alpha=0.0)
    x = s.grid.x
    y = np.broadcast_to(s.grid.y[None, :], x.shape)
    s.set_motion_shapes(y[None], np.zeros((1,) + x.shape))
    hist = wp.zeros((6, s.shape[1], 2), dtype=wp.float64, device=s.device)
    s.set_time_step(0.1, subiterations=3, first_guess="old level")  # (the quadratic needs 6)
    for n in range(6):
        t = 0.1 * (n + 1)
        s.q.assign(np.array([0.01 * np.sin(t)]))
        s.q_dot.assign(np.array([0.01 * np.cos(t)]))
        s.step()
        s.record_loads(hist, n)
    cl = hist.numpy()[:, :, 0]
    assert np.abs(cl).max() > 1e-4
    np.testing.assert_allclose(cl, -cl[:, ::-1], rtol=0, atol=1e-12 * np.abs(cl).max())


def vlm_reference(mach):
    """Converged vortex-lattice CL_alpha of the AR 5 rectangular wing (aerowarp.analysis.vlm):
    8 x 40 and 16 x 80 panels, extrapolated for the observed first-order convergence in
    1/N (16x80 -> 24x120 -> 32x160 gives 4.3355, 4.3284, 4.3248 at M = 0.5, limit ~4.314)."""
    from aerowarp.analysis.vlm import vlm_lift_slope
    coarse = vlm_lift_slope(2.5, 1.0, 1.0, 0.0, mach, 8, 40)
    fine = vlm_lift_slope(2.5, 1.0, 1.0, 0.0, mach, 16, 80)
    return 2.0 * fine - coarse


def test_vlm_reference_limits():
    from aerowarp.analysis.vlm import vlm_lift_slope
    # very high aspect ratio tends to the 2-D value 2 pi / beta
    assert vlm_lift_slope(200.0, 1.0, 1.0, 0.0, 0.5, 4, 200) == pytest.approx(
        2 * np.pi / np.sqrt(0.75), rel=0.02)
    # AR 5 rectangular, incompressible: below Helmbold's 4.25 by several per cent
    assert 3.9 < vlm_reference(0.0) < 4.0


def test_rectangular_wing_ar5_lift_slope_against_vortex_lattice():
    """AR 5 rectangular flat plate at M = 0.5 (linear TSP): CL_alpha within 3 % of the
    converged vortex-lattice value (4.314 per radian); half span, 30 x 14 points on
    the panel (the full table is in docs/validation/flow.md)."""
    from aerowarp.problems import rectangular_wing_ar5
    case = rectangular_wing_ar5(points=30, semispan_points=14, tip_spacing=0.15)
    s = FlowSolver(case, build_grid(case))
    result = s.steady(max_iterations=4000, tolerance=1e-7)
    assert result.converged
    cl, cm = s.section_loads()
    CL, _ = s.total_loads(cl, cm)
    slope = CL / np.radians(1.0)
    ref = vlm_reference(0.5)
    assert ref == pytest.approx(4.314, abs=0.005)
    assert slope == pytest.approx(ref, rel=0.03), f"TSP {slope:.4f} vs VLM {ref:.4f}"


def test_generalized_forces_of_rigid_shapes_are_lift_and_moment(full_and_half):
    """sum(h Delta Cp dA) for h = 1 is CL S; for h = -(x - x_p) it is CM S c_ref (nose up)."""
    s = full_and_half["full"]
    x = s.grid.x
    shapes = wp.array(np.stack([np.ones_like(x), -(x - 0.25)]), dtype=wp.float64, device=s.device)
    gf = s.generalized_forces(shapes).numpy()
    cl, cm = s.section_loads(x_axis=0.25)
    CL, CM = s.total_loads(cl, cm)
    area = s.span_weights().sum()
    assert gf[0] == pytest.approx(CL * area, rel=1e-10)
    assert gf[1] == pytest.approx(CM * area, rel=1e-10)


def test_transposed_z_sweep_gives_the_same_solution():
    """The GPU's coalesced route (z-lines solved on a transposed copy) forced on this device:
    the same iterates as the in-place z-sweep, to round-off."""
    a = wing("full", section="parabolic_arc", alpha=1.0, sweep=30.0, taper=0.5)
    case, grid = a.case, a.grid
    b = FlowSolver(case, grid, z_transposed=not a.z_transposed)
    for s in (a, b):
        s.steady(max_iterations=40, tolerance=1e-30)
    pa, pb = a.phi.numpy(), b.phi.numpy()
    np.testing.assert_allclose(pa, pb, rtol=0, atol=1e-12 * np.abs(pa).max())


def test_wing_body_is_mirror_symmetric_and_body_points_mirror():
    """Rectangular wing on an ogive-cylinder (a symmetric wing-body): the identified body
    points and the solution are mirror-symmetric in y to round-off; the march stays finite."""
    case = parse_case("""
[flow]
mach = 0.5
alpha_deg = 1.0
coefficients = "ames"
[wing.right]
root_y = 0.25
tip_chord = 1.0
semispan = 2.25
section = "parabolic_arc"
thickness = 0.06
[body]
kind = "ogive_cylinder"
length = 5.0
radius = 0.25
nose_length = 1.25
x_nose = -2.0
[grid]
points_on_chord = 12
edge_spacing = 0.04
plane_spacing = 0.05
upstream = 6
downstream = 6
vertical = 6
points_on_semispan = 10
tip_spacing = 0.15
beyond_tip = 4
max_stretch = 1.3
""", "wing_body.toml")
    s = FlowSolver(case, build_grid(case))
    bp = s.body_points
    assert bp.counts["inside"] > 0
    np.testing.assert_array_equal(bp.inside, bp.inside[:, ::-1, :])
    np.testing.assert_array_equal(bp.boundary, bp.boundary[:, ::-1, :])
    s.steady(max_iterations=150, tolerance=1e-30)
    phi = s.phi.numpy()
    assert np.all(np.isfinite(phi)) and np.abs(phi).max() > 1e-3
    np.testing.assert_allclose(phi, phi[:, ::-1, :], rtol=0, atol=1e-13 * np.abs(phi).max())
    assert np.all(phi[bp.inside] == 0.0)  # interior points are out of the solution


def test_arrays_on_another_device_are_refused():
    """A history on the wrong device would crash inside the kernel; it is refused."""
    s = wing("half")
    other = "cuda:0" if str(wp.get_device(s.device)) == "cpu" else "cpu"
    if other not in [str(d) for d in wp.get_devices()]:
        other = None
    wrong = wp.zeros((1, s.shape[1], 2), dtype=wp.float64, device=other or s.device)
    if other is None:  # one device only: the check must let the right one through
        s.record_loads(wrong, 0)
        return
    with pytest.raises(ValueError, match="allocate it with device=solver.device"):
        s.record_loads(wrong, 0)


def test_vortex_lattice_camber_acts_as_its_zero_lift_angle():
    """The vortex lattice's loading of a deformed wing (aerowarp.analysis.vlm, the k -> 0
    reference of AGARD 445.6's generalized forces): thin-airfoil theory gives a parabolic
    camber line of height m the zero-lift angle -2m (Abbott & von Doenhoff, section 4.3),
    so on a long rectangular wing the camber lifts as a flat plate at alpha = 2m does,
    the more nearly the longer the wing (the difference is of order 1/AR)."""
    from aerowarp.analysis.vlm import vlm_steady_loading
    m = 0.02
    gaps = []
    for semispan in (10.0, 25.0):
        lift = []
        for slope in (lambda x, y: 4 * m * (1 - 2 * x), lambda x, y: -2 * m * np.ones_like(x)):
            _, _, area, dcp = vlm_steady_loading(semispan, 1.0, 1.0, slope, 0.0, 0.0, 16, 80)
            lift.append(np.sum(area * dcp))
        gaps.append(lift[0] / lift[1] - 1.0)
    assert 0.0 < gaps[1] < 0.006
    assert gaps[1] == pytest.approx(gaps[0] * 10.0 / 25.0, rel=0.15)

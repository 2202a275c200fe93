"""The CPU lane march (aerowarp.kernels.march: residual and L_xi's diagonals in one pass,
k-lanes marching in x) against the point kernels it stands in for, bit for bit.

The point kernels are checked against NumPy transcriptions of the operator in
test_tsp_kernels.py (which also runs the solver's own launch, the lane march on the CPU,
against them); here the branches of the operator those cases do not reach: the
symmetry plane, 2-D sections, the linear equation (both signs), a supersonic free
stream, lane widths 2 to 12, and the time terms on and off.
"""
import numpy as np
import pytest

from aerowarp.case import parse_case
from aerowarp.grid import build_grid
from aerowarp.kernels.march import lane_width
from aerowarp.metrics import MASK_WAKE
from aerowarp.problems import airfoil_2d, rectangular_wing_ar5
from aerowarp.solver import BDF2, FlowSolver

from test_tsp_kernels import BODY_CASE, CASE, residual_launch, x_diagonals_launch

HALF_SPAN = rectangular_wing_ar5(points=16, far=4.0)
CONFIGS = {
    # name: (case text, coefficients, lane width expected)
    "full span, swept, tapered": (CASE, None, 10),
    "wing-body": (BODY_CASE, None, 2),
    "half span (symmetry plane)": (HALF_SPAN, None, None),
    "2-D section": (airfoil_2d(0.8, "parabolic_arc", 0.06, points=16, coefficients="ames",
                                far=4.0), None, None),
    "linear, subsonic": (CASE, "linear", 10),
    "supersonic free stream": (CASE.replace("mach = 0.85", "mach = 1.2"), None, 10),
    "linear, supersonic": (CASE.replace("mach = 0.85", "mach = 1.2"), "linear", 10),
    "nonreflecting, nz 12": (CASE.replace('far_field = "paper"', 'far_field = "nonreflecting"')
                             .replace("vertical = 1.0", "vertical = 1.3"), None, 12),
}


def _solver(text, coefficients):
    if coefficients:
        text = text.replace('coefficients = "ames"', f'coefficients = "{coefficients}"')
    case = parse_case(text) if isinstance(text, str) else text   # problems.* give cases
    return FlowSolver(case, build_grid(case), device="cpu", graphs=False)


def _fill(s, rng, unsteady):
    for a in (s.phi, s.phi_n, s.phi_n1, s.phi_n2):
        a.assign(0.15 * rng.standard_normal(s.shape))
    s.gam.assign(np.where(s.metrics.mask == MASK_WAKE, rng.standard_normal(s.shape[:2]), 0.0))
    if unsteady:
        s.set_time_weights(BDF2, 0.05)
    ny = s.shape[1]
    s.theta.assign(0.02 + 0.01 * np.arange(ny) / ny)
    s.alpha.assign(0.3 + 0.1 * np.arange(ny) / ny)
    s.alpha_sup.assign(0.7 * np.ones(ny))


def _outputs(s):
    return [x.numpy().copy() for x in (s.rhs, s.res, s.a, s.b, s.c)]


def _point_reference(s, seed, unsteady):
    """The point kernels' outputs from a random state (returned); then the outputs set to
    NaN, so that what the kernel under test does not write shows."""
    _fill(s, np.random.default_rng(seed), unsteady)
    residual_launch(s, "point")()
    x_diagonals_launch(s, "point")()
    ref = _outputs(s)
    for x in (s.rhs, s.res, s.a, s.b, s.c):
        x.fill_(np.nan)
    return ref


@pytest.mark.parametrize("unsteady", [False, True], ids=["steady", "unsteady"])
@pytest.mark.parametrize("name", list(CONFIGS))
def test_lane_march_equals_point_kernels(name, unsteady):
    text, coefficients, width = CONFIGS[name]
    s = _solver(text, coefficients)
    assert s.lane_width == lane_width(s.shape[2]) > 0
    if width is not None:
        assert s.lane_width == width
    ref = _point_reference(s, 11, unsteady)
    residual_launch(s, "solver")()
    got = _outputs(s)
    for label, r, g in zip(("rhs", "res", "a", "b", "c"), ref, got):
        np.testing.assert_array_equal(g, r, err_msg=f"{name}: {label}")
    # the random field reaches both sides of the sonic value where the equation is
    # nonlinear (the EO switch and the x-diagonals' supersonic branch are exercised)
    if s.coef.linear_sign == 0.0:
        u = np.diff(s.phi.numpy(), axis=0) / np.diff(s.grid.xi)[:, None, None]
        assert 0.02 < (u > s.coefficients.sonic_u).mean() < 0.98


@pytest.mark.parametrize("max_registers", [None, 64, 80],
                         ids=["uncapped", "64 registers", "80 registers"])
def test_fused_point_kernel_equals_the_two(device, max_registers):
    """residual_x_diagonals_kernel (the GPU's one launch) against residual_kernel and
    x_diagonals_kernel, bit for bit, with the time terms on; also compiled with its
    registers capped (spills move data, not arithmetic)."""
    import warp as wp

    from aerowarp.kernels import residual as KR
    s = FlowSolver(parse_case(BODY_CASE), build_grid(parse_case(BODY_CASE)), device=device,
                   graphs=False)
    ref = _point_reference(s, 5, True)
    st = s.state
    kernel = (KR.residual_x_diagonals_kernel if max_registers is None
              else KR.residual_x_diagonals_capped(max_registers))
    wp.launch(kernel, dim=s.shape, inputs=[
        st.phi, st.phi_n, st.phi_n1, st.phi_n2, s.tsp_grid, s.coef, s.scheme, s.w_up, s.w_lo,
        st.gam, s.theta, s.alpha, s.alpha_sup, s.rhs, s.res, s.a, s.b, s.c], device=device)
    for label, r, g in zip(("rhs", "res", "a", "b", "c"), ref, _outputs(s)):
        np.testing.assert_array_equal(g, r, err_msg=label)


def test_lane_march_off_keeps_the_point_kernels():
    """lane_march=False (the benchmark's baseline, and a CUDA device's default) launches
    the point kernels; lane_width picks the first width of WIDTHS dividing nz, none for a prime."""
    case = parse_case(CASE)
    s = FlowSolver(case, build_grid(case), device="cpu", graphs=False, lane_march=False)
    names = [n for n, _ in s.iteration_launches]
    assert s.lane_width == 0 and "residual" in names and "x-diagonals" in names
    assert [lane_width(n) for n in (40, 50, 54, 62, 120, 17)] == [8, 10, 6, 2, 8, 0]


@pytest.mark.parametrize("width", [1, 2])
def test_lane_march_of_given_lanes_equals_point_kernels(device, width):
    """``lane_march=W`` (the lanes given; 1 on a GPU: a thread an x-line, every face once)
    against the point kernels on the same device, time terms on, the wing-body (its box
    of point rows) and the transonic switch live: bit for bit on the CPU, to round-off on
    a GPU (another compiler may contract the same expressions into other FMAs)."""
    case = parse_case(BODY_CASE)
    s = FlowSolver(case, build_grid(case), device=device, graphs=False, lane_march=width)
    assert s.lane_width == width
    ref = _point_reference(s, 7, True)
    residual_launch(s, "solver")()
    for label, r, g in zip(("rhs", "res", "a", "b", "c"), ref, _outputs(s)):
        if device == "cpu":
            np.testing.assert_array_equal(g, r, err_msg=label)
        else:
            np.testing.assert_allclose(g, r, rtol=0, atol=1e-13 * np.abs(r).max(), err_msg=label)


@pytest.mark.parametrize("width,rows", [(1, 1), (1, 7), (1, 16), (2, 5), (10, 3)])
@pytest.mark.parametrize("name", ["wing-body", "full span, swept, tapered",
                                  "supersonic free stream", "2-D section"])
def test_lane_march_in_segments_equals_point_kernels(device, name, width, rows):
    """``march_rows`` (a thread marches a segment of x-rows, a GPU's many threads; the
    faces carried into a segment evaluated at its start) against the point kernels,
    time terms on: bit for bit on the CPU, to round-off on a GPU. Segments of 1 row, of a
    length that leaves a short last segment, and longer than some lines."""
    text, coefficients, _ = CONFIGS[name]
    if coefficients:
        text = text.replace('coefficients = "ames"', f'coefficients = "{coefficients}"')
    case = parse_case(text) if isinstance(text, str) else text
    grid = build_grid(case)
    if grid.shape[2] % width:
        width = 1
    s = FlowSolver(case, grid, device=device, graphs=False, lane_march=width, march_rows=rows)
    assert (s.lane_width, s.march_rows) == (width, rows)
    ref = _point_reference(s, 3, True)
    residual_launch(s, "solver")()
    for label, r, g in zip(("rhs", "res", "a", "b", "c"), ref, _outputs(s)):
        if device == "cpu":
            np.testing.assert_array_equal(g, r, err_msg=f"{name}: {label}")
        else:
            np.testing.assert_allclose(g, r, rtol=0, atol=1e-13 * np.abs(r).max(),
                                       err_msg=f"{name}: {label}")


def test_capped_lane_march_equals_the_uncapped(device):
    """The one-lane march compiled with its registers capped (CUDA's __maxnreg__; spills
    move data, not arithmetic) gives the uncapped march's numbers bit for bit."""
    case = parse_case(BODY_CASE)
    grid = build_grid(case)
    outs = []
    for cap in (0, 128):
        s = FlowSolver(case, grid, device=device, graphs=False, lane_march=1, march_rows=16,
                       march_max_registers=cap)
        _point_reference(s, 21, True)
        residual_launch(s, "solver")()
        outs.append(_outputs(s))
    for label, r, g in zip(("rhs", "res", "a", "b", "c"), *outs):
        assert np.isfinite(r).all()
        np.testing.assert_array_equal(g, r, err_msg=label)


@pytest.mark.parametrize("rows", [0, 7], ids=["whole lines", "segments of 7 rows"])
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_an_iteration_with_one_lane_a_thread_equals_the_point_kernels(device, precision, rows):
    """Five whole iterations (the march, its update, the sweeps) with lane_march=1
    against the point kernels' on the same device, from the same random state: bit for
    bit on the CPU, to round-off on a GPU."""
    case = parse_case(BODY_CASE)
    grid = build_grid(case)
    phis = []
    for lanes in (False, 1):
        s = FlowSolver(case, grid, device=device, graphs=False, lane_march=lanes,
                       line_precision=precision, march_rows=rows)
        _fill(s, np.random.default_rng(9), True)
        s.phi.assign(0.01 * s.phi.numpy())     # small: five iterations stay finite
        for _ in range(5):
            s.iterate()
        phis.append(s.phi.numpy())
    if device == "cpu":
        np.testing.assert_array_equal(phis[1], phis[0])
    else:
        np.testing.assert_allclose(phis[1], phis[0], rtol=0, atol=1e-12 * np.abs(phis[0]).max())


@pytest.mark.parametrize("lanes", [-1, 1.5, "2", 7])
def test_lane_march_must_be_a_flag_or_lanes_dividing_nz(lanes):
    case = parse_case(BODY_CASE)
    grid = build_grid(case)
    assert grid.shape[2] % 7
    with pytest.raises(ValueError, match="lane_march = .*dividing nz"):
        FlowSolver(case, grid, device="cpu", graphs=False, lane_march=lanes)
    s = FlowSolver(case, grid, device="cpu", graphs=False, lane_march=np.False_)
    assert s.lane_width == 0
    assert FlowSolver(case, grid, device="cpu", graphs=False, lane_march=0).lane_width == 0


@pytest.mark.parametrize("name", ["full span, swept, tapered", "wing-body",
                                  "supersonic free stream"])
@pytest.mark.parametrize("form", [dict(line_chunk=8, x_diagonals="on the fly"),
                                  dict(line_chunk=3, x_diagonals="on the fly"),
                                  dict(line_chunk=8, x_diagonals="stored")],
                         ids=["x on the fly, chunk 8", "x on the fly, chunk 3", "chunk 8"])
def test_an_iteration_of_the_gpu_forms_equals_the_stored_route(device, name, form):
    """Five whole iterations (time terms on, the wake, the transonic switch) with L_xi
    formed from phi inside the x-sweep and the line solves reading rows ahead in chunks
    (a GPU's defaults) against the point kernels with stored diagonals and plain line
    solves, from the same random state: bit for bit on the CPU, to round-off on a GPU."""
    text, coefficients, _ = CONFIGS[name]
    case = parse_case(text.replace('coefficients = "ames"', f'coefficients = "{coefficients}"')
                      if coefficients else text)
    grid = build_grid(case)
    phis = []
    for kw in (dict(line_chunk=0, x_diagonals="stored"), form):
        s = FlowSolver(case, grid, device=device, graphs=False, lane_march=False, **kw)
        assert s.x_diagonals == kw["x_diagonals"]
        _fill(s, np.random.default_rng(13), True)
        s.phi.assign(0.01 * s.phi.numpy())     # small: five iterations stay finite
        for _ in range(5):
            s.iterate()
        phis.append(np.concatenate([s.phi.numpy().ravel(), s.gam.numpy().ravel()]))
    assert np.abs(phis[0]).max() > 0
    if device == "cpu":
        np.testing.assert_array_equal(phis[1], phis[0])
    else:
        np.testing.assert_allclose(phis[1], phis[0], rtol=0, atol=1e-12 * np.abs(phis[0]).max())


def test_x_diagonals_on_the_fly_needs_the_point_residual_and_thomas_lines():
    case = parse_case(BODY_CASE)
    grid = build_grid(case)
    assert FlowSolver(case, grid, device="cpu", graphs=False).x_diagonals == "stored"
    for kw in (dict(lane_march=True), dict(lane_march=False, pcr_axes="x"),
               dict(lane_march=False, line_precision="float32"),
               dict(lane_march=False, line_chunk=0)):
        with pytest.raises(ValueError, match="on the fly"):
            FlowSolver(case, grid, device="cpu", graphs=False, x_diagonals="on the fly", **kw)
    with pytest.raises(ValueError, match="'stored' or 'on the fly'"):
        FlowSolver(case, grid, device="cpu", graphs=False, x_diagonals="fly")
    with pytest.raises(ValueError, match="line_chunk"):
        FlowSolver(case, grid, device="cpu", graphs=False, line_chunk=-2)


@pytest.mark.parametrize("kw,message", [
    (dict(partition_axes="xw"), "partition_axes: letters"),
    (dict(partition_axes="x", pcr_axes="xy"), "in both pcr_axes"),
    (dict(partition_rows=1), "partition_rows = 1"),
    (dict(residual_max_registers=8), "residual_max_registers = 8"),
    (dict(march_rows=-1), "march_rows = -1"),
    (dict(march_rows=2.5), "march_rows = 2.5"),
    (dict(march_max_registers=300), "march_max_registers = 300"),
    (dict(partition_axes="x", x_diagonals="on the fly", lane_march=False), "on the fly")])
def test_line_and_register_options_are_checked(kw, message):
    """Each bad option gets one message naming it; the default rule partitions no sweep
    on the CPU."""
    case = parse_case(BODY_CASE)
    grid = build_grid(case)
    with pytest.raises(ValueError, match=message):
        FlowSolver(case, grid, device="cpu", graphs=False, **kw)
    assert FlowSolver(case, grid, device="cpu", graphs=False).partition_axes == ""


def test_x_diagonals_on_the_fly_on_the_cpu_with_its_vector_plans():
    """On the CPU the x-lines' plan may be Warp vectors (ny*nz a multiple of 8 or 16):
    the x-sweep from phi gets a chunked plan all the same (the chunk defaults to
    LinePlan.GPU_CHUNK), bit for bit the stored route."""
    case = parse_case(CASE)
    grid = build_grid(case)
    assert (grid.shape[1] * grid.shape[2]) % 8 == 0
    phis = []
    for kw in (dict(x_diagonals="stored"), dict(x_diagonals="on the fly")):
        s = FlowSolver(case, grid, device="cpu", graphs=False, lane_march=False, **kw)
        _fill(s, np.random.default_rng(17), True)
        s.phi.assign(0.01 * s.phi.numpy())
        for _ in range(3):
            s.iterate()
        phis.append(s.phi.numpy())
    np.testing.assert_array_equal(phis[1], phis[0])

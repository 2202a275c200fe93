"""Batched Thomas line solves against a dense NumPy solve, each direction, each device.

Reference: ``numpy.linalg.solve`` of the full tridiagonal matrix of every line
(random, diagonally dominant). Tolerances: relative 1e-12 in float64 (the
issue's bound), 1e-5 in float32 (~100 ulp for these well-conditioned systems).
"""
import numpy as np
import pytest
import warp as wp

from aerowarp.kernels.tridiag import (line_view, solve_lines, transpose_first_to_last,
                                      transpose_last_to_first)

TOL = {np.float64: 1e-12, np.float32: 1e-5}
WARP_DTYPE = {np.float64: wp.float64, np.float32: wp.float32}


def random_systems(shape, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, shape)
    c = rng.uniform(-1.0, 1.0, shape)
    b = (np.abs(a) + np.abs(c)) * rng.uniform(1.2, 2.0, shape) * rng.choice([-1.0, 1.0], shape)
    d = rng.uniform(-1.0, 1.0, shape)
    return a, b, c, d


def dense_solution(a, b, c, d, axis):
    """Solve every line along ``axis`` with a dense matrix (the independent reference)."""
    mv = [np.moveaxis(q, axis, -1) for q in (a, b, c, d)]
    out = np.empty_like(mv[3])
    n = mv[3].shape[-1]
    for idx in np.ndindex(*mv[3].shape[:-1]):
        al, bl, cl, dl = (q[idx] for q in mv)
        m = np.diag(bl) + np.diag(al[1:], -1) + np.diag(cl[:-1], 1)
        out[idx] = np.linalg.solve(m, dl)
    assert out.shape[-1] == n
    return np.moveaxis(out, -1, axis)


CASES = [
    # shape,        lanes (None: the device default)
    ((9, 7, 6), None),
    ((5, 6, 16), None),  # CPU: 16-wide vectors (x- and y-lines), one block per thread
    ((3, 4, 8), None),   # CPU: 16-wide (x) and 8-wide (y) vectors
    ((3, 4, 1024), None),  # CPU: several 512-line blocks per row (x: 8, y: 2)
    ((4, 3, 16), 8),     # scalar lanes, no tail (unmasked)
    ((9, 7, 6), 1),
    ((5, 11, 13), 3),   # line counts not a multiple of the lanes: tail lanes
    ((4, 3, 17), 8),
]


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("shape,lanes", CASES)
def test_lines_match_dense_solve(device, dtype, axis, shape, lanes):
    a, b, c, d = random_systems(shape, seed=axis)
    ref = dense_solution(a, b, c, d, axis)
    wd = WARP_DTYPE[dtype]
    arrays = [wp.array(q.astype(dtype), dtype=wd, device=device) for q in (a, b, c, d)]
    x = wp.zeros(shape, dtype=wd, device=device)
    scratch = wp.zeros(shape, dtype=wd, device=device)
    solve_lines(*arrays, x, scratch, axis, lanes=lanes)
    err = np.max(np.abs(x.numpy() - ref)) / np.max(np.abs(ref))
    assert err <= TOL[dtype], f"{device} axis {axis} {dtype.__name__}: rel err {err:.2e}"


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("shape,chunk", [((9, 7, 6), 8), ((1, 2, 3), 8), ((82, 3, 2), 8),
                                         ((5, 33, 4), 4), ((17, 5, 3), 1), ((16, 3, 16), 8)])
def test_chunked_lines_match_dense_and_the_plain_kernel(device, axis, shape, chunk):
    """A thread a line reading ``chunk`` rows ahead (the GPU default): line lengths 1 to
    82, multiples of the chunk and not, in place; the same arithmetic as the plain
    thread-per-line kernel, so the same numbers (to the bit on the CPU, where no
    contraction differs)."""
    a, b, c, d = random_systems(shape, seed=30 + axis)
    ref = dense_solution(a, b, c, d, axis)
    arrays = [wp.array(q, dtype=wp.float64, device=device) for q in (a, b, c, d)]
    scratch = wp.zeros(shape, dtype=wp.float64, device=device)
    plain = wp.zeros(shape, dtype=wp.float64, device=device)
    solve_lines(*arrays[:3], arrays[3], plain, scratch, axis, lanes=1, chunk=0)
    solve_lines(*arrays, arrays[3], scratch, axis, lanes=1, chunk=chunk)   # x is d
    got = arrays[3].numpy()
    assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))
    if wp.get_device(device).is_cpu:
        assert np.array_equal(got, plain.numpy())
    else:
        assert np.max(np.abs(got - plain.numpy())) <= 1e-14 * np.max(np.abs(ref))


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("shape", [(9, 7, 6), (1, 2, 3), (82, 3, 2), (5, 33, 4)])
def test_parallel_cyclic_reduction_matches_dense_solve(device, dtype, axis, shape):
    """PCR (a thread an unknown, ceil(log2 n) levels): lines of 1 to 82 unknowns, powers
    of two and not, in place."""
    a, b, c, d = random_systems(shape, seed=20 + axis)
    ref = dense_solution(a, b, c, d, axis)
    wd = WARP_DTYPE[dtype]
    arrays = [wp.array(q.astype(dtype), dtype=wd, device=device) for q in (a, b, c, d)]
    solve_lines(*arrays, arrays[3], None, axis, method="pcr")
    err = np.max(np.abs(arrays[3].numpy() - ref)) / np.max(np.abs(ref))
    assert err <= TOL[dtype], f"{device} axis {axis} {dtype.__name__}: rel err {err:.2e}"


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("shape,rows", [((9, 7, 6), 4), ((1, 2, 3), 8), ((82, 3, 2), 8),
                                        ((82, 3, 2), 11), ((5, 33, 4), 2), ((17, 5, 3), 3),
                                        ((40, 2, 3), 10), ((41, 2, 3), 10)])
def test_partitioned_lines_match_dense_solve(device, dtype, axis, shape, rows):
    """The partition method (a thread a segment of ``rows`` rows, the interfaces by a
    reduced tridiagonal system): lines of 1 to 82 unknowns, segments that divide the line
    and not (a last segment of one row: 41 = 4 x 10 + 1), one segment, two-row segments,
    in place."""
    a, b, c, d = random_systems(shape, seed=40 + axis)
    ref = dense_solution(a, b, c, d, axis)
    wd = WARP_DTYPE[dtype]
    arrays = [wp.array(q.astype(dtype), dtype=wd, device=device) for q in (a, b, c, d)]
    solve_lines(*arrays, arrays[3], None, axis, method="partition", rows=rows)
    err = np.max(np.abs(arrays[3].numpy() - ref)) / np.max(np.abs(ref))
    assert err <= TOL[dtype], f"{device} axis {axis} {dtype.__name__}: rel err {err:.2e}"


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("shape", [(6, 5, 7), (6, 5, 16)])  # scalar lanes; CPU vectors
def test_in_place_solution(device, axis, shape):
    a, b, c, d = random_systems(shape, seed=10 + axis)
    ref = dense_solution(a, b, c, d, axis)
    arrays = [wp.array(q, dtype=wp.float64, device=device) for q in (a, b, c, d)]
    scratch = wp.zeros(shape, dtype=wp.float64, device=device)
    solve_lines(*arrays, arrays[3], scratch, axis)  # x is d
    assert np.max(np.abs(arrays[3].numpy() - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_strided_fields_are_refused(device):
    f = wp.zeros((4, 5, 32), dtype=wp.float64, device=device)
    with pytest.raises(ValueError, match="contiguous"):
        line_view(f[:, :, ::2], 1)


def test_line_views_are_views_not_copies(device):
    f = wp.zeros((4, 5, 6), dtype=wp.float64, device=device)
    for axis, shape in ((0, (1, 4, 30)), (1, (4, 5, 6)), (2, (20, 6, 1))):
        v = line_view(f, axis)
        assert v.shape == shape and v.ptr == f.ptr


def test_z_lines_on_transposed_storage(device):
    """The GPU route for z-lines: transpose, solve as axis-0 lines, transpose back."""
    shape = (6, 7, 37)
    a, b, c, d = random_systems(shape, seed=5)
    ref = dense_solution(a, b, c, d, 2)
    fields = [wp.array(q, dtype=wp.float64, device=device) for q in (a, b, c, d)]
    t_shape = (shape[2], shape[0], shape[1])
    t = [wp.zeros(t_shape, dtype=wp.float64, device=device) for _ in range(5)]
    for src, dst in zip(fields, t):
        transpose_last_to_first(src, dst)
    np.testing.assert_array_equal(t[3].numpy(), np.moveaxis(d, 2, 0))
    solve_lines(t[0], t[1], t[2], t[3], t[3], t[4], axis=0)
    x = wp.zeros(shape, dtype=wp.float64, device=device)
    transpose_first_to_last(t[3], x)
    assert np.max(np.abs(x.numpy() - ref)) <= 1e-12 * np.max(np.abs(ref))


def dense_second_difference(coords, theta):
    """Matrix of 1 - theta d/ds(d/ds) with Neumann ends (finite volumes on ``coords``)."""
    n = coords.size
    h = np.diff(coords)
    edges = np.r_[coords[0], 0.5 * (coords[1:] + coords[:-1]), coords[-1]]
    w = np.diff(edges)
    m = np.eye(n)
    for i in range(n):
        if i > 0:
            m[i, i - 1] -= theta / (w[i] * h[i - 1])
            m[i, i] += theta / (w[i] * h[i - 1])
        if i < n - 1:
            m[i, i + 1] -= theta / (w[i] * h[i])
            m[i, i] += theta / (w[i] * h[i])
    return m


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("lanes", [None, 1])
def test_on_the_fly_second_difference_matches_dense(device, dtype, axis, lanes):
    """Coefficients formed from 1-D metrics in the kernel (the ADI-sweep form)."""
    from aerowarp.kernels.tridiag import (line_view, plan_lines, second_difference_coefficients,
                                          second_difference_source)
    shape = (8, 6, 16)
    n = shape[axis]
    coords = np.cumsum(np.r_[0.0, 0.1 * 1.15 ** np.arange(n - 1)])
    d = np.random.default_rng(axis).uniform(-1, 1, shape)
    mat = dense_second_difference(coords, 0.05)
    moved = np.moveaxis(d, axis, 0)
    ref = np.moveaxis(np.linalg.solve(mat, moved.reshape(n, -1)).reshape(moved.shape), 0, axis)
    wd = WARP_DTYPE[dtype]
    plan = plan_lines(shape, axis, wd, device, lanes)
    src = second_difference_coefficients(coords, 0.05, plan.lane_type, device)
    fields = [wp.array(q, dtype=wd, device=device) for q in (d.astype(dtype), np.zeros(shape, dtype),
                                                             np.zeros(shape, dtype))]
    views = [plan.view(line_view(f, axis)) for f in fields]
    plan.launch(src, *views, source=second_difference_source)
    err = np.max(np.abs(fields[1].numpy() - ref)) / np.max(np.abs(ref))
    assert err <= TOL[dtype], f"{device} axis {axis} {plan.describe()}: rel err {err:.2e}"


@pytest.mark.parametrize("axis,shape,lines,steps", [
    (0, (82, 5, 8), 8, 3),      # the paper grid's x-line length, 2^3 systems of 10 or 11 rows
    (0, (82, 3, 7), 8, 2),      # a last block of lines past the end (21 lines, 8 a block)
    (1, (4, 50, 16), 4, 3),     # y-lines
    (1, (3, 5, 6), 8, 3),       # lines shorter than the 2^3 systems (some of them empty)
    (0, (9, 2, 4), 2, 0),       # no PCR step: Thomas alone
    (1, (2, 40, 9), 1, 4)])     # one line a block, four steps
def test_tile_hybrid_lines_match_dense_solve(device, axis, shape, lines, steps):
    """The block-cooperative PCR-Thomas hybrid (aerowarp.kernels.tile_lines) against dense
    solves of the same lines, in place (x = d)."""
    from aerowarp.kernels.tile_lines import launch_tile_hybrid
    a, b, c, d = random_systems(shape, seed=60 + axis)
    ref = dense_solution(a, b, c, d, axis)
    arrays = [wp.array(q, dtype=wp.float64, device=device) for q in (a, b, c, d)]
    views = [line_view(q, axis) for q in arrays]
    launch_tile_hybrid(*views, views[3], lines=lines, steps=steps)
    err = np.max(np.abs(arrays[3].numpy() - ref)) / np.max(np.abs(ref))
    assert err <= 1e-12, f"{device} axis {axis}: rel err {err:.2e}"

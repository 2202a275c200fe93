"""Anderson mixing (aerowarp.anderson) against a NumPy reference and against GMRES's
finite termination on a linear map.

The device class keeps its history in Warp arrays and solves the small least-squares
problem on the host; the reference below is the textbook type-II mixing (Walker & Ni,
SIAM J. Numer. Anal. 49, 2011, eq. 1.2 with full step) on NumPy vectors, window m + 1.
``device``: every Warp device found (tests/conftest.py).
"""
import numpy as np
import pytest
import warp as wp

from aerowarp.anderson import REGULARISATION, AndersonMixing


def numpy_mixing(g_map, x0, depth, steps):
    """Starts x_0..x_steps of type-II Anderson mixing of ``g_map`` (full step)."""
    xs, gs, out = [], [], [x0]
    x = x0
    for _ in range(steps):
        g = g_map(x)
        xs.append(x)
        gs.append(g)
        xs, gs = xs[-(depth + 1):], gs[-(depth + 1):]
        f = np.array([b - a for a, b in zip(xs, gs)])
        if len(f) == 1:
            x = g
        else:
            a = f @ f.T
            a[np.diag_indices_from(a)] += REGULARISATION * np.trace(a) / len(a)
            w = np.linalg.solve(a, np.ones(len(a)))
            x = (w / w.sum()) @ np.array(gs)
        out.append(x)
    return out


def linear_map(n, rho, seed):
    """G(x) = A x + b with A's eigenvalues from -rho to rho (a contraction) and a growing
    eigenvalue 1.05 (the march's slowly growing mode at large theta)."""
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    lam = np.r_[np.linspace(-rho, rho, n - 1), 1.05]
    a = q @ np.diag(lam) @ q.T
    b = rng.standard_normal(n)
    return (lambda x: a @ x + b), np.linalg.solve(np.eye(n) - a, b)


def device_mixing(g_map, x0, depth, steps, shapes, device):
    """The same with the device class, the vector split over arrays of ``shapes``."""
    sizes = [int(np.prod(s)) for s in shapes]
    fields = [wp.zeros(s, dtype=wp.float64, device=device) for s in shapes]

    def put(v):
        for f, part in zip(fields, np.split(v, np.cumsum(sizes)[:-1])):
            f.assign(part.reshape(f.shape))

    def get():
        return np.concatenate([f.numpy().ravel() for f in fields])

    mix = AndersonMixing(fields, depth, device)
    put(x0)
    mix.reset()
    out = [get()]
    for _ in range(steps):
        put(g_map(get()))      # the "block": the fields now hold G(x)
        mix.update()
        out.append(get())
    return out, mix


# (depth, steps): a window shorter than the history (the oldest pairs leave) and longer
@pytest.mark.parametrize("depth, steps", [(3, 12), (8, 10)])
def test_device_mixing_equals_numpy_reference(device, depth, steps):
    g_map, _ = linear_map(40, 0.95, seed=depth)
    x0 = np.zeros(40)
    ref = numpy_mixing(g_map, x0, depth, steps)
    got, mix = device_mixing(g_map, x0, depth, steps, [(2, 3, 5), (3, 2), (4,)], device)
    for k, (a, b) in enumerate(zip(ref, got)):
        assert np.abs(a - b).max() < 1e-11 * max(1.0, np.abs(a).max()), k
    assert mix.mixes == steps - 1


def test_mixing_terminates_like_gmres_on_a_linear_map(device):
    """With a window of at least n + 1 pairs, mixing on an n-dimensional affine map is
    GMRES on (I - A) x = b: exact after n + 1 maps in exact arithmetic, though one
    eigenvalue of A is 1.05 (the plain iteration grows) and the others reach 0.95. The
    regularisation of the normal equations (1e-12 of their mean diagonal) leaves about
    its square root there (1e-6 to 1e-9 measured for n = 4 to 10); one map later the
    window holds that residual too and the error is round-off (1e-11 to 1e-12)."""
    n = 6
    g_map, x_star = linear_map(n, 0.95, seed=1)
    got, _ = device_mixing(g_map, np.zeros(n), n + 1, n + 2, [(n,)], device)
    scale = np.abs(x_star).max()
    assert np.abs(got[n + 1] - x_star).max() < 1e-5 * scale
    assert np.abs(got[n + 2] - x_star).max() < 1e-9 * scale
    plain = np.zeros(n)
    for _ in range(n + 2):
        plain = g_map(plain)
    assert np.abs(plain - x_star).max() > 0.1 * scale   # the plain iteration is far off


def test_depth_must_be_positive(device):
    with pytest.raises(ValueError, match="at least 1"):
        AndersonMixing([wp.zeros(3, dtype=wp.float64, device=device)], 0, device)


@pytest.mark.parametrize("n", [1, 63, 64, 1000, 164_000])
@pytest.mark.parametrize("layout", ["contiguous", "interleaved"])
def test_inner_products_in_a_fixed_order(device, n, layout):
    """The history's inner products f_row . f_j by the kernels of both layouts (contiguous
    runs: the CPU's; interleaved, through 64 lanes: a GPU's), against NumPy's dot to 1e-13
    of |f_row| |f_j|, and the same to the bit when repeated (no atomics: the restart test
    failed on an H100 when they were atomic adds)."""
    from aerowarp.anderson import PRODUCT_COUNT, PRODUCT_LANES
    from aerowarp.kernels import anderson as KA
    rows, row = 4, 2
    rng = np.random.default_rng(n)
    f = rng.standard_normal((rows, n))
    f_hist = wp.array(f, dtype=wp.float64, device=device)
    threads = (n + PRODUCT_COUNT - 1) // PRODUCT_COUNT
    first, step = (PRODUCT_COUNT, 1) if layout == "contiguous" else (1, threads)
    runs = []
    for _ in range(2):
        part = wp.zeros((rows, threads), dtype=wp.float64, device=device)
        out = wp.zeros(rows, dtype=wp.float64, device=device)
        wp.launch(KA.residual_products_kernel, dim=(threads, rows),
                  inputs=[f_hist, row, PRODUCT_COUNT, first, step, part], device=device)
        if layout == "interleaved":
            lanes = wp.zeros((rows, min(PRODUCT_LANES, threads)), dtype=wp.float64,
                             device=device)
            wp.launch(KA.sum_lanes_kernel, dim=lanes.shape, inputs=[part, lanes],
                      device=device)
            part = lanes
        wp.launch(KA.add_sums_kernel, dim=rows, inputs=[part, out], device=device)
        runs.append(out.numpy())
    ref = f @ f[row]
    scale = np.linalg.norm(f, axis=1) * np.linalg.norm(f[row])
    assert np.all(np.abs(runs[0] - ref) <= 1e-13 * scale)
    assert np.array_equal(runs[0], runs[1])

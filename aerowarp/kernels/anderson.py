"""Field operations of Anderson mixing (:class:`aerowarp.anderson.AndersonMixing`) on
flat views of the flow's state: a block's pair (f = g - x, g) into the history rows, the
inner products of the residuals f_j, and the mixed iterate sum_j a_j g_j (no driver
logic; a NumPy reference in tests/test_anderson.py)."""
import warp as wp

f64 = wp.float64


@wp.kernel
def store_pair_kernel(g: wp.array(dtype=f64), x: wp.array(dtype=f64),
                      f_hist: wp.array2d(dtype=f64), g_hist: wp.array2d(dtype=f64), row: int):
    """f_hist[row] = g - x, g_hist[row] = g (g: the block's image of its start x)."""
    i = wp.tid()
    v = g[i]
    f_hist[row, i] = v - x[i]
    g_hist[row, i] = v


@wp.kernel
def residual_products_kernel(f_hist: wp.array2d(dtype=f64), row: int, count: int,
                             first: int, step: int, partial: wp.array2d(dtype=f64)):
    """partial[j, t] = sum over thread t's entries of f_row f_j; launched over (threads,
    rows): thread (t, j) takes the ``count`` entries t first + m step (contiguous runs on
    the CPU, first = count, step = 1; interleaved on a GPU, first = 1, step = threads, so
    a warp's loads are coalesced). No atomics: the sums are added in a fixed order
    (:func:`sum_lanes_kernel`, :func:`add_sums_kernel`), so a run repeats to the bit."""
    t, j = wp.tid()
    n = f_hist.shape[1]
    s = f64(0.0)
    for m in range(count):
        i = t * first + m * step
        if i < n:
            s += f_hist[row, i] * f_hist[j, i]
    partial[j, t] = s


@wp.kernel
def sum_lanes_kernel(partial: wp.array2d(dtype=f64), lanes: wp.array2d(dtype=f64)):
    """lanes[j, l] = sum of partial[j, t] over t = l, l + L, l + 2 L, ... in that order
    (L = lanes.shape[1]): the middle stage of the products on a GPU."""
    j, l = wp.tid()
    n = partial.shape[1]
    L = lanes.shape[1]
    s = f64(0.0)
    for m in range((n - l + L - 1) // L):
        s += partial[j, l + m * L]
    lanes[j, l] = s


@wp.kernel
def add_sums_kernel(sums: wp.array2d(dtype=f64), out: wp.array(dtype=f64)):
    """out[j] += sums[j, 0], sums[j, 1], ... one after the other (the order the CPU's
    sequential atomic adds took before 0.7.1: the same numbers to the bit)."""
    j = wp.tid()
    s = out[j]
    for t in range(sums.shape[1]):
        s += sums[j, t]
    out[j] = s


@wp.kernel
def mix_kernel(g_hist: wp.array2d(dtype=f64), weights: wp.array(dtype=f64), rows: int,
               out: wp.array(dtype=f64), x: wp.array(dtype=f64)):
    """out = x = sum_j weights[j] g_j over the rows j < rows of nonzero weight (x: the next
    block's start)."""
    i = wp.tid()
    v = f64(0.0)
    for j in range(rows):
        if weights[j] != f64(0.0):   # a row out of the window may hold anything
            v += weights[j] * g_hist[j, i]
    out[i] = v
    x[i] = v

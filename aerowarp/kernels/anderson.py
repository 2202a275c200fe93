"""Field operations of Anderson mixing (:class:`aerowarp.anderson.AndersonMixing`) on
flat views of the flow's state: a copy into a history row, the inner products of the
residuals f_j = g_j - x_j, and the mixed iterate sum_j a_j g_j (no driver logic; a NumPy
reference in tests/test_anderson.py)."""
import warp as wp

f64 = wp.float64

# entries one thread sums before its one atomic update (one a point would serialise)
GRAM_CHUNK = 256


@wp.kernel
def store_row_kernel(src: wp.array(dtype=f64), hist: wp.array2d(dtype=f64), row: int):
    """hist[row, :] = src."""
    i = wp.tid()
    hist[row, i] = src[i]


@wp.kernel
def residual_products_kernel(x_hist: wp.array2d(dtype=f64), g_hist: wp.array2d(dtype=f64),
                             row: int, rows: int, chunk: int, out: wp.array(dtype=f64)):
    """out[j] += sum_i f_row[i] f_j[i] for j < rows, f = g_hist - x_hist; a thread sums
    ``chunk`` entries of every row (launched over ceil(n / chunk))."""
    t = wp.tid()
    n = x_hist.shape[1]
    lo = t * chunk
    hi = wp.min(lo + chunk, n)
    for j in range(rows):
        s = f64(0.0)
        for i in range(lo, hi):
            s += (g_hist[row, i] - x_hist[row, i]) * (g_hist[j, i] - x_hist[j, i])
        wp.atomic_add(out, j, s)


@wp.kernel
def mix_kernel(g_hist: wp.array2d(dtype=f64), weights: wp.array(dtype=f64), rows: int,
               out: wp.array(dtype=f64), x_hist: wp.array2d(dtype=f64), row: int):
    """out = sum_j weights[j] g_j over the rows j < rows of nonzero weight, also kept as
    x_hist[row] (the next block's start)."""
    i = wp.tid()
    v = f64(0.0)
    for j in range(rows):
        if weights[j] != f64(0.0):   # a row out of the window may hold anything
            v += weights[j] * g_hist[j, i]
    out[i] = v
    x_hist[row, i] = v

"""Batched tridiagonal line solves (Thomas algorithm), independent lines in parallel.

Layout
------
A 3-D field of shape (n0, n1, n2) is stored C-contiguous (n2 fastest). Lines
along ``axis`` are seen through a 3-D *line view* ``(n_outer, n_march, n_inner)``
of the same memory (a reshape, never a copy)::

    axis 0 : (1,       n0, n1*n2)     line index = (j, k)   marching stride n1*n2
    axis 1 : (n0,      n1, n2)        line index = (i, k)   marching stride n2
    axis 2 : (n0*n1,   n2, 1)         line index = (i, j)   marching stride 1

For axes 0 and 1 the line index runs along contiguous memory, so neighbouring
GPU threads (one thread per line) read neighbouring words at every marching
step: coalesced. Axis-2 lines are contiguous lines instead; on a GPU they are
solved on a transposed copy of shape (n2, n0, n1) as axis-0 lines
(:func:`transpose_last_to_first`, :func:`transpose_first_to_last`, through
32 x 32 shared-memory tiles so that both the read and the write coalesce);
:func:`solve_lines` does this itself on CUDA. A :class:`LinePlan` for axis 2
plans the in-place (uncoalesced) z-solve; a solver that wants the coalesced
route plans axis 0 of its transposed fields.

Lanes
-----
On the CPU Warp runs a kernel on one thread, and a single line's recurrence
(one division per unknown) is latency-bound. A thread therefore solves
``width`` neighbouring lines held in a Warp vector (``vector(width, float64)``
read through a vector-typed view of the same memory), so the chains overlap
and the arithmetic is SIMD: :func:`make_vector_line_solver`. Where the lane
axis is not a multiple of a vector width (and for axis-2 lines on the CPU),
:func:`make_line_solver` gives each thread ``lanes`` scalar lanes, tails
masked. On a GPU: one thread per line, reading a chunk of rows ahead of its
recurrence (:func:`make_chunked_line_solver`), so a row's wait on memory is not paid
once per unknown.

Coefficients
------------
Line ``l`` solves ``a[m] x[m-1] + b[m] x[m] + c[m] x[m+1] = d[m]`` (``a[0]``
and ``c[n-1]`` unused), with one reciprocal per unknown. The diagonals come
from a *coefficient source*: a callable ``source(lane_type) -> (Struct, func)``
where ``func(s: Struct, o, m, r) -> (a, b, c)`` of ``lane_type`` (a scalar or a
vector of lanes). :func:`stored_source` reads three stored fields; the
flow-solver sweeps form them on the fly from metrics and the local flow, so
they are never stored.
"""

import functools

import numpy as np
import warp as wp

__all__ = [
    "line_view",
    "vector_view",
    "stored_source",
    "second_difference_source",
    "second_difference_coefficients",
    "make_line_solver",
    "make_vector_line_solver",
    "make_chunked_line_solver",
    "LinePlan",
    "PCRSolve",
    "PartitionSolve",
    "make_partition_kernels",
    "plan_lines",
    "solve_lines",
    "transpose_last_to_first",
    "transpose_first_to_last",
]

_MODULE_OPTIONS = {"enable_backward": False, "max_unroll": 64}
VECTOR_WIDTHS = (16, 8)   # CPU: widest that divides the lane axis
VECTOR_BLOCK_LANES = 512  # CPU: lines per thread in vector kernels (4 KiB rows in float64)
SCALAR_LANES_CPU = 8


def line_view(field: wp.array, axis: int) -> wp.array:
    """3-D view (n_outer, n_march, n_inner) of a C-contiguous 3-D field."""
    if not field.is_contiguous:
        raise ValueError("line solves need C-contiguous fields (got a strided view)")
    n0, n1, n2 = field.shape
    if axis == 0:
        return field.reshape((1, n0, n1 * n2))
    if axis == 1:
        return field
    if axis == 2:
        return field.reshape((n0 * n1, n2, 1))
    raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")


@functools.cache
def lane_vector(dtype, width: int):
    return wp.types.vector(length=width, dtype=dtype)


def vector_view(view: wp.array, width: int) -> wp.array:
    """The same memory as ``view`` (n_outer, n_march, n_inner), read ``width`` lanes at a time."""
    n_outer, n_march, n_inner = view.shape
    if n_inner % width:
        raise ValueError(f"lane axis {n_inner} is not a multiple of {width}")
    vec = lane_vector(view.dtype, width)
    s = view.strides
    out = wp.array(ptr=view.ptr, dtype=vec, shape=(n_outer, n_march, n_inner // width),
                   strides=(s[0], s[1], s[2] * width), device=view.device)
    out._aerowarp_base = view  # keep the owner alive
    return out


# ---------------------------------------------------------------- coefficient sources
@functools.cache
def stored_source(lane_type):
    """Coefficient source reading three stored fields (line views of ``lane_type``)."""

    @wp.struct
    class StoredDiagonals:
        a: wp.array3d(dtype=lane_type)
        b: wp.array3d(dtype=lane_type)
        c: wp.array3d(dtype=lane_type)

    @wp.func(inline=True)
    def stored_abc(s: StoredDiagonals, o: int, m: int, r: int):
        return s.a[o, m, r], s.b[o, m, r], s.c[o, m, r]

    return StoredDiagonals, stored_abc


# a source whose diagonals read large fields (not only cached 1-D metrics) says so: the
# chunked solver then forms its rows ahead, with the right sides
stored_source.reads_fields = True


def stored_diagonals(a, b, c, lane_type):
    """An instance of the stored source's struct from three line views."""
    Struct, _ = stored_source(lane_type)
    s = Struct()
    s.a, s.b, s.c = a, b, c
    return s


@functools.cache
def second_difference_source(lane_type):
    """Coefficients of ``1 - theta * delta_m(delta_m .)`` on a stretched line, formed on the fly.

    The implicit operator of an ADI sweep for a second derivative along the
    marching coordinate: row m is ``-theta w_m (x[m+1]-x[m]) / h_{m+1/2}
    + theta w_m (x[m]-x[m-1]) / h_{m-1/2} + x[m]`` with ``w_m`` the inverse
    cell width. Only 1-D metric arrays are read (``inv_h[m] = 1/(s_m - s_{m-1})``,
    ``inv_h[0] = inv_h[n] = 0`` closing the line with Neumann ends; ``inv_w[m]``);
    the diagonals are never stored.
    """
    scalar = lane_type if not wp.types.type_is_vector(lane_type) else lane_type._wp_scalar_type_

    @wp.struct
    class SecondDifference:
        inv_h: wp.array(dtype=scalar)  # n + 1
        inv_w: wp.array(dtype=scalar)  # n
        theta: scalar

    @wp.func(inline=True)
    def second_difference_abc(s: SecondDifference, o: int, m: int, r: int):
        tw = s.theta * s.inv_w[m]
        lo = tw * s.inv_h[m]
        hi = tw * s.inv_h[m + 1]
        return lane_type(-lo), lane_type(scalar(1.0) + lo + hi), lane_type(-hi)

    return SecondDifference, second_difference_abc


def second_difference_coefficients(coords, theta, lane_type, device):
    """A :func:`second_difference_source` struct for the line coordinates ``coords``."""
    coords = np.asarray(coords, dtype=float)
    if coords.ndim != 1 or coords.size < 2 or np.any(np.diff(coords) <= 0):
        raise ValueError("coords must be increasing line coordinates (one per marching point)")
    Struct, _ = second_difference_source(lane_type)
    scalar = lane_type if not wp.types.type_is_vector(lane_type) else lane_type._wp_scalar_type_
    np_dtype = np.float64 if scalar is wp.float64 else np.float32
    inv_h = np.zeros(coords.size + 1)
    inv_h[1:-1] = 1.0 / np.diff(coords)
    edges = np.r_[coords[0], 0.5 * (coords[1:] + coords[:-1]), coords[-1]]
    s = Struct()
    s.inv_h = wp.array(inv_h.astype(np_dtype), dtype=scalar, device=device)
    s.inv_w = wp.array((1.0 / np.diff(edges)).astype(np_dtype), dtype=scalar, device=device)
    s.theta = scalar(theta)
    return s


# ---------------------------------------------------------------- kernels
@functools.cache
def make_vector_line_solver(dtype, width: int, block: int, source=stored_source):
    """Thomas kernel: a thread solves a block of neighbouring lines, ``width`` at a time.

    The lines of a thread are ``width``-lane vectors ``r0 .. r1-1`` of one outer
    index; the marching loop is outermost, so each step reads contiguous runs of
    every array (streaming, few pages) and the vectors' recurrences overlap.
    Arguments ``(src, d, x, scratch)``: vector views (:func:`vector_view`) of
    line views; ``x`` may be ``d``; ``scratch`` receives the modified upper
    diagonal. ``block`` vectors per thread (a compile-time constant, so the
    compiler can unroll). Launch dim: ``n_outer * ceil(n_vectors / block)``.
    """
    vec = lane_vector(dtype, width)
    Struct, abc = source(vec)
    one = vec(dtype(1.0))

    def thomas_vector(src: Struct, d: wp.array3d(dtype=vec), x: wp.array3d(dtype=vec),
                      cp: wp.array3d(dtype=vec)):
        g = wp.tid()
        n = d.shape[1]
        n_blocks = (d.shape[2] + block - 1) // block
        o = g // n_blocks
        r0 = (g - o * n_blocks) * block
        r1 = wp.min(r0 + block, d.shape[2])
        for r in range(r0, r1):
            a, b, c = abc(src, o, 0, r)
            rcp = wp.cw_div(one, b)
            cp[o, 0, r] = wp.cw_mul(c, rcp)
            x[o, 0, r] = wp.cw_mul(d[o, 0, r], rcp)
        for m in range(1, n):
            for r in range(r0, r1):
                a, b, c = abc(src, o, m, r)
                rcp = wp.cw_div(one, b - wp.cw_mul(a, cp[o, m - 1, r]))
                cp[o, m, r] = wp.cw_mul(c, rcp)
                x[o, m, r] = wp.cw_mul(d[o, m, r] - wp.cw_mul(a, x[o, m - 1, r]), rcp)
        for mm in range(n - 1):
            m = n - 2 - mm
            for r in range(r0, r1):
                x[o, m, r] = x[o, m, r] - wp.cw_mul(cp[o, m, r], x[o, m + 1, r])

    name = f"thomas_vector_{abc.key}_{dtype.__name__}_w{width}_b{block}"
    return wp.kernel(thomas_vector, name=name, module="unique", module_options=_MODULE_OPTIONS)


@functools.cache
def make_line_solver(dtype, lanes: int, along: str = "inner", masked: bool = True,
                     source=stored_source):
    """Thomas kernel: one thread solves ``lanes`` lines as scalar lanes.

    ``along="inner"``: a thread's lanes are consecutive inner indices of one
    outer index; ``"outer"``: consecutive outer indices (axis 2, n_inner = 1).
    With ``masked`` lanes past the end repeat the last line and write nothing;
    without, the caller guarantees the lane axis is a multiple of ``lanes``.
    Arguments ``(src, d, x, scratch)``: line views; ``x`` may be ``d``.
    Launch dim: :func:`scalar_launch_dim`.
    """
    if along not in ("inner", "outer"):
        raise ValueError(f"along must be 'inner' or 'outer', got {along!r}")
    Struct, abc = source(dtype)
    W = int(lanes)
    by_inner = along == "inner"
    vec = lane_vector(dtype, W)
    one = dtype(1.0)

    def thomas(src: Struct, d: wp.array3d(dtype=dtype), x: wp.array3d(dtype=dtype),
               cp: wp.array3d(dtype=dtype)):
        g = wp.tid()
        n = d.shape[1]
        # lanes q = 0..W-1 are the lines (o0, r0 + q) ("inner") or (o0 + q, 0) ("outer")
        o0 = int(0)
        r0 = int(0)
        n_lane_axis = int(0)
        if wp.static(by_inner):
            n_lane_axis = d.shape[2]
            groups = (n_lane_axis + W - 1) // W
            o0 = g // groups
            r0 = (g - o0 * groups) * W
        else:
            n_lane_axis = d.shape[0]
            o0 = g * W
        first = o0
        if wp.static(by_inner):
            first = r0
        last = n_lane_axis - 1
        cv = vec()
        dv = vec()
        for q in range(W):
            lane = first + q
            if wp.static(masked):
                lane = wp.min(lane, last)
            o = o0
            r = lane
            if wp.static(not by_inner):
                o = lane
                r = int(0)
            a, b, c = abc(src, o, 0, r)
            rcp = one / b
            cv[q] = c * rcp
            dv[q] = d[o, 0, r] * rcp
            if not wp.static(masked) or first + q <= last:
                cp[o, 0, r] = cv[q]
                x[o, 0, r] = dv[q]
        for m in range(1, n):
            for q in range(W):
                lane = first + q
                if wp.static(masked):
                    lane = wp.min(lane, last)
                o = o0
                r = lane
                if wp.static(not by_inner):
                    o = lane
                    r = int(0)
                a, b, c = abc(src, o, m, r)
                rcp = one / (b - a * cv[q])
                cv[q] = c * rcp
                dv[q] = (d[o, m, r] - a * dv[q]) * rcp
                if not wp.static(masked) or first + q <= last:
                    cp[o, m, r] = cv[q]
                    x[o, m, r] = dv[q]
        for mm in range(n - 1):
            m = n - 2 - mm
            for q in range(W):
                lane = first + q
                if wp.static(masked):
                    lane = wp.min(lane, last)
                o = o0
                r = lane
                if wp.static(not by_inner):
                    o = lane
                    r = int(0)
                dv[q] = x[o, m, r] - cp[o, m, r] * dv[q]
                if not wp.static(masked) or first + q <= last:
                    x[o, m, r] = dv[q]

    name = f"thomas_{abc.key}_{dtype.__name__}_l{W}_{along}{'_masked' if masked else ''}"
    return wp.kernel(thomas, name=name, module="unique", module_options=_MODULE_OPTIONS)


@functools.cache
def make_chunked_line_solver(dtype, chunk: int, along: str = "inner", source=stored_source,
                             form_ahead: bool = False):
    """Thomas kernel, a thread a line, reading ``chunk`` rows ahead (GPU).

    A thread's recurrence waits on memory at every row when each row's loads follow
    the previous row's stores (the compiler cannot move a load above a store that may
    alias it): one memory latency per unknown, twice. Here a thread first loads the
    diagonals and right sides of ``chunk`` rows into registers, all in flight at once,
    then runs the recurrence through them and stores; the backward sweep likewise
    (diagonals formed on the fly, by a source without ``reads_fields``, are formed in the
    recurrence's loop: their reads are of small cached metric arrays). The
    arithmetic is :func:`make_line_solver`'s, in its order. ``form_ahead``: rows formed
    on the fly are formed with the chunk's loads too (their metric reads in flight
    together, at the cost of registers). Arguments and launch dim as
    :func:`make_line_solver` with one lane (``n_outer * n_inner`` or ``n_outer``).
    """
    if along not in ("inner", "outer"):
        raise ValueError(f"along must be 'inner' or 'outer', got {along!r}")
    Struct, abc = source(dtype)
    P = int(chunk)
    by_inner = along == "inner"
    # diagonals read from fields are loaded with the chunk; those formed on the fly from
    # 1-D metrics (cached) are formed row by row, sparing the chunk's registers
    ahead = getattr(source, "reads_fields", False) or bool(form_ahead)
    vec = lane_vector(dtype, P)
    one = dtype(1.0)

    def thomas_chunked(src: Struct, d: wp.array3d(dtype=dtype), x: wp.array3d(dtype=dtype),
                       cp: wp.array3d(dtype=dtype)):
        g = wp.tid()
        n = d.shape[1]
        o = g
        r = int(0)
        if wp.static(by_inner):
            o = g // d.shape[2]
            r = g - o * d.shape[2]
        av = vec()
        bv = vec()
        cv = vec()
        dv = vec()
        c_prev = dtype(0.0)
        x_prev = dtype(0.0)
        for m0 in range(0, n, P):
            for q in range(P):   # the loads of P rows (the last row repeated past the end)
                m = wp.min(m0 + q, n - 1)
                if wp.static(ahead):
                    a, b, c = abc(src, o, m, r)
                    av[q] = a
                    bv[q] = b
                    cv[q] = c
                dv[q] = d[o, m, r]
            for q in range(P):
                m = m0 + q
                if m < n:
                    a = av[q]
                    b = bv[q]
                    c = cv[q]
                    if wp.static(not ahead):   # formed from small (cached) metric arrays
                        a, b, c = abc(src, o, m, r)
                    if m == 0:
                        rcp = one / b
                        c_prev = c * rcp
                        x_prev = dv[q] * rcp
                    else:
                        rcp = one / (b - a * c_prev)
                        c_prev = c * rcp
                        x_prev = (dv[q] - a * x_prev) * rcp
                    cp[o, m, r] = c_prev
                    x[o, m, r] = x_prev
        # backward: x[m] -= cp[m] x[m+1], m = n-2 .. 0, P rows loaded at a time
        for mm0 in range(0, n - 1, P):
            for q in range(P):
                m = wp.max(n - 2 - (mm0 + q), 0)
                av[q] = x[o, m, r]
                cv[q] = cp[o, m, r]
            for q in range(P):
                m = n - 2 - (mm0 + q)
                if m >= 0:
                    x_prev = av[q] - cv[q] * x_prev
                    x[o, m, r] = x_prev

    name = f"thomas_chunked_{abc.key}_{dtype.__name__}_p{P}_{along}{'_ahead' if ahead else ''}"
    return wp.kernel(thomas_chunked, name=name, module="unique", module_options=_MODULE_OPTIONS)


def scalar_launch_dim(view_shape, lanes: int, along: str) -> int:
    n_outer, _, n_inner = view_shape
    if along == "outer":
        return -(-n_outer // lanes)
    return n_outer * -(-n_inner // lanes)


# ---------------------------------------------------------------- parallel cyclic reduction
@functools.cache
def make_pcr_level(dtype, source=stored_source):
    """One level of parallel cyclic reduction, a thread an unknown (GPU).

    Row m at stride s: with k1 = a_m / b_{m-s} and k2 = c_m / b_{m+s} (0 past the ends),
    a' = -a_{m-s} k1, b' = b_m - c_{m-s} k1 - a_{m+s} k2, c' = -c_{m+s} k2,
    d' = d_m - d_{m-s} k1 - d_{m+s} k2: the row then couples unknowns 2s away. After
    ceil(log2 n) levels every row stands alone and x = d / b, which the last level
    writes (``final``). The first level reads its diagonals from ``source`` (stored or
    formed on the fly) and ``d``; the others read the previous level's arrays (passed as
    ``src`` of :func:`stored_source`). Stable for diagonally dominant rows (the sweeps'
    are: b = 1 + |a| + |c| or more). Launch dim: the line view's shape.
    """
    Struct, abc = source(dtype)
    zero = dtype(0.0)

    def pcr_level(src: Struct, d: wp.array3d(dtype=dtype), stride: int, final: int,
                  a1: wp.array3d(dtype=dtype), b1: wp.array3d(dtype=dtype),
                  c1: wp.array3d(dtype=dtype), d1: wp.array3d(dtype=dtype),
                  x: wp.array3d(dtype=dtype)):
        o, m, r = wp.tid()
        n = d.shape[1]
        a, b, c = abc(src, o, m, r)
        dd = d[o, m, r]
        an = zero
        cn = zero
        if m - stride >= 0:
            al, bl, cl = abc(src, o, m - stride, r)
            k1 = a / bl
            an = -al * k1
            b = b - cl * k1
            dd = dd - d[o, m - stride, r] * k1
        if m + stride < n:
            ar, br, cr = abc(src, o, m + stride, r)
            k2 = c / br
            cn = -cr * k2
            b = b - ar * k2
            dd = dd - d[o, m + stride, r] * k2
        if final != 0:
            x[o, m, r] = dd / b
        else:
            a1[o, m, r] = an
            b1[o, m, r] = b
            c1[o, m, r] = cn
            d1[o, m, r] = dd

    name = f"pcr_level_{abc.key}_{dtype.__name__}"
    return wp.kernel(pcr_level, name=name, module="unique", module_options=_MODULE_OPTIONS)


class PCRSolve:
    """Parallel cyclic reduction of every line of a line view (a thread an unknown:
    ceil(log2 n) launches instead of one thread walking each line's 2n-step chain).
    Allocates its two sets of level arrays once; :meth:`launch` takes the same arguments
    as :meth:`LinePlan.launch` (``scratch`` unused)."""

    kind = "pcr"

    def __init__(self, view_shape, dtype, device):
        self.view_shape = tuple(view_shape)
        self.dtype, self.device = dtype, wp.get_device(device)
        self.width, self.block, self.lane_type = 1, None, dtype
        n = self.view_shape[1]
        # two levels at least: the last writes x, which may be d, so it must not read d
        self.levels = max(2, int(np.ceil(np.log2(max(n, 2)))))
        self.buffers = [[wp.empty(self.view_shape, dtype=dtype, device=self.device)
                         for _ in range(4)] for _ in range(2)]
        self._stored = [stored_diagonals(*bufs[:3], dtype) for bufs in self.buffers]

    def view(self, line_view_array):
        return line_view_array

    def launch(self, src, d, x, scratch=None, source=stored_source) -> None:
        first = make_pcr_level(self.dtype, source)
        rest = make_pcr_level(self.dtype, stored_source)
        kernel, s_in, d_in = first, src, d
        for level in range(self.levels):
            final = int(level == self.levels - 1)
            out = self.buffers[level % len(self.buffers)]
            wp.launch(kernel, dim=self.view_shape, inputs=[
                s_in, d_in, 1 << level, final, *out, x], device=self.device)
            kernel, s_in, d_in = rest, self._stored[level % len(self.buffers)], out[3]

    def describe(self) -> str:
        return f"parallel cyclic reduction, {self.levels} levels, a thread an unknown"


# ---------------------------------------------------------------- partitioned lines
@functools.cache
def make_partition_kernels(dtype, segments: int, source=stored_source):
    """The three kernels of a partitioned line solve (Wang's partition method, a GPU form).

    A line of n rows is cut into ``segments`` segments of L = ceil(n / segments) rows
    (L >= 2). The last row of every segment but the last is an *interface* row t_s; the
    other rows of segment s are its interior. With the interfaces X_{s-1} = x[t_{s-1}]
    and X_s = x[t_s] given, an interior row is x_m = y_m + alpha_m X_{s-1} + beta_m X_s,
    where the interior block T_s (a principal block of the line's matrix) solves
    T_s y = d, T_s alpha = -a_lo e_first, T_s beta = -c_last e_last.

    1. ``segment``, a thread a (line, segment): Thomas through the interior with the three
       right sides (one reciprocal a row); y into ``x``, alpha into ``alpha``, beta into
       ``cp`` (the forward sweep's c' there first). The chain is 2 L long, not 2 n.
    2. ``reduced``, a thread a line: the interface rows, with the interiors substituted,
       form a tridiagonal system in X (a Schur complement: diagonally dominant where the
       line's matrix is): A_s = a_t alpha_{t-1}, B_s = b_t + a_t beta_{t-1} +
       c_t alpha_{t+1}, C_s = c_t beta_{t+1}, D_s = d_t - a_t y_{t-1} - c_t y_{t+1}. Its
       ``segments - 1`` rows are loaded first, then solved in registers; X into x[t_s].
    3. ``combine``, a thread a row: x_m += alpha_m X_{s-1} + beta_m X_s.

    The arithmetic differs from Thomas's only in its order (round-off). Launch dims: the
    line view's (n_outer, segments, n_inner), (n_outer, n_inner) and its shape.
    """
    Struct, abc = source(dtype)
    S = int(segments)
    if S < 2:
        raise ValueError(f"segments must be at least 2, got {segments!r}")
    zero, one = dtype(0.0), dtype(1.0)
    red = lane_vector(dtype, S)   # the reduced rows in registers (S - 1 used)

    def segment(src: Struct, d: wp.array3d(dtype=dtype), x: wp.array3d(dtype=dtype),
                cp: wp.array3d(dtype=dtype), alpha: wp.array3d(dtype=dtype), rows: int):
        o, s, r = wp.tid()
        n = d.shape[1]
        lo = s * rows
        if lo >= n:
            return
        last = lo + rows >= n
        e = wp.min(lo + rows, n) - 1     # the last interior row
        if not last:
            e = e - 1
        c_prev = zero
        y_prev = zero
        al_prev = zero
        for m in range(lo, e + 1):
            a, b, c = abc(src, o, m, r)
            if m == lo:
                rcp = one / b
                y_prev = d[o, m, r] * rcp
                al_prev = zero
                if s > 0:
                    al_prev = -a * rcp
            else:
                rcp = one / (b - a * c_prev)
                y_prev = (d[o, m, r] - a * y_prev) * rcp
                al_prev = -a * al_prev * rcp
            c_prev = c * rcp
            cp[o, m, r] = c_prev
            x[o, m, r] = y_prev
            alpha[o, m, r] = al_prev
        be_next = zero
        if not last:
            be_next = -c_prev
        cp[o, e, r] = be_next
        y_next = y_prev
        al_next = al_prev
        for q in range(e - lo):
            m = e - 1 - q
            cm = cp[o, m, r]
            y_next = x[o, m, r] - cm * y_next
            al_next = alpha[o, m, r] - cm * al_next
            be_next = -cm * be_next
            x[o, m, r] = y_next
            alpha[o, m, r] = al_next
            cp[o, m, r] = be_next

    def reduced(src: Struct, d: wp.array3d(dtype=dtype), x: wp.array3d(dtype=dtype),
                cp: wp.array3d(dtype=dtype), alpha: wp.array3d(dtype=dtype), rows: int):
        o, r = wp.tid()
        n = d.shape[1]
        count = (n + rows - 1) // rows - 1    # interfaces
        A = red()
        B = red()
        C = red()
        D = red()
        for s in range(wp.static(S - 1)):     # every row's loads first, all in flight
            if s < count:
                t = (s + 1) * rows - 1
                a, b, c = abc(src, o, t, r)
                A[s] = a * alpha[o, t - 1, r]
                B[s] = b + a * cp[o, t - 1, r] + c * alpha[o, t + 1, r]
                C[s] = c * cp[o, t + 1, r]
                D[s] = d[o, t, r] - a * x[o, t - 1, r] - c * x[o, t + 1, r]
        c_prev = zero
        y_prev = zero
        for s in range(wp.static(S - 1)):
            if s < count:
                rcp = one / (B[s] - A[s] * c_prev)
                c_prev = C[s] * rcp
                y_prev = (D[s] - A[s] * y_prev) * rcp
                C[s] = c_prev
                D[s] = y_prev
        for q in range(wp.static(S - 1)):
            s = S - 2 - q
            if s < count:
                if s < count - 1:
                    y_prev = D[s] - C[s] * y_prev
                x[o, (s + 1) * rows - 1, r] = y_prev

    def combine(d: wp.array3d(dtype=dtype), x: wp.array3d(dtype=dtype),
                cp: wp.array3d(dtype=dtype), alpha: wp.array3d(dtype=dtype), rows: int):
        o, m, r = wp.tid()
        n = d.shape[1]
        s = m // rows
        t = (s + 1) * rows - 1
        if t < n - 1 and m == t:
            return                            # an interface row: solved by ``reduced``
        v = x[o, m, r]
        if s > 0:
            v = v + alpha[o, m, r] * x[o, s * rows - 1, r]
        if t < n - 1:
            v = v + cp[o, m, r] * x[o, t, r]
        x[o, m, r] = v

    key = f"{abc.key}_{dtype.__name__}_s{S}"
    return tuple(wp.kernel(f, name=f"partition_{f.__name__}_{key}", module="unique",
                           module_options=_MODULE_OPTIONS)
                 for f in (segment, reduced, combine))


class PartitionSolve:
    """Partitioned line solves (:func:`make_partition_kernels`) of every line of a line view:
    ``segments`` threads a line, chains of 2 L + 2 (segments - 1) dependent steps instead of
    2 n, in three launches. For short lines that are too few to fill a GPU (the paper
    grid's 2 000 to 4 100 lines). Allocates its two work fields once; :meth:`launch` takes
    :meth:`LinePlan.launch`'s arguments (``scratch`` unused). ``x`` may be ``d``."""

    kind = "partition"

    def __init__(self, view_shape, dtype, device, rows: int = 8):
        self.view_shape = tuple(view_shape)
        self.dtype, self.device = dtype, wp.get_device(device)
        self.width, self.block, self.lane_type = 1, None, dtype
        n = self.view_shape[1]
        if not isinstance(rows, (int, np.integer)) or isinstance(rows, bool) or rows < 2:
            raise ValueError(f"rows (a segment's rows) must be an int >= 2, got {rows!r}")
        self.rows = min(int(rows), max(n, 2))
        self.segments = max(2, -(-n // self.rows))
        self.cp, self.alpha = (wp.empty(self.view_shape, dtype=dtype, device=self.device)
                               for _ in range(2))

    def view(self, line_view_array):
        return line_view_array

    def launch(self, src, d, x, scratch=None, source=stored_source) -> None:
        seg, red, comb = make_partition_kernels(self.dtype, self.segments, source)
        n_outer, n, n_inner = self.view_shape
        args = [d, x, self.cp, self.alpha, self.rows]
        wp.launch(seg, dim=(n_outer, self.segments, n_inner), inputs=[src, *args],
                  device=self.device)
        if n > self.rows:      # one segment: no interfaces
            wp.launch(red, dim=(n_outer, n_inner), inputs=[src, *args], device=self.device)
            wp.launch(comb, dim=self.view_shape, inputs=args, device=self.device)

    def describe(self) -> str:
        return (f"partitioned lines, {self.segments} segments of {self.rows} rows, "
                "a thread a segment")


# ---------------------------------------------------------------- plans
class LinePlan:
    """How the lines of a line view are solved on a device (chosen once, reused).

    ``kind`` is ``"vector"`` (``width`` lanes in a Warp vector, CPU), ``"scalar"``
    (``width`` scalar lanes per thread along ``along``) or ``"chunked"`` (a thread a
    line reading ``chunk`` rows ahead: a GPU's default, :data:`GPU_CHUNK` rows;
    ``chunk=0`` there gives the plain thread-per-line kernel).
    """

    GPU_CHUNK = 8

    def __init__(self, view_shape, dtype, device, force_lanes: int | None = None,
                 chunk: int | None = None, form_ahead: bool = False):
        self.view_shape = tuple(view_shape)
        self.dtype = dtype
        self.device = wp.get_device(device)
        n_outer, _, n_inner = self.view_shape
        self.along = "outer" if n_inner == 1 else "inner"
        self.kind = "scalar"
        self.chunk = 0
        self.form_ahead = bool(form_ahead)
        if chunk is not None and (not isinstance(chunk, (int, np.integer)) or isinstance(chunk, bool)
                                  or chunk < 0):
            raise ValueError(f"chunk must be an int >= 0 (rows read ahead), got {chunk!r}")
        if chunk and force_lanes not in (None, 1):
            raise ValueError("a chunked plan solves one line a thread (force_lanes 1 or None)")
        if chunk is None and force_lanes is None and self.device.is_cuda:
            chunk = self.GPU_CHUNK
        if chunk:
            self.kind, self.width, self.chunk = "chunked", 1, int(chunk)
        elif force_lanes is not None:
            self.width = int(force_lanes)
        elif self.device.is_cuda:
            self.width = 1  # one thread per line
        else:
            fits = [w for w in VECTOR_WIDTHS if n_inner % w == 0]
            if self.along == "inner" and fits:
                self.kind, self.width = "vector", fits[0]
            else:
                self.width = SCALAR_LANES_CPU
        n_lane_axis = n_inner if self.along == "inner" else n_outer
        self.masked = self.kind == "scalar" and n_lane_axis % self.width != 0
        if self.kind == "vector":
            n_vectors = n_inner // self.width
            self.block = max(1, min(n_vectors, VECTOR_BLOCK_LANES // self.width))
            self.dim = n_outer * -(-n_vectors // self.block)
        else:
            self.block = None
            self.dim = scalar_launch_dim(self.view_shape, self.width, self.along)

    @property
    def lane_type(self):
        return lane_vector(self.dtype, self.width) if self.kind == "vector" else self.dtype

    def kernel(self, source=stored_source):
        if self.kind == "chunked":
            return make_chunked_line_solver(self.dtype, self.chunk, self.along, source,
                                            self.form_ahead)
        if self.kind == "vector":
            return make_vector_line_solver(self.dtype, self.width, self.block, source)
        return make_line_solver(self.dtype, self.width, self.along, self.masked, source)

    def view(self, line_view_array: wp.array) -> wp.array:
        """The array form the kernel takes (vector view or the line view itself)."""
        if self.kind == "vector":
            return vector_view(line_view_array, self.width)
        return line_view_array

    def launch(self, src, d, x, scratch, source=stored_source) -> None:
        """Launch the solve; ``d``, ``x``, ``scratch`` are :meth:`view` arrays, ``src`` the
        instance of ``source``'s struct for :attr:`lane_type`."""
        wp.launch(self.kernel(source), dim=self.dim, inputs=[src, d, x, scratch],
                  device=self.device)

    def describe(self) -> str:
        if self.kind == "vector":
            return f"{self.width * self.block} lines per thread ({self.width}-wide vectors)"
        if self.kind == "chunked":
            return f"1 line per thread, {self.chunk} rows read ahead"
        return f"{self.width} line{'s' if self.width > 1 else ''} per thread"


def plan_lines(shape, axis: int, dtype, device, lanes: int | None = None,
               chunk: int | None = None, form_ahead: bool = False) -> LinePlan:
    """The :class:`LinePlan` for lines along ``axis`` of fields of ``shape``."""
    n0, n1, n2 = shape
    view_shape = {0: (1, n0, n1 * n2), 1: (n0, n1, n2), 2: (n0 * n1, n2, 1)}[axis]
    return LinePlan(view_shape, dtype, device, force_lanes=lanes, chunk=chunk,
                    form_ahead=form_ahead)


_TRANSPOSED_BUFFERS = {}


def _transposed_buffers(shape, dtype, device):
    key = (tuple(shape), dtype, str(device))
    if key not in _TRANSPOSED_BUFFERS:
        n0, n1, n2 = shape
        _TRANSPOSED_BUFFERS[key] = [wp.empty((n2, n0, n1), dtype=dtype, device=device)
                                    for _ in range(6)]
    return _TRANSPOSED_BUFFERS[key]


def solve_lines(a, b, c, d, x, scratch, axis: int, lanes: int | None = None,
                method: str = "thomas", chunk: int | None = None, rows: int = 8):
    """Solve every line along ``axis`` of the 3-D fields (stored diagonals).

    ``x`` may be ``d``. All arrays share shape, dtype and device. ``lanes``
    forces that many scalar lanes per thread in place (default: the device's
    plan); ``chunk`` the rows a thread reads ahead (:class:`LinePlan`). On CUDA, z-lines
    (axis 2) are solved on transposed copies as axis-0 lines, so every access is
    coalesced (buffers kept between calls).
    Convenience for tests and benchmarks; a solver keeps its plan and views.
    """
    if axis == 2 and d.device.is_cuda and lanes is None:
        ta, tb, tc, td, tx, ts = _transposed_buffers(d.shape, d.dtype, d.device)
        for src, dst in ((a, ta), (b, tb), (c, tc), (d, td)):
            transpose_last_to_first(src, dst)
        solve_lines(ta, tb, tc, td, tx, ts, 0, chunk=chunk)
        transpose_first_to_last(tx, x)
        return
    if method in ("pcr", "partition"):
        views = [line_view(q, axis) for q in (a, b, c, d, x)]
        solve = (PCRSolve(views[3].shape, d.dtype, d.device) if method == "pcr"
                 else PartitionSolve(views[3].shape, d.dtype, d.device, rows=rows))
        solve.launch(stored_diagonals(*views[:3], d.dtype), views[3], views[4])
        return
    plan = plan_lines(d.shape, axis, d.dtype, d.device, lanes, chunk)
    v = [plan.view(line_view(q, axis)) for q in (a, b, c, d, x, scratch)]
    plan.launch(stored_diagonals(v[0], v[1], v[2], plan.lane_type), v[3], v[4], v[5])


# ---------------------------------------------------------------- transposes
TILE = 32


@functools.cache
def _transpose_kernel(dtype):
    def transpose_2d(src: wp.array2d(dtype=dtype), dst: wp.array2d(dtype=dtype)):
        bi, bj = wp.tid()
        t = wp.tile_load(src, shape=(TILE, TILE), offset=(bi * TILE, bj * TILE))
        wp.tile_store(dst, wp.tile_transpose(t), offset=(bj * TILE, bi * TILE))

    return wp.kernel(transpose_2d, name=f"transpose_2d_{dtype.__name__}", module="unique",
                     module_options=_MODULE_OPTIONS)


def _transpose(src2d: wp.array, dst2d: wp.array) -> None:
    m, n = src2d.shape
    block = 256 if src2d.device.is_cuda else 1
    wp.launch_tiled(_transpose_kernel(src2d.dtype), dim=(-(-m // TILE), -(-n // TILE)),
                    inputs=[src2d, dst2d], block_dim=block, device=src2d.device)


def transpose_last_to_first(field: wp.array, out: wp.array) -> None:
    """out[k, i, j] = field[i, j, k]: axis-2 lines become axis-0 lines."""
    n0, n1, n2 = field.shape
    _transpose(field.reshape((n0 * n1, n2)), out.reshape((n2, n0 * n1)))


def transpose_first_to_last(field: wp.array, out: wp.array) -> None:
    """Inverse of :func:`transpose_last_to_first`: out[i, j, k] = field[k, i, j]."""
    n2, n0, n1 = field.shape
    _transpose(field.reshape((n2, n0 * n1)), out.reshape((n0 * n1, n2)))

"""Tridiagonal lines solved by a thread block together: PCR steps in shared memory, then
Thomas on the interleaved systems that remain (a hybrid PCR-Thomas; Warp tiles).

A block takes ``lines`` neighbouring lines of a line view (:func:`.tridiag.line_view`,
(n_outer, n, n_inner), the line index the contiguous inner one) and loads their rows
(a, b, c, d) into a shared tile of ``n + 2 P`` rows, the ``P = 2^(steps-1)`` rows of
padding each side identity rows. Each of ``steps`` parallel-cyclic-reduction steps
(strides 1, 2, 4, ...) eliminates the rows at +-stride from every row at once: one tile
map over the whole block's rows. After them a line is ``2^steps`` independent systems
(rows q, q + 2^steps, ...), each solved by one thread by the Thomas algorithm in
registers, which writes the solution. Every chain is ``2 ceil(n / 2^steps)`` rows long
instead of ``2 n``, in one launch, with the line's data read once (no global work
fields, unlike :class:`.tridiag.PartitionSolve`'s three launches).

Stored diagonals only (the x-sweep's form); on the CPU a block is one thread, which does
the same arithmetic. Measured, not planned by the flow solver: on an H200 the paper
grid's x-lines took 17.6 us in the best form (8 lines a block, 4 steps, 128 threads)
against 18.5 partitioned and 22.9 by chunked Thomas, but its y- and z-lines 23.6 and
14.7 against 15.3 and 12.2 by Thomas, the other forms slower still (up to 80 us), and
long lines do not fit shared memory (246 rows: 323 KB; scripts/bench_tile_lines.py,
docs/benchmarks/tile_lines_h200.txt).
"""

import functools

import warp as wp

f64 = wp.float64


@functools.cache
def make_tile_hybrid_solver(n: int, lines: int, steps: int, dtype=wp.float64):
    """The kernel solving every line of length ``n`` of a line view, ``lines`` lines a
    block, ``steps`` PCR steps then Thomas. Launch with :func:`launch_tile_hybrid`."""
    N, G, S = int(n), int(lines), int(steps)
    if N < 1 or G < 1 or S < 0:
        raise ValueError(f"n {n}, lines {lines}, steps {steps}: n and lines >= 1, steps >= 0")
    P = 1 << max(S - 1, 0)          # the largest stride
    NS = 1 << S                     # interleaved systems a line after the PCR steps
    L = -(-N // NS)                 # rows of the longest of them
    NPAD = N + 2 * P
    scalar = dtype
    row4 = wp.types.vector(length=4, dtype=scalar)
    chain = wp.types.vector(length=L, dtype=scalar)

    @wp.func
    def row_of(a: scalar, b: scalar, c: scalar, d: scalar):
        return row4(a, b, c, d)

    @wp.func
    def pcr_row(r0: row4, rm: row4, rp: row4):
        # row i less a_i / b_{i-s} times row i-s and c_i / b_{i+s} times row i+s
        al = -r0[0] / rm[1]
        ga = -r0[2] / rp[1]
        return row4(al * rm[0], r0[1] + al * rm[2] + ga * rp[0], ga * rp[2],
                    r0[3] + al * rm[3] + ga * rp[3])

    def tile_hybrid(a: wp.array3d(dtype=scalar), b: wp.array3d(dtype=scalar),
                    c: wp.array3d(dtype=scalar), d: wp.array3d(dtype=scalar),
                    x: wp.array3d(dtype=scalar)):
        blk, lane = wp.tid()
        n_inner = d.shape[2]
        per_outer = (n_inner + G - 1) // G
        o = blk // per_outer
        r0 = (blk - o * per_outer) * G
        # (a tile past the last line reads zeros: those lanes are never written)
        ta = wp.tile_reshape(wp.tile_load(a, shape=(1, N, G), offset=(o, 0, r0)), shape=(N, G))
        tb = wp.tile_reshape(wp.tile_load(b, shape=(1, N, G), offset=(o, 0, r0)), shape=(N, G))
        tc = wp.tile_reshape(wp.tile_load(c, shape=(1, N, G), offset=(o, 0, r0)), shape=(N, G))
        td = wp.tile_reshape(wp.tile_load(d, shape=(1, N, G), offset=(o, 0, r0)), shape=(N, G))
        ident = row4(scalar(0.0), scalar(1.0), scalar(0.0), scalar(0.0))
        buf0 = wp.tile_full(shape=(NPAD, G), value=ident, dtype=row4, storage="shared")
        buf1 = wp.tile_full(shape=(NPAD, G), value=ident, dtype=row4, storage="shared")
        wp.tile_assign(buf0, wp.tile_map(row_of, ta, tb, tc, td), offset=(P, 0))
        s = 1
        for step in range(S):     # ping-pong: a step reads one buffer, writes the other
            if step % 2 == 0:
                new = wp.tile_map(pcr_row, wp.tile_view(buf0, offset=(P, 0), shape=(N, G)),
                                  wp.tile_view(buf0, offset=(P - s, 0), shape=(N, G)),
                                  wp.tile_view(buf0, offset=(P + s, 0), shape=(N, G)))
                wp.tile_assign(buf1, new, offset=(P, 0))
            else:
                new = wp.tile_map(pcr_row, wp.tile_view(buf1, offset=(P, 0), shape=(N, G)),
                                  wp.tile_view(buf1, offset=(P - s, 0), shape=(N, G)),
                                  wp.tile_view(buf1, offset=(P + s, 0), shape=(N, G)))
                wp.tile_assign(buf0, new, offset=(P, 0))
            s = s * 2
        fin = buf0
        if wp.static(S % 2 == 1):
            fin = buf1
        # Thomas on system q of line g, a thread each
        for w in range(lane, NS * G, wp.block_dim()):
            q = w // G
            g = w - q * G
            if r0 + g < n_inner:
                cp = chain()
                dp = chain()
                prev_c = scalar(0.0)
                prev_d = scalar(0.0)
                for m in range(L):
                    i = q + m * NS
                    if i < N:
                        r = fin[P + i, g]
                        inv = scalar(1.0) / (r[1] - r[0] * prev_c)
                        prev_c = r[2] * inv
                        prev_d = (r[3] - r[0] * prev_d) * inv
                        cp[m] = prev_c
                        dp[m] = prev_d
                xv = scalar(0.0)
                for mm in range(L):
                    m = L - 1 - mm
                    i = q + m * NS
                    if i < N:
                        xv = dp[m] - cp[m] * xv
                        x[o, i, r0 + g] = xv

    return wp.kernel(tile_hybrid, name=f"tile_hybrid_n{N}_g{G}_s{S}", module="unique",
                     module_options={"enable_backward": False, "max_unroll": 64})


def launch_tile_hybrid(a, b, c, d, x, lines: int = 8, steps: int = 3, block_dim: int = 64):
    """Solve every line of the line views ``a, b, c, d`` (x may be d: each block reads its
    lines whole before it writes). ``block_dim``: threads a block on CUDA (1 on the CPU)."""
    n_outer, n, n_inner = d.shape
    kernel = make_tile_hybrid_solver(n, lines, steps, d.dtype)
    blocks = n_outer * (-(-n_inner // lines))
    dev = d.device
    wp.launch_tiled(kernel, dim=[blocks], inputs=[a, b, c, d, x],
                    block_dim=block_dim if dev.is_cuda else 1, device=dev)

"""Anderson mixing of a fixed-point iteration on device arrays.

For a map x -> G(x) (here a block of steady ADI iterations at one pseudo-time
sequence), Anderson mixing of depth m (type II, full step: Walker & Ni, SIAM J. Numer.
Anal. 49, 2011) keeps the last m + 1 starts x_j and images g_j = G(x_j) and starts the
next block from

    x_new = sum_j a_j g_j,   a = argmin || sum_j a_j f_j ||_2  with  sum_j a_j = 1,

f_j = g_j - x_j. On a linear contraction this is GMRES on (I - G) x = b, restarted
by the window; it removes the few slow (or slowly growing) modes that a stationary
iteration leaves. The solution of x = G(x) is not changed: mixing moves the path only.

The fields stay on the device: the history rows, the inner products (m + 1 scalars
read back a block) and the mixed state are kernel launches; the (m + 1)-square
least-squares problem is solved on the host.
"""
from __future__ import annotations

import numpy as np
import warp as wp

from .kernels import anderson as KA

# Tikhonov term of the normal equations, relative to their mean diagonal: the f_j
# become nearly parallel as the march converges
REGULARISATION = 1e-12
# entries a thread of the inner products sums into its partial sum; on a GPU the
# partial sums are then added in PRODUCT_LANES lanes, each in a fixed order
PRODUCT_COUNT = 64
PRODUCT_LANES = 64


class AndersonMixing:
    """Anderson mixing of depth ``depth`` over the arrays ``fields`` (float64, contiguous;
    mixed together as one vector). History allocated at construction: 2 (depth + 1) + 1
    copies of them. The inner products add their partial sums in a fixed order (no
    atomics), so a march repeats to the bit on a GPU too.

    Use: :meth:`reset` at the start of a block whose map differs from the last ones'
    (and after the fields were put back); :meth:`update` after each block, which moves
    the fields to the mixed start of the next one.
    """

    def __init__(self, fields, depth: int, device):
        if depth < 1:
            raise ValueError(f"Anderson depth {depth!r}: at least 1")
        self.depth, self.device = int(depth), device
        self.rows = self.depth + 1
        self.flat = [f.flatten() for f in fields]
        zeros = lambda shape: wp.zeros(shape, dtype=wp.float64, device=device)  # noqa: E731
        self.start = [zeros(f.size) for f in self.flat]              # x of the current block
        self.f_hist = [zeros((self.rows, f.size)) for f in self.flat]  # f_j = g_j - x_j
        self.g_hist = [zeros((self.rows, f.size)) for f in self.flat]  # g_j = G(x_j)
        self.products = zeros(self.rows)
        self.weights = zeros(self.rows)
        self.gram = np.zeros((self.rows, self.rows))
        self.filled: list[int] = []   # history rows in use, oldest first
        self.slot = 0                 # the row the current block's pair goes to
        self.mixes = 0                # blocks started from a mixed state (for reports)
        cuda = wp.get_device(device).is_cuda
        # the products' layout: a GPU thread every PRODUCT_COUNT-th entry (coalesced), a
        # CPU thread a contiguous run
        self._layout = []
        for f in self.flat:
            threads = (f.size + PRODUCT_COUNT - 1) // PRODUCT_COUNT
            self._layout.append((threads, 1, threads) if cuda else (threads, PRODUCT_COUNT, 1))
        # the partial sums (a thread's), and on a GPU the lanes that add them, each field
        self.partials = [zeros((self.rows, threads)) for threads, _, _ in self._layout]
        self.lanes = ([zeros((self.rows, min(PRODUCT_LANES, threads)))
                       for threads, _, _ in self._layout] if cuda else [None] * len(self.flat))

    def reset(self) -> None:
        """Forget the history; the fields as they are now start the next block."""
        self.filled = []
        self.slot = 0
        for f, x in zip(self.flat, self.start):
            wp.copy(x, f)

    def coefficients(self) -> np.ndarray | None:
        """The mixing weights a over ``filled`` (sum 1) from the stored inner products;
        None when the system is singular."""
        idx = self.filled
        a = self.gram[np.ix_(idx, idx)].copy()
        a[np.diag_indices_from(a)] += REGULARISATION * max(np.trace(a) / len(idx), 1e-300)
        try:
            w = np.linalg.solve(a, np.ones(len(idx)))
        except np.linalg.LinAlgError:
            return None
        s = w.sum()
        if not (np.all(np.isfinite(w)) and np.isfinite(s)) or s == 0.0:
            return None
        return w / s

    def update(self) -> None:
        """The fields hold G(x) of the block just run (x: the stored start): record the
        pair and move the fields to the mixed start of the next block."""
        s, dev = self.slot, self.device
        for f, x, fh, gh in zip(self.flat, self.start, self.f_hist, self.g_hist):
            wp.launch(KA.store_pair_kernel, dim=f.size, inputs=[f, x, fh, gh, s], device=dev)
        self.filled.append(s)
        self.products.zero_()
        for fh, (threads, first, step), part, lanes in zip(self.f_hist, self._layout,
                                                          self.partials, self.lanes):
            wp.launch(KA.residual_products_kernel, dim=(threads, self.rows),
                      inputs=[fh, s, PRODUCT_COUNT, first, step, part], device=dev)
            if lanes is not None:
                wp.launch(KA.sum_lanes_kernel, dim=lanes.shape, inputs=[part, lanes],
                          device=dev)
                part = lanes
            wp.launch(KA.add_sums_kernel, dim=self.rows, inputs=[part, self.products],
                      device=dev)
        p = self.products.numpy()
        self.gram[s, :] = p
        self.gram[:, s] = p
        a = self.coefficients() if len(self.filled) > 1 else None
        w = np.zeros(self.rows)
        if a is None:            # one pair, or a singular system: plain iteration
            w[s] = 1.0
            self.filled = [s]
        else:
            w[self.filled] = a
            self.mixes += 1
        if len(self.filled) < self.rows:
            nxt = next(r for r in range(self.rows) if r not in self.filled)
        else:
            nxt = self.filled.pop(0)   # the oldest pair leaves the window
        self.weights.assign(w)
        for f, x, gh in zip(self.flat, self.start, self.g_hist):
            wp.launch(KA.mix_kernel, dim=f.size, inputs=[gh, self.weights, self.rows, f, x],
                      device=dev)
        self.slot = nxt

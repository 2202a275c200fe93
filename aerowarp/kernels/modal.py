"""The modal structure's step on the device: small matrix products, so that a coupled time
step (predict q, the flow step, the loads, correct q, record) is one captured graph.

The matrices come from the NumPy integrator
(:meth:`aerowarp.structure.integrator.LinearAcceleration.step_matrices`); these kernels
only apply them. The state s = (q, q', q'') has 3 n entries; ``loads`` holds the n
generalized forces Q, then CL and CM.
"""

import warp as wp

from .structs import f64

wp.set_module_options({"enable_backward": False})


@wp.kernel
def modal_predict_kernel(s: wp.array(dtype=f64), predict: wp.array2d(dtype=f64),
                         q: wp.array(dtype=f64), q_dot: wp.array(dtype=f64)):
    """(q, q') the flow step is to see: ``predict`` (2 n x 3 n) times s."""
    r = wp.tid()
    n = q.shape[0]
    acc = f64(0.0)
    for c in range(3 * n):
        acc += predict[r, c] * s[c]
    if r < n:
        q[r] = acc
    else:
        q_dot[r - n] = acc


@wp.kernel
def modal_advance_kernel(s: wp.array(dtype=f64), advance: wp.array2d(dtype=f64),
                         load: wp.array2d(dtype=f64), loads: wp.array(dtype=f64),
                         s_new: wp.array(dtype=f64)):
    """s_new = advance s + load Q: the linear-acceleration step to the new time."""
    r = wp.tid()
    m = s.shape[0]
    nq = load.shape[1]
    acc = f64(0.0)
    for c in range(m):
        acc += advance[r, c] * s[c]
    for c in range(nq):
        acc += load[r, c] * loads[c]
    s_new[r] = acc


@wp.kernel
def modal_record_kernel(s: wp.array(dtype=f64), loads: wp.array(dtype=f64),
                        row: wp.array(dtype=wp.int32), q_rows: wp.array2d(dtype=f64),
                        q_dot_rows: wp.array2d(dtype=f64), load_rows: wp.array2d(dtype=f64)):
    """Row ``row[0]`` (modulo the buffer's length) of the step's record: q, q', then Q,
    CL, CM; the row counter moves on in :func:`next_row_kernel`."""
    i = wp.tid()
    r = row[0] % q_rows.shape[0]
    n = q_rows.shape[1]
    if i < n:
        q_rows[r, i] = s[i]
        q_dot_rows[r, i] = s[n + i]
    load_rows[r, i] = loads[i]


@wp.kernel
def next_row_kernel(row: wp.array(dtype=wp.int32)):
    row[0] = row[0] + 1

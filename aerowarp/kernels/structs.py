"""Data the TSP kernels share: the grid struct, the equation coefficients, the time scheme.

Discrete operator (computational coordinates xi, eta = y, zeta = z; the sheared
map x = x_LE(y) + xi c(y), Jacobian c). The equation, multiplied by c:

    c M^2 phi_tt + 2 M^2 phi_xi,t = D_xi[F] + D_eta[c g] + c D_zeta[phi_z]
    F = f(u) + G v^2 + c xi_y g,   g = v + H u v,   u = phi_x = phi_xi / c,
    v = phi_y = phi_eta + xi_y phi_xi,   f(u) = E u + F u^2.

Time: phi_t ~ (a0 phi + a1 phi^n + a2 phi^{n-1}) / dt and
phi_tt ~ (b0 phi + b1 phi^n + b2 phi^{n-1} + b3 phi^{n-2}) / dt^2 (second-order
backward: a = (3/2, -2, 1/2), b = (2, -5, 4, -1)); all zero for steady flow. The
kernels read the weights already divided by dt and dt^2 (``A_k = a_k / dt``,
``B_k = b_k / dt^2``: no division per point).
``phi`` is always the level being solved for (or the latest one), ``phi_n`` the
one before it: the levels shift at the start of a step, so the same
(phi, phi_n, phi_n1) give phi_t at the current level during and after a step.

The weights and dt live in a small device array (``scheme``, indexed by the ``TS_*``
constants: configuration), the clock (``clock[0]`` = tau of the current level) and
the iteration and step counters (``counters``, ``CT_*``) in others (state), so a
captured graph of a step reads the current values at replay instead of the ones
baked in at capture.
"""

import warp as wp

f64 = wp.float64
wp.set_module_options({"enable_backward": False})

MASK_OFF, MASK_WING, MASK_WAKE = 0, 1, 2

# scheme[]: time weights of the current step (A_k = a_k / dt, B_k = b_k / dt^2), time step,
# pseudo-time delta_xi weight, ...
TS_A0, TS_A1, TS_A2 = 0, 1, 2
TS_B0, TS_B1, TS_B2, TS_B3 = 3, 4, 5, 6
TS_DT = 7          # time step (1 for steady flow, where every weight is 0)
TS_ALPHA_P = 8     # alpha_p: pseudo-time delta_xi term at near-sonic/supersonic points
TS_NSEQ = 9        # length of the pseudo-time sequence (a whole number)
TS_RELAX = 10      # under-relaxation of the Kutta condition (1: none)
TS_NONREFLECT = 11 # M a0 / dt on non-reflecting upper/lower faces (0 with 'paper' walls)
TS_FIRST = 12      # 12..18: a, b of a step taken from rest (first order: one level)
TS_REGULAR = 19    # 19..25: a, b of every later step; a step scales one set into 0..6
TS_OUTER_M = 26    # M on non-reflecting upper/lower faces, 0 with 'paper' walls
TS_OUTER_BETA = 27 # sqrt(M^2 - 1) there in a supersonic free stream, else 0
TS_DOWNSTREAM = 28 # 1: the downstream condition a row of L_xi (implicit); 0: identity (lagged)
TS_PREDICT = 29    # the first guess of a step's phi and Gamma: 0 the old level, 1 linear and
                   # 2 quadratic extrapolation from the levels before it
TS_SIZE = 32

# counters[]: iteration index into the pseudo-time sequence, steps taken, sub-iterations
# in the current step, 1 while the state is at rest (no step taken since the start)
CT_ITER, CT_STEP, CT_SUB, CT_REST = 0, 1, 2, 3
CT_SIZE = 4


@wp.struct
class TSPGrid:
    """Grid, metrics and cut data (device arrays, float64)."""
    xi: wp.array(dtype=f64)          # (nx,)
    inv_hx: wp.array(dtype=f64)      # (nx+1,) 1/(xi_i - xi_{i-1}); 0 at both ends
    inv_wx: wp.array(dtype=f64)      # (nx,) 1 / cell width
    y: wp.array(dtype=f64)           # (ny,)
    inv_hy: wp.array(dtype=f64)      # (ny+1,) zero at both ends (zero-flux boundaries)
    inv_wy: wp.array(dtype=f64)      # (ny,)
    z: wp.array(dtype=f64)           # (nz,)
    inv_hz: wp.array(dtype=f64)      # (nz+1,) zero at both ends
    inv_wz: wp.array(dtype=f64)      # (nz,)
    chord: wp.array(dtype=f64)       # (ny,) c(y) at stations
    chord_face: wp.array(dtype=f64)  # (ny+1,) c at y-faces (j-1/2)
    # reciprocals formed once on the host (the kernels multiply: a float64 division is a
    # sequence of some 20 instructions on a GPU, and no SIMD lane on a CPU divides fast)
    inv_chord: wp.array(dtype=f64)       # (ny,) 1 / c
    inv_chord_face: wp.array(dtype=f64)  # (ny+1,) 1 / c at y-faces (0 where c is)
    inv_xi_span: wp.array(dtype=f64)     # (nx,) 1 / (xi_{i+1} - xi_{i-1}), one-sided at the ends
    inv_eta_span: wp.array(dtype=f64)    # (ny,) 1 / (y_{j+1} - y_{j-1}), one-sided at the ends,
                                         #   1 / (y_1 + y_0) at a symmetry plane, 1 in 2-D
    xi_y: wp.array2d(dtype=f64)      # (nx, ny) at points
    xi_y_face: wp.array2d(dtype=f64) # (nx, ny+1) at y-faces (i, j-1/2)
    mask: wp.array2d(dtype=wp.int32) # (nx, ny) 0 off, 1 wing, 2 wake (on the cut)
    k_upper: int
    symmetry_plane: int              # 1: half span, the mirror of station 0 lies at -y_0
    nonreflecting: int               # 1: phi_z -+ M phi_t = 0 on the upper/lower boundaries
    has_body: int                    # 1: a fuselage (the arrays below are (nx, ny(+1), nz(+1)))
    body_lo: wp.vec3i                # the box of points the body touches (interior points,
    body_hi: wp.vec3i                #   plus 2 in x and 1 in y, z), inclusive; body code skips the rest
    body_inside: wp.array3d(dtype=wp.int32)   # points inside the body (out of the solution)
    body_yface: wp.array3d(dtype=wp.int32)    # (nx, ny+1, nz) nonzero on faces crossing it
    body_yflux: wp.array3d(dtype=f64)         # phi_y there from the body condition
    body_zface: wp.array3d(dtype=wp.int32)    # (nx, ny, nz+1)
    body_zflux: wp.array3d(dtype=f64)         # phi_z there (body at rest)
    body_ymotion: wp.array3d(dtype=f64)       # n_z n_y on crossing y-faces: phi_y += it * body_w
    body_zmotion: wp.array3d(dtype=f64)       # n_z n_z on crossing z-faces: phi_z += it * body_w
    body_w: wp.array2d(dtype=f64)             # (nx, ny) Z_x + Z_tau of the shapes (motion), read
    body_station: int                         #   at this station through the body (its axis)
    body_ycut: wp.array3d(dtype=f64)          # (nx, ny, nz) 1 / (y-width from the surface to the
    body_zcut: wp.array3d(dtype=f64)          #   far face) at flow points on a crossing face; z alike


@wp.struct
class TSPCoef:
    """Coefficients of the TSP equation (constant during a run)."""
    E: f64
    F: f64
    G: f64
    H: f64
    u_star: f64      # sonic phi_x (finite stand-in when F = 0)
    linear_sign: f64 # F == 0: +1 all elliptic (E > 0), -1 all hyperbolic (E < 0); else 0
    mach2: f64


@wp.func
def time_derivative(ts: wp.array(dtype=f64), phi: wp.array3d(dtype=f64),
                    phi_n: wp.array3d(dtype=f64), phi_n1: wp.array3d(dtype=f64),
                    i: int, j: int, k: int):
    """phi_t at the current level, A0 phi + A1 phi^n + A2 phi^{n-1}."""
    return (ts[TS_A0] * phi[i, j, k] + ts[TS_A1] * phi_n[i, j, k]
            + ts[TS_A2] * phi_n1[i, j, k])

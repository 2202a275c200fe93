"""The linear acceleration method for [M] q'' + [G] q' + [K] q = F(t).

Newmark's family with gamma = 1/2, beta = 1/6 (the acceleration varies linearly
over a step). Full matrices: M (symmetric positive definite), G and K need not
be diagonal or symmetric. Per step, with a = q'' from the equation itself,

    q_{n+1} = q_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}]
    v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}]
    M a_{n+1} + G v_{n+1} + K q_{n+1} = F_{n+1},

i.e. one linear solve with the effective stiffness
K* = K + gamma/(beta dt) G + 1/(beta dt^2) M per step; it is solved here in
the equivalent acceleration form (M + gamma dt G + beta dt^2 K) a_{n+1} = ...
(that matrix is beta dt^2 K*, better scaled at small dt), factorised once.

Properties (undamped mode of frequency omega, Omega = omega dt):

- Conditionally stable: Omega < 2 sqrt(3) = 3.464 (1 / sqrt(gamma/2 - beta));
  with gamma = 1/2 the limit does not depend on viscous damping.
- No numerical damping: the amplification eigenvalues lie on the unit circle
  for Omega below the limit (gamma = 1/2), so a free vibration keeps its
  amplitude for ever.
- Period error: the discrete solution is exactly a sampled sinusoid with
  cos(Omega_bar) = (1 - Omega^2/3) / (1 + Omega^2/6)  (Omega_bar = apparent
  omega dt), a period elongation T_bar/T - 1 = Omega / Omega_bar - 1
  = Omega^2/24 + O(Omega^4): second order, half that of the average
  acceleration method (beta = 1/4: Omega^2/12). ``period_elongation`` gives
  the exact value; 20 steps a period give 0.41 %. Table in docs/structure.md.

Coupling with a flow solver, once per flow step:

    q_p, qdot_p = integ.predict()    # explicit guess of q, q' at t + dt
    F = flow.step(q_p, qdot_p)       # aerodynamic forces at t + dt
    integ.correct(F)                 # implicit Newmark update to t + dt

Units are the caller's and consistent: dt in seconds when the modal model's
frequencies are rad/s (convert a flow step in tau = t U/c by dt = dtau c/U).
NumPy/SciPy only.
"""
import numpy as np
from scipy.linalg import eigvals, lu_factor, lu_solve

from .modal import ModalModel, ModalModelError

__all__ = ["LinearAcceleration", "IntegratorError", "STABILITY_LIMIT", "period_elongation",
           "apparent_frequency_ratio"]

GAMMA = 0.5
BETA = 1.0 / 6.0
STABILITY_LIMIT = 2.0 * np.sqrt(3.0)   # largest omega * dt, = 1 / sqrt(gamma/2 - beta)


class IntegratorError(ModalModelError):
    """An integrator that cannot be set up or advanced, with one message saying why."""


def apparent_frequency_ratio(omega_dt):
    """Omega_bar / Omega of the linear acceleration method for Omega = omega * dt < 2 sqrt(3)."""
    w = np.asarray(omega_dt, dtype=float)
    # cos(Omega_bar) = (1 - w^2/3) / (1 + w^2/6), i.e. sin^2(Omega_bar/2) = w^2 / (4 (1 + w^2/6)):
    # the half-angle form keeps full precision at small w (arccos near 1 does not)
    return 2.0 * np.arcsin(w / (2.0 * np.sqrt(1.0 + w ** 2 / 6.0))) / w


def period_elongation(omega_dt):
    """Relative period error T_bar/T - 1 (exact for the method; ~ (omega dt)^2 / 24)."""
    return 1.0 / apparent_frequency_ratio(omega_dt) - 1.0


def _square(name, a, n=None):
    a = np.atleast_2d(np.asarray(a, dtype=float))
    if a.ndim != 2 or a.shape[0] != a.shape[1] or (n is not None and a.shape[0] != n):
        want = f"({n}, {n})" if n is not None else "square"
        raise IntegratorError(f"{name} must be {want}; got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise IntegratorError(f"{name} has non-finite entries")
    return a


class LinearAcceleration:
    """Linear acceleration (Newmark gamma = 1/2, beta = 1/6) integrator, predict/correct form.

    M, G, K  (n, n) mass, damping, stiffness (scalars for one degree of freedom)
    dt       time step (the frequencies' time unit: s when omega is in rad/s)
    q0, qdot0, F0  initial state and force (zeros by default); the initial
             acceleration is solved from the equation, M q''0 = F0 - G q'0 - K q0.
    t0       initial time.

    Raises IntegratorError if dt * omega_max >= 2 sqrt(3), omega_max the largest
    undamped natural frequency (K phi = omega^2 M phi).
    """

    gamma = GAMMA
    beta = BETA

    def __init__(self, M, G, K, dt, q0=None, qdot0=None, F0=None, t0: float = 0.0):
        M = _square("M", M)
        n = M.shape[0]
        G, K = _square("G", G, n), _square("K", K, n)
        if not (np.isfinite(dt) and dt > 0.0):
            raise IntegratorError(f"time step dt = {float(dt)!r} must be finite and > 0")
        lam = eigvals(K, M)
        if not np.all(np.isfinite(lam)):
            raise IntegratorError("M is singular: the undamped frequencies K phi = omega^2 M phi "
                                  "are not all finite")
        self.omega_max = float(np.sqrt(np.abs(lam).max()))
        if dt * self.omega_max >= STABILITY_LIMIT:
            raise IntegratorError(
                f"dt = {float(dt):.6g} is above the linear acceleration stability limit for the "
                f"highest frequency omega = {self.omega_max:.6g}: omega*dt = "
                f"{dt * self.omega_max:.4g} >= 2*sqrt(3) = {STABILITY_LIMIT:.4f}; use "
                f"dt < {STABILITY_LIMIT / self.omega_max:.6g} (about 20 steps per period of the "
                f"highest mode kept for 0.4 % period error)")
        self.M, self.G, self.K, self.dt, self.n = M, G, K, float(dt), n
        self._q = self._vector("q0", q0)
        self._qdot = self._vector("qdot0", qdot0)
        force = self._vector("F0", F0)
        self._qddot = np.linalg.solve(M, force - G @ self._qdot - K @ self._q)
        # beta dt^2 times the effective stiffness; factorised once.
        self._lu = lu_factor(M + self.gamma * self.dt * G + self.beta * self.dt ** 2 * K)
        self._time = float(t0)
        self.steps = 0

    @classmethod
    def from_modal(cls, model: ModalModel, dt, q0=None, qdot0=None, F0=None, t0=0.0,
                   structural_damping: bool = True):
        """Integrator of the modal equations: M = diag(M_i), K = diag(M_i omega_i^2),
        G = diag(2 zeta_i M_i omega_i) (zero if ``structural_damping`` is False)."""
        G = model.damping_matrix() if structural_damping else np.zeros((model.n_modes,) * 2)
        try:
            return cls(model.mass_matrix(), G, model.stiffness_matrix(), dt, q0, qdot0, F0, t0)
        except IntegratorError as exc:
            raise IntegratorError(f"{model.source + ': ' if model.source else ''}{exc}") from None

    # ------------------------------------------------------------ state
    @property
    def q(self) -> np.ndarray:
        return self._q.copy()

    @property
    def qdot(self) -> np.ndarray:
        return self._qdot.copy()

    @property
    def qddot(self) -> np.ndarray:
        return self._qddot.copy()

    @property
    def time(self) -> float:
        return self._time

    # ------------------------------------------------------------ stepping
    def predict(self):
        """(q, q') at t + dt predicted explicitly from the current state.

        The Newmark formulas with the new acceleration taken equal to the current
        one (a_{n+1} := a_n): q_p = q + dt q' + dt^2/2 q'', q'_p = q' + dt q''.
        Local errors O(dt^3) in q and O(dt^2) in q'. Does not change the state.
        """
        dt, a = self.dt, self._qddot
        return self._q + dt * self._qdot + 0.5 * dt ** 2 * a, self._qdot + dt * a

    def trial(self, F_new):
        """(q, q', q'') at t + dt for the force F(t + dt), without advancing (the strongly
        coupled stepper's inner update)."""
        force = self._vector("F_new", F_new, required=True)
        dt, b, g = self.dt, self.beta, self.gamma
        q_tilde = self._q + dt * self._qdot + (0.5 - b) * dt ** 2 * self._qddot
        v_tilde = self._qdot + (1.0 - g) * dt * self._qddot
        a_new = lu_solve(self._lu, force - self.G @ v_tilde - self.K @ q_tilde)
        return q_tilde + b * dt ** 2 * a_new, v_tilde + g * dt * a_new, a_new

    def step_matrices(self, lagged: bool = False):
        """The step as matrices on the state s = (q, q', q'') (3 n): ``predict`` (2 n x 3 n)
        gives :meth:`predict`'s (q, q') (``lagged``: the current q, q'), and
        s_{n+1} = ``advance`` s_n + ``load`` F_{n+1} is :meth:`correct` (``advance``
        3 n x 3 n, ``load`` 3 n x n): the linear acceleration method is linear in the state
        and the force. A device applies them inside a captured coupled step
        (aerowarp.kernels.modal); they agree with :meth:`correct` to round-off."""
        n, dt, b, g = self.n, self.dt, self.beta, self.gamma
        eye, zero = np.eye(n), np.zeros((n, n))
        lq = np.hstack([eye, dt * eye, (0.5 - b) * dt ** 2 * eye])       # q~ of s
        lv = np.hstack([zero, eye, (1.0 - g) * dt * eye])               # v~ of s
        a_force = lu_solve(self._lu, eye)                               # a_{n+1} per F
        a_state = -a_force @ (self.G @ lv + self.K @ lq)                # a_{n+1} per s
        advance = np.vstack([lq + b * dt ** 2 * a_state, lv + g * dt * a_state, a_state])
        load = np.vstack([b * dt ** 2 * a_force, g * dt * a_force, a_force])
        if lagged:
            predict = np.hstack([np.eye(2 * n), np.zeros((2 * n, n))])
        else:
            predict = np.vstack([np.hstack([eye, dt * eye, 0.5 * dt ** 2 * eye]),
                                 np.hstack([zero, eye, dt * eye])])
        return predict, advance, load

    def correct(self, F_new) -> np.ndarray:
        """Advance to t + dt with the force F(t + dt); returns the new q."""
        self._q, self._qdot, self._qddot = self.trial(F_new)
        self.steps += 1
        self._time = self._time + self.dt
        return self.q

    def get_state(self) -> dict:
        """q, q', q'', time and step count (copies): with :meth:`set_state`, a restart that
        continues bit for bit."""
        return {"q": self.q, "qdot": self.qdot, "qddot": self.qddot,
                "time": np.float64(self._time), "steps": np.int64(self.steps)}

    def set_state(self, state) -> None:
        self._q = self._vector("q", state["q"], required=True)
        self._qdot = self._vector("qdot", state["qdot"], required=True)
        self._qddot = self._vector("qddot", state["qddot"], required=True)
        self._time = float(state["time"])
        self.steps = int(state["steps"])

    def run(self, force, n_steps: int) -> np.ndarray:
        """Convenience for prescribed forces: ``force(t)`` -> (n,); returns q at each step (n_steps+1, n)."""
        out = np.empty((n_steps + 1, self.n))
        out[0] = self._q
        t0 = self._time
        for k in range(1, n_steps + 1):
            # time from the step count: no drift from repeated additions of dt
            out[k] = self.correct(force(t0 + k * self.dt))
        return out

    def _vector(self, name, v, required=False):
        if v is None:
            if required:
                raise IntegratorError(f"{name} is required: a force vector of length {self.n}")
            return np.zeros(self.n)
        v = np.atleast_1d(np.asarray(v, dtype=float)).copy()
        if v.shape != (self.n,):
            raise IntegratorError(f"{name} must have length {self.n} (one per degree of freedom); "
                                  f"got shape {v.shape}")
        if not np.all(np.isfinite(v)):
            raise IntegratorError(f"{name} has non-finite entries")
        return v

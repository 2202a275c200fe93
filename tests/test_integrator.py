"""Linear acceleration method (Newmark gamma = 1/2, beta = 1/6) against exact solutions."""
import numpy as np
import pytest
from scipy.linalg import eigh, expm

from aerowarp.structure.integrator import (STABILITY_LIMIT, IntegratorError, LinearAcceleration,
                                           apparent_frequency_ratio, period_elongation)
from aerowarp.structure.modal_io import read_agard445_modes

GAMMA, BETA = 0.5, 1.0 / 6.0


def amplification_matrix(omega_dt, zeta=0.0):
    """One Newmark step of q'' + 2 zeta w q' + w^2 q = 0 on x = (q, dt q', dt^2 q''),
    written from the three defining equations: L x_{n+1} = R x_n."""
    w2, c = omega_dt ** 2, 2.0 * zeta * omega_dt
    L = np.array([[1.0, 0.0, -BETA], [0.0, 1.0, -GAMMA], [w2, c, 1.0]])
    R = np.array([[1.0, 1.0, 0.5 - BETA], [0.0, 1.0, 1.0 - GAMMA], [0.0, 0.0, 0.0]])
    return np.linalg.solve(L, R)


def principal_eigenvalue(omega_dt, zeta=0.0):
    lam = np.linalg.eigvals(amplification_matrix(omega_dt, zeta))
    return lam[np.argmax(lam.imag)]          # e^{+i Omega_bar}; the third eigenvalue is 0


def zero_crossing_times(t, q):
    i = np.flatnonzero((q[:-1] < 0.0) & (q[1:] >= 0.0))
    return t[i] - q[i] * (t[i + 1] - t[i]) / (q[i + 1] - q[i])


def test_amplification_eigenvalues_closed_form_and_stability_limit():
    omega_dt = np.array([0.01, 0.1, 0.5, 1.0, 2.0, 3.0, 3.4])
    lam = np.array([principal_eigenvalue(w) for w in omega_dt])
    # gamma = 1/2: on the unit circle (no numerical damping) below the limit
    np.testing.assert_allclose(np.abs(lam), 1.0, rtol=0, atol=1e-13)
    # phase per step = the closed form cos(Omega_bar) = (1 - Omega^2/3) / (1 + Omega^2/6)
    np.testing.assert_allclose(np.angle(lam) / omega_dt, apparent_frequency_ratio(omega_dt), rtol=1e-12)
    # period elongation -> Omega^2/24 (second order); at Omega = 0.1 the next term is 1e-7
    assert period_elongation(0.1) == pytest.approx(0.1 ** 2 / 24, rel=2e-3)
    # just above 2 sqrt(3) an eigenvalue leaves the unit circle: the limit is sharp
    above = np.abs(np.linalg.eigvals(amplification_matrix(STABILITY_LIMIT * 1.001))).max()
    below = np.abs(np.linalg.eigvals(amplification_matrix(STABILITY_LIMIT * 0.999))).max()
    assert above > 1.01 and below == pytest.approx(1.0, abs=1e-12)
    # a damped mode: |lambda| < 1 (the physical decay); with gamma = 1/2 the limit is
    # the same for any viscous damping
    assert np.abs(principal_eigenvalue(0.5, 0.05)) < 1.0
    for zeta in (0.05, 1.0, 3.0):
        assert np.abs(np.linalg.eigvals(amplification_matrix(STABILITY_LIMIT * 0.999, zeta))).max() < 1
        assert np.abs(np.linalg.eigvals(amplification_matrix(STABILITY_LIMIT * 1.001, zeta))).max() > 1


@pytest.mark.parametrize("steps_per_period", [10, 20, 40, 80])
def test_free_vibration_amplitude_and_period(steps_per_period):
    omega = 2.0 * np.pi                                  # T = 1
    dt = 1.0 / steps_per_period
    integ = LinearAcceleration(1.0, 0.0, omega ** 2, dt, q0=[1.0], qdot0=[0.3])
    q = integ.run(lambda t: np.zeros(1), 200 * steps_per_period)[:, 0]   # 200 periods
    t = dt * np.arange(q.size)
    lam = principal_eigenvalue(omega * dt)
    # energy-like invariant of the discrete motion: q_n^2 + q_{n-1}^2 - 2 cos(Omega_bar) q_n q_{n-1}
    # (= amplitude^2 sin^2 Omega_bar); constant over 200 periods
    inv = q[1:] ** 2 + q[:-1] ** 2 - 2.0 * lam.real * q[1:] * q[:-1]
    assert np.abs(inv / inv[0] - 1.0).max() < 1e-10
    # period measured from the zero crossings = period of the amplification eigenvalue
    crossings = zero_crossing_times(t, q)
    measured = (crossings[-1] - crossings[0]) / (crossings.size - 1)
    predicted = 2.0 * np.pi / np.angle(lam) * dt
    assert (measured - 1.0) == pytest.approx(predicted - 1.0, rel=1e-3)
    assert predicted - 1.0 == pytest.approx(period_elongation(omega * dt), rel=1e-10)


def test_period_error_converges_at_second_order():
    elongation = []
    for n in (10, 20, 40, 80):
        integ = LinearAcceleration(1.0, 0.0, (2 * np.pi) ** 2, 1.0 / n, q0=[1.0])
        q = integ.run(lambda t: np.zeros(1), 50 * n)[:, 0]
        c = zero_crossing_times(np.arange(q.size) / n, q)
        elongation.append((c[-1] - c[0]) / (c.size - 1) - 1.0)
    ratio = np.array(elongation[:-1]) / np.array(elongation[1:])
    # exact ratios from the closed form: 3.918, 3.979, 3.995
    np.testing.assert_allclose(ratio, period_elongation(2 * np.pi / np.array([10, 20, 40])) /
                               period_elongation(2 * np.pi / np.array([20, 40, 80])), rtol=2e-3)
    assert np.all(np.abs(ratio - 4.0) < 0.1)


def test_stability_limit_is_enforced_on_the_highest_frequency():
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    K = np.array([[40.0, -12.0], [-12.0, 90.0]])
    omega_max = np.sqrt(eigh(K, M, eigvals_only=True).max())           # SciPy reference
    dt_limit = STABILITY_LIMIT / omega_max
    with pytest.raises(IntegratorError, match=r"omega\*dt = 3\.4[67].* >= 2\*sqrt\(3\)"):
        LinearAcceleration(M, np.zeros((2, 2)), K, 1.001 * dt_limit)
    integ = LinearAcceleration(M, np.zeros((2, 2)), K, 0.98 * dt_limit, q0=[1.0, 1.0])
    assert integ.omega_max == pytest.approx(omega_max, rel=1e-12)
    q = integ.run(lambda t: np.zeros(2), 4000)
    # just inside the limit the motion stays bounded (no growth over 4000 steps)
    assert np.abs(q[-1000:]).max() < 1.01 * np.abs(q[:1000]).max()


@pytest.mark.parametrize("steps_per_period", [32, 64])
def test_damped_forced_steady_state_amplitude_and_phase(steps_per_period):
    m, omega, zeta, F, Omega = 2.0, 2 * np.pi * 1.5, 0.05, 3.0, 0.8 * 2 * np.pi * 1.5
    k, c = m * omega ** 2, 2 * zeta * m * omega
    amplitude = F / np.hypot(k - m * Omega ** 2, c * Omega)             # analytic steady state
    lag = np.arctan2(c * Omega, k - m * Omega ** 2)
    period = 2 * np.pi / Omega
    dt = period / steps_per_period
    n = int(np.ceil(14.0 / (zeta * omega) / dt))                        # transient down to e^-14
    integ = LinearAcceleration(m, c, k, dt, F0=[F])
    q = integ.run(lambda t: np.array([F * np.cos(Omega * t)]), n)[:, 0]
    t = dt * np.arange(n + 1)
    last = t > t[-1] - 2 * period
    basis = np.column_stack([np.cos(Omega * t[last]), np.sin(Omega * t[last])])
    a, b = np.linalg.lstsq(basis, q[last], rcond=None)[0]               # q = X cos(Omega t - lag)
    # measured: 32 steps 0.55 % amplitude, 0.56 % phase; 64 steps 0.14 %, 0.14 %
    assert np.hypot(a, b) == pytest.approx(amplitude, rel=0.01)
    assert np.arctan2(b, a) == pytest.approx(lag, rel=0.01)


def _two_dof():
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    G = np.array([[0.4, 0.9], [-0.7, 0.3]])          # damping plus a gyroscopic-like skew part
    K = np.array([[40.0, -12.0], [-12.0, 90.0]])
    f0, f1, Omega = np.array([1.0, -0.5]), np.array([0.3, 0.8]), 5.0
    return M, G, K, f0, f1, Omega


def test_two_dof_full_matrices_match_the_matrix_exponential():
    M, G, K, f0, f1, Omega = _two_dof()
    force = lambda t: f0 + f1 * np.cos(Omega * t)      # noqa: E731
    q0, v0 = np.array([0.1, -0.05]), np.array([0.0, 0.3])
    # augmented state z = (q, q', 1, cos Omega t, sin Omega t): z' = Z z exactly
    Minv = np.linalg.inv(M)
    Z = np.zeros((7, 7))
    Z[0:2, 2:4] = np.eye(2)
    Z[2:4, 0:2], Z[2:4, 2:4] = -Minv @ K, -Minv @ G
    Z[2:4, 4], Z[2:4, 5] = Minv @ f0, Minv @ f1
    Z[5, 6], Z[6, 5] = -Omega, Omega
    T, errors = 4.0, []
    for n in (200, 400, 800):
        dt = T / n
        step = expm(Z * dt)
        z = [np.r_[q0, v0, 1.0, 1.0, 0.0]]
        for _ in range(n):
            z.append(step @ z[-1])
        exact = np.array(z)
        integ = LinearAcceleration(M, G, K, dt, q0, v0, force(0.0))
        q = integ.run(force, n)
        errors.append(np.abs(q - exact[:, :2]).max() / np.abs(exact[:, :2]).max())
        assert integ.time == pytest.approx(T, rel=1e-12)
    ratio = np.array(errors[:-1]) / np.array(errors[1:])
    # measured: 2.26e-2, 5.65e-3, 1.41e-3 (max over the history, relative): ratios 3.995, 3.999
    assert np.all(np.abs(ratio - 4.0) < 0.05), ratio
    assert errors[-1] < 2e-3


def test_predictor_is_third_order_and_leaves_the_state_alone():
    omega, q_amp = 3.0, 0.7
    exact_q = lambda t: q_amp * np.cos(omega * t)                   # noqa: E731
    exact_v = lambda t: -q_amp * omega * np.sin(omega * t)          # noqa: E731
    t0, errs_q, errs_v = 0.4, [], []
    for dt in (0.02, 0.01, 0.005):
        integ = LinearAcceleration(1.0, 0.0, omega ** 2, dt, q0=[exact_q(t0)], qdot0=[exact_v(t0)],
                                   t0=t0)
        qp, vp = integ.predict()
        assert integ.q[0] == exact_q(t0) and integ.time == t0
        errs_q.append(abs(qp[0] - exact_q(t0 + dt)))
        errs_v.append(abs(vp[0] - exact_v(t0 + dt)))
    assert np.log2(errs_q[0] / errs_q[1]) == pytest.approx(3.0, abs=0.1)
    assert np.log2(errs_v[0] / errs_v[1]) == pytest.approx(2.0, abs=0.1)


def test_from_modal_runs_the_agard445_modes():
    model = read_agard445_modes().with_damping([0.0, 0.02, 0.0, 0.0])
    omega = model.frequencies
    dt = 2 * np.pi / omega[-1] / 20                     # 20 steps in the highest mode's period
    integ = LinearAcceleration.from_modal(model, dt, q0=[1.0, 1.0, 0.0, 0.0])
    q = integ.run(lambda t: np.zeros(4), 2000)
    # diagonal modal matrices: an unexcited mode stays exactly at rest
    assert np.all(q[:, 2:] == 0.0)
    # mode 1: the discrete sinusoid's step phase cos(Omega_bar) = (q_{n+1} + q_{n-1}) / (2 q_n)
    q1 = q[:, 0]
    n = np.argmax(np.abs(q1[1:-1])) + 1
    measured = np.arccos((q1[n + 1] + q1[n - 1]) / (2 * q1[n])) / dt
    assert measured == pytest.approx(omega[0] * apparent_frequency_ratio(omega[0] * dt), rel=1e-9)
    # mode 2 decays by its damping: log decrement over 10 periods ~ 2 pi zeta / sqrt(1 - zeta^2)
    per = 2 * np.pi / (omega[1] * apparent_frequency_ratio(omega[1] * dt))
    peaks = [np.abs(q[(k * per <= dt * np.arange(q.shape[0])) &
                      (dt * np.arange(q.shape[0]) < (k + 1) * per), 1]).max() for k in (0, 10)]
    delta = np.log(peaks[0] / peaks[1]) / 10
    # measured 0.26 % high (peak sampling at 48 steps per period)
    assert delta == pytest.approx(2 * np.pi * 0.02 / np.sqrt(1 - 0.02 ** 2), rel=0.01)
    with pytest.raises(IntegratorError, match=r"445\.6-mode\.dat: dt = .* highest frequency "
                                              r"omega = 575\.19"):
        LinearAcceleration.from_modal(model, 3.5 / omega[-1])


def test_bad_arguments_are_refused():
    with pytest.raises(IntegratorError, match=r"F_new must have length 2"):
        LinearAcceleration(np.eye(2), np.zeros((2, 2)), np.eye(2), 0.1).correct([1.0])
    with pytest.raises(IntegratorError, match=r"dt = 0\.0 must be finite and > 0"):
        LinearAcceleration(1.0, 0.0, 1.0, 0.0)
    with pytest.raises(IntegratorError, match=r"G must be \(2, 2\)"):
        LinearAcceleration(np.eye(2), np.zeros((3, 3)), np.eye(2), 0.1)


def test_step_matrices_are_the_step():
    """The step as matrices (what a device applies inside the captured coupled step):
    a damped, coupled 3-mode system under a random force, 300 steps, against
    :meth:`correct` to round-off; one mode's ``advance`` has the eigenvalues of the
    amplification matrix written from the method's three defining equations."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3))
    M = A @ A.T + 3.0 * np.eye(3)
    K = np.diag([4.0, 25.0, 60.0]) + 0.5 * (A + A.T)
    G = 0.05 * np.diag([1.0, 2.0, 3.0]) + 0.01 * A
    dt = 0.05
    forces = rng.normal(size=(301, 3))
    ref = LinearAcceleration(M, G, K, dt, q0=[0.1, -0.2, 0.05], qdot0=[0.0, 0.3, 0.0],
                             F0=forces[0])
    predict, advance, load = ref.step_matrices()
    s = np.concatenate([ref.q, ref.qdot, ref.qddot])
    for k in range(1, 301):
        qp, vp = ref.predict()
        np.testing.assert_allclose(predict @ s, np.concatenate([qp, vp]), rtol=1e-13,
                                   atol=1e-13 * np.abs(s).max())
        ref.correct(forces[k])
        s = advance @ s + load @ forces[k]
        np.testing.assert_allclose(s, np.concatenate([ref.q, ref.qdot, ref.qddot]),
                                   rtol=1e-11, atol=1e-12 * np.abs(s).max())
    lagged = ref.step_matrices(lagged=True)[0]
    np.testing.assert_array_equal(lagged @ s, s[:6])
    for w in (0.3, 1.0, 3.0):
        _, adv, _ = LinearAcceleration(1.0, 0.0, w ** 2, 1.0).step_matrices()
        got = np.sort_complex(np.linalg.eigvals(adv))
        want = np.sort_complex(np.linalg.eigvals(amplification_matrix(w)))
        np.testing.assert_allclose(got, want, atol=1e-12)

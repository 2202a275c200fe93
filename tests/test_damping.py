"""Damping and frequency identification on synthetic records whose poles are known.

y(t) = sum_m A_m exp(-zeta_m w_m t) cos(w_m sqrt(1 - zeta_m^2) t + p_m) + noise: the
matrix pencil must return each mode's damped frequency and damping ratio, and the
log decrement the dominant one's, within tolerances set by the noise level.
"""
import math
import warnings

import numpy as np
import pytest

from aerowarp.analysis.damping import DampingWarning, log_decrement, matrix_pencil


def signal(t, modes, noise=0.0, seed=0, channels=1):
    rng = np.random.default_rng(seed)
    y = np.zeros((t.size, channels))
    for c in range(channels):
        for m, (amp, w, zeta, ph) in enumerate(modes):
            wd = w * math.sqrt(1.0 - zeta ** 2)
            a = amp[c] if np.ndim(amp) else amp
            y[:, c] += a * np.exp(-zeta * w * t) * np.cos(wd * t + ph)
    y += noise * rng.standard_normal(y.shape) * np.max(np.abs(y))
    return y[:, 0] if channels == 1 else y


def noise_ratio(t, modes, noise):
    """||noise|| / ||y|| of the record: the least a fit residual can be."""
    y = signal(t, modes, noise)
    return np.linalg.norm(y - signal(t, modes)) / np.linalg.norm(y)


# modes (amplitude, omega, zeta, phase), noise (fraction of the peak), tolerance on zeta, on
# omega_d (relative)
CASES = {
    "one mode clean": ([(1.0, 2.0, 0.03, 0.3)], 0.0, 1e-8, 1e-9),
    "growing mode clean": ([(1.0, 1.0, -0.02, 0.0)], 0.0, 1e-8, 1e-9),
    "two modes clean": ([(1.0, 1.0, 0.05, 0.0), (0.5, 2.7, -0.01, 1.0)], 0.0, 1e-8, 1e-9),
    "two modes 1 % noise": ([(1.0, 1.0, 0.05, 0.0), (0.5, 2.7, -0.01, 1.0)], 0.01, 2e-3, 1e-3),
    "close modes 0.1 % noise": ([(1.0, 1.0, 0.01, 0.0), (1.0, 1.15, 0.03, 2.0)], 1e-3, 1e-3, 1e-3),
}


@pytest.mark.parametrize("name", CASES)
def test_matrix_pencil_recovers_known_poles(name):
    modes, noise, tol_zeta, tol_w = CASES[name]
    t = np.linspace(0.0, 60.0, 601)
    y = signal(t, modes, noise)
    fit = matrix_pencil(t, y, order=2 * len(modes))
    osc = [p for p in fit.poles if p.frequency > 0]
    assert len(osc) == len(modes)
    for amp, w, zeta, _ in modes:
        p = min(osc, key=lambda q: abs(q.frequency - w * math.sqrt(1 - zeta ** 2)))
        assert p.frequency == pytest.approx(w * math.sqrt(1 - zeta ** 2), rel=tol_w)
        assert p.damping_ratio == pytest.approx(zeta, abs=tol_zeta)
        assert p.natural_frequency == pytest.approx(w, rel=tol_w + tol_zeta)
    # the fit leaves the noise and no more
    assert fit.residual < (1e-8 if noise == 0 else 1.02 * noise_ratio(t, modes, noise))


def test_matrix_pencil_amplitudes_and_shared_poles_of_several_channels():
    # one pole pair seen in two channels with amplitudes 1 and 0.25
    t = np.linspace(0.0, 40.0, 401)
    y = signal(t, [((1.0, 0.25), 1.3, 0.02, 0.4)], channels=2)
    fit = matrix_pencil(t, y, order=2)
    p = fit.dominant()
    assert p.amplitude == pytest.approx([1.0, 0.25], rel=1e-8)
    assert p.damping_ratio == pytest.approx(0.02, abs=1e-10)


def test_matrix_pencil_default_order_counts_the_modes_of_a_clean_record():
    t = np.linspace(0.0, 50.0, 501)
    y = signal(t, [(1.0, 1.0, 0.05, 0.0), (0.3, 3.0, 0.02, 0.0)])
    fit = matrix_pencil(t, y)
    assert fit.order == 4
    assert fit.least_damped().damping_ratio == pytest.approx(0.02, abs=1e-8)


def test_short_record_warns():
    t = np.linspace(0.0, 5.0, 101)   # 0.8 cycles of omega = 1
    with pytest.warns(DampingWarning, match="cycles"):
        matrix_pencil(t, signal(t, [(1.0, 1.0, 0.02, 0.0)]), order=2)


@pytest.mark.parametrize("zeta", [0.05, 0.01, 0.0, -0.01])
def test_log_decrement_of_one_mode(zeta):
    t = np.linspace(0.0, 80.0, 8001)
    z, w, n = log_decrement(t, signal(t, [(1.0, 1.5, zeta, 0.2)]))
    assert n >= 15
    assert z == pytest.approx(zeta, abs=2e-5)
    assert w == pytest.approx(1.5 * math.sqrt(1 - zeta ** 2), rel=1e-5)


def test_log_decrement_needs_three_peaks():
    t = np.linspace(0.0, 6.0, 200)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(DampingWarning):
            log_decrement(t, np.cos(t))


def test_least_damped_mode_of_a_response_ignores_a_weak_channels_faint_pole():
    """identify_response weighs the poles by velocity amplitude in the coordinates' own
    units: a growing pole at 5e-6 of the flutter branch's amplitude (the AGARD 445.6 M 0.96
    record had one, at twice its highest mode's frequency) is not the least-damped mode,
    though the pencil sees it and it is 1e-3 of its own faint channel's RMS."""
    from aerowarp.analysis.damping import identify_response
    t = np.linspace(0.0, 400.0, 1601)
    q = signal(t, [((1.0, 1e-3), 0.2, 0.01, 0.0), ((0.0, 5e-6), 3.0, -0.001, 0.5)],
               channels=2)
    ident = identify_response(t, q, order=6)
    assert ident["least_damped"]["damping_ratio"] == pytest.approx(0.01, abs=1e-6)
    assert ident["least_damped"]["frequency"] == pytest.approx(0.2 * math.sqrt(1 - 1e-4),
                                                               rel=1e-6)
    faint = [p for p in ident["poles"] if abs(p["frequency"] - 3.0) < 1e-3]
    assert len(faint) == 1 and faint[0]["damping_ratio"] == pytest.approx(-0.001, abs=1e-5)
    # weighed per channel as fitted, the faint pole would have been taken
    fit = matrix_pencil(t[400:], q[400:] / q[400:].std(axis=0), order=6)
    assert fit.least_damped().damping_ratio == pytest.approx(-0.001, abs=1e-5)


def test_least_damped_mode_weighs_a_high_mode_by_its_velocity_amplitude():
    """A high mode (omega 3.0) whose displacement is 6e-4 of the low mode's (omega 0.2)
    carries 9e-3 of its velocity amplitude: a mode of the system (kept, and the least
    damped, zeta 0.005 against 0.02), where by displacement alone it would fall below
    the 1e-3 threshold."""
    from aerowarp.analysis.damping import identify_response
    t = np.linspace(0.0, 300.0, 3001)
    q = signal(t, [(1.0, 0.2, 0.02, 0.0), (6e-4, 3.0, 0.005, 0.3)])
    ident = identify_response(t, q[:, None], order=4)
    assert ident["least_damped"]["damping_ratio"] == pytest.approx(0.005, abs=1e-5)
    fit = matrix_pencil(t[750:], q[750:, None], order=4)
    assert fit.least_damped().damping_ratio == pytest.approx(0.02, abs=1e-5)


def test_least_damped_mode_weighs_each_coordinate_by_its_generalized_mass():
    """The same faint high mode (6e-4 of the displacement, 9e-3 of the velocity) in a
    coordinate whose generalized mass is 1e-2 of the other's: sqrt(M) takes its strength
    to 9e-4, below the 1e-3 threshold, so the low mode (zeta 0.02) is the least damped;
    with equal masses it is the high one (0.005)."""
    from aerowarp.analysis.damping import identify_response
    t = np.linspace(0.0, 300.0, 3001)
    q = np.c_[signal(t, [(1.0, 0.2, 0.02, 0.0)]), signal(t, [(6e-4, 3.0, 0.005, 0.3)])]
    equal = identify_response(t, q, order=4)
    assert equal["least_damped"]["damping_ratio"] == pytest.approx(0.005, abs=1e-5)
    light = identify_response(t, q, order=4, weights=np.sqrt([1.0, 1e-2]))
    assert light["least_damped"]["damping_ratio"] == pytest.approx(0.02, abs=1e-5)


def test_least_damped_pole_is_located_when_it_is_no_coordinates_dominant():
    """Two coordinates both dominated by a pole at omega 0.2, zeta 0.02 (amplitudes 1 and
    0.5) and carrying a weaker one at omega 0.5, zeta 0.005 (0.1 and 0.3): each row
    reports the dominant pole, the least-damped one is the weaker pole, with its
    amplitude in each coordinate and strongest in the second."""
    from aerowarp.analysis.damping import identify_response
    t = np.linspace(0.0, 400.0, 4001)
    q = signal(t, [((1.0, 0.5), 0.2, 0.02, 0.0), ((0.1, 0.3), 0.5, 0.005, 0.7)], channels=2)
    ident = identify_response(t, q, names=("bending", "torsion"), order=4)
    for row in ident["modes"]:
        assert row["damping_ratio"] == pytest.approx(0.02, abs=1e-6)
    ld = ident["least_damped"]
    assert ld["damping_ratio"] == pytest.approx(0.005, abs=1e-6)
    assert ld["strongest_in"] == "torsion"
    # the pencil's amplitude is that of the fitted window (the record after skip = 1/4)
    decay = math.exp(-0.005 * 0.5 * t[1000])
    np.testing.assert_allclose(ld["amplitude"], [0.1 * decay, 0.3 * decay], rtol=1e-4)
    assert [r["least_damped_amplitude"] for r in ident["modes"]] == ld["amplitude"]


def test_log_decrement_skips_the_wiggles_of_a_faster_weaker_component():
    """A growing mode (omega 0.364, zeta -0.025, like the Isogai section's flutter branch)
    with a faster, decaying one (omega 2.5, zeta 0.05, 0.3 of its amplitude) that puts
    extra local extrema into the first cycles: the peaks taken at least 0.6 of the
    dominant period apart give zeta within 3 % and omega within 3 % over the 7 cycles
    (counting every local extremum gave 9 "cycles" and zeta -0.045)."""
    t = np.linspace(0.0, 125.0, 3001)
    y = signal(t, [(1.0, 0.364, -0.025, 0.0), (0.3, 2.5, 0.05, 0.3)])
    zeta, omega, n = log_decrement(t, y)
    assert zeta == pytest.approx(-0.025, rel=0.03)
    assert omega == pytest.approx(0.364 * math.sqrt(1 - 0.025 ** 2), rel=0.03)
    assert n == 7


@pytest.mark.parametrize("offset", ["none", "decaying"])
def test_log_decrement_keeps_its_cycles_on_a_settling_offset(offset):
    """One mode (omega 0.5, zeta 0.02, 15 cycles) with or without a decaying offset
    2 exp(-t/60) (a static deflection settling): the spectrum's dominant period is the
    mode's, not the offset's leakage into the lowest frequencies (found by review: a
    period of most of the record left 2 cycles and NaN), so all 15 cycles are used and
    zeta is within 4 %."""
    t = np.linspace(0.0, 200.0, 2001)
    y = signal(t, [(1.0, 0.5, 0.02, 0.0)]) + (2.0 * np.exp(-t / 60.0) if offset != "none" else 0.0)
    zeta, omega, n = log_decrement(t, y)
    assert n == 15
    assert zeta == pytest.approx(0.02, rel=0.04)
    assert omega == pytest.approx(0.5 * math.sqrt(1 - 0.02 ** 2), rel=2e-3)

"""Frequency and damping of decaying (or growing) oscillations from a time record.

Two independent estimates (NumPy/SciPy only):

* :func:`matrix_pencil`: the matrix-pencil method (Hua & Sarkar, IEEE Trans. ASSP
  38(5), 1990; the multi-channel form of Sarkar & Pereira, IEEE AP Magazine 37(1),
  1995). The record y_k = sum_m R_m z_m^k + noise is put in a Hankel matrix (the
  channels stacked, so they share the poles z_m), its leading singular vectors give
  the poles, z_m = exp(s_m dt), s_m = -zeta_m omega_m + i omega_m sqrt(1 - zeta_m^2),
  and the residues R_m follow by least squares. Its fit residual says how well the
  poles describe the record.
* :func:`log_decrement`: the logarithmic decrement of successive peaks of one
  channel, zeta = delta / sqrt(4 pi^2 + delta^2), the classical cross-check; right
  only where one mode dominates the channel.

Time in any unit: frequencies come out in radians per that unit.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Pole", "PencilFit", "matrix_pencil", "log_decrement", "identify_response", "DampingWarning",
           "MIN_CYCLES"]

MIN_CYCLES = 2.0   # fewer cycles of a mode in the record draw a DampingWarning


class DampingWarning(UserWarning):
    """A damping estimate to be read with care (too short a record, too few peaks)."""


@dataclass(frozen=True)
class Pole:
    """One oscillatory (or real) component of the record."""
    frequency: float         # damped frequency omega_d = |Im s|, rad per time unit
    damping_ratio: float     # zeta = -Re(s) / |s|; negative: growing (flutter)
    growth_rate: float       # Re(s), per time unit (negative: decaying)
    amplitude: np.ndarray    # (channels,) peak amplitude of the component in each channel
    cycles: float            # cycles of the component in the record

    @property
    def natural_frequency(self) -> float:
        return math.hypot(self.frequency, self.growth_rate)


@dataclass
class PencilFit:
    """The poles of a record, strongest first, and how well they fit it."""
    poles: list = field(default_factory=list)
    residual: float = math.nan      # ||y - fit|| / ||y|| over all channels
    singular_values: np.ndarray | None = None
    order: int = 0

    def dominant(self, channel: int | None = None) -> Pole | None:
        """The oscillatory pole of largest amplitude (in ``channel``, or summed over all)."""
        osc = [p for p in self.poles if p.frequency > 0.0]
        if not osc:
            return None
        key = (lambda p: np.sum(p.amplitude ** 2)) if channel is None else \
            (lambda p: p.amplitude[channel])
        return max(osc, key=key)

    def least_damped(self, min_amplitude: float = 1e-3, scale=None,
                     velocity: bool = False) -> Pole | None:
        """The oscillatory pole of smallest damping ratio among those whose strength is at
        least ``min_amplitude`` of the strongest one's. Strength: the largest amplitude
        over the channels, each times ``scale`` (default 1: the amplitudes as fitted), and
        times the pole's frequency with ``velocity``."""
        osc = [p for p in self.poles if p.frequency > 0.0]
        if not osc:
            return None
        w = np.ones(len(osc[0].amplitude)) if scale is None else np.asarray(scale, float)
        strength = [float(np.max(p.amplitude * w)) * (p.frequency if velocity else 1.0)
                    for p in osc]
        top = max(strength)
        strong = [p for p, s in zip(osc, strength) if s >= min_amplitude * top]
        return min(strong, key=lambda p: p.damping_ratio)


def _hankel(y: np.ndarray, pencil: int) -> np.ndarray:
    n = y.shape[0]
    idx = np.arange(n - pencil)[:, None] + np.arange(pencil + 1)[None, :]
    return np.vstack([y[idx, c] for c in range(y.shape[1])])


def matrix_pencil(t, y, order: int | None = None, pencil: int | None = None,
                  rtol: float = 1e-6, warn: bool = True) -> PencilFit:
    """Poles of the uniformly sampled record ``y`` (n,) or (n, channels) at times ``t``.

    ``order``: the number of complex exponentials (a damped oscillation takes two);
    default: the singular values above ``rtol`` times the largest (at most n/3).
    ``pencil``: the pencil parameter L (default n/3, the noise-robust choice of Hua &
    Sarkar). A mode with fewer than MIN_CYCLES cycles in the record draws a
    :class:`DampingWarning` (its damping is poorly determined).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    y = y[:, None] if y.ndim == 1 else y
    n = y.shape[0]
    if t.shape != (n,) or n < 8:
        raise ValueError(f"matrix_pencil needs at least 8 samples and one time per sample; "
                         f"got {n} samples and t of shape {t.shape}")
    dt = float(t[1] - t[0])
    if not dt > 0 or np.max(np.abs(np.diff(t) - dt)) > 1e-4 * dt:  # CSV rounding passes
        raise ValueError("matrix_pencil needs uniformly increasing sample times")
    if not np.all(np.isfinite(y)):
        raise ValueError("the record has non-finite values")
    L = int(pencil or n // 3)
    L = min(max(L, 2), n - 2)
    H = _hankel(y, L)
    _, s, vh = np.linalg.svd(H, full_matrices=False)
    if s[0] == 0.0:
        return PencilFit([], 0.0, s, 0)
    m = int(order) if order else int(np.sum(s > rtol * s[0]))
    m = max(1, min(m, L, H.shape[0]))
    v = vh[:m].conj().T                      # (L+1, m)
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    # residues: y_k = sum R z^k, least squares over all channels at once
    k = np.arange(n)[:, None]
    with np.errstate(over="ignore", invalid="ignore"):
        Z = z[None, :] ** k
    good = np.all(np.isfinite(Z), axis=0)
    z, Z = z[good], Z[:, good]
    R, *_ = np.linalg.lstsq(Z, y.astype(complex), rcond=None)
    fit = (Z @ R).real
    residual = float(np.linalg.norm(y - fit) / max(np.linalg.norm(y), 1e-300))
    s_poles = np.log(z) / dt
    duration = dt * (n - 1)
    poles = []
    for i, sp in enumerate(s_poles):
        if sp.imag < -1e-12 * abs(sp):       # the conjugate of one kept below
            continue
        osc = sp.imag > 1e-12 * abs(sp)
        amp = np.abs(R[i]) * (2.0 if osc else 1.0)
        wn = abs(sp)
        zeta = -sp.real / wn if wn > 0 else 0.0
        cycles = duration * sp.imag / (2 * math.pi) if osc else 0.0
        poles.append(Pole(float(sp.imag) if osc else 0.0, float(zeta), float(sp.real), amp,
                          float(cycles)))
    poles.sort(key=lambda p: -float(np.sum(p.amplitude ** 2)))
    out = PencilFit(poles, residual, s, m)
    if warn:
        top = max((float(np.max(p.amplitude)) for p in poles), default=0.0)
        for p in poles:
            if p.frequency > 0 and p.cycles < MIN_CYCLES and np.max(p.amplitude) > 1e-2 * top:
                warnings.warn(f"the record holds {p.cycles:.2g} cycles of the mode at "
                              f"{p.frequency:.4g} rad per time unit (fewer than {MIN_CYCLES:g}): "
                              "its damping is poorly determined; run longer", DampingWarning,
                              stacklevel=2)
    return out


def _extrema(t, y, sign, distance: int = 1):
    """Times and values of the interior local maxima of sign * y at least ``distance``
    samples apart (scipy.signal.find_peaks), refined by a parabola through the samples
    around each."""
    from scipy.signal import find_peaks
    v = sign * y
    i, _ = find_peaks(v, distance=max(int(distance), 1))
    i = i[(i > 0) & (i < v.size - 1)]
    ym, y0, yp = v[i - 1], v[i], v[i + 1]
    den = ym - 2.0 * y0 + yp
    off = np.where(den != 0.0, 0.5 * (ym - yp) / np.where(den != 0.0, den, 1.0), 0.0)
    return t[i] + off * (t[1] - t[0]), sign * (y0 - 0.25 * (ym - yp) * off)


def _dominant_period(t, y) -> float:
    """Period of the largest peak of the record's spectrum (a straight line through the
    record removed, Hann window, zero-padded eightfold), among periods of at most a third
    of the record (a settling offset or a drift leaks into the lowest frequencies); inf
    when there is none."""
    dt = t[1] - t[0]
    v = y - np.polyval(np.polyfit(t, y, 1), t)
    spectrum = np.abs(np.fft.rfft(v * np.hanning(y.size), 8 * y.size))
    f = np.fft.rfftfreq(8 * y.size, dt)
    usable = f >= 3.0 / (t[-1] - t[0])
    if not np.any(usable) or not np.any(spectrum[usable] > 0.0):
        return math.inf
    return 1.0 / f[usable][int(np.argmax(spectrum[usable]))]


def log_decrement(t, y):
    """(damping ratio, damped frequency, number of cycles used) from successive
    peak-to-trough heights of ``y`` (a constant offset cancels):
    delta = the least-squares decay of ln(height) per cycle,
    zeta = delta / sqrt(4 pi^2 + delta^2), omega = 2 pi / the mean peak spacing; peaks
    and troughs by parabolic interpolation of the samples around each, at least 0.6 of
    the record's dominant period apart (the largest peak of its spectrum), so that the
    wiggles of a faster, weaker component are not counted as cycles. NaNs (and a
    DampingWarning) with fewer than three cycles."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    period = _dominant_period(t, y) if y.size > 2 else math.inf
    distance = 1 if not math.isfinite(period) else int(0.6 * period / (t[1] - t[0]))
    tmax, vmax = _extrema(t, y, 1.0, distance)
    tmin, vmin = _extrema(t, y, -1.0, distance)
    heights, times = [], []
    for tp, vp in zip(tmax, vmax):
        after = np.flatnonzero(tmin > tp)
        if after.size:
            heights.append(vp - vmin[after[0]])
            times.append(tp)
    n = len(heights)
    heights = np.array(heights)
    if n < 3 or np.any(heights <= 0.0):
        warnings.warn(f"log_decrement: {n} cycles in the record (3 needed)", DampingWarning,
                      stacklevel=2)
        return math.nan, math.nan, n
    delta = -np.polyfit(np.arange(n), np.log(heights), 1)[0]
    zeta = delta / math.sqrt(4.0 * math.pi ** 2 + delta ** 2)
    omega = 2.0 * math.pi * (n - 1) / (times[-1] - times[0])
    return float(zeta), float(omega), n


def identify_response(t, q, names=(), skip: float = 0.25, order: int | None = None,
                      weights=None) -> dict:
    """Frequency and damping of each generalized coordinate of a coupled response.

    ``q`` (n_samples, n): the record; the first ``skip`` of it (the start-up, where the
    flow's own transients still ring) is left out. One matrix pencil of all the channels
    (each scaled to unit RMS) gives the system's poles, order 2 n + 2 by default (n
    oscillatory pairs and two real aerodynamic lag poles); each coordinate reports its
    dominant pole, with the logarithmic decrement of that channel beside it, and the
    system its least-damped pole (the flutter-critical one), with its amplitude in each
    coordinate (also each mode row's ``least_damped_amplitude``) and the coordinate it is
    strongest in (``strongest_in``, by the same weights times |q_i|): a coordinate's dominant pole
    may be another one, so the least-damped pole can be the dominant of none. ``weights`` (n,): each
    coordinate's energy weight, sqrt of its generalized mass (default equal), for the
    strength of a pole (its velocity amplitude) in that choice."""
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    q = q[:, None] if q.ndim == 1 else q
    n = q.shape[1]
    start = int(skip * t.size)
    tt, qq = t[start:], q[start:]
    rms = np.sqrt(np.mean((qq - qq.mean(axis=0)) ** 2, axis=0))
    use = rms > 0
    out = {"skip_fraction": skip, "samples": int(tt.size), "modes": [], "least_damped": None,
           "residual": None}
    if tt.size < 8 or not np.any(use):
        return out
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit = matrix_pencil(tt, qq[:, use] / rms[use], order=order or 2 * n + 2)
    out["residual"] = fit.residual
    out["warnings"] = sorted({str(w.message) for w in caught})
    amp = np.zeros((len(fit.poles), n))
    for k, p in enumerate(fit.poles):
        amp[k, use] = p.amplitude * rms[use]
    for i in range(n):
        name = names[i] if i < len(names) else f"q{i + 1}"
        row = {"name": name, "frequency": None, "damping_ratio": None, "amplitude": 0.0}
        osc = [k for k, p in enumerate(fit.poles) if p.frequency > 0]
        if use[i] and osc:
            k = max(osc, key=lambda k: amp[k, i])
            p = fit.poles[k]
            row.update(frequency=p.frequency, damping_ratio=p.damping_ratio,
                       growth_rate=p.growth_rate, amplitude=float(amp[k, i]), cycles=p.cycles)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                z, w, peaks = log_decrement(tt, qq[:, i])
            row.update(log_decrement_damping_ratio=None if math.isnan(z) else z,
                       log_decrement_frequency=None if math.isnan(w) else w,
                       log_decrement_cycles=peaks)
        out["modes"].append(row)
    # significance in the coordinates' own units, by velocity amplitude omega |q| times
    # sqrt(M_i) (the kinetic energy's measure), not per channel as fitted:
    # a channel's RMS can be 1e-3 of another's, and its noise poles (AGARD 445.6 at M 0.96:
    # amplitude 5e-6 of the flutter branch's, at twice the highest mode's frequency) are
    # not the system's least-damped mode
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    p = fit.least_damped(scale=(rms * w)[use], velocity=True)
    if p is not None:
        # where it shows: each coordinate's amplitude of it (a coordinate's panel reports its
        # dominant pole, which may be another), the strongest by sqrt(M_i) |q_i|
        k = next(k for k, pole in enumerate(fit.poles) if pole is p)
        i = int(np.argmax(amp[k] * w))
        out["least_damped"] = {"frequency": p.frequency, "damping_ratio": p.damping_ratio,
                               "growth_rate": p.growth_rate, "cycles": p.cycles,
                               "amplitude": [float(a) for a in amp[k]],
                               "strongest_in": names[i] if i < len(names) else f"q{i + 1}"}
        for row, a in zip(out["modes"], amp[k]):
            row["least_damped_amplitude"] = float(a)
    out["poles"] = [{"frequency": p.frequency, "damping_ratio": p.damping_ratio,
                     "amplitude": [float(a) for a in amp[k]]} for k, p in enumerate(fit.poles)]
    return out

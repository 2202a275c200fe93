"""Forced-motion runs: prescribed pitch, plunge or mode shape q = A sin(k tau).

The flow starts from the current (usually steady) state and is marched for
``cycles`` periods; the first harmonics of the last cycle are returned as
complex amplitudes per unit motion amplitude (magnitude and phase, lead +),
so that Re(X e^{i k tau}) is the response to q = Re(e^{i k tau}) up to the
phase of the sine: the motion itself is projected the same way, and X is the
ratio of the two projections.

The motion, the sectional loads of every step and the Fourier sums of Cp over the
last cycle are kernels driven by the device clock and step counter (step hooks of
the solver), so a step is one replayed graph; the host reads the flow only at
checks (finite?) every ``check_every`` steps and once at the end.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import warp as wp

from .analysis.theory import first_harmonic
from .kernels import loads as KL
from .kernels import motion as KM
from .case import QUADRATIC_MIN_SUBITERATIONS
from .solver import NonFiniteFlowError, TimeStep

__all__ = ["ForcedResponse", "run_forced_motion", "subiteration_warning"]


@dataclass
class ForcedResponse:
    reduced_frequency: float
    motion: str
    amplitude: float
    tau: np.ndarray          # (n,) time of each record
    q: np.ndarray            # (n,) motion
    cl: np.ndarray           # (n, ny) sectional lift
    cm: np.ndarray           # (n, ny) sectional moment
    cl_harmonic: np.ndarray  # (ny,) complex cl per unit q (per radian of pitch, per chord of plunge)
    cm_harmonic: np.ndarray  # (ny,)
    cp_harmonic: np.ndarray  # (2, nx, ny) complex Cp upper, lower per unit q
    time_step: TimeStep | None = None
    steps_per_cycle: int = 0
    subiterations: float = 0.0   # mean sub-iterations a step over the last cycle
    convergence: float = 0.0     # median last correction / change over the step, last cycle

    def magnitude_phase(self, x):
        return np.abs(x), np.degrees(np.angle(x))


# What an unconverged step costs in accuracy, measured on the 2-D flat plate of
# cases/validation/plate_pitch_m01.toml (M 0.1, k 0.5, 40 points on the chord; section 6
# of scripts/validate_flow.py writes these tables into docs/validation/flow.md).
# Dual time, 64 steps a cycle, fixed sub-iteration counts against sub-iterations converged
# from the same first guess: the median ratio of the last correction to the step's change of
# phi over the last cycle, the error of |cl| (fraction) and of its phase (deg), rows of
# increasing ratio. The quadratic guess's table stops at 6 sub-iterations (ratio 2e-3):
# with 1 to 5 (ratio 0.19 to 0.25) its response grew without bound.
SUBITERATION_ERRORS = {
    "quadratic": ((5.9e-6, 4.5e-5, 0.003), (3.1e-5, 1.0e-4, 0.006), (1.4e-4, 2.5e-4, 0.014),
                  (8.4e-4, 5.3e-4, 0.020), (9.4e-4, 7.0e-4, 0.029), (2.0e-3, 8.4e-4, 0.036)),
    "linear": ((6.0e-5, 5.4e-4, -0.03), (3.1e-4, 1.1e-3, -0.06), (1.5e-3, 2.8e-3, -0.15),
               (8.5e-3, 5.3e-3, -0.34), (9.6e-3, 7.0e-3, -0.45), (2.0e-2, 8.4e-3, -0.52),
               (5.3e-2, -0.012, -1.5), (7.5e-2, 0.018, -3.3), (8.7e-2, -0.098, -24.2),
               (9.1e-2, -0.67, -64.0), (9.7e-2, -0.89, -58.0)),
    "old level": ((6.1e-4, -0.0050, -0.33), (3.2e-3, -0.0104, -0.67), (1.5e-2, -0.026, -1.6),
                  (9.0e-2, -0.059, -2.8), (0.10, -0.076, -3.5), (0.20, -0.090, -4.0),
                  (0.51, -0.15, -4.8), (0.67, -0.37, -10.7), (0.71, -0.72, -17.1),
                  (0.95, -0.90, -15.3), (1.0, -0.97, -18.6)),
}
# The non-iterated AF step against Theodorsen: steps a cycle, |cl| error, phase error.
AF_ERRORS = ((64, -0.253, -12.8), (128, -0.131, -6.2), (256, -0.096, -4.3),
             (512, -0.054, -3.3), (1024, -0.017, -1.7), (2048, 0.001, -0.5))
AF_STEPS_PER_CYCLE = 1024  # fewer draw a warning


def _interpolate(table, x, log: bool = True):
    t = np.array(table, dtype=float)
    f = np.log if log else (lambda v: v)
    x = min(max(x, t[0, 0]), t[-1, 0])
    return float(np.interp(f(x), f(t[:, 0]), t[:, 1])), float(np.interp(f(x), f(t[:, 0]), t[:, 2]))


def subiteration_warning(ratio: float, time_step: TimeStep, subiterations: float,
                         steps_per_cycle: int) -> str | None:
    """A warning when a step is left unconverged (dual time: the last correction above
    the automatic rule's tolerance; AF: fewer than AF_STEPS_PER_CYCLE steps a cycle),
    naming the error that left on the flat plate; None when converged."""
    if time_step.scheme == "af":
        if steps_per_cycle >= AF_STEPS_PER_CYCLE:
            return None
        mag, ph = _interpolate(AF_ERRORS, steps_per_cycle)
        return (f"time.scheme = 'af' with {steps_per_cycle} steps a cycle: the non-iterated step "
                f"left the unsteady lift of the 2-D flat plate (k 0.5) {abs(100 * mag):.0f} % low "
                f"and {abs(ph):.1f} deg late at this step count; take {AF_STEPS_PER_CYCLE} or more "
                "steps a cycle, or use time.scheme = 'dual'")
    if not ratio > time_step.tolerance:
        return None
    guess = time_step.first_guess
    why = (f"{subiterations:.0f} sub-iterations a step" if not time_step.automatic else
           f"the cap of {time_step.max_subiterations} sub-iterations")
    head = (f"with {why} the last correction is still {100 * ratio:.3g} % of the change of phi "
            f"over a step (the automatic rule stops below {100 * time_step.tolerance:g} %); ")
    advice = ("Leave time.subiterations at 0 (automatic) or raise time.max_subiterations")
    table = SUBITERATION_ERRORS[guess]
    if guess == "quadratic" and 0 < time_step.subiterations < QUADRATIC_MIN_SUBITERATIONS:
        return (head + f"on the 2-D flat plate the quadratic first guess's response grew without "
                f"bound with 1 to {QUADRATIC_MIN_SUBITERATIONS - 1} sub-iterations a step. "
                + advice)
    if ratio > table[-1][0]:
        measured = (f"the largest measured ratio ({100 * table[-1][0]:.2g} %) left the unsteady "
                    f"lift {_lift_error(table[-1][1], table[-1][2])}")
        beyond = ("; with the quadratic guess the plate's responses at ratios of 0.19 to 0.25 "
                  "grew without bound" if guess == "quadratic" else "")
        return (head + f"on the 2-D flat plate, with the {guess} first guess, {measured}; this "
                f"ratio lies beyond what was measured{beyond}. " + advice)
    mag, ph = _interpolate(table, ratio)
    return (head + f"on the 2-D flat plate, with the {guess} first guess, such a ratio leaves "
            f"the unsteady lift about {_lift_error(mag, ph)}. " + advice)


def _lift_error(mag: float, phase: float) -> str:
    """'1.2 % low and 0.8 deg late' from a fractional |cl| error and a phase error (deg)."""
    return (f"{abs(100 * mag):.2g} % {'low' if mag < 0 else 'high'} and "
            f"{abs(phase):.2g} deg {'late' if phase < 0 else 'early'}")


def run_forced_motion(solver, motion: str, amplitude: float, reduced_frequency: float,
                      cycles: int = 3, steps_per_cycle: int = 64, subiterations: int = 0,
                      pitch_axis: float = 0.25, mode_shape=None, moment_axis: float = 0.25,
                      progress=None, scheme: str = "dual", tolerance: float = TimeStep.tolerance,
                      max_subiterations: int = TimeStep.max_subiterations,
                      check_every: int | None = None,
                      first_guess: str = TimeStep.first_guess) -> ForcedResponse:
    """March ``cycles`` periods of q = amplitude sin(k tau) and analyse the last one.

    ``motion``: "pitch" (amplitude in radians, nose up, about x = pitch_axis),
    "plunge" (chords, up +) or "mode" (``mode_shape`` = (h, dh/dx) arrays on the
    cut). The time step (``scheme``, ``subiterations`` with 0 = automatic,
    ``tolerance``, ``max_subiterations``, ``first_guess``) is
    :class:`aerowarp.solver.TimeStep`'s.
    ``progress(step, total)`` is called after every step. Raises
    :class:`aerowarp.solver.NonFiniteFlowError` (its ``state`` the last finite one) if
    the flow goes non-finite, found within ``check_every`` steps.
    """
    k = float(reduced_frequency)
    if not k > 0:
        raise ValueError("reduced_frequency must be > 0")
    if steps_per_cycle < 4 or cycles < 1:
        raise ValueError("steps_per_cycle must be >= 4 and cycles >= 1")
    if motion == "mode":
        if mode_shape is None:
            raise ValueError("motion 'mode' needs mode_shape = (h, dh/dx)")
        h, hx = (np.asarray(a, float)[None] if np.ndim(a) == 2 else np.asarray(a, float)
                 for a in mode_shape)
    else:
        h, hx = solver.rigid_shapes(motion, pitch_axis)
    solver.set_motion_shapes(h, hx)
    dt = 2.0 * math.pi / k / steps_per_cycle
    ts = solver.set_time_step(dt, scheme, subiterations, tolerance, max_subiterations,
                              first_guess)
    n = cycles * steps_per_cycle
    ny = solver.shape[1]
    dev = solver.device
    history = wp.zeros((n, ny, 2), dtype=wp.float64, device=dev)
    acc = wp.zeros((4,) + solver.shape[:2], dtype=wp.float64, device=dev)
    tau0, step0 = solver.tau, solver.steps_taken
    s, g = solver.state, solver.tsp_grid
    amp = float(amplitude)
    weight = 2.0 / steps_per_cycle

    def motion_now():
        wp.launch(KM.harmonic_motion_kernel, dim=1, inputs=[s.clock, amp, k, tau0, s.q, s.q_dot],
                  device=dev)

    def record():
        solver.launch_surface_cp()
        wp.launch(KL.section_loads_step_kernel, dim=ny, inputs=[
            solver.cp_up, solver.cp_lo, g, solver.x_le, float(moment_axis), s.counters, step0,
            history], device=dev)
        wp.launch(KL.harmonic_accumulate_kernel, dim=solver.shape[:2], inputs=[
            solver.cp_up, solver.cp_lo, s.clock, s.counters, step0 + n - steps_per_cycle, k,
            weight, acc], device=dev)

    solver.set_step_hooks(pre=[motion_now], post=[record])
    check = check_every or max(1, min(16, steps_per_cycle // 4))
    good, good_step = solver.save_state(), 0
    try:
        for step in range(1, n + 1):
            solver.step()
            if step % check == 0 or step == n:
                if not solver.is_finite():
                    exc = NonFiniteFlowError(
                        f"forced {motion} (k = {k:g}, {steps_per_cycle} steps a cycle) went "
                        f"non-finite between steps {good_step} and {step} (tau {tau0 + good_step * dt:.4g}"
                        f" to {tau0 + step * dt:.4g}); hint: more steps a cycle "
                        "(time.steps_per_cycle) or sub-iterations (time.subiterations = 0: "
                        "automatic)")
                    exc.state, exc.step = good, good_step
                    raise exc
                good.assign(solver.state)
                good_step = step
            if progress is not None:
                progress(step, n)
    finally:
        solver.set_step_hooks()
    used = solver.subiterations_used(steps_per_cycle)
    subs, ratio = float(np.mean(used[:, 0])), float(np.median(used[:, 1]))
    msg = subiteration_warning(ratio, ts, subs, steps_per_cycle)
    if msg:
        warnings.warn(msg, stacklevel=2)
    loads = history.numpy()
    taus = tau0 + dt * np.arange(1, n + 1)
    q = amp * np.sin(k * (taus - tau0))
    last = slice(n - steps_per_cycle, n)
    qh = first_harmonic(taus[last], q[last], k)
    clh = np.array([first_harmonic(taus[last], loads[last, j, 0], k) for j in range(ny)]) / qh
    cmh = np.array([first_harmonic(taus[last], loads[last, j, 1], k) for j in range(ny)]) / qh
    a = acc.numpy()
    cph = np.stack([a[0] + 1j * a[1], a[2] + 1j * a[3]]) / qh
    return ForcedResponse(k, motion, amplitude, taus, q, loads[:, :, 0], loads[:, :, 1],
                          clh, cmh, cph, ts, steps_per_cycle, subs, ratio)

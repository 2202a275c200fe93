"""A whole run of a case: the steady march, then the case's prescribed motion.

``run_case`` dispatches stage by stage (steady -> forced); each stage returns a
record of what it computed, labelled by the state it holds (the steady solution,
the first harmonic of the last cycle), and :mod:`aerowarp.outputs` writes them. If
the flow goes non-finite the run stops at the next check with a message naming
where, and ``last_good_state.npz`` holds the last finite state beside whatever was
already written.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import loads as L
from . import outputs
from .forced import ForcedResponse, run_forced_motion
from .grid import build_grid
from .solver import FlowSolver, NonFiniteFlowError, SteadyResult

__all__ = ["RunError", "run_case", "steps_per_cycle", "DEFAULT_STEPS_PER_CYCLE"]

DEFAULT_STEPS_PER_CYCLE = 64


class RunError(RuntimeError):
    """A run that could not finish (non-finite flow); the message says where and why."""


@dataclass
class SteadyStage:
    """The steady solution: the march's record and the surface loads it gives."""
    result: SteadyResult
    cp_upper: np.ndarray
    cp_lower: np.ndarray
    cl: np.ndarray
    cm: np.ndarray
    CL: float | None
    CM: float | None
    phi: np.ndarray
    body: object | None = None       # aerowarp.body.BodySurface of the steady flow


def steps_per_cycle(case) -> int:
    """Steps a cycle of the case's motion: time.steps_per_cycle, else from time.dt
    (rounded; at least 16), else the default."""
    tm, m = case.time, case.motion
    if tm.steps_per_cycle is not None:
        return tm.steps_per_cycle
    if tm.dt is not None:
        return max(16, int(round(2 * math.pi / (m.reduced_frequency * tm.dt))))
    return DEFAULT_STEPS_PER_CYCLE


def _progress_bar(total, desc, enabled):
    if not enabled:
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="it", leave=False, dynamic_ncols=True)


def _stop(case, out, exc, state, where) -> RunError:
    """The run's error for a non-finite flow; the last finite state written."""
    path = out / "last_good_state.npz"
    if state is not None:
        outputs.write_state(path, state, where)
    return RunError(f"{case.path}: {exc}; last finite state ({where}) in {path}")


def run_steady(case, solver, out, progress) -> SteadyStage:
    bar = _progress_bar(case.time.steady_steps, "steady", progress)
    good = {"state": None, "it": 0}

    def on_check(it, r):
        if bar is not None:
            bar.n = it
            bar.set_postfix(residual=f"{r:.2e}")
            bar.refresh()
        if math.isfinite(r) and r < 1e300:
            if good["state"] is None:
                good["state"] = solver.save_state()
            else:
                good["state"].assign(solver.state)
            good["it"] = it

    try:
        result = solver.steady(progress=on_check, check_every=50)
    except NonFiniteFlowError as exc:
        raise _stop(case, out, f"{exc}. Hint: lower grid.max_stretch or refine the grid near "
                    "the wing", good["state"], f"iteration {good['it']}") from None
    finally:
        if bar is not None:
            bar.close()
    axis = case.motion.pitch_axis
    cpu, cpl = solver.surface_cp()
    cl, cm = L.section_loads(solver.grid, cpu, cpl, axis)
    CL, CM = (None, None) if case.body_alone else L.total_loads(solver.grid, cl, cm)
    body = solver.body_surface() if case.body is not None else None
    return SteadyStage(result, cpu, cpl, cl, cm, CL, CM, solver.phi.numpy().copy(), body)


def run_forced(case, solver, out, progress) -> ForcedResponse:
    m, tm = case.motion, case.time
    if m.kind == "mode":
        raise RunError(f"{case.path}: motion.kind = 'mode' needs the coupling issue's mode "
                       "shapes on the cut; use 'pitch' or 'plunge' for now")
    amplitude = math.radians(m.amplitude) if m.kind == "pitch" else m.amplitude
    spc = steps_per_cycle(case)
    bar = _progress_bar(m.cycles * spc, f"{m.kind} k={m.reduced_frequency:g}", progress)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            forced = run_forced_motion(
                solver, m.kind, amplitude, m.reduced_frequency, cycles=m.cycles,
                steps_per_cycle=spc, subiterations=tm.subiterations, pitch_axis=m.pitch_axis,
                moment_axis=m.pitch_axis, scheme=tm.scheme, tolerance=tm.subiteration_tolerance,
                max_subiterations=tm.max_subiterations,
                progress=(lambda s, n: bar.update(1)) if bar is not None else None)
    except NonFiniteFlowError as exc:
        raise _stop(case, out, exc, exc.state, f"step {exc.step} of the motion") from None
    finally:
        if bar is not None:
            bar.close()
    for w in caught:
        warnings.warn(f"{case.path}: {w.message}", stacklevel=2)
    return forced


def run_case(case, out_dir, device=None, progress: bool = True) -> dict:
    """Run ``case`` (steady, then its motion) and write every result into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.time()
    grid = build_grid(case)
    solver = FlowSolver(case, grid, device=device)
    steady = run_steady(case, solver, out, progress)
    forced = run_forced(case, solver, out, progress) if case.motion.kind != "none" else None
    summary = outputs.summary(case, solver, steady, forced)
    summary["wall_seconds"] = time.time() - t_start
    outputs.write_run(out, case, solver, steady, forced, summary)
    return summary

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


class RunInterrupted(RunError):
    """A run stopped by SIGINT or SIGTERM (its checkpoint written, when it keeps files)."""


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


def _mode_shape(case, grid, mode: int):
    """(h / c, dh/dx) of mode ``mode`` (1-based) of the case's modal model on the cut."""
    from .aeroelastic import mode_shapes_on_grid
    from .structure.from_case import model_length_per_chord, modal_model_from_case
    if case.structure.source not in ("file", "nastran", "plate"):
        raise RunError(f"{case.path}: motion.kind = 'mode' needs a modal model "
                       "([structure] source = 'file', 'nastran' or 'plate')")
    model = modal_model_from_case(case)
    if mode > model.n_modes:
        raise RunError(f"{case.path}: motion.mode = {mode}: the model has {model.n_modes} "
                       "modes (structure.n_modes)")
    h, hx = mode_shapes_on_grid(model, grid, model_length_per_chord(case))
    return h[mode - 1], hx[mode - 1]


def _vtk_writer(case, out, grid, resume_until=None):
    if not case.output.vtk:
        return None
    from .vtk import VTKWriter
    return VTKWriter(out, case, grid, resume_until)


def _vtk_every(case, vtk, snap):
    """A step callback that writes a VTK snapshot every output.vtk_every steps."""
    every = case.output.vtk_every
    if vtk is None or not every:
        return lambda step: None
    return lambda step: snap() if step % every == 0 else None


def run_forced(case, solver, out, progress, vtk=None) -> ForcedResponse:
    m, tm = case.motion, case.time
    shape = None
    if m.kind == "mode":     # the case's own mode, motion.amplitude its generalized coordinate
        shape = _mode_shape(case, solver.grid, m.mode)
    amplitude = math.radians(m.amplitude) if m.kind == "pitch" else m.amplitude
    spc = steps_per_cycle(case)
    bar = _progress_bar(m.cycles * spc, f"{m.kind} k={m.reduced_frequency:g}", progress)
    snap = _vtk_every(case, vtk, lambda: vtk.snapshot(solver, solver.tau, unsteady=True))
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            forced = run_forced_motion(
                solver, m.kind, amplitude, m.reduced_frequency, cycles=m.cycles,
                steps_per_cycle=spc, subiterations=tm.subiterations, pitch_axis=m.pitch_axis,
                mode_shape=shape,
                moment_axis=m.pitch_axis, scheme=tm.scheme, tolerance=tm.subiteration_tolerance,
                max_subiterations=tm.max_subiterations, first_guess=tm.first_guess,
                progress=lambda s, n: (bar.update(1) if bar is not None else None,
                                       snap(s)))
    except NonFiniteFlowError as exc:
        raise _stop(case, out, exc, exc.state, f"step {exc.step} of the motion") from None
    finally:
        if bar is not None:
            bar.close()
    for w in caught:
        warnings.warn(f"{case.path}: {w.message}", stacklevel=2)
    if vtk is not None and not (case.output.vtk_every and
                                (m.cycles * spc) % case.output.vtk_every == 0):
        vtk.snapshot(solver, solver.tau, unsteady=True)   # the last step, if not written yet
    return forced


class _Signals:
    """SIGINT/SIGTERM set a flag (the march checkpoints and stops at the end of the step, or
    of the chunk of at most CHUNK steps with the structure on the device)."""

    def __init__(self):
        self.caught = None

    def __enter__(self):
        import signal
        self._old = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handle)
            except ValueError:   # not the main thread (a Dask worker): no handlers
                pass
        return self

    def _handle(self, signum, frame):
        import signal
        self.caught = signal.Signals(signum).name

    def __exit__(self, *exc):
        import signal
        for sig, h in self._old.items():
            signal.signal(sig, h)
        return False


CHECKPOINT = "checkpoint.npz"


def write_checkpoint(out, ae, history, total_steps: int, case=None) -> Path:
    """The state of a coupled run and its history, atomically (aerowarp.io), with the case
    file's path and text (a restart refuses a case that changed)."""
    from .io import write_npz
    arrays = {**ae.get_state(), **{f"history_{k}": v for k, v in history.arrays().items()},
              "total_steps": np.int64(total_steps), "dt": np.float64(ae.dt)}
    if case is not None:
        p = Path(case.path)
        arrays["case_path"] = np.array(str(p.resolve()) if p.exists() else case.path)
        arrays["case_text"] = np.array(p.read_text() if p.exists() else "")
    return write_npz(Path(out) / CHECKPOINT, **arrays)


def read_checkpoint(path) -> dict:
    path = Path(path)
    if path.is_dir():
        path = path / CHECKPOINT
    if not path.exists():
        raise RunError(f"{path}: no checkpoint here (an aeroelastic run writes {CHECKPOINT} "
                       "every output.checkpoint_every steps)")
    with np.load(path) as d:
        return {k: d[k] for k in d.files}


def restart_case(directory):
    """The case of the checkpoint in ``directory``, read from its file (which must not have
    changed since), and the checkpoint's arrays."""
    from .case import load_case
    ck = read_checkpoint(directory)
    path = Path(str(ck.get("case_path", "")))
    if not path.exists():
        raise RunError(f"{directory}: the checkpoint's case file {str(path)!r} is not there")
    if path.read_text() != str(ck["case_text"]):
        raise RunError(f"{path}: the case file changed since the checkpoint in {directory} "
                       "was written; a restart continues the same case")
    return load_case(path), ck


def run_aeroelastic(case, solver, out, progress, restart=None, free=None, stop_after=None,
                    vtk=None):
    """The coupled response from the solver's (steady) state, or from ``restart`` (a
    checkpoint's arrays), checkpointed into ``out`` (None: no files); returns (AeroelasticSolver, CaseStructure, FreeStream,
    AeroelasticHistory, identification). ``stop_after``: end after that many steps of this
    call, with a checkpoint (tests of the restart)."""
    from .aeroelastic import AeroelasticHistory, from_case
    from .analysis.damping import identify_response
    ae, cs, free = from_case(case, solver, free)
    total = ae.default_steps
    if restart is not None:
        if abs(float(restart["dt"]) - ae.dt) > 1e-15 * ae.dt:
            raise RunError(f"{case.path}: the checkpoint's dt {float(restart['dt'])!r} is not "
                           f"this case's {ae.dt!r}: restart with the case it was written by")
        total = int(restart["total_steps"])
        ae.set_state(restart)
        history = AeroelasticHistory.from_arrays(
            {k[8:]: v for k, v in restart.items() if k.startswith("history_")}, total)
    else:
        history = AeroelasticHistory.empty(total, ae.n)
        ae.record(history)
    done = history.rows - 1
    todo = total - done if stop_after is None else min(stop_after, total - done)
    bar = _progress_bar(total, "aeroelastic", progress)
    if bar is not None:
        bar.update(done)
    every = case.output.checkpoint_every
    h_shapes = None if vtk is None else solver.shape_h.numpy()[:ae.n]

    def snapshot():
        vtk.snapshot(solver, ae.integrator.time, unsteady=True,
                     deflection=np.tensordot(ae.integrator.q, h_shapes, axes=1))
    snap = _vtk_every(case, vtk, snapshot)
    step0 = done
    if vtk is not None and restart is None:
        snapshot()        # the start: the structure at q0 and the flow it starts from

    def checkpoint(h):
        _fill_subiterations(solver, h)
        if out is not None:        # None: a sweep's response, its record returned instead
            write_checkpoint(out, ae, h, total, case)
            # the readable history too, so that a crash leaves it up to this step
            outputs.write_history(Path(out) / "history.csv", h, ae.equations.time_scale,
                                  ae.equations.names)

    try:
        with _Signals() as sig:
            try:
                ae.march(todo, history,
                         progress=lambda k: (bar.update(1) if bar else None, snap(step0 + k)),
                         checkpoint=checkpoint, checkpoint_every=every,
                         stop=lambda: sig.caught is not None,
                         sync_every=case.output.vtk_every if vtk is not None else 0)
            except NonFiniteFlowError as exc:
                checkpoint(history)
                raise RunError(f"{case.path}: {exc}; the history up to step {history.rows - 1} "
                               f"and the last checkpoint are in {out}") from None
            if sig.caught is not None:
                checkpoint(history)
                where = ("" if out is None else    # a sweep's response keeps no files
                         f"; checkpoint in {Path(out) / CHECKPOINT}: continue with "
                         f"`aerowarp run --restart {out}`")
                raise RunInterrupted(f"{case.path}: stopped by {sig.caught} after step "
                                     f"{history.rows - 1} of {total}{where}")
    finally:
        if bar is not None:
            bar.close()
    _fill_subiterations(solver, history)
    if every or stop_after is not None:
        checkpoint(history)
    # the last state, when the run is over (a march stopped to be continued by a restart
    # leaves its series to the restart, which takes it up from the checkpoint)
    over = history.rows - 1 >= total or ae.stopped
    if vtk is not None and over and not (case.output.vtk_every and
                                         (history.rows - 1) % case.output.vtk_every == 0):
        snapshot()
    h = history.trimmed()
    # the flutter sweep's weighting (flutter._identify): sqrt of a modal model's generalized
    # masses, so a run names the least-damped pole the sweep would take
    gm = getattr(cs.model, "generalized_masses", None)
    weights = (np.sqrt(np.asarray(gm, float)) if gm is not None
               and len(gm) == h.q.shape[1] else None)
    ident = identify_response(h.tau, h.q, names=cs.equations.names, weights=weights)
    return ae, cs, free, history, ident


def _fill_subiterations(solver, history) -> None:
    """Sub-iterations of the steps not yet filled in (from the solver's log of the last
    4096 steps; called at every checkpoint and at the end)."""
    n = history.rows - 1
    if n <= history.filled:
        return
    k = min(n - history.filled, 4096)
    used = solver.subiterations_used(k)
    history.subiterations[n - k + 1:n + 1] = used[:, 0]
    history.filled = n


def output_bytes(case, grid) -> int:
    """About what a run writes at its largest (bytes): the final state and the steady
    surface fields (eight fields of the grid), a checkpoint and its temporary copy (eight
    more), the VTK snapshots (three fields each), with half again for the small files."""
    fields = 16
    if case.output.vtk:
        from .case import is_aeroelastic
        steps = case.time.steps if is_aeroelastic(case) else \
            case.motion.cycles * steps_per_cycle(case) if case.motion.kind != "none" else 0
        every = case.output.vtk_every
        fields += 3 * (2 + (steps // every if every and steps else 0))
    return int(1.5 * fields * 8 * grid.size)


def check_output_dir(out: Path, need: int, where: str) -> None:
    """Refuse, before any work, an output folder that cannot be made or written, or whose
    disk lacks the room the run needs (one RunError naming the folder and what to do)."""
    import shutil
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".aerowarp_write_test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise RunError(f"{where}: output folder {out}: cannot be written "
                       f"({exc.strerror or exc}); give another with --out (or "
                       "output.directory)") from None
    from .io import remove_stale_temporaries
    remove_stale_temporaries(out)     # a killed run's half-written files (never read)
    free = shutil.disk_usage(out).free
    if free < need:
        raise RunError(f"{where}: output folder {out}: {free / 1e6:.1f} MB free on its disk, "
                       f"and the run writes about {need / 1e6:.1f} MB (the final state, "
                       "checkpoints, VTK snapshots); free some room or give another folder "
                       "with --out")


def run_case(case, out_dir, device=None, progress: bool = True, restart: str | None = None,
             stop_after: int | None = None) -> dict:
    """Run ``case`` (steady, then its motion or its coupled response) and write every result
    into ``out_dir``. ``restart``: a checkpoint file to continue from (aeroelastic)."""
    from .case import is_aeroelastic
    out = Path(out_dir)
    t_start = time.time()
    grid = build_grid(case)
    check_output_dir(out, output_bytes(case, grid), case.path)
    solver = FlowSolver(case, grid, device=device)
    aeroelastic = is_aeroelastic(case)
    if restart is not None:
        if not aeroelastic:
            raise RunError(f"{case.path}: --restart continues an aeroelastic run; this case is not one")
        old = out / "summary.json"
        import json
        summary = json.loads(old.read_text()) if old.exists() else {}
        ck = restart if isinstance(restart, dict) else read_checkpoint(restart)
        ae, cs, free, history, ident = run_aeroelastic(
            case, solver, out, progress, restart=ck, stop_after=stop_after,
            vtk=_vtk_writer(case, out, grid, resume_until=float(ck["structure_time"])))
    else:
        if aeroelastic and case.structure.start == "held":
            from .aeroelastic import hold_initial_shape
            hold_initial_shape(case, solver)
        steady = run_steady(case, solver, out, progress)
        vtk = _vtk_writer(case, out, grid)
        if vtk is not None and not aeroelastic:   # a coupled run's series starts at its start
            vtk.snapshot(solver, 0.0)
        forced = run_forced(case, solver, out, progress, vtk) if case.motion.kind != "none" \
            else None
        summary = outputs.summary(case, solver, steady, forced)
        summary["wall_seconds"] = time.time() - t_start
        outputs.write_run(out, case, solver, steady, forced, summary)
        if not aeroelastic:
            return summary
        ae, cs, free, history, ident = run_aeroelastic(case, solver, out, progress,
                                                       stop_after=stop_after, vtk=vtk)
    summary["aeroelastic"] = outputs.aeroelastic_summary(case, ae, cs, free, history, ident)
    # a restart adds this run's time to the earlier runs'; a fresh run's steady-stage
    # summary held a partial time of this same run, which is not added again
    earlier = summary.get("wall_seconds", 0.0) if restart is not None else 0.0
    summary["wall_seconds"] = earlier + time.time() - t_start
    outputs.write_aeroelastic(out, case, ae, cs, history, summary)
    return summary

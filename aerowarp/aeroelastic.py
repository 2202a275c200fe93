"""The coupled aeroelastic stepper: the flow and the structural equations marched together.

Every time step (the paper's procedure, DESIGN.md section 3), in tau = t U / c:

1. predict q, q' at n+1 from the linear-acceleration state (``coupling = "predictor"``,
   the default; ``"lagged"`` keeps q^n, q'^n, the paper's literal order, whose
   boundary conditions lag a step);
2. write them to the device (2 n numbers) and take the flow step: the tangency from
   the modal slope and velocity, phi_z = sum q_i dh_i/dx + q_i' h_i, the dual-time
   sub-iterations, then the reduction kernels of the generalized forces
   Q_i = sum (h_i/c) Delta Cp dA/c^2 and of CL, CM (one replayed graph);
3. read Q, CL, CM back (n + 2 numbers) and correct the structure with P Q.

With ``structure_on_device`` (the default for these two couplings) steps 1 and 3 are
small matrix products in the flow step's own hooks (aerowarp.kernels.modal), so a
whole coupled step is one replayed graph; the host looks in every CHUNK steps.

``coupling = "strong"`` repeats 2-3 inside the step: after each cycle of the pseudo-time
sequence the forces are read, the structure re-solved for them and the tangency
updated, until both the flow's correction and the change of q are below tolerance;
the step is then implicit in both fields. The structural equations are those of
:class:`aerowarp.structure.equations.StructuralEquations` (NumPy); the modal shapes come
onto the wing points of the cut by the surface spline, the body rigid.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import warp as wp

from . import loads as L
from .flow import FreeStream
from .kernels import modal as KM
from .solver import NonFiniteFlowError
from .structure.from_case import structure_from_case
from .structure.integrator import LinearAcceleration
from .structure.spline import interpolate_modes
from .units import density_to_si, length_to_si

__all__ = ["AeroelasticSolver", "AeroelasticHistory", "COUPLINGS", "mode_shapes_on_grid",
           "MIN_STEPS_PER_PERIOD", "StepTooCoarseWarning", "FarFieldTooCoarseWarning",
           "MIN_CELLS_PER_WAVELENGTH", "far_field_advice", "pressure_wavelength",
           "speed_index_reference", "free_stream", "from_case",
           "DEFAULT_STEPS_PER_PERIOD", "AUTO_PERIODS", "STARTS", "hold_initial_shape"]

DEFAULT_STEPS_PER_PERIOD = 64   # of the highest in-vacuo mode, when time.dt is not given
AUTO_PERIODS = 8                # of the lowest in-vacuo mode, when time.steps = 0

COUPLINGS = ("predictor", "lagged", "strong")
STARTS = ("held", "impulsive")
MIN_STEPS_PER_PERIOD = 40   # per period of the highest retained mode; fewer draw a warning
# A response whose surface slope passes this (radians) has left small-perturbation
# theory: the march stops there (a diverging response, flutter or divergence).
MAX_SLOPE = 0.5
# Steps the device takes between two looks from the host (the records copied back, the
# divergence and finite-force checks) when the structure steps on the device.
CHUNK = 32


class StepTooCoarseWarning(UserWarning):
    """A time step that resolves the highest retained mode with few steps a period."""


def pressure_wavelength(omega: float, A: float) -> float:
    """Wavelength (reference chords) of the vertically running pressure waves of a motion
    at omega (rad per tau): 2 pi / (sqrt(A) omega), A the TSP's phi_tt coefficient (M^2
    with every coefficient set here)."""
    return 2.0 * math.pi / (math.sqrt(A) * omega)


class FarFieldTooCoarseWarning(UserWarning):
    """Far-field cells too wide for the pressure waves of the highest retained mode."""


# cells a pressure wavelength of the highest mode needs out to the boundaries: coarser
# cells reflect the waves back to the wing (docs/aeroelastic.md, "Far field")
MIN_CELLS_PER_WAVELENGTH = 8


def far_field_advice(grid, wavelength: float) -> str | None:
    """None, or why ``grid``'s far cells are too wide for pressure waves of ``wavelength``
    chords, with the grid.far_spacing to set."""
    widest = max(float(np.max(np.diff(grid.z))),
                 float(np.max(np.diff(grid.xi)) * np.max(grid.chord)))
    cap = wavelength / MIN_CELLS_PER_WAVELENGTH
    if widest <= cap:
        return None
    return (f"the far-field cells (up to {widest:.3g} chords) are wider than "
            f"1/{MIN_CELLS_PER_WAVELENGTH} of the pressure wavelength ({wavelength:.3g} "
            "chords): the waves reflect from the coarse cells back to the wing and that "
            f"mode's damping comes out too low (it may pass for flutter); set "
            f"grid.far_spacing <= {cap:.3g}")


def mode_shapes_on_grid(model, grid, length_per_chord: float, scale=None):
    """(h / c, dh/dx), each (n_modes, nx, ny), of ``model`` at the wing points of the cut
    (zero elsewhere: the body and the wake do not move). ``length_per_chord``: the model's
    length unit per reference chord; ``scale`` per mode (default 1)."""
    nx, ny = grid.shape[:2]
    on = grid.wing_mask
    X = grid.x
    Y = np.broadcast_to(grid.y[None, :], (nx, ny))
    xy = np.column_stack([X[on], Y[on]]) * length_per_chord
    h, hx, _ = interpolate_modes(model, xy)
    n = model.n_modes
    out_h = np.zeros((n, nx, ny))
    out_hx = np.zeros((n, nx, ny))
    out_h[:, on] = h / length_per_chord
    out_hx[:, on] = hx
    if scale is not None:
        s = np.asarray(scale, dtype=float)[:, None, None]
        out_h, out_hx = out_h * s, out_hx * s
    return out_h, out_hx


@dataclass
class AeroelasticHistory:
    """The record of a coupled run, one row a step (row 0: the initial state)."""
    tau: np.ndarray
    q: np.ndarray          # (rows, n)
    q_dot: np.ndarray      # (rows, n) dq/dtau
    force: np.ndarray      # (rows, n) Q_i = sum (h_i/c) Delta Cp dA / c^2
    CL: np.ndarray
    CM: np.ndarray
    subiterations: np.ndarray
    rows: int = 0
    filled: int = 0        # rows whose sub-iteration counts are filled in

    @classmethod
    def empty(cls, steps: int, n: int) -> "AeroelasticHistory":
        z = lambda *s: np.full(s, np.nan)  # noqa: E731
        return cls(z(steps + 1), z(steps + 1, n), z(steps + 1, n), z(steps + 1, n),
                   z(steps + 1), z(steps + 1), np.zeros(steps + 1), 0)

    FIELDS = ("tau", "q", "q_dot", "force", "CL", "CM", "subiterations")

    def trimmed(self) -> "AeroelasticHistory":
        r = self.rows
        return AeroelasticHistory(*(getattr(self, k)[:r] for k in self.FIELDS), r, self.filled)

    def arrays(self) -> dict:
        return {k: getattr(self, k)[:self.rows] for k in self.FIELDS}

    @classmethod
    def from_arrays(cls, arrays, steps: int) -> "AeroelasticHistory":
        r = int(np.asarray(arrays["tau"]).shape[0])
        n = np.asarray(arrays["q"]).shape[1]
        h = cls.empty(max(steps, r - 1), n)
        for k in cls.FIELDS:
            getattr(h, k)[:r] = arrays[k]
        h.rows, h.filled = r, r - 1
        return h


class AeroelasticSolver:
    """A :class:`aerowarp.solver.FlowSolver` and structural equations, stepped together.

    flow        the flow solver, its state the start (usually the converged steady flow)
    equations   :class:`aerowarp.structure.equations.StructuralEquations` in tau
    shapes      (h/c, dh/dx) on the cut, (n, nx, ny) each (:func:`mode_shapes_on_grid`)
    dt          time step in tau
    q0, q_dot0  initial generalized displacements and velocities (d/dtau)
    coupling    one of COUPLINGS
    force_factor  multiplies the forces (2 on a half-span grid: the left panel's mirror)
    moment_axis   x (chords) of CM
    time_step   keyword arguments of :meth:`FlowSolver.set_time_step` (scheme,
                subiterations, tolerance, max_subiterations)
    structure_on_device  (predictor and lagged couplings) the structure's step as small
                matrix products inside the captured flow step (aerowarp.kernels.modal),
                so that a whole coupled step is one graph and the host looks in every
                CHUNK steps; False: the NumPy integrator between two flow steps (the
                strong coupling always). The two agree to round-off.
    """

    def __init__(self, flow, equations, shapes, dt: float, q0=None, q_dot0=None,
                 coupling: str = "predictor", force_factor: float = 1.0,
                 moment_axis: float = 0.25, time_step=None, coupling_tolerance: float = 1e-6,
                 start: str = "impulsive", structure_on_device: bool = True):
        if coupling not in COUPLINGS:
            raise ValueError(f"coupling must be one of {COUPLINGS}, got {coupling!r}")
        if start not in STARTS:
            raise ValueError(f"start must be one of {STARTS}, got {start!r}")
        self.start_kind = start
        self.moment_axis = float(moment_axis)
        self.flow, self.equations, self.coupling = flow, equations, coupling
        self.coupling_tolerance = float(coupling_tolerance)
        n = self.n = equations.n_modes
        h, hx = (np.asarray(a, dtype=float) for a in shapes)
        if h.shape != (n,) + flow.shape[:2] or hx.shape != h.shape:
            raise ValueError(f"shapes must be two ({n}, {flow.shape[0]}, {flow.shape[1]}) arrays; "
                             f"got {h.shape} and {hx.shape}")
        grid, dev = flow.grid, flow.device
        self.dt = float(dt)
        self.check_time_step()
        self.check_far_field()
        flow.set_motion_shapes(h, hx)
        self._slope_per_q = np.abs(hx).reshape(n, -1).max(axis=1)
        self.stopped = None          # why a march ended early (a diverging response)
        area = L.span_weights(grid).sum()
        on = grid.wing_mask.astype(float)
        load_shapes = np.concatenate([h * force_factor, (on / area)[None],
                                      (on * (moment_axis - grid.x) / area)[None]])
        self._load_shapes = wp.array(load_shapes, dtype=wp.float64, device=dev)
        self._strips = wp.zeros((n + 2, flow.shape[1]), dtype=wp.float64, device=dev)
        self._loads = wp.zeros(n + 2, dtype=wp.float64, device=dev)
        pinned = wp.get_device(dev).is_cuda
        self._loads_host = wp.zeros(n + 2, dtype=wp.float64, device="cpu", pinned=pinned)
        self._motion_host = [wp.zeros(n, dtype=wp.float64, device="cpu", pinned=pinned)
                             for _ in range(2)]
        flow.set_step_hooks(post=[self._launch_loads])
        # the forces of the starting flow (phi_tau = 0 in a rest state) with its own tangency:
        # that of q0 for a flow held there ("held", :func:`hold_initial_shape`), of q = 0 for
        # the undeformed wing's flow ("impulsive")
        q_start = np.zeros(n) if start == "impulsive" or q0 is None else np.asarray(q0, float)
        self._stage(q_start, np.zeros(n))
        flow.update_tangency()
        # the time step first: Cp's phi_tau of the rest state (zero up to round-off) then
        # comes from these weights, not from whatever scheme the solver last ran
        flow.set_time_step(self.dt, **dict(time_step or {}))
        self._launch_loads()
        Q0, CL0, CM0 = self._read_loads()
        self.integrator = LinearAcceleration(equations.mass, equations.damping,
                                             equations.stiffness, self.dt, q0, q_dot0,
                                             equations.force @ Q0, t0=flow.tau)
        self._stage(self.integrator.q, self.integrator.qdot)
        self.start = (Q0, CL0, CM0)
        self.on_device = bool(structure_on_device) and coupling != "strong"
        if self.on_device:
            self._device_structure()

    def _device_structure(self) -> None:
        """The step matrices, the state and a CHUNK-row record on the device; the flow
        step's hooks predict q (pre) and, after the loads, advance and record (post)."""
        n, dev = self.n, self.flow.device
        predict, advance, load = self.integrator.step_matrices(lagged=self.coupling == "lagged")
        per_loads = np.zeros((3 * n, n + 2))
        per_loads[:, :n] = load @ self.equations.force      # Q -> F: CL, CM columns zero
        f64 = wp.float64
        self._predict = wp.array(predict, dtype=f64, device=dev)
        self._advance = wp.array(advance, dtype=f64, device=dev)
        self._per_loads = wp.array(per_loads, dtype=f64, device=dev)
        self._s = wp.zeros(3 * n, dtype=f64, device=dev)
        self._s_new = wp.zeros(3 * n, dtype=f64, device=dev)
        self._row = wp.zeros(1, dtype=wp.int32, device=dev)
        self._rows = (wp.zeros((CHUNK, n), dtype=f64, device=dev),
                      wp.zeros((CHUNK, n), dtype=f64, device=dev),
                      wp.zeros((CHUNK, n + 2), dtype=f64, device=dev))
        pinned = wp.get_device(dev).is_cuda
        self._rows_host = tuple(wp.zeros(a.shape, dtype=f64, device="cpu", pinned=pinned)
                                for a in self._rows)
        self._s_host = wp.zeros(3 * n, dtype=f64, device="cpu", pinned=pinned)
        self._rows_done = 0
        # the state at the chunk's start: a chunk that ends early (a diverged response, a
        # non-finite force) is replayed to its last kept row, so that the state, the
        # checkpoint and the last snapshot are that row's
        self._chunk_start = (self.flow.state.copy(), wp.clone(self._s), wp.clone(self._row))
        self._push_state()
        self.flow.set_step_hooks(pre=[self._launch_predict],
                                 post=[self._launch_loads, self._launch_advance])

    def _push_state(self) -> None:
        """The NumPy integrator's state (q, q', q'') onto the device."""
        integ = self.integrator
        self._s_host.numpy()[:] = np.concatenate([integ.q, integ.qdot, integ.qddot])
        wp.copy(self._s, self._s_host)
        wp.synchronize_device(self.flow.device)

    def _launch_predict(self) -> None:
        st = self.flow.state
        wp.launch(KM.modal_predict_kernel, dim=2 * self.n,
                  inputs=[self._s, self._predict, st.q, st.q_dot], device=self.flow.device)

    def _launch_advance(self) -> None:
        dev, n = self.flow.device, self.n
        wp.launch(KM.modal_advance_kernel, dim=3 * n, inputs=[
            self._s, self._advance, self._per_loads, self._loads, self._s_new], device=dev)
        wp.copy(self._s, self._s_new)
        wp.launch(KM.modal_record_kernel, dim=n + 2, inputs=[
            self._s, self._loads, self._row, *self._rows], device=dev)
        wp.launch(KM.next_row_kernel, dim=1, inputs=[self._row], device=dev)

    # ------------------------------------------------------------ checks
    def steps_per_period(self) -> float:
        """Steps a period of the highest in-vacuo mode."""
        w = self.equations.in_vacuo_frequencies().max()
        return 2.0 * math.pi / (w * self.dt)

    def check_time_step(self) -> None:
        spp = self.steps_per_period()
        if spp < MIN_STEPS_PER_PERIOD:
            warnings.warn(f"dt = {self.dt:.4g} gives {spp:.1f} steps a period of the highest "
                          f"retained mode (fewer than {MIN_STEPS_PER_PERIOD}); its frequency and "
                          "damping will carry the integrator's and the flow's time error: take "
                          f"dt <= {self.dt * spp / MIN_STEPS_PER_PERIOD:.4g}",
                          StepTooCoarseWarning, stacklevel=3)

    def pressure_wavelength(self) -> float:
        """Wavelength (reference chords) of the highest in-vacuo mode's pressure waves."""
        return pressure_wavelength(self.equations.in_vacuo_frequencies().max(),
                                   self.flow.coefficients.A)

    def check_far_field(self) -> None:
        advice = far_field_advice(self.flow.grid, self.pressure_wavelength())
        if advice:
            warnings.warn(f"the highest retained mode: {advice}", FarFieldTooCoarseWarning,
                          stacklevel=3)

    # ------------------------------------------------------------ device traffic
    def _launch_loads(self) -> None:
        self.flow.generalized_forces(self._load_shapes, self._loads, self._strips)

    def _send_loads(self) -> None:
        """Queue the copy of the loads to the host (asynchronous into pinned memory)."""
        wp.copy(self._loads_host, self._loads)

    def _loads_arrived(self):
        # wait for this solver's stream only: the other members of a batch keep running
        if wp.get_device(self.flow.device).is_cuda:
            wp.synchronize_stream(wp.get_stream(self.flow.device))
        v = self._loads_host.numpy().copy()
        return v[:self.n], float(v[self.n]), float(v[self.n + 1])

    def _read_loads(self):
        self._send_loads()
        return self._loads_arrived()

    def _stage(self, q, q_dot) -> None:
        for host, value, dst in zip(self._motion_host, (q, q_dot),
                                    (self.flow.state.q, self.flow.state.q_dot)):
            host.numpy()[:] = value
            wp.copy(dst, host)

    # ------------------------------------------------------------ stepping
    def step(self):
        """One coupled time step; returns (Q, CL, CM) at the new time."""
        self.launch_chunk(1)
        return self.finish_chunk(1)[1]

    def launch_step(self) -> None:
        """The first half of a (predictor or lagged) step, queued on the current stream
        without waiting: the predicted motion to the device, the flow step, the loads to
        the host. :func:`march_together` launches every member of a batch so before
        finishing any."""
        integ = self.integrator
        if self.coupling == "lagged":
            self._stage(integ.q, integ.qdot)
        else:
            self._stage(*integ.predict())
        self.flow.step()
        self._send_loads()

    def finish_step(self):
        """The second half: wait for the loads, correct the structure; (Q, CL, CM)."""
        Q, CL, CM = self._loads_arrived()
        if not np.all(np.isfinite(Q)):
            raise NonFiniteFlowError(f"the generalized forces went non-finite at tau "
                                     f"{self.flow.tau:.6g}")
        self.integrator.correct(self.equations.force @ Q)
        return Q, CL, CM

    def launch_chunk(self, steps: int) -> None:
        """Queue ``steps`` whole coupled steps without waiting: with the structure on the
        device up to CHUNK (each one replayed graph) and the copies of their records and
        of the state to the host; else one step's first half (:meth:`launch_step`; the
        strong coupling's whole step waits for :meth:`finish_chunk`)."""
        if not 0 < steps <= self.chunk_length(CHUNK, 0):
            raise ValueError(f"a chunk is 1 to {self.chunk_length(CHUNK, 0)} steps, not {steps}")
        if not self.on_device:
            if self.coupling != "strong":
                self.launch_step()
            return
        flow_start, s_start, row_start = self._chunk_start
        flow_start.assign(self.flow.state)
        wp.copy(s_start, self._s)
        wp.copy(row_start, self._row)
        self._launch_steps(steps)

    def _launch_steps(self, steps: int) -> None:
        for _ in range(steps):
            self.flow.step()
        for host, rows in zip(self._rows_host, self._rows):
            wp.copy(host, rows)
        wp.copy(self._s_host, self._s)

    def _wait(self) -> None:
        if wp.get_device(self.flow.device).is_cuda:
            wp.synchronize_stream(wp.get_stream(self.flow.device))

    def _replay(self, kept: int) -> None:
        """Back to the chunk's start, then ``kept`` steps again (bit for bit the same)."""
        flow_start, s_start, row_start = self._chunk_start
        self.flow.state.assign(flow_start)
        wp.copy(self._s, s_start)
        wp.copy(self._row, row_start)
        if kept:
            self._launch_steps(kept)
        else:
            wp.copy(self._s_host, self._s)
        self._wait()

    def finish_chunk(self, steps: int, history: "AeroelasticHistory | None" = None):
        """Wait for a chunk, append its rows to ``history`` (None: keep none), bring the
        NumPy integrator to its end. Returns (rows appended, the last row's (Q, CL, CM)):
        the record ends at the row where the response diverged (``stopped`` says where);
        a non-finite force raises NonFiniteFlowError after the finite rows before it.
        Either way the flow and the structure are put back to the last row kept."""
        if not self.on_device:
            loads = self.finish_step() if self.coupling != "strong" else self._strong_step(
                predicted=True)
            if history is not None:
                self.record(history, loads)
                self.diverged(history)
            return 1, loads
        self._wait()
        q_rows, qd_rows, load_rows = (a.numpy() for a in self._rows_host)
        n, integ = self.n, self.integrator
        t = integ.time
        appended, last, bad = 0, None, None
        for j in range(steps):
            r = (self._rows_done + j) % CHUNK
            t = t + self.dt                 # as the integrator's clock: one dt at a time
            Q = load_rows[r, :n].copy()
            if not np.all(np.isfinite(Q)):
                bad = t
                break
            last = (Q, float(load_rows[r, n]), float(load_rows[r, n + 1]))
            appended += 1
            if history is not None:
                k = history.rows
                history.tau[k] = t
                history.q[k], history.q_dot[k], history.force[k] = q_rows[r], qd_rows[r], Q
                history.CL[k], history.CM[k] = last[1], last[2]
                history.rows = k + 1
                if self._slope_exceeded(q_rows[r], t, k):
                    break
        if appended < steps:
            self._replay(appended)
        self._rows_done += appended
        s = self._s_host.numpy()
        time = integ.time
        for _ in range(appended):
            time = time + self.dt
        integ.set_state({"q": s[:n], "qdot": s[n:2 * n], "qddot": s[2 * n:],
                         "time": time, "steps": integ.steps + appended})
        if bad is not None:
            raise NonFiniteFlowError(f"the generalized forces went non-finite at tau {bad:.6g}")
        return appended, last

    def _slope_exceeded(self, q, tau: float, row: int) -> bool:
        slope = float(np.abs(q) @ self._slope_per_q)
        if slope > MAX_SLOPE:
            self.stopped = (f"the response diverged: at tau {tau:.5g} (step {row}) the surface "
                            f"slope reached {slope:.3g} rad, beyond small-perturbation theory "
                            f"(limit {MAX_SLOPE}); the march stopped there")
            warnings.warn(self.stopped, stacklevel=4)
            return True
        return False

    def _strong_step(self, predicted: bool = False):
        f, integ = self.flow, self.integrator
        if predicted:
            self._stage(*integ.predict())
        cycle = int(f.STEADY_COUNT)
        ts = f.time_step
        f.begin_step()
        q_prev = None
        Q = None
        for _ in range(max(1, math.ceil(ts.max_subiterations / cycle))):
            flow_done = f.subiterate(cycle)
            self._launch_loads()
            Q, CL, CM = self._read_loads()
            if not np.all(np.isfinite(Q)):
                raise NonFiniteFlowError(f"the generalized forces went non-finite at tau "
                                         f"{f.tau:.6g}")
            q_new, v_new, _ = integ.trial(self.equations.force @ Q)
            scale = max(float(np.max(np.abs(q_new))), 1e-300)
            moved = math.inf if q_prev is None else float(np.max(np.abs(q_new - q_prev))) / scale
            q_prev = q_new
            if flow_done and moved < self.coupling_tolerance:
                break
            self._stage(q_new, v_new)
            f.update_tangency()
        f.end_step()
        integ.correct(self.equations.force @ Q)
        return Q, CL, CM

    # ------------------------------------------------------------ restart
    def get_state(self) -> dict:
        """Everything a restart needs beside the history: the flow state (host arrays) and
        the integrator's."""
        out = {f"flow_{k}": v for k, v in self.flow.state.numpy().items()}
        out.update({f"structure_{k}": v for k, v in self.integrator.get_state().items()})
        return out

    def set_state(self, state) -> None:
        self.flow.state.load_numpy({k[5:]: v for k, v in state.items() if k.startswith("flow_")})
        self.integrator.set_state({k[10:]: v for k, v in state.items()
                                   if k.startswith("structure_")})
        if self.on_device:
            self._push_state()

    # ------------------------------------------------------------ marching
    def record(self, history: AeroelasticHistory, loads=None) -> None:
        """Append the current state (and its loads, default those of the start) to history."""
        Q, CL, CM = self.start if loads is None else loads
        r = history.rows
        integ = self.integrator
        history.tau[r] = integ.time
        history.q[r], history.q_dot[r], history.force[r] = integ.q, integ.qdot, Q
        history.CL[r], history.CM[r] = CL, CM
        history.rows = r + 1

    def diverged(self, history: AeroelasticHistory) -> bool:
        """True (and ``stopped`` says why) once the surface slope leaves small-perturbation
        theory: the march stops there."""
        return self._slope_exceeded(self.integrator.q, self.integrator.time, history.rows - 1)

    def chunk_length(self, left: int, done: int, every: int = 0, step: int = 0,
                     sync_every: int = 0) -> int:
        """Steps of the next chunk: at most CHUNK and ``left``, ending on the multiples of
        ``every`` (of ``done``, the steps of this march) and of ``sync_every`` (of ``step``,
        the record's step) where the host needs the state (checkpoints, snapshots); one
        step with the structure on the host."""
        if not self.on_device:
            return 1
        m = min(CHUNK, left)
        if every:
            m = min(m, every - done % every)
        if sync_every:
            m = min(m, sync_every - step % sync_every)
        return m

    def march(self, steps: int, history: AeroelasticHistory, progress=None, checkpoint=None,
              checkpoint_every: int = 0, stop=None, sync_every: int = 0) -> None:
        """Take ``steps`` coupled steps, recording each. ``checkpoint(history)`` is called
        every ``checkpoint_every`` steps, ``progress(step)`` after every step and
        ``stop()`` (True: stop now) after every step, or with the structure on the device
        after every chunk of steps (which also end on the record's multiples of
        ``sync_every``, where ``progress`` may look at the state)."""
        k = 0
        while k < steps:
            m = self.chunk_length(steps - k, k, checkpoint_every, history.rows - 1, sync_every)
            self.launch_chunk(m)
            got, _ = self.finish_chunk(m, history)
            for j in range(got):
                if progress is not None:
                    progress(k + j + 1)
            k += got
            if got < m or self.stopped:     # diverged
                return
            if checkpoint is not None and checkpoint_every and k % checkpoint_every == 0:
                checkpoint(history)
            if stop is not None and stop():
                return


def march_together(members, steps, histories, streams=None, progress=None) -> list:
    """March a batch of independent coupled solvers in lockstep, each on its own CUDA
    stream (``streams``, one a member; None on the CPU): every member's step is queued
    before any is waited for, so the GPU runs the members' graphs side by side and one
    member's host work (its loads, its structural update) overlaps the others' flow.
    Each member computes exactly what it computes alone (tests/test_batch.py).
    ``steps``: one count a member; a member stops early when it diverges (its
    ``stopped`` says why) or raises (its error is returned in its slot, the others go
    on). Returns, a member, None or the exception that stopped it."""
    import contextlib
    n = len(members)
    streams = list(streams) if streams is not None else [None] * n
    scope = [(lambda s=s: wp.ScopedStream(s)) if s is not None else contextlib.nullcontext
             for s in streams]
    errors = [None] * n
    done = [0] * n
    active = [i for i in range(n) if steps[i] > 0]
    for m in members:
        if m.coupling == "strong":
            raise ValueError("march_together: strong coupling waits on the structure within "
                             "a step; batch predictor or lagged couplings")
    while active:       # every member's chunk of steps queued before any is waited for
        chunk = {i: members[i].chunk_length(steps[i] - done[i], done[i]) for i in active}
        for i in active:
            with scope[i]():
                members[i].launch_chunk(chunk[i])
        still = []
        for i in active:
            try:
                with scope[i]():
                    got, _ = members[i].finish_chunk(chunk[i], histories[i])
            except NonFiniteFlowError as exc:
                errors[i] = exc
                continue
            done[i] += got
            if got < chunk[i] or members[i].stopped or done[i] >= steps[i]:
                continue
            still.append(i)
        active = still
        if progress is not None:
            progress(min(done))
    return errors


def speed_index_reference(case):
    """(b in m, omega_alpha in rad/s, mu) of the case's flutter speed index
    V_I = U / (b omega_alpha sqrt(mu)), or None: a typical section's own semichord, pitch
    frequency and mass ratio, else [structure.speed_index]."""
    st = case.structure
    if st.source == "section" and st.section is not None:
        return (0.5 * length_to_si(case.wing.chord_length, case.flow.units),
                st.section.frequency_pitch, st.section.mass_ratio)
    ref = st.speed_index
    if ref is None:
        return None
    return length_to_si(ref.semichord, case.flow.units), ref.frequency, ref.mass_ratio


def free_stream(case) -> FreeStream:
    """The dimensional free stream of an aeroelastic case (SI), any of the [flow] ways."""
    f = case.flow
    if f.speed_index is not None:
        b, omega, mu = speed_index_reference(case)
        rho = float("nan") if f.density is None else density_to_si(f.density, f.units)
        return FreeStream.from_speed_index(f.mach, f.speed_index, mu, b, omega, rho)
    fs = FreeStream.from_case(f)
    if fs is None:
        raise ValueError(f"{case.path}: no free stream in [flow]: give dynamic_pressure and "
                         "speed_of_sound, altitude, velocity and density, or speed_index")
    return fs


def _shapes_and_start(case, flow, cs):
    """(shapes, moment axis, q0, q_dot0) of a case's structure on ``flow``'s grid."""
    grid = flow.grid
    if case.structure.source == "section":
        x_le = case.wing.right.root_x_le / case.reference_chord
        shapes = cs.model.shapes(grid.x, x_le)
        axis = cs.model.elastic_axis_x(x_le)
    else:
        shapes = mode_shapes_on_grid(cs.model, grid, cs.length_per_chord)
        axis = case.motion.pitch_axis
    st, n = case.structure, cs.equations.n_modes
    scale = np.asarray(cs.q_scale, dtype=float)
    q0, v0 = np.zeros(n), np.zeros(n)
    q0[:len(st.initial_q)] = np.asarray(st.initial_q) * scale[:len(st.initial_q)]
    v0[:len(st.initial_q_dot)] = np.asarray(st.initial_q_dot) * scale[:len(st.initial_q_dot)]
    return shapes, axis, q0, v0


def hold_initial_shape(case, flow, free=None) -> None:
    """Give ``flow`` the case's motion shapes with q = structure.initial_q (q' = 0) and its
    tangency, so that a steady march converges the flow about the wing held at its initial
    displacement (``structure.start = "held"``: the release then starts smoothly)."""
    free = free_stream(case) if free is None else free
    cs = structure_from_case(case, free)
    (h, hx), _, q0, _ = _shapes_and_start(case, flow, cs)
    flow.set_motion_shapes(h, hx)
    flow.state.q.assign(q0)
    flow.update_tangency()


def from_case(case, flow, free=None, structure_on_device: bool = True):
    """(AeroelasticSolver, CaseStructure, FreeStream) of an aeroelastic case on ``flow``
    (its state the start: the steady flow, held at the initial displacement for
    ``structure.start = "held"``); ``free`` overrides the case's free stream (sweeps)."""
    free = free_stream(case) if free is None else free
    cs = structure_from_case(case, free)
    eq = cs.equations
    shapes, axis, q0, v0 = _shapes_and_start(case, flow, cs)
    tm = case.time
    w_hi, w_lo = eq.in_vacuo_frequencies().max(), eq.in_vacuo_frequencies().min()
    dt = tm.dt if tm.dt is not None else \
        2.0 * math.pi / (w_hi * (tm.steps_per_cycle or DEFAULT_STEPS_PER_PERIOD))
    st = case.structure
    factor = 2.0 if flow.grid.span == "half" else 1.0
    ae = AeroelasticSolver(flow, eq, shapes, dt, q0, v0, coupling=st.coupling,
                           force_factor=factor, moment_axis=axis, start=st.start,
                           structure_on_device=structure_on_device,
                           time_step=dict(scheme=tm.scheme, subiterations=tm.subiterations,
                                          tolerance=tm.subiteration_tolerance,
                                          max_subiterations=tm.max_subiterations,
                                          first_guess=tm.first_guess))
    ae.default_steps = tm.steps or int(math.ceil(AUTO_PERIODS * 2.0 * math.pi / (w_lo * dt)))
    return ae, cs, free

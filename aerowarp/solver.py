"""The TSP flow solver: owns the device arrays; a step only launches kernels.

Each iteration (a steady iteration or a sub-iteration of a time step) is the
approximately factored scheme

    L_xi L_eta L_zeta dphi = -theta R(phi),   phi <- phi + dphi,

R the residual of the fully discrete equation (:mod:`aerowarp.kernels.residual`),
L_xi = 1 + alpha delta_xi - theta N'_xi (Engquist-Osher linearisation),
L_eta = 1 - theta N'_eta, L_zeta = 1 - theta N'_zeta, each a batch of
independent tridiagonal line solves (:mod:`aerowarp.kernels.tridiag`), then the
downstream boundary, the Kutta condition and the wake update.
theta_j = 1 / (1/theta_p + c_j M^2 b0 / dt^2): a steady march cycles theta_p
through a geometric sequence (ADI parameters); a time step (second-order backward
differences) either sub-iterates in dual time with the same sequence until the
correction is small (converged sub-iterations satisfy the discrete equation at
the new time exactly), or takes one iteration with the physical theta alone (the
classic non-iterated AF step, ``scheme = "af"``).

The launches of one iteration are one list built once (:attr:`FlowSolver.iteration_launches`,
used by :meth:`iterate`, by graph capture and by ``scripts/bench_step.py``); the
time weights, dt, the clock and the counters are device arrays, the time levels
shift by copies, so one time step (or a block of steady iterations) is captured as a
graph once and replayed (CUDA graphs on a GPU, Warp's CPU graphs on the CPU).
"""
from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from . import loads as L
from .anderson import AndersonMixing
from .case import QUADRATIC_MIN_SUBITERATIONS
from .device import init_warp, resolve_device
from .flow import tsp_coefficients
from .kernels import body as KB
from .kernels import cut as KC
from .kernels import farfield as KF
from .kernels import march as KM
from .kernels import loads as KL
from .kernels import residual as KR
from .kernels import sweeps as KS
from .kernels import timestep as KT
from .kernels.structs import (CT_ITER, CT_REST, CT_SIZE, CT_STEP, TS_A0, TS_ALPHA_P, TS_DT, TS_FIRST,
                              TS_DOWNSTREAM, TS_NONREFLECT, TS_NSEQ, TS_OUTER_BETA, TS_OUTER_M,
                              TS_PREDICT, TS_REGULAR, TS_RELAX, TS_SIZE, TSPCoef)
from .kernels.tridiag import (LinePlan, PartitionSolve, PCRSolve, line_view, plan_lines,
                              stored_diagonals, stored_source, transpose_first_to_last,
                              transpose_last_to_first)
from .metrics import device_grid, grid_metrics
from .tangency import rigid_shapes, static_tangency

__all__ = ["FlowSolver", "FlowState", "TimeStep", "SteadyResult", "NonFiniteFlowError",
           "STEADY", "BDF1", "BDF2", "TIME_SCHEMES", "QUADRATIC_MIN_SUBITERATIONS"]

# time-difference weights
STEADY = dict(a=(0.0, 0.0, 0.0), b=(0.0, 0.0, 0.0, 0.0))
BDF1 = dict(a=(1.0, -1.0, 0.0), b=(1.0, -2.0, 1.0, 0.0))
BDF2 = dict(a=(1.5, -2.0, 0.5), b=(2.0, -5.0, 4.0, -1.0))
TIME_SCHEMES = ("dual", "af")
# a dual-time step's first guess -> ts[TS_PREDICT]: the extrapolation's order. Quadratic:
# AGARD 445.6's coupled response at M 0.954 takes 12.5 sub-iterations a step instead of
# 18.0 at the same tolerance, q nearer the converged one (docs/flow-solver.md, "Time stepping")
FIRST_GUESSES = {"old level": 0, "linear": 1, "quadratic": 2}
PSEUDO_CAPACITY = 32  # longest pseudo-time sequence (a fixed array, so graphs stay valid)


class NonFiniteFlowError(FloatingPointError):
    """The flow went non-finite; the message says where (iteration or step, tau)."""


@dataclass
class SteadyResult:
    iterations: int
    converged: bool
    residual: list = field(default_factory=list)      # (iteration, max |R|)
    circulation: list = field(default_factory=list)   # (iteration, Gamma_TE at mid-span station)
    theta_max: list = field(default_factory=list)     # adaptive march: (check, theta_max) changes
    mixed: int = 0                                     # adaptive march: blocks started mixed


@dataclass(frozen=True)
class TimeStep:
    """How a time step is taken.

    ``scheme``: ``"dual"`` (dual-time sub-iterations of the second-order backward
    scheme) or ``"af"`` (one factored iteration with the physical theta, no
    sub-iteration: the non-iterated AF step). ``subiterations``: sub-iterations a
    step (dual); 0 = automatic: whole cycles of the pseudo-time sequence (six) until
    the last correction max |dphi| is below ``tolerance`` times the change of phi over
    the step, stopping at the first whole cycle at or past ``max_subiterations``.
    ``first_guess``: where a dual-time step's sub-iterations start, phi and Gamma
    extrapolated from the earlier levels (``"quadratic"``, ``"linear"``) or the old level
    (``"old level"``, the AF step's always).
    """
    dt: float
    scheme: str = "dual"
    subiterations: int = 0
    tolerance: float = 1e-3
    max_subiterations: int = 96
    first_guess: str = "quadratic"

    def __post_init__(self):
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"time step dt = {self.dt!r}: must be a finite number > 0")
        if self.scheme not in TIME_SCHEMES:
            raise ValueError(f"time scheme {self.scheme!r}: must be one of {TIME_SCHEMES}")
        if self.subiterations < 0 or self.max_subiterations < 1:
            raise ValueError("subiterations must be >= 0 and max_subiterations >= 1")
        if self.first_guess not in FIRST_GUESSES:
            raise ValueError(f"first guess {self.first_guess!r}: must be one of "
                             f"{tuple(FIRST_GUESSES)}")

    @property
    def automatic(self) -> bool:
        return self.scheme == "dual" and self.subiterations == 0


class FlowState:
    """The flow's state on the device, everything a restart needs: the time levels of
    phi and of the wake jump Gamma, the trailing-edge Gamma of the Kutta condition, the
    motion (q, q_dot), the clock (tau of the current level) and the counters. The time
    step itself (weights, dt: :meth:`FlowSolver.set_time_step`) is configuration, not
    state.

    The solver's live state is ``solver.state``; :meth:`copy` takes a snapshot (a
    flutter sweep restarts each response from one steady state), :meth:`assign`
    copies one back in place (captured graphs keep pointing at the live arrays).
    """
    NAMES = ("phi", "phi_n", "phi_n1", "phi_n2", "gam", "gam_n", "gam_n1", "gam_te", "q",
             "q_dot", "clock", "counters")

    def __init__(self, **arrays):
        missing = set(self.NAMES) - set(arrays)
        if missing:
            raise ValueError(f"FlowState needs {sorted(missing)}")
        for name in self.NAMES:
            setattr(self, name, arrays[name])

    def arrays(self) -> dict:
        return {n: getattr(self, n) for n in self.NAMES}

    def copy(self) -> "FlowState":
        return FlowState(**{n: wp.clone(a) for n, a in self.arrays().items()})

    def assign(self, other: "FlowState") -> None:
        for n, a in self.arrays().items():
            b = getattr(other, n)
            if a.shape != b.shape:
                raise ValueError(f"FlowState.{n}: shape {b.shape} does not fit {a.shape}")
            wp.copy(a, b)

    def numpy(self) -> dict:
        """Host copies of every array (for checkpoint files)."""
        return {n: a.numpy().copy() for n, a in self.arrays().items()}

    def load_numpy(self, data: dict) -> None:
        """Fill the arrays from :meth:`numpy`'s dictionary (same shapes)."""
        for n, a in self.arrays().items():
            v = np.asarray(data[n])
            if v.shape != a.shape:
                raise ValueError(f"state {n}: shape {v.shape} does not fit {a.shape}")
            a.assign(v.astype(np.int32 if a.dtype == wp.int32 else np.float64))


class _MarchControl:
    """theta_max of the adaptive steady march (:meth:`FlowSolver.steady`): grown while
    max |R| falls, cut (and the lowest-residual state put back) when it rises or stalls.
    Host logic between blocks of iterations; the state copy is allocated once."""

    def __init__(self, solver, alpha_pseudo: float):
        self.s, self.alpha = solver, alpha_pseudo
        self.theta = solver.MARCH_THETA_START
        self.ceiling = solver.MARCH_THETA_MAX
        self.best, self.good = math.inf, solver.state.copy()
        self.streak = self.stall = self.grace = 0
        self.history = [(0, self.theta)]
        self.checks = 0
        self._write()

    def _write(self):
        s = self.s
        self.grace = s.MARCH_GRACE   # a new sequence starts with a transient: not a stall
        self.changed = True          # another map: the mixing's history no longer holds
        self.s._write_scheme(STEADY, 1.0, self.alpha, s.adi_parameters(
            s.MARCH_COUNT, (s.march_theta_min, self.theta)))

    def restore(self):
        self.s.state.assign(self.good)

    def check(self, r: float, iteration: int) -> bool:
        """Take one check's max |R|; True when the state was put back."""
        s = self.s
        self.checks += 1
        if math.isfinite(r) and r < self.best:
            self.best, self.stall = r, 0
            self.good.assign(s.state)
            self.streak += 1
            if (s.MARCH_GROW_AFTER and self.streak >= s.MARCH_GROW_AFTER
                    and self.theta * 2.0 <= self.ceiling):
                self.theta *= 2.0
                self.streak = 0
                self.history.append((self.checks, self.theta))
                self._write()
            return False
        self.streak = 0
        if self.grace > 0:
            self.grace -= 1
        else:
            self.stall += 1
        if math.isfinite(r) and r < s.MARCH_RISE * self.best and self.stall < s.MARCH_PATIENCE:
            return False
        if self.theta <= s.MARCH_THETA_MIN:    # nothing left to cut
            if math.isfinite(r):
                self.stall = 0                 # march on as it is
                return False
            self.restore()                     # the solver keeps the last good state
            raise NonFiniteFlowError(f"steady march went non-finite at iteration {iteration} "
                                     f"with theta_max at the adaptive march's floor "
                                     f"{self.theta:g}")
        # diverging, or stalled (PATIENCE checks without a new lowest, as at a theta just
        # above the stable one): back to the lowest-residual state, a quarter of theta
        self.restore()
        self.ceiling = self.theta / 2.0         # never back up to the theta that failed
        self.theta = max(self.theta / s.MARCH_CUT, s.MARCH_THETA_MIN)
        self.stall = 0
        self.history.append((self.checks, self.theta))
        self._write()
        return True


class FlowSolver:
    """TSP flow about the wing (and body) of a case on its grid; arrays allocated once.

    ``device``: ``cpu`` (default), ``cuda[:n]`` or ``auto``. ``z_transposed``: solve
    z-lines on a transposed copy (coalesced on a GPU; the default on CUDA) instead of
    in place. ``graphs``: capture a time step (and blocks of steady iterations) once
    and replay it (default: on). ``lane_march``: compute the residual and L_xi's
    diagonals in one pass of k-lanes marching in x (:mod:`.kernels.march`; the same
    numbers to the bit, about three times faster on one CPU thread; default
    :attr:`LANE_MARCH`, None: on the CPU where nz has a lane width); an int gives the
    lanes a thread on any device (1 on a GPU: a thread an x-line). ``pcr_axes``: the
    sweeps ('x', 'y', 'z') solved by parallel cyclic reduction (default :attr:`PCR_AXES`).
    ``partition_axes``: the sweeps solved by the partition method, a thread a segment of
    ``partition_rows`` rows (defaults :attr:`PARTITION_AXES`, :attr:`PARTITION_ROWS`;
    :class:`.kernels.tridiag.PartitionSolve`; on CUDA the sweeps of few lines).
    ``line_form_ahead``: chunked GPU lines form the y/z rows with each chunk's loads
    (default :attr:`LINE_FORM_AHEAD`).
    ``residual_max_registers``: a register cap for the fused residual pass on CUDA
    (default :attr:`RESIDUAL_MAX_REGISTERS`; 0: none). ``march_rows``: the interior x-rows
    a lane march's thread takes (default :attr:`MARCH_ROWS`: the whole line on the CPU,
    :attr:`GPU_MARCH_ROWS` on CUDA; the same numbers whatever it is);
    ``march_max_registers`` its register cap on CUDA (default :attr:`MARCH_MAX_REGISTERS`).
    ``line_precision``: 'float64'
    or 'float32' for the line solves (default :attr:`LINE_PRECISION`). ``line_chunk``: the
    rows a GPU line solve reads ahead of its recurrence (default
    ``LinePlan.GPU_CHUNK``; 0: none, one memory wait a row; on the CPU only when given).
    ``x_diagonals``: L_xi's diagonals 'stored' by the residual's pass and read by the
    x-sweep (default :attr:`X_DIAGONALS`), or formed 'on the fly' from phi inside the
    x-sweep (chunked Thomas x-lines in float64: three fields neither written nor read,
    but slower on an H100).
    """

    # Steady march defaults. They set how fast the iteration converges, not what it
    # converges to (the converged phi solves R = 0 whatever they are). Found by trial
    # on 2-D cases: a theta above ~0.03 with no delta_xi term lets the lagged Kutta
    # condition run away; a delta_xi term (like phi_xt, it carries changes
    # downstream) of about half the x second difference on the finest cells keeps
    # large theta stable, transonic cases included.
    # The order of the sweeps (the factors do not commute: L_xi's coefficients vary
    # with the station j). z first: the wake jump's forcing is antisymmetric across
    # the cut and local in z; the z-sweep resolves it where the cut couples the
    # planes, before the x-sweep spreads it along the chord (x first made the lagged
    # Kutta condition run away at large theta). x before y: on a sheared grid
    # (xi_y varying from station to station, tapered or kinked planforms) y before x
    # makes the modes uniform in z grow: above theta ~ 3 with the downstream condition
    # lagged (0.5.1), above ~100 with it in the x-sweep (scripts/sweep_order_model.py
    # --coarse --unswept: spectral radius 2.620 at theta 1000 with y then x, 0.99999 with
    # x then y; docs/flow-solver.md, "Sweep order", "Downstream condition").
    SWEEP_ORDER = (2, 0, 1)
    # sweeps solved by parallel cyclic reduction (kernels/tridiag.PCRSolve) instead of a
    # thread walking each line; "" (Thomas everywhere): no faster on an H100 on any grid
    # measured (docs/benchmarks/step_h100.txt)
    PCR_AXES = ""
    # sweeps solved by the partition method (kernels/tridiag.PartitionSolve: a thread a
    # segment of PARTITION_ROWS rows, the interfaces by a reduced system; three launches a
    # sweep, chains of 2 L + 2 S instead of 2 n). None: on CUDA the axes with fewer than
    # PARTITION_MAX_LINES lines, none on the CPU. On an H100 (docs/benchmarks/
    # step_h100_0.6.0.txt) the paper grid's 2 000 to 4 100 lines a sweep gain (113.8
    # against 127.7 us an iteration; segments of 4 rows 141.6, of 16 125.8); 4.3M points'
    # 17 500 to 36 000 lose (0.303 against 0.238 ns a point: the added passes over memory)
    PARTITION_AXES = None
    PARTITION_ROWS = 8
    PARTITION_MAX_LINES = 8192
    # chunked GPU lines (LinePlan kind "chunked"): the y/z rows, formed from metrics on the
    # fly, formed with each chunk's loads (True) or row by row in the recurrence (False)
    LINE_FORM_AHEAD = False
    # the fused residual pass's registers a thread on CUDA (None or 0: as the compiler
    # chooses: 126 on an H100, 25 % occupancy, before the reciprocals of 0.6.0; 106 since).
    # 80, timed before the reciprocals: 1.07x and 1.08x an iteration on 4.3M and 16.8M
    # points, 1.06x for a batch of 32, the paper grid unchanged; 64: 1.10x on the large
    # grids but 0.95x on the paper grid (docs/benchmarks/step_h100_0.6.0.txt)
    RESIDUAL_MAX_REGISTERS = 80
    # the residual and L_xi's diagonals by the lane march (kernels/march.py): None = on the
    # CPU (its widest lanes dividing nz), the point kernels on a GPU; an int = those lanes
    LANE_MARCH = None
    # the interior x-rows a lane march's thread takes: None = the whole line on the CPU
    # (one thread a line block), GPU_MARCH_ROWS on CUDA (a line a thread is too few threads)
    MARCH_ROWS = None
    GPU_MARCH_ROWS = 16
    MARCH_MAX_REGISTERS = 0   # the lane march's register cap on CUDA (0: none)
    # the line solves' precision (the residual is always float64): 'float32' converges to
    # the same steady flow (the paper's RAE wing-body: CL equal to 8 digits in the same
    # 810 iterations) but costs more on the CPU (the conversions); docs/flow-solver.md
    LINE_PRECISION = "float64"
    # L_xi's diagonals: "stored" by the residual's pass (fused with it on a GPU) and read by
    # the x-sweep, or "on the fly" (formed from phi inside a chunked x-sweep: three fields
    # neither written nor read); None = on the fly on CUDA. Stored, since 0.5.2: on an H100
    # the x-lines that form their rows took 0.72 ns a point on the paper grid against 0.14
    # stored, 232.9 against 143.9 us an iteration (4.3M points: 0.309 against 0.243 ns a
    # point; docs/benchmarks/step_h100_0.5.2.txt); "stored" with line_chunk=0 gives
    # 0.4.1's GPU iteration
    X_DIAGONALS = "stored"
    # the downstream condition phi_t + phi_x = 0 in the x-sweep: "implicit" (its increment
    # form the last row of L_xi) or "lagged" (an identity row, phi at nx-1 imposed after
    # the iteration only: 0.5.1 and before). Lagged, the sweeps solve with phi held there
    # and the smooth error phi ~ x decays by (x_{N-1} - x_0) / (x_N - x_0) an iteration at
    # best (0.971 on the paper grid): the paper's rectangular wing-body took 1280
    # iterations, implicit 540 (docs/flow-solver.md, "Downstream condition").
    DOWNSTREAM_ROW = "implicit"
    STEADY_THETA = (1e-4, 10.0)  # dual-time sub-iterations; a fixed steady sequence
    STEADY_COUNT = 6
    STEADY_ALPHA_H = 0.5  # alpha_p times the finest x spacing (dimensionless)
    # The adaptive steady march (the default of :meth:`steady`): a geometric sequence of
    # MARCH_COUNT values from march_theta_min up to theta_max, each block of
    # MARCH_CHECK_EVERY iterations started from the Anderson mixture of the last
    # MARCH_ANDERSON + 1 blocks (:mod:`aerowarp.anderson`), theta_max at MARCH_THETA_START
    # (doubled after MARCH_GROW_AFTER checks that each set a new lowest max |R|, up to
    # MARCH_THETA_MAX; 0: never) and cut by MARCH_CUT (the state put back to the
    # lowest-residual one, the mixing's history dropped) when max |R| rises MARCH_RISE
    # times above that lowest or sets no new lowest for MARCH_PATIENCE checks (the
    # MARCH_GRACE checks after each change of the sequence not counted). Why: the slow
    # error of the plain iteration on swept, tapered grids is a handful of modes that
    # decay at 0.99 an iteration or grow slowly at large theta (on the sheared grid a
    # mode uniform along the physical span sees E phi_xx, small near M 1, while L_xi
    # carries xi_y^2 phi_xi_xi); mixing removes them as GMRES would, and a moderate
    # fixed theta_max leaves fewer of them (0.6.1 grew theta_max from 10 and took 1720 to
    # 2820 iterations on AGARD 445.6 and the fighter; mixed at theta_max 160, 350 to 470:
    # every doubling of theta_max starts a new map and empties the mixing's window;
    # docs/flow-solver.md, "Anderson mixing").
    MARCH_THETA_LOW = 2.5   # theta_min times the largest stiffness of the finest cells
    MARCH_THETA_START = 160.0
    # grown back after a cut, never above the start (0.6.1: from 10 up to 1e4). Never
    # grown at all (as first in 0.7.0), the NACA 65A010 at M 0.875 in 2-D was cut to the
    # floor in its start's transient and took 3480 iterations (0.6.1: 1830; now 890)
    MARCH_THETA_MAX = 160.0
    MARCH_THETA_MIN = 0.3
    MARCH_COUNT = 5
    MARCH_ALPHA_H = 0.02
    MARCH_GROW_AFTER = 3
    MARCH_ANDERSON = 8       # blocks mixed (0: none, the march of 0.6.1)
    # A supersonic free stream marches the fixed sequence (below), its blocks of two
    # cycles mixed once max |R| < SUPERSONIC_MIX_BELOW (0: never). Mixed from the start,
    # AGARD 445.6 at M 1.141 stood near 1e-1 for thousands of iterations (its
    # trailing-edge shocks creep, not a linear mode); mixed below 1e-3 it reached 1e-7
    # in 8 088 iterations (18 100 unmixed), and M 1.072 in 14 856 (2.4e-5 after 40 000).
    SUPERSONIC_MIX_BELOW = 1e-3
    MARCH_RISE = 30.0
    MARCH_PATIENCE = 12
    MARCH_GRACE = 3
    MARCH_CUT = 4.0
    MARCH_CHECK_EVERY = 10   # iterations between its decisions: two whole sequences

    def __init__(self, case, grid, device: str | None = None, z_transposed: bool | None = None,
                 graphs: bool | None = None, lane_march: bool | int | None = None,
                 pcr_axes: str | None = None, line_precision: str | None = None,
                 line_chunk: int | None = None, x_diagonals: str | None = None,
                 partition_axes: str | None = None, partition_rows: int | None = None,
                 line_form_ahead: bool | None = None,
                 residual_max_registers: int | None = None, march_rows: int | None = None,
                 march_max_registers: int | None = None):
        init_warp()
        self.device = resolve_device(device)
        self._device_name = str(wp.get_device(self.device))
        self.case = case
        self.grid = grid
        flow = case.flow
        self.coefficients = tsp_coefficients(flow.mach, flow.coefficients, flow.gamma)
        nx, ny, nz = grid.shape
        self.shape = (nx, ny, nz)
        dev = self.device
        self.use_graphs = True if graphs is None else bool(graphs)
        if line_chunk is not None and (not isinstance(line_chunk, numbers.Integral)
                                       or isinstance(line_chunk, bool) or line_chunk < 0):
            raise ValueError(f"line_chunk = {line_chunk!r}: the rows read ahead, an int >= 0")
        self.line_chunk = line_chunk
        self.line_form_ahead = bool(self.LINE_FORM_AHEAD if line_form_ahead is None
                                    else line_form_ahead)
        regs = (self.RESIDUAL_MAX_REGISTERS if residual_max_registers is None
                else residual_max_registers)
        if regs is not None and (not isinstance(regs, numbers.Integral) or isinstance(regs, bool)
                                 or not (regs == 0 or 16 <= regs <= 255)):
            raise ValueError(f"residual_max_registers = {regs!r}: an int from 16 to 255, or 0 "
                             "(no cap)")
        self.residual_max_registers = regs or None
        mregs = self.MARCH_MAX_REGISTERS if march_max_registers is None else march_max_registers
        if (not isinstance(mregs, numbers.Integral) or isinstance(mregs, bool)
                or not (mregs == 0 or 16 <= mregs <= 255)):
            raise ValueError(f"march_max_registers = {mregs!r}: an int from 16 to 255, or 0 "
                             "(no cap)")
        self.march_max_registers = int(mregs)
        rows = self.MARCH_ROWS if march_rows is None else march_rows
        if rows is None:
            rows = self.GPU_MARCH_ROWS if wp.get_device(dev).is_cuda else 0
        if not isinstance(rows, numbers.Integral) or isinstance(rows, bool) or rows < 0:
            raise ValueError(f"march_rows = {rows!r}: the x-rows a lane march's thread takes, "
                             "an int >= 1, or 0 (the whole line)")
        self.march_rows = int(rows)
        if self.DOWNSTREAM_ROW not in ("implicit", "lagged"):
            raise ValueError(f"DOWNSTREAM_ROW = {self.DOWNSTREAM_ROW!r}: 'implicit' or 'lagged'")
        self.pcr_axes = self.PCR_AXES if pcr_axes is None else str(pcr_axes)
        if set(self.pcr_axes) - set("xyz"):
            raise ValueError(f"pcr_axes: letters of 'xyz', got {pcr_axes!r}")
        if partition_axes is None:
            partition_axes = self.PARTITION_AXES
        if partition_axes is None:
            lines = (ny * nz, nx * nz, nx * ny)
            fly = (self.X_DIAGONALS if x_diagonals is None else x_diagonals) == "on the fly"
            partition_axes = "".join(
                "xyz"[a] for a in range(3) if wp.get_device(dev).is_cuda
                and lines[a] < self.PARTITION_MAX_LINES and "xyz"[a] not in self.pcr_axes
                and not (a == 0 and fly))
        self.partition_axes = str(partition_axes)
        if set(self.partition_axes) - set("xyz"):
            raise ValueError(f"partition_axes: letters of 'xyz', got {partition_axes!r}")
        if set(self.partition_axes) & set(self.pcr_axes):
            raise ValueError(f"an axis in both pcr_axes ({self.pcr_axes!r}) and "
                             f"partition_axes ({self.partition_axes!r})")
        self.partition_rows = self.PARTITION_ROWS if partition_rows is None else partition_rows
        if (not isinstance(self.partition_rows, numbers.Integral)
                or isinstance(self.partition_rows, bool) or self.partition_rows < 2):
            raise ValueError(f"partition_rows = {partition_rows!r}: a segment's rows, an int >= 2")
        width = KM.lane_width(nz)
        if lane_march is None:
            lane_march = self.LANE_MARCH
        if isinstance(lane_march, (bool, np.bool_)) or lane_march is None:
            if lane_march and (width == 0 or wp.get_device(dev).is_cuda):
                raise ValueError(f"lane_march needs the CPU and nz divisible by one of "
                                 f"{KM.WIDTHS} (nz = {nz}, device {dev}); on a GPU give "
                                 f"the lanes a thread (1: a thread an x-line)")
            self.lane_width = width if (lane_march or (lane_march is None and width and
                                                       not wp.get_device(dev).is_cuda)) else 0
        elif isinstance(lane_march, numbers.Integral) and lane_march >= 0 and \
                (lane_march == 0 or nz % int(lane_march) == 0):
            self.lane_width = int(lane_march)   # the lanes given, on any device; 0 = off
        else:
            raise ValueError(f"lane_march = {lane_march!r}: True, False, None or the lanes a "
                             f"thread (an int >= 1 dividing nz = {nz}; 0 = off)")

        def arr(a, dtype=wp.float64):
            return wp.array(np.ascontiguousarray(a), dtype=dtype, device=dev)

        def zeros(shape, dtype=wp.float64):
            return wp.zeros(shape, dtype=dtype, device=dev)

        # ---- grid, metrics, body
        self.metrics = grid_metrics(grid)
        self.body_condition = self._body_condition()
        g = device_grid(grid, self.metrics, self.body_condition, case.grid.far_field, dev)
        self.tsp_grid = g
        self.coef = self._equation_coefficients()

        # ---- tangency: phi_z on each side of the cut, static part and current value
        self.w_up_static, self.w_lo_static = static_tangency(grid, case.wing, flow.alpha_deg)
        self.w_up_static_dev = arr(self.w_up_static)
        self.w_lo_static_dev = arr(self.w_lo_static)
        self.w_up = arr(self.w_up_static)
        self.w_lo = arr(self.w_lo_static)

        # ---- state (allocated once) and work fields
        self.state = FlowState(
            phi=zeros(self.shape), phi_n=zeros(self.shape), phi_n1=zeros(self.shape),
            phi_n2=zeros(self.shape), gam=zeros((nx, ny)), gam_n=zeros((nx, ny)),
            gam_n1=zeros((nx, ny)), gam_te=zeros(ny), q=zeros(1), q_dot=zeros(1),
            clock=zeros(2), counters=wp.array(np.eye(CT_SIZE, dtype=np.int32)[CT_REST],
                                              device=dev))  # the zero flow is at rest
        self.scheme = zeros(TS_SIZE)  # the time step's weights (configuration)
        self.rhs, self.res = zeros(self.shape), zeros(self.shape)
        self.a, self.b, self.c, self.scratch = (zeros(self.shape) for _ in range(4))
        line_precision = self.LINE_PRECISION if line_precision is None else line_precision
        if line_precision not in ("float64", "float32"):
            raise ValueError(f"line_precision must be 'float64' or 'float32', got "
                             f"{line_precision!r}")
        self.line_precision = line_precision
        self.line_dtype = wp.float64 if line_precision == "float64" else wp.float32
        if line_precision == "float32":   # the sweeps' arrays; the residual stays float64
            self.rhs_l, self.scratch_l, self.a_l, self.b_l, self.c_l = (
                zeros(self.shape, wp.float32) for _ in range(5))
        else:
            self.rhs_l, self.scratch_l = self.rhs, self.scratch
            self.a_l, self.b_l, self.c_l = self.a, self.b, self.c
        self.cp_up, self.cp_lo = zeros((nx, ny)), zeros((nx, ny))
        self.i_te = arr(self.metrics.i_te, wp.int32)
        self.wake_weights = zeros((3, nx, ny))   # the wake's d/dx weights (the grid's alone)
        wp.launch(KC.wake_weights_kernel, dim=ny, inputs=[self.tsp_grid, self.i_te,
                                                         self.wake_weights], device=dev)
        self.theta, self.alpha, self.alpha_sup = zeros(ny), zeros(ny), zeros(ny)
        self.norm = zeros(1)       # max |R| at checks
        self.norms = zeros(4)      # [max |dphi|, max |phi - phi^n|, their ratio, -]
        self.keep_going = wp.ones(1, dtype=wp.int32, device=dev)
        self.inv_pseudo = zeros(PSEUDO_CAPACITY)
        self.x_le = arr(grid.x_le)
        self.point_area = arr(L.point_areas(grid))
        self.subiteration_log = zeros((4096, 2))  # per step: sub-iterations, last ratio

        # ---- line solves: plans, views and coefficient structs made once
        if z_transposed is None:
            z_transposed = wp.get_device(dev).is_cuda
        self.z_transposed = bool(z_transposed)
        self.rhs_t = self.scratch_t = None
        if self.z_transposed:
            self.rhs_t, self.scratch_t = (zeros((nz, nx, ny), self.line_dtype)
                                          for _ in range(2))
        # the i of each z-line i*ny + j (the z sweeps' coefficients: no division per unknown)
        self.line_i = arr(np.repeat(np.arange(nx, dtype=np.int32), ny), wp.int32)
        on_the_fly_ok = (not self.lane_width and "x" not in self.pcr_axes + self.partition_axes
                         and self.line_dtype == wp.float64 and line_chunk != 0)
        if x_diagonals is None:
            x_diagonals = self.X_DIAGONALS
        if x_diagonals is None:
            x_diagonals = "on the fly" if on_the_fly_ok and wp.get_device(dev).is_cuda \
                else "stored"
        if x_diagonals not in ("stored", "on the fly"):
            raise ValueError(f"x_diagonals must be 'stored' or 'on the fly', got "
                             f"{x_diagonals!r}")
        if x_diagonals == "on the fly" and not on_the_fly_ok:
            raise ValueError("x_diagonals = 'on the fly' needs the point residual (no "
                             "lane_march), Thomas x-lines (no 'x' in pcr_axes) in float64 "
                             "and line_chunk > 0")
        self.x_diagonals = x_diagonals
        self.iteration_launches = self._build_iteration()

        self.time_step: TimeStep | None = None
        self._pre_step, self._post_step = [], []
        self._graphs, self._warm = {}, set()
        self.set_motion_shapes(np.zeros((0, nx, ny)), np.zeros((0, nx, ny)))
        self._write_scheme(STEADY, 1.0, 0.0, self.adi_parameters())

    # ------------------------------------------------------------ set-up helpers
    def _body_condition(self):
        case = self.case
        if case.body is None:
            return None
        from .body import body_condition
        from .geometry.bodies import BodyOfRevolution
        body = BodyOfRevolution.from_case(case.body, case.reference_chord)
        return body_condition(
            self.grid, body, math.radians(case.flow.alpha_deg),
            where=f"{case.path}: body.radius = {case.body.radius:g}: ",
            hint=f"; make grid.plane_spacing ({case.grid.plane_spacing:g}) and "
                 f"grid.tip_spacing ({case.grid.tip_spacing:g} chords) a fraction of its "
                 "radius (4 cells per radius or more)")

    @property
    def body_points(self):
        """The body's :class:`aerowarp.grid.BodyPoints` (None without a body)."""
        return None if self.body_condition is None else self.body_condition.points

    @property
    def body(self):
        return None if self.body_condition is None else self.body_condition.body

    def _equation_coefficients(self) -> TSPCoef:
        co = TSPCoef()
        t = self.coefficients
        co.E, co.F, co.G, co.H = t.E, t.F, t.G, t.H
        if t.F == 0.0:
            co.u_star = 1e30 if t.E > 0 else -1e30
            co.linear_sign = 1.0 if t.E > 0 else -1.0
        else:
            co.u_star = t.sonic_u
            co.linear_sign = 0.0
        co.mach2 = t.A
        return co

    def _build_iteration(self):
        """The launches of one factored iteration, in order, as (name, callable)."""
        g, co, dev, sh, s = self.tsp_grid, self.coef, self.device, self.shape, self.state
        nx, ny, nz = sh
        out = [
            ("theta", lambda: wp.launch(KT.theta_kernel, dim=ny, inputs=[
                g.chord, co, self.scheme, self.inv_pseudo, s.counters, self.theta, self.alpha,
                self.alpha_sup], device=dev)),
            ("residual", lambda: wp.launch(KR.residual_kernel, dim=sh, inputs=[
                s.phi, s.phi_n, s.phi_n1, s.phi_n2, g, co, self.scheme, self.w_up, self.w_lo, s.gam,
                self.theta, self.rhs, self.res], device=dev)),
        ]
        on_the_fly = self.x_diagonals == "on the fly"
        if self.lane_width:
            out[-1] = ("residual + x-diagonals", self._lane_march_launch())
        elif wp.get_device(dev).is_cuda and not on_the_fly:   # one launch, one read of phi
            fused_kernel = (KR.residual_x_diagonals_kernel if self.residual_max_registers is None
                            else KR.residual_x_diagonals_capped(self.residual_max_registers))
            out[-1] = ("residual + x-diagonals", lambda: wp.launch(
                fused_kernel, dim=sh, inputs=[
                    s.phi, s.phi_n, s.phi_n1, s.phi_n2, g, co, self.scheme, self.w_up,
                    self.w_lo, s.gam, self.theta, self.alpha, self.alpha_sup, self.rhs,
                    self.res, self.a, self.b, self.c], device=dev))
        fused = out[-1][0] == "residual + x-diagonals"
        lt = self.line_dtype
        if self.body_condition is not None:
            box = self.body_condition.box_shape
            out.append(("body residual", lambda: wp.launch(KB.body_residual_kernel, dim=box, inputs=[
                s.phi, g, co, self.w_up, self.w_lo, s.gam, self.theta, self.rhs, self.res],
                device=dev)))
        sweeps = []
        for axis in self.SWEEP_ORDER:
            if sh[axis] == 1:
                continue
            pcr = "xyz"[axis] in self.pcr_axes
            part = "xyz"[axis] in self.partition_axes
            if axis == 2 and self.z_transposed and not pcr:  # PCR reads z-lines coalesced
                plan = (PartitionSolve((1, nz, nx * ny), lt, dev, self.partition_rows) if part
                        else plan_lines((nz, nx, ny), 0, lt, dev, chunk=self.line_chunk,
                                        form_ahead=self.line_form_ahead))
                d, sc = (plan.view(line_view(q, 0)) for q in (self.rhs_t, self.scratch_t))
                source = KS.z_sweep_source_transposed
                src = self._sweep_struct(source, plan)

                def z_route(plan=plan, src=src, d=d, sc=sc, source=source):
                    transpose_last_to_first(self.rhs_l, self.rhs_t)
                    plan.launch(src, d, d, sc, source=source)
                    transpose_first_to_last(self.rhs_t, self.rhs_l)
                sweeps.append(("z-lines (T" + (", partition)" if part else ")"), z_route))
                continue
            chunk = self.line_chunk
            if axis == 0 and on_the_fly:   # a chunked plan on any device (one line a thread)
                chunk = chunk or LinePlan.GPU_CHUNK
            view_shape = line_view(self.rhs_l, axis).shape
            plan = (PCRSolve(view_shape, lt, dev) if pcr
                    else PartitionSolve(view_shape, lt, dev, self.partition_rows) if part
                    else plan_lines(sh, axis, lt, dev, chunk=chunk,
                                    form_ahead=self.line_form_ahead))
            d, sc = (plan.view(line_view(q, axis)) for q in (self.rhs_l, self.scratch_l))
            name = f"{'xyz'[axis]}-lines" + (" (PCR)" if pcr else " (partition)" if part else "")
            if axis == 0 and on_the_fly:
                source, src = KS.x_sweep_source, KS.x_sweep_source(lt)[0]()
                src.phi, src.g, src.co, src.ts = s.phi, g, co, self.scheme
                src.theta, src.alpha, src.alpha_sup = self.theta, self.alpha, self.alpha_sup
                name = "x-lines (L_xi from phi)"
            elif axis == 0:
                v = [plan.view(line_view(q, axis)) for q in (self.a_l, self.b_l, self.c_l)]
                source, src = stored_source, stored_diagonals(*v, plan.lane_type)
                if not fused:   # else made with the residual
                    out.append(("x-diagonals", lambda: wp.launch(
                        KS.x_diagonals_kernel, dim=sh, inputs=[
                            s.phi, g, co, self.scheme, self.theta, self.alpha, self.alpha_sup,
                            self.a, self.b, self.c], device=dev)))
            else:
                source = KS.y_sweep_source if axis == 1 else KS.z_sweep_source
                src = self._sweep_struct(source, plan)
            sweeps.append((name, lambda plan=plan, src=src, d=d, sc=sc,
                           source=source: plan.launch(src, d, d, sc, source=source)))
        if lt == wp.float32:
            out.append(("to float32", lambda: wp.launch(KT.to_float32_kernel, dim=sh, inputs=[
                self.rhs, self.a, self.b, self.c, self.rhs_l, self.a_l, self.b_l, self.c_l],
                device=dev)))
        out += sweeps
        # one launch for both (the lane update on the CPU: one thread for W points)
        lane_update = self.lane_width and not wp.get_device(dev).is_cuda
        if self.line_dtype != wp.float32 and not lane_update:
            out.append(("update + downstream", lambda: wp.launch(
                KT.update_downstream_kernel, dim=sh, inputs=[
                    s.phi, self.rhs, s.phi_n, s.phi_n1, g, self.scheme, s.counters],
                device=dev)))
        else:
            out += [("update", self._update_launch()),
                    ("downstream", lambda: wp.launch(KF.downstream_kernel, dim=(ny, nz), inputs=[
                        s.phi, s.phi_n, s.phi_n1, g, self.scheme], device=dev))]
        out += [
            ("wake", lambda: wp.launch_tiled(
                KC.make_wake_kernel(nx), dim=[ny], inputs=[
                    s.phi, g, self.scheme, self.w_up, self.w_lo, s.gam_n, s.gam_n1, self.i_te,
                    self.wake_weights, s.gam, s.gam_te],
                block_dim=KC.WAKE_BLOCK if wp.get_device(dev).is_cuda else 1, device=dev)),
        ]
        return out

    def _update_launch(self):
        s, dev = self.state, self.device
        if self.line_dtype == wp.float32:
            return lambda: wp.launch(KT.update_from_float32_kernel, dim=self.shape, inputs=[
                s.phi, self.rhs_l, self.rhs, s.counters], device=dev)
        if not self.lane_width:
            return lambda: wp.launch(KT.update_kernel, dim=self.shape, inputs=[
                s.phi, self.rhs, s.counters], device=dev)
        W = self.lane_width
        flat = [KM.lane_views_1d(a.reshape(-1), W, a.size // W) for a in (s.phi, self.rhs)]
        kernel = KT.make_update_lanes(W)
        return lambda: wp.launch(kernel, dim=s.phi.size // W, inputs=[*flat, s.counters],
                                 device=dev)

    def _lane_march_launch(self):
        """The launch of :func:`.kernels.march.make_residual_march` on this solver's arrays
        (lane views made once: the arrays stay in place)."""
        W, s, g, nz = self.lane_width, self.state, self.tsp_grid, self.shape[2]
        lanes = KM.lane_views
        kernel = KM.make_residual_march(W, self.march_rows, self.march_max_registers)
        inputs = [lanes(s.phi, W), lanes(s.phi, W, -1), lanes(s.phi, W, 1),
                  lanes(s.phi_n, W), lanes(s.phi_n1, W), lanes(s.phi_n2, W),
                  s.phi, s.phi_n, s.phi_n1, s.phi_n2, g, self.coef, self.scheme, self.w_up,
                  self.w_lo,
                  s.gam, self.theta, self.alpha, self.alpha_sup,
                  KM.lane_views_1d(g.inv_hz, W, nz // W), KM.lane_views_1d(g.inv_hz, W, nz // W, 1),
                  KM.lane_views_1d(g.inv_wz, W, nz // W),
                  lanes(self.rhs, W), lanes(self.res, W),
                  lanes(self.a, W), lanes(self.b, W), lanes(self.c, W)]
        dim = (KM.march_segments(self.shape[0], self.march_rows), self.shape[1], nz // W)
        return lambda: wp.launch(kernel, dim=dim, inputs=inputs, device=self.device)

    def _sweep_struct(self, source, plan):
        Struct, _ = source(plan.lane_type)
        src = Struct()
        src.g, src.theta = self.tsp_grid, self.theta
        if hasattr(src, "ts"):
            src.ts = self.scheme
        if hasattr(src, "line_i"):
            src.line_i = self.line_i
        return src

    def _same_device(self, array, name: str) -> None:
        # a kernel handed another device's pointer crashes the process: refuse it here
        if str(array.device) != self._device_name:
            raise ValueError(f"{name} is on {array.device}, the solver on {self.device}: "
                             f"allocate it with device=solver.device")

    # ------------------------------------------------------------ state access
    phi = property(lambda self: self.state.phi, doc="Potential at the current level (device).")
    phi_n = property(lambda self: self.state.phi_n)
    phi_n1 = property(lambda self: self.state.phi_n1)
    phi_n2 = property(lambda self: self.state.phi_n2)
    gam = property(lambda self: self.state.gam, doc="Wake jump Gamma on the cut (device).")
    gam_n = property(lambda self: self.state.gam_n)
    gam_n1 = property(lambda self: self.state.gam_n1)
    gam_te = property(lambda self: self.state.gam_te, doc="Gamma at each trailing edge (device).")
    q = property(lambda self: self.state.q, doc="Motion amplitudes at the current level (device).")
    q_dot = property(lambda self: self.state.q_dot)

    @property
    def tau(self) -> float:
        """tau of the current level (reads the device clock)."""
        return float(self.state.clock.numpy()[0])

    @property
    def steps_taken(self) -> int:
        return int(self.state.counters.numpy()[CT_STEP])

    def save_state(self) -> FlowState:
        """A snapshot of the flow state (device copies)."""
        return self.state.copy()

    def load_state(self, state: FlowState) -> None:
        """Copy ``state`` (from :meth:`save_state`) into the live state."""
        self.state.assign(state)

    # ------------------------------------------------------------ motion
    def set_motion_shapes(self, h, hx) -> None:
        """Motion shapes on the (i, j) points of the cut: deflection h (up +) and dh/dx,
        (n_shapes, nx, ny) each; q and q_dot become n_shapes long (zeros)."""
        h = np.asarray(h, dtype=float)
        hx = np.asarray(hx, dtype=float)
        m = max(h.shape[0], 1)
        pad = lambda a: a if a.shape[0] else np.zeros((1,) + self.shape[:2])  # noqa: E731
        self.shape_h = wp.array(pad(h), dtype=wp.float64, device=self.device)
        self.shape_hx = wp.array(pad(hx), dtype=wp.float64, device=self.device)
        self.state.q = wp.zeros(m, dtype=wp.float64, device=self.device)
        self.state.q_dot = wp.zeros(m, dtype=wp.float64, device=self.device)
        self._graphs.clear()

    def rigid_shapes(self, kind: str, pitch_axis: float = 0.25):
        """(h, dh/dx) of a rigid pitch (per radian, nose up, about x = pitch_axis) or plunge."""
        return rigid_shapes(self.grid, kind, pitch_axis)

    def update_tangency(self) -> None:
        """w_up, w_lo and the body's motion from the static tangency and q, q_dot."""
        s = self.state
        wp.launch(KC.tangency_kernel, dim=self.shape[:2],
                  inputs=[self.w_up_static_dev, self.w_lo_static_dev, self.shape_h, self.shape_hx,
                          s.q, s.q_dot, self.w_up, self.w_lo, self.tsp_grid.body_w],
                  device=self.device)

    # ------------------------------------------------------------ the time scheme
    def _write_scheme(self, weights, dt: float, alpha_pseudo: float, pseudo, first=None,
                      predict: int = 0) -> None:
        """Time weights (``first``: those of a step from rest, default the same), dt,
        alpha_p and the pseudo-time sequence (theta_p; inf: none) into the device arrays
        (the state, clock and counters included, is kept)."""
        ts = np.zeros(TS_SIZE)
        w = np.r_[weights["a"], weights["b"]]
        ts[TS_A0:TS_A0 + 7] = w / np.r_[[dt] * 3, [dt * dt] * 4]  # the kernels' scaled form
        ts[TS_REGULAR:TS_REGULAR + 7] = w
        ts[TS_FIRST:TS_FIRST + 7] = w if first is None else np.r_[first["a"], first["b"]]
        ts[TS_DT] = dt
        ts[TS_ALPHA_P] = alpha_pseudo
        ts[TS_RELAX] = 1.0
        ts[TS_DOWNSTREAM] = {"implicit": 1.0, "lagged": 0.0}[self.DOWNSTREAM_ROW]
        ts[TS_PREDICT] = predict
        if self.tsp_grid.nonreflecting == 1:
            ts[TS_OUTER_M] = math.sqrt(self.coefficients.A)
            if self.coefficients.E < 0.0:   # supersonic free stream: the Mach waves leave too
                ts[TS_OUTER_BETA] = math.sqrt(-self.coefficients.E)
        ts[TS_NONREFLECT] = ts[TS_OUTER_M] * ts[TS_A0]
        pseudo = np.asarray(pseudo, dtype=float).ravel()
        if not 1 <= pseudo.size <= PSEUDO_CAPACITY:
            raise ValueError(f"pseudo-time sequence of {pseudo.size}: 1 to {PSEUDO_CAPACITY} values")
        inv = np.zeros(PSEUDO_CAPACITY)
        inv[:pseudo.size] = np.where(np.isfinite(pseudo), 1.0 / pseudo, 0.0)
        self.inv_pseudo.assign(inv)
        ts[TS_NSEQ] = pseudo.size
        self.scheme.assign(ts)
        c = self.state.counters.numpy().copy()
        c[CT_ITER] = 0
        self.state.counters.assign(c)

    def set_time_weights(self, weights, dt: float, alpha_pseudo: float = 0.0,
                         pseudo=(math.inf,)) -> None:
        """Set the time-difference weights (``STEADY``, ``BDF1``, ``BDF2``), dt, the
        pseudo-time delta_xi weight and the pseudo-time sequence directly (default: none;
        kernel tests; runs use :meth:`set_time_step` and :meth:`steady`)."""
        self._write_scheme(weights, float(dt), float(alpha_pseudo), pseudo)

    def set_time_step(self, dt: float, scheme: str = "dual", subiterations: int = 0,
                      tolerance: float = TimeStep.tolerance,
                      max_subiterations: int = TimeStep.max_subiterations,
                      first_guess: str = TimeStep.first_guess) -> TimeStep:
        """Configure the time step (see :class:`TimeStep`); the state is kept."""
        ts = TimeStep(float(dt), scheme, int(subiterations), float(tolerance),
                      int(max_subiterations), str(first_guess))
        if (ts.scheme == "dual" and 0 < ts.subiterations < QUADRATIC_MIN_SUBITERATIONS
                and ts.first_guess == "quadratic"):
            warnings.warn(
                f"{ts.subiterations} fixed sub-iterations a step from the quadratic first guess: "
                f"on the 2-D flat plate 1 to {QUADRATIC_MIN_SUBITERATIONS - 1} grew without "
                "bound (docs/validation/flow.md, "
                f"section 6); take 0 (automatic), at least {QUADRATIC_MIN_SUBITERATIONS} (a whole "
                "cycle of the pseudo-time sequence), or first_guess 'linear' or 'old level'",
                stacklevel=2)
        self._apply_time_step(ts)
        return ts

    def _apply_time_step(self, ts: TimeStep) -> None:
        """Write ``ts``'s weights and pseudo-time sequence (a steady march puts the step
        back this way, without set_time_step's warnings again)."""
        self.time_step = ts
        pseudo = [math.inf] if ts.scheme == "af" else self.adi_parameters()
        self._write_scheme(BDF2, ts.dt, 0.0, pseudo, first=BDF1,
                           predict=FIRST_GUESSES[ts.first_guess] if ts.scheme == "dual" else 0)
        self._graphs.pop("step", None)

    def start_from_rest(self) -> None:
        """Make the current state the whole past (the flow was at rest in it before tau):
        the earlier time levels become copies of phi and of Gamma, and the next step is
        taken from rest (first-order weights: its history is one level)."""
        s = self.state
        for a in (s.phi_n, s.phi_n1, s.phi_n2):
            wp.copy(a, s.phi)
        for a in (s.gam_n, s.gam_n1):
            wp.copy(a, s.gam)
        c = s.counters.numpy().copy()
        c[CT_REST] = 1
        s.counters.assign(c)

    def set_step_hooks(self, pre=(), post=()) -> None:
        """Launch callables run in every step: ``pre`` after the clock advances (set the
        motion q, q_dot at the new time), ``post`` after the sub-iterations (record loads).
        They become part of the captured step, so they may only launch kernels."""
        self._pre_step, self._post_step = list(pre), list(post)
        self._graphs.pop("step", None)

    # ------------------------------------------------------------ launching
    def iterate(self) -> None:
        """One factored iteration with the current scheme (kernel launches only)."""
        for _, launch in self.iteration_launches:
            launch()

    def _run(self, key, launches) -> None:
        """Run ``launches`` (a callable that launches kernels only). With graphs on, the
        first call launches them (compiling and loading every kernel), the second
        captures them under ``key``, and every call after replays the graph."""
        if not self.use_graphs:
            launches()
            return
        graph = self._graphs.get(key)
        if graph is None:
            if key not in self._warm:
                self._warm.add(key)
                launches()
                return
            try:
                with wp.ScopedCapture(device=self.device) as cap:
                    launches()
            except Exception as exc:  # e.g. a CUDA driver without conditional graph nodes
                import warnings
                warnings.warn(f"graph capture failed on {self.device} ({exc}); launching the "
                              "kernels directly from now on (the same results, slower)",
                              stacklevel=3)
                self.use_graphs = False
                launches()
                return
            graph = self._graphs[key] = cap.graph
        wp.capture_launch(graph)

    def iterations(self, n: int) -> None:
        """``n`` iterations with the current scheme (one replayed graph per block size)."""
        if n <= 0:
            return

        def block():
            for _ in range(n):
                self.iterate()
        self._run(("iterations", n), block)

    def begin_step(self) -> None:
        """The opening of a step (kernels only): shift the time levels, advance the clock,
        the ``pre`` hooks, the tangency from q, q_dot. With :meth:`subiterate` and
        :meth:`end_step`, a step taken in parts (the strongly coupled stepper updates q
        between sub-iterations); :meth:`step` is the three in one graph."""
        s = self.state
        wp.launch(KT.begin_step_kernel, dim=self.shape, inputs=[
            s.phi, s.phi_n, s.phi_n1, s.phi_n2, s.gam, s.gam_n, s.gam_n1, self.scheme, s.clock,
            s.counters],
            device=self.device)
        for launch in self._pre_step:
            launch()
        self.update_tangency()

    def subiterate(self, n: int) -> bool:
        """``n`` sub-iterations of the open step, then the correction check; True when the
        step meets the automatic rule (one flag read back)."""
        for _ in range(n):
            self.iterate()
        self._correction_check(self.time_step)
        return int(self.keep_going.numpy()[0]) == 0

    def end_step(self) -> None:
        """The close of a step: the sub-iteration log and the ``post`` hooks."""
        wp.launch(KT.log_subiterations_kernel, dim=1, inputs=[
            self.state.counters, self.norms, self.subiteration_log], device=self.device)
        for launch in self._post_step:
            launch()

    def _step_launches(self) -> None:
        ts, dev = self.time_step, self.device
        self.begin_step()
        if ts.scheme == "af":
            self.iterate()
            self._correction_check(ts)  # for the log only
        elif ts.automatic:
            cycle = int(self.STEADY_COUNT)
            wp.launch(KT.set_flag_kernel, dim=1, inputs=[self.keep_going, 1], device=dev)

            def sub_cycle():
                for _ in range(cycle):
                    self.iterate()
                self._correction_check(ts)
            wp.capture_while(self.keep_going, sub_cycle)
        else:
            for _ in range(ts.subiterations):
                self.iterate()
            self._correction_check(ts)
        self.end_step()

    def _correction_check(self, ts: TimeStep) -> None:
        """norms: the last correction and the change over the step; keep_going from them."""
        s, dev, sh = self.state, self.device, self.shape
        wp.launch(KR.max_abs_kernel, dim=sh[1:], inputs=[self.rhs, self.norms, 0], device=dev)
        wp.launch(KR.max_abs_difference_kernel, dim=sh[1:], inputs=[s.phi, s.phi_n, self.norms, 1],
                  device=dev)
        wp.launch(KT.subiteration_check_kernel, dim=1, inputs=[
            self.norms, s.counters, ts.tolerance, ts.max_subiterations, self.keep_going],
            device=dev)

    def step(self) -> None:
        """Advance one time step (:meth:`set_time_step` first); q, q_dot come from the
        ``pre`` hooks or, set on the host before the call, hold the motion at the new time."""
        if self.time_step is None:
            raise RuntimeError("set_time_step(dt, ...) before step()")
        self._run("step", self._step_launches)

    def capture(self) -> None:
        """Capture the time step now (otherwise done by the first :meth:`step`)."""
        if self.time_step is None:
            raise RuntimeError("set_time_step(dt, ...) before capture()")
        if "step" not in self._graphs:
            with wp.ScopedCapture(device=self.device) as cap:
                self._step_launches()
            self._graphs["step"] = cap.graph

    def subiterations_used(self, steps: int) -> np.ndarray:
        """(steps, 2) of the last ``steps`` steps: sub-iterations taken and the last
        correction over the step's change (the convergence ratio)."""
        log = self.subiteration_log.numpy()
        n = self.steps_taken
        rows = [(n - 1 - i) % log.shape[0] for i in range(min(steps, n))][::-1]
        return log[rows].copy()

    # ------------------------------------------------------------ checks
    def residual_norm(self) -> float:
        """max |R| over the grid (one scalar copied to the host)."""
        self.norm.zero_()
        wp.launch(KR.max_abs_kernel, dim=self.shape[1:], inputs=[self.res, self.norm, 0],
                  device=self.device)
        return float(self.norm.numpy()[0])

    def max_abs_phi(self) -> float:
        """max |phi| (a NaN gives 1e308; one scalar copied to the host)."""
        self.norm.zero_()
        wp.launch(KR.max_abs_kernel, dim=self.shape[1:], inputs=[self.state.phi, self.norm, 0],
                  device=self.device)
        return float(self.norm.numpy()[0])

    def is_finite(self) -> bool:
        return self.max_abs_phi() < 1e300

    # ------------------------------------------------------------ steady flow
    @property
    def steady_alpha(self) -> float:
        """Default alpha_p = STEADY_ALPHA_H / (finest x spacing in chords)."""
        return self.STEADY_ALPHA_H / float(np.min(np.diff(self.grid.xi)) * self.grid.chord.min())

    @property
    def march_theta_min(self) -> float:
        """Smallest theta of the adaptive march: MARCH_THETA_LOW over the largest
        eigenvalue scale of the factors, max(1/(c dxi^2), c/dy^2, c/dz^2) on the finest
        cells (the classic ADI rule: the sequence's low end damps the grid's
        highest-frequency error; the slender body alone, dz = R/4, needs 1e-4 where the
        wing grids take 1e-3)."""
        g = self.grid
        c_lo, c_hi = float(np.min(g.chord)), float(np.max(g.chord))
        lam = 1.0 / (c_lo * float(np.min(np.diff(g.xi))) ** 2)
        for coords in (g.y, g.z):
            if len(coords) > 1:
                lam = max(lam, c_hi / float(np.min(np.diff(coords))) ** 2)
        return min(self.MARCH_THETA_LOW / lam, 0.1 * self.MARCH_THETA_START)

    @classmethod
    def adi_parameters(cls, count: int | None = None, theta_range=None):
        """Geometric sequence of pseudo-time parameters theta, cycled by :meth:`steady`
        and by dual-time sub-iterations."""
        lo, hi = theta_range or cls.STEADY_THETA
        n = count or cls.STEADY_COUNT
        return lo * (hi / lo) ** (np.arange(n) / (n - 1))

    def steady(self, max_iterations: int | None = None, tolerance: float | None = None,
               check_every: int = 10, parameters=None, alpha_pseudo: float | None = None,
               progress=None) -> SteadyResult:
        """March the steady equation (time terms off) to ``tolerance`` in max |R|.

        Checks (one host read of max |R| and of Gamma) every ``check_every`` iterations;
        ``progress(iteration, residual)`` is called at each. ``parameters`` given: that
        fixed pseudo-time sequence, cycled (and ``alpha_pseudo``, default
        STEADY_ALPHA_H); not given: the adaptive march (see MARCH_* above: blocks of
        iterations Anderson-mixed, theta_max cut on divergence or stall; it reads max |R|
        every MARCH_CHECK_EVERY iterations, whole cycles of its sequence, whatever
        ``check_every``, which then sets only how often ``progress`` is called; the state
        kept at the lowest max |R| so far).
        The converged state becomes the rest state of a following time march
        (:meth:`start_from_rest`).
        """
        tm = self.case.time
        max_iterations = tm.steady_steps if max_iterations is None else max_iterations
        tolerance = tm.steady_tolerance if tolerance is None else tolerance
        # a supersonic free stream keeps the fixed sequence: the slow creep of its
        # trailing-edge shocks reads as a stall to the adaptive march (M 1.141 section:
        # stuck at max |R| 0.4 with theta cut to its floor; fixed: 1e-9 in 10 400)
        adaptive = parameters is None and self.coefficients.E > 0.0
        mixed_late = parameters is None and not adaptive and bool(self.MARCH_ANDERSON) \
            and self.SUPERSONIC_MIX_BELOW > 0.0
        if parameters is None and not adaptive:
            parameters = self.adi_parameters()
        block = check_every   # iterations between two reads of max |R|
        mix = None
        if mixed_late:
            # blocks of two whole cycles (one map), mixed once max |R| is below
            # SUPERSONIC_MIX_BELOW: the shocks' creep first, then the slow modes
            block = 2 * len(parameters)
            mix = self._steady_mixing()
            mixing, r_mixed = False, math.inf
        if adaptive:
            # the march decides on its own cadence, whatever the caller's progress
            # interval (at checks every 50, as `aerowarp run` asks, theta_max grew five
            # times slower: the AR 5 wing took 1050 iterations instead of 630)
            block = self.MARCH_CHECK_EVERY
            alpha_pseudo = (self.steady_alpha * self.MARCH_ALPHA_H / self.STEADY_ALPHA_H
                            if alpha_pseudo is None else alpha_pseudo)
            ctl = _MarchControl(self, alpha_pseudo)
            mix = self._steady_mixing()
            if mix is not None:
                mix.reset()
                ctl.changed = False
        else:
            alpha_pseudo = self.steady_alpha if alpha_pseudo is None else alpha_pseudo
            self._write_scheme(STEADY, 1.0, alpha_pseudo, np.asarray(parameters))
        out = SteadyResult(0, False)
        j_mid = int(np.argmax(self.grid.span_mask)) if self.grid.span == "2d" else \
            int(np.argmin(np.abs(self.grid.y - 0.5 * self.grid.planform.right.tip_y)))
        it = reported = 0
        try:
            while it < max_iterations:
                n = min(block, max_iterations - it)
                self.iterate_block(n)
                it += n
                r = self.residual_norm()
                if not self.is_finite():  # the last update may have gone where R did not
                    r = math.inf
                seen = r
                if adaptive and ctl.check(r, it):
                    r = ctl.best   # put back: the lowest-residual state is the current one
                out.residual.append((it, r))
                out.circulation.append((it, float(self.state.gam_te.numpy()[j_mid])))
                done = r < tolerance or it >= max_iterations or not math.isfinite(seen)
                if progress is not None and (done or it - reported >= check_every):
                    progress(it, seen)
                    reported = it
                if not math.isfinite(r) or r > 1e300:
                    raise NonFiniteFlowError(f"steady march went non-finite at iteration {it}")
                if r < tolerance:
                    out.converged = True
                    break
                if adaptive and mix is not None and not done:
                    if ctl.changed:   # another sequence, or the state put back
                        mix.reset()
                        ctl.changed = False
                    else:
                        mix.update()   # the next block starts from the mixed state
                elif mixed_late and not done:
                    if not mixing and r < self.SUPERSONIC_MIX_BELOW:
                        mixing, r_mixed = True, r
                        mix.reset()
                    elif mixing and r > self.MARCH_RISE * r_mixed:
                        r_mixed = r    # the mixture went astray: start the history again
                        mix.reset()
                    elif mixing:
                        r_mixed = min(r_mixed, r)
                        mix.update()
            if adaptive and not out.converged and ctl.best < r:
                ctl.restore()   # end on the lowest-residual state met (the record says so)
                out.residual[-1] = (it, ctl.best)
                out.circulation[-1] = (it, float(self.state.gam_te.numpy()[j_mid]))
            out.iterations = it
            if adaptive:
                out.theta_max = ctl.history
            if mix is not None:
                out.mixed = mix.mixes
            return out
        finally:
            self.start_from_rest()
            if self.time_step is not None:  # back to the unsteady scheme
                self._apply_time_step(self.time_step)

    def _steady_mixing(self):
        """A steady march's :class:`~aerowarp.anderson.AndersonMixing` of phi, Gamma and
        Gamma_TE (None when MARCH_ANDERSON is 0). Allocated for the march and released
        with it, so a time march after it keeps its own footprint (19 copies of the state
        at depth 8)."""
        depth = self.MARCH_ANDERSON
        if not depth:
            return None
        s = self.state
        return AndersonMixing([s.phi, s.gam, s.gam_te], depth, self.device)

    def iterate_block(self, n: int) -> None:
        """``n`` steady iterations between two checks (a replayed graph when enabled)."""
        self.iterations(n)

    # ------------------------------------------------------------ outputs
    def surface_cp(self):
        """(Cp upper, Cp lower) at every (i, j) of the cut at the current level, as new
        NumPy arrays."""
        self.launch_surface_cp()
        return self.cp_up.numpy().copy(), self.cp_lo.numpy().copy()

    def launch_surface_cp(self) -> None:
        """Cp on both sides of the cut into ``cp_up``, ``cp_lo`` (kernel only)."""
        s = self.state
        wp.launch(KL.surface_cp_kernel, dim=self.shape[:2],
                  inputs=[s.phi, s.phi_n, s.phi_n1, self.tsp_grid, self.scheme, self.w_up, self.w_lo,
                          self.cp_up, self.cp_lo], device=self.device)

    def point_areas(self) -> np.ndarray:
        return L.point_areas(self.grid)

    def span_weights(self) -> np.ndarray:
        return L.span_weights(self.grid)

    def total_loads(self, cl, cm):
        """CL and CM (per reference chord) from sectional cl, cm (:func:`aerowarp.loads.total_loads`)."""
        return L.total_loads(self.grid, cl, cm)

    def section_loads(self, x_axis: float = 0.25):
        """Sectional cl(y) and cm(y) at the current level about x = x_axis (nose-up +),
        per local chord."""
        cpu, cpl = self.surface_cp()
        return L.section_loads(self.grid, cpu, cpl, x_axis)

    def record_loads(self, history, n: int, x_axis: float = 0.25) -> None:
        """Sectional cl, cm at the current level into device array history[n] (no host copy)."""
        self._same_device(history, "history")
        self.launch_surface_cp()
        wp.launch(KL.section_loads_kernel, dim=self.shape[1], inputs=[
            self.cp_up, self.cp_lo, self.tsp_grid, self.x_le, float(x_axis), history, n],
            device=self.device)

    def generalized_forces(self, shapes_h, out=None, strips=None):
        """sum(h_m Delta Cp dA) for each shape m (chords^2; times q_inf c^2 for a force).

        ``shapes_h``: device array (n_modes, nx, ny). A sum per station, then over the
        stations, in a fixed order (bit-reproducible). Kernel launches only when ``out``
        (n_modes) and ``strips`` (n_modes, ny) device arrays are given; returns ``out``.
        """
        self._same_device(shapes_h, "shapes_h")
        m = shapes_h.shape[0]
        out = wp.zeros(m, dtype=wp.float64, device=self.device) if out is None else out
        if strips is None:
            strips = wp.zeros((m, self.shape[1]), dtype=wp.float64, device=self.device)
        self.launch_surface_cp()
        wp.launch(KL.generalized_force_strips_kernel, dim=strips.shape, inputs=[
            self.cp_up, self.cp_lo, self.tsp_grid, self.point_area, shapes_h, strips],
            device=self.device)
        wp.launch(KL.sum_strips_kernel, dim=m, inputs=[strips, out], device=self.device)
        return out

    def phi_t(self) -> np.ndarray:
        """phi_tau at the current level (host array; zeros for steady flow)."""
        ts = self.scheme.numpy()
        s = self.state
        if ts[TS_A0] == 0.0:
            return np.zeros(self.shape)
        return (ts[TS_A0] * s.phi.numpy() + ts[TS_A0 + 1] * s.phi_n.numpy()
                + ts[TS_A0 + 2] * s.phi_n1.numpy())  # the weights are a_k / dt

    def body_surface(self, unsteady: bool = False):
        """The body's surface read-out (:class:`aerowarp.body.BodySurface`) at the current
        level; ``unsteady`` includes phi_tau and the body's motion in Cp."""
        if self.body_condition is None:
            raise ValueError("this case has no [body]")
        from .body import body_surface
        return body_surface(self.grid, self.body_condition, self.state.phi.numpy(),
                            math.radians(self.case.flow.alpha_deg), self.case.flow.mach,
                            motion=self.tsp_grid.body_w.numpy() if unsteady else None,
                            phi_t=self.phi_t() if unsteady else None)


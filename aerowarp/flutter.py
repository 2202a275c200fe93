"""Flutter boundaries: responses along a sweep of the free stream, their damping, the point
where the least-damped mode's damping crosses zero.

At one Mach number the steady TSP flow does not depend on the dynamic pressure (the
equation is nondimensional; only the structure sees q_inf), so each Mach's steady flow
is computed once and every response of the sweep restarts from it. The responses are
independent and run in parallel on dask.distributed: a local cluster of one worker
process per core by default (``jobs``), or an existing cluster (``scheduler``, its
address); ``jobs = 1`` runs them here, one after the other, with the same results. A
worker keeps its flow solver (grid, compiled kernels, captured graphs) between the
points it runs.

The flutter point: the first sign change (+ to -) of the least-damped mode's damping
ratio along the sweep, linearly interpolated, then refined by secant steps (``refine``
more responses, each at the secant root of the two nearest points bracketing it).

Each finished response is kept in the sweep's directory (``point_*.pkl``, keyed by a hash
of its whole case); a sweep run again over the same directory takes them from there
instead of running them again (``resume``), so that a sweep cut short loses only the
responses under way.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import pickle
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .units import length_to_si

__all__ = ["SWEEP_VARIABLES", "FlutterPoint", "FlutterSweep", "flutter_sweep", "sweep_case",
           "response_point", "find_crossing", "FlutterError"]

SWEEP_VARIABLES = {
    "speed_index": "flutter speed index U / (b omega_alpha sqrt(mu)) (a typical section, or "
                   "a modal model with [structure.speed_index]) at the case's density",
    "dynamic_pressure": "dynamic pressure (Pa or psi) at the case's speed of sound: U fixed by "
                        "the Mach number, the density varies",
    "altitude": "standard-atmosphere altitude (m or ft): speed of sound and density vary",
    "velocity": "free-stream speed (m/s or ft/s) at the case's density",
}


class FlutterError(ValueError):
    """A sweep that cannot be run, with one message saying why."""


def sweep_case(case, variable: str, value: float, mach: float | None = None):
    """``case`` with its free stream given by ``variable`` = ``value`` (and ``mach``); the
    quantities a sweep holds fixed (speed of sound, density) are the case's."""
    if variable not in SWEEP_VARIABLES:
        raise FlutterError(f"sweep variable must be one of {', '.join(SWEEP_VARIABLES)}; got "
                           f"{variable!r}")
    f = case.flow
    new = dict(dynamic_pressure=None, altitude=None, velocity=None, speed_index=None,
               speed_of_sound=None, density=None)
    new[variable] = float(value)
    if variable == "dynamic_pressure":
        if f.speed_of_sound is None:
            raise FlutterError(f"{case.path}: a dynamic-pressure sweep needs flow.speed_of_sound "
                               "(held fixed, with the Mach number: U fixed, the density varies)")
        new["speed_of_sound"] = f.speed_of_sound
    if variable == "velocity":
        if f.density is None:
            raise FlutterError(f"{case.path}: a velocity sweep needs flow.density (held fixed)")
        new["density"] = f.density
    if variable == "speed_index":
        if case.structure.source != "section" and (case.structure.speed_index is None
                                                   or f.density is None):
            raise FlutterError(f"{case.path}: a speed-index sweep of a modal model needs its "
                               "reference ([structure.speed_index]: semichord, frequency, "
                               "mass_ratio) and flow.density (held fixed)")
        new["density"] = f.density
    if mach is not None:
        new["mach"] = float(mach)
    if case.structure.source == "none":
        raise FlutterError(f"{case.path}: a flutter sweep needs a [structure]")
    if case.motion.kind != "none":
        raise FlutterError(f"{case.path}: a flutter sweep runs free responses; remove [motion]")
    return dataclasses.replace(case, flow=dataclasses.replace(f, **new))


# ---------------------------------------------------------------- one response
_SOLVERS = {}   # per process: (grid key) -> FlowSolver, kept between the points it runs
# the line solves of a batch's members: Thomas lines (no partitioned sweeps). Side by side
# the members fill the GPU, so the partition's added passes only cost: on an H100 the
# paper grid's coupled step took 59.6 against 48.9 us a case-iteration at B = 8 with them
# (docs/benchmarks/batch_h100_0.6.0.txt)
BATCH_PARTITION_AXES = ""


def _solver(case, device):
    from .grid import build_grid
    from .solver import FlowSolver
    key = (repr(case.grid), repr(case.wing), repr(case.body), case.flow.mach, case.flow.alpha_deg,
           case.flow.coefficients, case.flow.gamma, device)
    if key not in _SOLVERS:
        _SOLVERS.clear()                   # one solver a process at a time
        _SOLVERS[key] = FlowSolver(case, build_grid(case), device=device)
    return _SOLVERS[key]


def steady_state(case, device="cpu"):
    """(facts, arrays) of the steady flow of ``case`` (its Mach number): the flow state as
    host arrays, sent to every response of the sweep (no shared file system needed)."""
    solver = _solver(case, device)
    for a in solver.state.arrays().values():   # from rest, whatever this process ran before:
        a.zero_()                              # the same steady flow in every process
    solver.update_tangency()                   # the undeformed wing (q = 0), not the last one
    if case.structure.start == "held":     # the same held flow for every point of the sweep
        from .aeroelastic import hold_initial_shape
        hold_initial_shape(case, solver)
    # this case's limits: a process's solver is kept across cases of the same grid and flow
    res = solver.steady(case.time.steady_steps, case.time.steady_tolerance)
    facts = {"iterations": res.iterations, "converged": res.converged,
             "final_residual": res.residual[-1][1] if res.residual else None}
    return facts, solver.state.numpy()


def response_point(case, variable: str, value: float, steady: dict, device="cpu") -> dict:
    """The coupled response at ``variable`` = ``value`` from the steady state ``steady``
    (:func:`steady_state`'s arrays): its record and identified damping (a picklable dict;
    the driver writes the files)."""
    import time
    import warnings

    from .aeroelastic import free_stream
    t0 = time.time()
    pc = sweep_case(case, variable, value)
    solver = _solver(pc, device)
    free = free_stream(pc)
    from .run import RunError, RunInterrupted
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            ae, cs, free, history, ident = _run_from(pc, solver, steady, free)
        except RunInterrupted:        # stopped by a signal: the sweep stops, nothing is kept
            raise
        except RunError as exc:       # a response that went non-finite: a point without damping
            return _failed_record(pc, variable, value, free, exc, caught, time.time() - t0)
    return _response_record(pc, variable, value, free, ae, cs, history, caught,
                            time.time() - t0)


def _failed_record(pc, variable, value, free, error, caught, seconds) -> dict:
    return {"variable": variable, "value": float(value), "mach": pc.flow.mach,
            "velocity": free.velocity, "density": free.density,
            "dynamic_pressure": free.dynamic_pressure if math.isfinite(free.density)
            else None, "error": str(error), "damping_ratio": None, "frequency": None,
            "frequency_rad_per_s": None, "modes": [], "poles": [], "names": [],
            "steps": 0, "wall_seconds": seconds, "worker_pid": os.getpid(),
            "warnings": sorted({str(w.message) for w in caught})}


def _response_record(pc, variable, value, free, ae, cs, history, caught, seconds) -> dict:
    h = history.trimmed()
    ts = cs.equations.time_scale
    out = {"variable": variable, "value": float(value), "mach": pc.flow.mach,
           "velocity": free.velocity, "density": free.density,
           "dynamic_pressure": free.dynamic_pressure if math.isfinite(free.density) else None,
           "seconds_per_tau": ts, "dt": ae.dt, "steps": int(h.rows - 1),
           "stopped_early": ae.stopped, "names": list(cs.equations.names),
           "warnings": sorted({str(w.message) for w in caught}),
           "wall_seconds": seconds, "worker_pid": os.getpid(),
           "history": h.arrays()}
    gm = getattr(cs.model, "generalized_masses", None)   # modal models: the energy weights
    if gm is not None and len(gm) == len(out["names"]):
        out["generalized_masses"] = [float(m) for m in gm]
    _identify(out)
    return out


def response_points(cases, variable: str, values, steadies, device="cpu",
                    together: bool | None = None) -> list:
    """The responses of a batch (``cases[i]`` at ``variable`` = ``values[i]`` from the
    steady arrays ``steadies[i]``: any mix of Mach numbers, pressures and modes) in one
    process. On a CUDA device each member has its own flow solver and stream and the
    members march in lockstep (:func:`aerowarp.aeroelastic.march_together`), their
    graphs side by side on the GPU; elsewhere they run one after another (the CPU has
    one thread a process: its parallelism is the sweep's worker processes). Each member
    is computed as :func:`response_point` computes it alone (tests/test_batch.py).
    ``wall_seconds`` of a member is the batch's wall time. ``together``: march in
    lockstep (default: on CUDA devices only; on the CPU it changes nothing but the order
    of the work, which the tests use to show the members do not touch each other)."""
    import time
    import warnings

    import warp as wp

    from .aeroelastic import AeroelasticHistory, free_stream, from_case, march_together
    from .grid import build_grid
    from .run import _fill_subiterations
    from .solver import FlowSolver
    cases, values, steadies = list(cases), list(values), list(steadies)
    cuda = wp.get_device(device).is_cuda
    if not (cuda if together is None else together) or len(cases) <= 1:
        return [response_point(c, variable, v, s, device)
                for c, v, s in zip(cases, values, steadies)]
    t0 = time.time()
    grids, members, out = {}, [], [None] * len(cases)
    for i, (case, value, steady) in enumerate(zip(cases, values, steadies)):
        pc = sweep_case(case, variable, value)
        free = free_stream(pc)
        key = repr(pc.grid), repr(pc.wing), repr(pc.body)
        if key not in grids:
            grids[key] = build_grid(pc)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            solver = FlowSolver(pc, grids[key], device=device,
                                partition_axes=BATCH_PARTITION_AXES)
            ae, cs, free = from_case(_start_from(pc, solver, steady), solver, free)
        history = AeroelasticHistory.empty(ae.default_steps, ae.n)
        ae.record(history)
        members.append(dict(i=i, pc=pc, value=value, free=free, ae=ae, cs=cs,
                            history=history, caught=list(caught),
                            stream=wp.Stream(device) if cuda else None))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        errors = march_together([m["ae"] for m in members],
                                [m["ae"].default_steps for m in members],
                                [m["history"] for m in members],
                                [m["stream"] for m in members])
    wp.synchronize_device(device)
    seconds = time.time() - t0
    for m, err in zip(members, errors):
        notes = m["caught"] + ([w for w in caught if m["ae"].stopped and
                                str(w.message) == m["ae"].stopped])
        if err is not None:
            out[m["i"]] = _failed_record(m["pc"], variable, m["value"], m["free"],
                                         f"{m['pc'].path}: {err}", notes, seconds)
            continue
        _fill_subiterations(m["ae"].flow, m["history"])
        rec = _response_record(m["pc"], variable, m["value"], m["free"], m["ae"], m["cs"],
                               m["history"], notes, seconds)
        rec["batch"] = len(members)
        out[m["i"]] = rec
    return out


def _identify(p: dict) -> dict:
    """Fill in the damping and frequencies of a response from its record (``tau``, ``q``).
    The sweep does it again in the driving process, so that a parallel sweep's numbers
    are those of a serial one (a worker's BLAS threads would change the SVD's round-off)."""
    from .analysis.damping import identify_response
    if "history" not in p:            # a failed response
        return p
    gm = p.get("generalized_masses")
    ident = identify_response(p["history"]["tau"], p["history"]["q"], names=p["names"],
                              weights=None if gm is None else np.sqrt(gm))
    ld = ident.get("least_damped") or {}
    p.update(damping_ratio=ld.get("damping_ratio"), frequency=ld.get("frequency"),
             frequency_rad_per_s=None if not ld else ld["frequency"] / p["seconds_per_tau"],
             modes=ident["modes"], poles=ident.get("poles", []), fit_residual=ident["residual"])
    if p.get("stopped_early") and not (p["damping_ratio"] is not None and p["damping_ratio"] < 0):
        # the march stopped on a diverging response whose record is too short (or too
        # non-oscillatory: static divergence) for the fit to see the growth: unstable
        p["identified_damping_ratio"] = p["damping_ratio"]
        p["damping_ratio"] = -1.0
        p["warnings"] = p.get("warnings", []) + [
            "the response diverged before the fit could measure its growth; counted as "
            "unstable (damping ratio -1) in the flutter search"]
    return p


def _start_from(case, solver, steady: dict):
    """The solver at the steady state, its motion arrays sized for this structure (the
    steady file holds q0 for a held start); returns the case without checkpoints (a
    sweep's response keeps no files)."""
    n = 2 if case.structure.source == "section" else case.structure.modes_kept
    shape = solver.shape[:2]
    solver.set_motion_shapes(np.zeros((n,) + shape), np.zeros((n,) + shape))
    if np.shape(steady["q"]) != (n,):   # an impulsive start's steady flow: q sized otherwise
        steady = dict(steady, q=np.zeros(n), q_dot=np.zeros(n))
    solver.state.load_numpy(steady)
    solver.start_from_rest()
    return dataclasses.replace(case, output=dataclasses.replace(case.output, checkpoint_every=0))


def _run_from(case, solver, steady: dict, free):
    """run_aeroelastic from a steady state (:func:`_start_from`)."""
    from .run import run_aeroelastic
    return run_aeroelastic(_start_from(case, solver, steady), solver, None, False, free=free)


# ---------------------------------------------------------------- the crossing
def find_crossing(values, damping):
    """(value, index) of the first + to - sign change of ``damping`` along increasing
    ``values`` (linear interpolation), or (None, None)."""
    v = np.asarray(values, dtype=float)
    z = np.asarray([np.nan if d is None else d for d in damping], dtype=float)
    order = np.argsort(v)
    v, z = v[order], z[order]
    for i in range(len(v) - 1):
        if np.isfinite(z[i]) and np.isfinite(z[i + 1]) and z[i] > 0.0 >= z[i + 1]:
            return float(v[i] + (v[i + 1] - v[i]) * z[i] / (z[i] - z[i + 1])), i
    return None, None


@dataclass
class FlutterPoint:
    mach: float
    variable: str
    value: float | None            # the sweep variable at flutter
    frequency: float | None = None  # omega_f c / U = k_f (full chord)
    frequency_rad_per_s: float | None = None
    velocity: float | None = None
    density: float | None = None
    dynamic_pressure: float | None = None
    speed_index: float | None = None
    frequency_ratio: float | None = None   # omega_f / omega_alpha of the speed index's reference
    bracket: tuple = ()
    refined: int = 0


@dataclass
class FlutterSweep:
    variable: str
    points: list = field(default_factory=list)     # response_point dicts, all Machs
    flutter: list = field(default_factory=list)    # FlutterPoint per Mach
    steady: dict = field(default_factory=dict)

    @property
    def meaning(self) -> str:
        return SWEEP_VARIABLES[self.variable]


def _interp(a, b, frac):
    if a is None or b is None:
        return None
    return a + (b - a) * frac


BRANCH_RATIO = 1.5   # a pole within this factor of a frequency is on its branch


def _on_branch(p: dict, omega: float):
    """(damping ratio, omega c / U) of the pole of response ``p`` on the branch of
    ``omega`` (rad/s): the largest-amplitude pole within BRANCH_RATIO of it, or None."""
    poles = [q for q in p.get("poles") or [] if q.get("frequency", 0.0) > 0.0]
    if not poles or not omega or not p.get("seconds_per_tau"):
        return None
    top = max(max(q["amplitude"]) for q in poles)
    near = [q for q in poles if max(q["amplitude"]) >= 1e-3 * top and
            abs(math.log(q["frequency"] / p["seconds_per_tau"] / omega)) < math.log(BRANCH_RATIO)]
    if not near:
        return None
    q = max(near, key=lambda q: max(q["amplitude"]))
    return q["damping_ratio"], q["frequency"]


def _growing(p: dict):
    """rad/s of the strongest growing pole of response ``p`` (the one its record is made
    of), else of its least-damped pole: the flutter branch, read at a stable point by
    :func:`_on_branch`. (A weak pole can be the least damped: the rectangular wing-body of
    cases/paper at M 0.795, antisymmetric, q 3.84 psi: -0.37 at 0.139 per tau with 1 % of
    the amplitude of the -0.13 at 0.152 that dominates; read on 0.139, the stable point's
    branch at 0.224 fell outside BRANCH_RATIO.)"""
    grow = [q for q in p.get("poles") or [] if q.get("frequency", 0.0) > 0.0
            and q.get("damping_ratio", 0.0) < 0.0]
    if not grow or not p.get("seconds_per_tau"):
        return p.get("frequency_rad_per_s")
    return max(grow, key=lambda q: max(q["amplitude"]))["frequency"] / p["seconds_per_tau"]


def _flutter_point(case, variable, mach, pts, refined) -> FlutterPoint:
    """The zero crossing between the last stable and the first unstable response. The
    unstable end fixes the branch (its strongest growing pole); the stable end's damping
    and frequency are read on that branch when its record shows it (a lighter-damped other
    mode there would otherwise be mixed into the interpolation), else the bracket's middle
    stands for the crossing."""
    from .aeroelastic import free_stream, speed_index_reference
    pts = sorted(pts, key=lambda p: p["value"])
    value, i = find_crossing([p["value"] for p in pts], [p["damping_ratio"] for p in pts])
    if value is None:
        return FlutterPoint(mach, variable, None, refined=refined)
    a, b = pts[i], pts[i + 1]
    za, ka = a["damping_ratio"], a["frequency"]
    branch = _on_branch(a, _growing(b))
    if branch is None and b.get("poles"):
        # the stable end shows no pole on the flutter branch (it moved by more than
        # BRANCH_RATIO across a wide bracket, as in a bending-torsion coalescence): its
        # least-damped pole is another mode's, which says nothing of where the branch
        # crosses. The bracket's middle, at the unstable end's frequency; the refinement
        # bisects until both ends show the branch.
        value, ka = 0.5 * (a["value"] + b["value"]), b["frequency"]
    elif branch is not None and branch[0] > 0.0 and b["damping_ratio"] > -1.0:
        za, ka = branch
        value = a["value"] + (b["value"] - a["value"]) * za / (za - b["damping_ratio"])
    frac = (value - a["value"]) / (b["value"] - a["value"])
    fs = free_stream(sweep_case(case, variable, value, mach))
    ts_f = length_to_si(case.wing.chord_length, case.flow.units) / fs.velocity
    k = _interp(ka, b["frequency"], frac)
    fp = FlutterPoint(mach, variable, value, k, None if k is None else k / ts_f, fs.velocity,
                      fs.density if math.isfinite(fs.density) else None,
                      fs.dynamic_pressure if math.isfinite(fs.density) else None,
                      bracket=(a["value"], b["value"]), refined=refined)
    ref = speed_index_reference(case)
    if ref is not None:
        semichord, omega, mu = ref
        fp.speed_index = fs.velocity / (semichord * omega * math.sqrt(mu))
        if fp.frequency_rad_per_s is not None:
            fp.frequency_ratio = fp.frequency_rad_per_s / omega
    return fp


def next_refinement(case, variable, mach, pts):
    """The next response of a search: the secant through the two stable responses nearest
    the crossing (their damping read on the unstable end's branch) where it falls inside
    the bracket, else the bracket's interpolation. Interpolating alone keeps the far
    unstable end when the damping drops steeply past flutter (AGARD 445.6 at M 0.954:
    +0.0035, +0.0024, +0.0017 at V_I 0.306, 0.308, 0.310 against -0.13 at 0.398), and
    creeps toward the crossing."""
    fp = _flutter_point(case, variable, mach, pts, 0)
    if fp.value is None:
        return None
    lo, hi = fp.bracket
    pts = sorted(pts, key=lambda p: p["value"])
    unstable = next(p for p in pts if p["value"] == hi)
    omega = _growing(unstable)
    stable = [p for p in pts if p["value"] <= lo][-2:]
    if len(stable) == 2:
        z = []
        for p in stable:
            on = _on_branch(p, omega)
            z.append(on[0] if on is not None else None)   # both on the branch, or none
        (v1, z1), (v2, z2) = zip((p["value"] for p in stable), z)
        if z1 is not None and z2 is not None and z1 > z2 > 0.0:
            v = v2 + (v2 - v1) * z2 / (z1 - z2)
            if lo < v < hi:
                return v
    return fp.value


# ---------------------------------------------------------------- the sweep
class _Serial:
    def map(self, fn, *iterables):
        return [fn(*args) for args in zip(*iterables)]

    def as_completed(self, fn, *iterables):
        """(index, result) of each call as it finishes."""
        for i, args in enumerate(zip(*iterables)):
            yield i, fn(*args)

    def share(self, value):
        return value

    def close(self):
        pass


def source_fingerprint() -> str:
    """A hash of the aerowarp source this process runs (its .py files as imported here)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


_SOURCE = source_fingerprint()     # at import: the code this process loaded


def _worker_source() -> str:
    from . import __version__
    return f"{__version__} {_SOURCE}"


class _Dask:
    def __init__(self, jobs, scheduler, client=None):
        from dask.distributed import Client, LocalCluster
        self.own = client is None
        if client is not None:           # the caller's, shared with its other sweeps
            self.cluster, self.client = None, client
        elif scheduler:
            self.cluster = None
            self.client = Client(scheduler)
        else:
            self.cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                        dashboard_address=":0")
            self.client = Client(self.cluster)
        self._check_workers()

    def _check_workers(self) -> None:
        """Refuse workers that run other aerowarp code than this process: a case built here
        would be read there by other classes (a cluster's machines on another release, or
        the source edited since this process started)."""
        here = _worker_source()
        there = self.client.run(_worker_source)
        other = {w: v for w, v in there.items() if v != here}
        if other:
            w, v = next(iter(other.items()))
            self.close()
            raise FlutterError(f"the Dask worker {w} runs aerowarp {v.split()[0]} (source "
                               f"{v.split()[1]}), this process {here.split()[0]} (source "
                               f"{here.split()[1]}): {len(other)} of {len(there)} workers differ; "
                               "start the workers from the same installation (and restart a "
                               "sweep after editing aerowarp)")

    def map(self, fn, *iterables):
        futures = self.client.map(fn, *iterables, pure=False)
        return self.client.gather(futures)

    def as_completed(self, fn, *iterables):
        from dask.distributed import as_completed
        futures = self.client.map(fn, *iterables, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for f in as_completed(futures):
            yield index[f.key], f.result()

    def share(self, value):
        """One copy of ``value`` on every worker (the steady state of a Mach number), under
        a key of its own: a dict scattered as such would be keyed by its own keys ('phi',
        ...), the same for every Mach number and every sweep sharing the cluster, so that a
        response could start from another's steady flow."""
        return self.client.scatter([value], broadcast=True, hash=False)[0]

    def close(self):
        if self.own:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def point_key(case, variable: str, value: float, mach: float) -> str:
    """The hash that names a response's record in the sweep's directory: the whole case of
    the response (its free stream set), whatever file it came from."""
    from . import __version__    # a record of another release is not taken
    pc = dataclasses.replace(sweep_case(case, variable, value, mach), path="")
    return hashlib.sha1(f"{__version__} {pc!r}".encode()).hexdigest()[:16]


def steady_key(case, mach: float) -> str:
    """The hash that names a Mach number's kept steady flow: what the steady march depends
    on (grid, geometry, the flow's Mach, incidence and coefficients, the march's limits, a
    held start's structure), not the free stream's speed or density."""
    from . import __version__
    f = case.flow
    held = repr(case.structure) if case.structure.start == "held" else ""
    what = (__version__, repr(case.grid), repr(case.wing), repr(case.body), float(mach),
            f.alpha_deg, repr(f.coefficients), f.gamma, case.time.steady_steps,
            case.time.steady_tolerance, held)
    return hashlib.sha1(repr(what).encode()).hexdigest()[:16]


def _steady_file(out, case, mach) -> Path:
    return Path(out) / f"steady_M{mach:g}_{steady_key(case, mach)}.pkl"


def _point_file(out, case, variable, value, mach) -> Path:
    return Path(out) / (f"point_M{mach:g}_{variable}_{value:.6g}_"
                        f"{point_key(case, variable, value, mach)}.pkl")


def _load_point(path: Path):
    try:
        with open(path, "rb") as f:
            return pickle.load(f)
    except (OSError, pickle.UnpicklingError, EOFError):
        return None


def _save_point(path: Path, p: dict) -> None:
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as f:
        pickle.dump(p, f)
    os.replace(tmp, path)     # whole or absent, even when the sweep is killed here


def flutter_sweep(case, variable: str, values, machs=None, jobs: int | None = None,
                  scheduler: str | None = None, refine: int = 0, device: str = "cpu",
                  out_dir=None, log=print, resume: bool = True, client=None,
                  batch: int | None = None) -> FlutterSweep:
    """Responses of ``case`` at each of ``values`` of ``variable`` (and each Mach number of
    ``machs``, default the case's), the flutter point of each Mach, ``refine`` secant steps
    each. ``jobs``: local worker processes (default: the cores; 1: here, serially);
    ``scheduler``: the address of a running Dask scheduler instead; ``client``: a
    dask.distributed Client to use (and leave open), e.g. one that several sweeps run from
    threads share; ``resume``: take the
    responses already in ``out_dir`` from a sweep of the same case (module docstring);
    ``batch``: responses a task marches together (:func:`response_points`; default on a
    CUDA device :func:`default_batch`, 1 elsewhere)."""
    values = sorted(float(v) for v in values)
    if len(values) < 2:
        raise FlutterError("a flutter sweep needs at least two values of the sweep variable")
    machs = [case.flow.mach] if not machs else [float(m) for m in machs]
    from .aeroelastic import (FarFieldTooCoarseWarning, far_field_advice, free_stream,
                              pressure_wavelength)
    from .flow import tsp_coefficients
    from .grid import build_grid
    from .structure.from_case import structure_from_case
    shortest = math.inf
    for m in machs:   # refuse a bad sweep before any work: keys, grid, structure
        for v in (values[0], values[-1]):
            c = sweep_case(case, variable, v, m)
            eq = structure_from_case(c, free_stream(c)).equations
            shortest = min(shortest, pressure_wavelength(
                eq.in_vacuo_frequencies().max(), tsp_coefficients(m, case.flow.coefficients).A))
    advice = far_field_advice(build_grid(case), shortest)
    if advice:
        msg = f"{case.path}: the highest mode at the sweep's fastest end: {advice}"
        log("warning: " + msg)
        warnings.warn(msg, FarFieldTooCoarseWarning, stacklevel=2)
    out = Path(out_dir) if out_dir else Path(case.output.directory) / f"{case.case.name}_flutter"
    out.mkdir(parents=True, exist_ok=True)
    jobs = jobs or os.cpu_count() or 1
    if batch is None:
        batch = default_batch(build_grid(case), device)
    if int(batch) < 1:
        raise FlutterError(f"batch must be 1 or more, got {batch}")
    batch = int(batch)
    runner = _Serial() if (jobs == 1 and not scheduler and client is None) else \
        _Dask(jobs, scheduler, client)
    result = FlutterSweep(variable)
    refined = {}
    try:
        cases = {m: sweep_case(case, variable, values[0], m) for m in machs}
        kept = {m: _load_point(_steady_file(out, case, m)) if resume else None for m in machs}
        march = [m for m in machs if kept[m] is None]
        marched = runner.map(steady_state, [cases[m] for m in march],
                             [device] * len(march)) if march else []
        for m, fa in zip(march, marched):      # kept for a later sweep at this Mach
            _save_point(_steady_file(out, case, m), fa)
        got = dict(zip(march, marched))
        steady = [got.get(m) or kept[m] for m in machs]
        result.steady = {f"{m:g}": facts for m, (facts, _) in zip(machs, steady)}
        for m, (facts, _) in zip(machs, steady):
            r = facts["final_residual"]
            whence = "" if m in got else f" (kept from {_steady_file(out, case, m).name})"
            log(f"steady flow M {m:g}: {facts['iterations']} iterations, "
                f"{'converged' if facts['converged'] else 'NOT converged'} (max |R| "
                f"{'n/a' if r is None else f'{r:.2e}'}){whence}; every response at this "
                "Mach starts from it")
        states = {m: runner.share(arrays) for m, (_, arrays) in zip(machs, steady)}
        for m, (_, arrays) in zip(machs, steady):
            from .io import write_npz
            write_npz(out / f"steady_M{m:g}.npz", where=f"steady flow, M {m:g}", **arrays)
        tasks = [(m, v) for m in machs for v in values]
        log(f"flutter sweep: {len(tasks)} responses ({len(machs)} Mach x {len(values)} "
            f"{variable}) on {'1 process' if isinstance(runner, _Serial) else 'dask'}"
            + (f", {batch} a task side by side on {device}" if batch > 1 else ""))

        size = batch

        def run(batch, what):
            """The responses of ``batch``, each logged and written as it finishes; kept in
            the batch's order (so that a parallel sweep's record is the serial one's)."""
            pts = [None] * len(batch)
            files = [_point_file(out, case, variable, v, m) for m, v in batch]
            k = 0
            for i, f in enumerate(files):
                p = _load_point(f) if resume and f.exists() else None
                if p is not None:
                    k += 1
                    _identify(p)
                    _log_point(log, p, f"{what} {k}/{len(batch)} (kept from {f.name})")
                    pts[i] = p
            todo = [i for i in range(len(batch)) if pts[i] is None]
            # chunks of `size` responses a task (one process marches a chunk together)
            chunks = [todo[c:c + size] for c in range(0, len(todo), size)]
            done = iter(runner.as_completed(
                response_points, [[cases[batch[i][0]] for i in ch] for ch in chunks],
                [variable] * len(chunks), [[batch[i][1] for i in ch] for ch in chunks],
                [[states[batch[i][0]] for i in ch] for ch in chunks],
                [device] * len(chunks))) if todo else iter(())
            done = ((chunks[n][q], p) for n, ps in done for q, p in enumerate(ps))
            for i, p in done:
                k += 1
                _identify(p)
                _save_point(files[i], p)
                if "history" in p:
                    _write_point(out, p)
                _log_point(log, p, f"{what} {k}/{len(batch)}")
                pts[i] = p
            result.points.extend(pts)

        run(tasks, "point")
        refined = {m: 0 for m in machs}
        for _ in range(refine):
            new = []
            for m in machs:
                v = next_refinement(case, variable, m, [p for p in result.points
                                                        if p["mach"] == m])
                done = [p["value"] for p in result.points if p["mach"] == m]
                if v is not None and min(abs(v - d) for d in done) > 1e-9 * abs(v):
                    new.append((m, v))
                    refined[m] += 1
            if not new:
                break
            run(new, "refine")
    finally:
        runner.close()
    for m in machs:
        result.flutter.append(_flutter_point(case, variable, m, [p for p in result.points
                                                                if p["mach"] == m],
                                             refined.get(m, 0)))
    return result


BATCH_MAX = 32


def default_batch(grid, device) -> int:
    """Responses a task marches together: 1 off CUDA; on a GPU as many as a third of its
    free memory holds (each member's flow solver about 24 fields of the grid), at most
    BATCH_MAX."""
    import warp as wp
    dev = wp.get_device(device)
    if not dev.is_cuda:
        return 1
    member = 24 * 8 * grid.size
    free = getattr(dev, "free_memory", None) or dev.total_memory
    return max(1, min(BATCH_MAX, int(free / 3 // member)))


def _write_point(out, p) -> None:
    from .aeroelastic import AeroelasticHistory
    from .outputs import write_history
    h = AeroelasticHistory.from_arrays(p["history"], 0)
    write_history(Path(out) / f"history_M{p['mach']:g}_{p['variable']}_{p['value']:.6g}.csv",
                  h, p["seconds_per_tau"], p["names"])


def _log_point(log, p, what="point"):
    z, w = p["damping_ratio"], p["frequency"]
    zs = "n/a" if z is None else f"{z:+.5f}"
    ws = "n/a" if w is None else f"{w:.4f}"
    if "error" in p:
        log(f"  {what} M {p['mach']:g} {p['variable']} {p['value']:.6g}: FAILED: {p['error']}")
        return
    log(f"  {what} M {p['mach']:g} {p['variable']} {p['value']:.6g}: least-damped zeta {zs} "
        f"at omega c/U {ws} ({p['steps']} steps, {p['wall_seconds']:.1f} s)")

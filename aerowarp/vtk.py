"""ParaView output (VTK XML through pyevtk): the field, the wing and body surfaces, and a
``.pvd`` time series of them.

Files (``out/vtk/``; coordinates in the case's length unit of ``flow.units``, m or ft:
grid chords times ``wing.chord_length``):

- ``field_NNNNN.vts``: the structured grid (x = x_LE(y) + xi c(y) sheared, y, z) with
  point data ``phi`` (the disturbance potential, per U c), ``u`` = phi_x (central in xi,
  per U) and ``cp`` = -2 (phi_x + phi_tau);
- ``wing_NNNNN.vtu``: the wing's upper and lower surfaces as quadrilaterals on the cut
  (a 2-D section: segments along the chord)
  (z = +0 and -0, lifted by the deflection), point data ``cp`` and ``deflection`` (the
  modal deflection h = sum q_i h_i, same length unit; 0 for a rigid wing), and ``side``
  (+1 upper, -1 lower);
- ``body_NNNNN.vtu``: the body of revolution (36 generators), point data ``cp``;
- ``run.pvd``: the snapshots against tau = t U / c (the steady flow at 0 for a run
  without a structure; a coupled run's first snapshot is its start, structure and flow).
  A restart (``resume_until``) keeps the series up to its checkpoint and goes on from
  there.

Host copies only: called at the end of a stage or every ``output.vtk_every`` steps by the
drivers, never inside a step.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

BODY_GENERATORS = 36


def _pyevtk():
    try:
        from pyevtk.hl import gridToVTK, unstructuredGridToVTK
        from pyevtk.vtk import VtkGroup, VtkLine, VtkQuad
    except ImportError as exc:   # a dependency: say how to get it
        raise RuntimeError("VTK output needs pyevtk: pip install pyevtk") from exc
    return gridToVTK, unstructuredGridToVTK, VtkGroup, VtkQuad, VtkLine


def length_unit_per_chord(case) -> float:
    return float(case.wing.chord_length) if case.wing is not None else 1.0


def field_arrays(grid, phi, phi_t=None):
    """(X, Y, Z, point data) of the field in chords: phi, u = phi_x, cp."""
    nx, ny, nz = grid.shape
    xi = grid.xi
    dphi = np.gradient(phi, xi, axis=0) if nx > 1 else np.zeros_like(phi)
    u = dphi / grid.chord[None, :, None]
    cp = -2.0 * u if phi_t is None else -2.0 * (u + phi_t)
    X = np.repeat(grid.x[:, :, None], nz, axis=2)
    Y = np.broadcast_to(grid.y[None, :, None], (nx, ny, nz))
    Z = np.broadcast_to(grid.z[None, None, :], (nx, ny, nz))
    return X, Y, Z, {"phi": phi, "u": u, "cp": cp}


def wing_cells(grid):
    """Cells of the wing's (i, j) points: quadrilaterals whose four corners are wing
    points (a 2-D section, one station: segments along the chord), as (connectivity
    (n_cells, corners), (i, j) of the points used)."""
    wing = grid.wing_mask
    nx, ny = wing.shape
    index = -np.ones((nx, ny), dtype=np.int64)
    ii, jj = np.nonzero(wing)
    index[ii, jj] = np.arange(ii.size)
    cells = []
    for i in range(nx - 1):
        if ny == 1:
            c = index[i, 0], index[i + 1, 0]
            if min(c) >= 0:
                cells.append(c)
        for j in range(ny - 1):
            c = index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]
            if min(c) >= 0:
                cells.append(c)
    return np.asarray(cells, dtype=np.int64).reshape(-1, 2 if ny == 1 else 4), ii, jj


class VTKWriter:
    """Writes numbered snapshots into ``out/vtk`` and keeps ``run.pvd`` up to date (each
    file, and the ``.pvd`` after each snapshot, written whole: a run killed between two
    snapshots leaves every earlier one readable)."""

    def __init__(self, out, case, grid, resume_until: float | None = None):
        self.dir = Path(out) / "vtk"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.case, self.grid = case, grid
        self.scale = length_unit_per_chord(case)
        self.count = 0
        self.entries = []     # (time, file names)
        if resume_until is not None:
            self._resume(resume_until)
        self._remove_stale()

    def _remove_stale(self) -> None:
        """Remove an earlier run's snapshots from this one's number on (a fresh run: all
        of them): a shorter run into the same folder would leave them beside its series."""
        for f in self.dir.glob("*_[0-9][0-9][0-9][0-9][0-9].vt[su]"):
            stem = f.stem.rsplit("_", 1)
            if stem[0] in ("field", "wing", "body") and int(stem[1]) >= self.count:
                f.unlink()
        if self.count == 0:
            (self.dir / "run.pvd").unlink(missing_ok=True)

    def _resume(self, until: float) -> None:
        """Take up the series of ``run.pvd`` to time ``until`` (a restart's checkpoint):
        the snapshots after it belong to the steps the restart takes again."""
        import xml.etree.ElementTree as ET
        pvd = self.dir / "run.pvd"
        if not pvd.exists():
            return
        by_time = {}
        for d in ET.parse(pvd).getroot().iter("DataSet"):
            by_time.setdefault(float(d.get("timestep")), []).append(d.get("file"))
        self.entries = [(t, names) for t, names in sorted(by_time.items())
                        if t <= until * (1.0 + 1e-12)]
        self.count = len(self.entries)

    # ------------------------------------------------------------ one snapshot
    def snapshot(self, solver, time: float, deflection=None, unsteady: bool = False) -> list:
        """Write the field, the wing and the body of ``solver``'s current state; returns
        the paths written. ``deflection``: (nx, ny) in chords; default the solver's own
        motion, sum q_i h_i of its shapes and current q (a prescribed motion's, or zero)."""
        gridToVTK, unstructuredGridToVTK, _, VtkQuad, VtkLine = _pyevtk()
        g, s, n = self.grid, self.scale, self.count
        phi = solver.phi.numpy().astype(float)
        phi_t = solver.phi_t() if unsteady else None
        X, Y, Z, data = field_arrays(g, phi, phi_t)
        written = [gridToVTK(str(self.dir / f"field_{n:05d}"), *(np.ascontiguousarray(a * s)
                                                              for a in (X, Y, Z)),
                             pointData={k: np.ascontiguousarray(v) for k, v in data.items()})]
        if g.wing_mask.any():
            cells, ii, jj = wing_cells(g)
            cpu, cpl = solver.surface_cp()
            h = np.asarray(deflection) if deflection is not None else np.tensordot(
                solver.q.numpy(), solver.shape_h.numpy(), axes=1)
            m = ii.size
            x = np.r_[g.x[ii, jj], g.x[ii, jj]] * s
            y = np.r_[g.y[jj], g.y[jj]] * s
            z = np.r_[h[ii, jj], h[ii, jj]] * s
            conn = np.r_[cells, cells + m].ravel()
            k, corners = len(cells) * 2, cells.shape[1]
            written.append(unstructuredGridToVTK(
                str(self.dir / f"wing_{n:05d}"), x, y, z, connectivity=conn,
                offsets=corners * np.arange(1, k + 1, dtype=np.int64),
                cell_types=np.full(k, VtkQuad.tid if corners == 4 else VtkLine.tid,
                                   dtype=np.uint8),
                pointData={"cp": np.r_[cpu[ii, jj], cpl[ii, jj]],
                           "deflection": np.r_[h[ii, jj], h[ii, jj]] * s,
                           "side": np.r_[np.ones(m), -np.ones(m)]}))
        if solver.body_condition is not None:
            written.append(self._body(solver, n, unsteady))
        self.count += 1
        self.entries.append((float(time), [Path(w).name for w in written]))
        self._write_pvd()
        return written

    def _body(self, solver, n, unsteady):
        _, unstructuredGridToVTK, _, VtkQuad, _ = _pyevtk()
        bs = solver.body_surface(unsteady=unsteady)
        ang = np.linspace(-180.0, 180.0, BODY_GENERATORS, endpoint=False)
        cp = bs.cp_map(ang)                                   # (n_angles, nx)
        ok = np.nonzero((bs.radius > 0) & np.all(np.isfinite(cp), axis=0))[0]
        na, ns = ang.size, ok.size
        th = np.radians(ang)[:, None]
        r = bs.radius[ok][None, :]
        x = np.broadcast_to(bs.x[ok][None, :], (na, ns)).ravel() * self.scale
        y = (r * np.cos(th)).ravel() * self.scale
        z = (r * np.sin(th)).ravel() * self.scale
        pid = np.arange(na * ns).reshape(na, ns)
        quads = np.stack([pid[:, :-1], pid[:, 1:], np.roll(pid, -1, 0)[:, 1:],
                          np.roll(pid, -1, 0)[:, :-1]], axis=-1).reshape(-1, 4)
        k = len(quads)
        return unstructuredGridToVTK(
            str(self.dir / f"body_{n:05d}"), np.ascontiguousarray(x), np.ascontiguousarray(y),
            np.ascontiguousarray(z), connectivity=quads.ravel().astype(np.int64),
            offsets=4 * np.arange(1, k + 1, dtype=np.int64),
            cell_types=np.full(k, VtkQuad.tid, dtype=np.uint8),
            pointData={"cp": np.ascontiguousarray(cp[:, ok].ravel())})

    def _write_pvd(self):
        _, _, VtkGroup, _, _ = _pyevtk()
        tmp = self.dir / "run.tmp"
        group = VtkGroup(str(tmp))
        for t, names in self.entries:
            for part, name in enumerate(names):
                group.addFile(filepath=str(self.dir / name), sim_time=t, part=str(part))
        group.save()
        (self.dir / "run.tmp.pvd").replace(self.dir / "run.pvd")

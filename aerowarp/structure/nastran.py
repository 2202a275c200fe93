"""Nastran normal modes (SOL 103) from an OP2 file, read with pyNastran, as a ModalModel.

What is read (docs/structure.md, "Nastran modes"):

- the real eigenvectors of one subcase (``subcase`` picks one of several; OUGV1 or
  BOPHIG; a table of displacements of a real-eigenvalue analysis, as pyNastran's own
  writer leaves them, is taken too): of each GRID point its z translation T3 and its
  rotations R1, R2, in the basic system (x aft, y to the right wing tip, z up:
  aerowarp's axes);
- the GRID points' positions from the OP2 file's geometry (PARAM,POST,-1) or from the
  bulk data file given as ``geometry``;
- the frequencies and generalized masses from the real eigenvalue table (LAMA) whose
  eigenvalues are the eigenvector table's (pyNastran keys LAMA by title, not subcase);
  without one, the frequencies from the eigenvector table's eigenvalues (omega^2) and the
  generalized masses from the caller (1 each for Nastran's default mass normalisation).

The deflection is h = T3 and its slopes dh/dx = -R2, dh/dy = R1 (small rotations by the
right-hand rule about the basic axes). The points are the GRIDs projected on the plane
z = 0; GRIDs at one (x, y) (upper and lower skins, an RBE2's independent point) become
one point with their mean motion. Lengths and masses are the file's own: the caller
says which they are.

pyNastran is an optional dependency (``pip install 'aerowarp[nastran]'``; pyNastran 1.4
needs numpy < 2). Every failure is a ``ModalFormatError`` of one line.
"""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from .modal import ModalModel
from .modal_io import ModalFormatError

__all__ = ["read_nastran_modes", "NASTRAN_INSTALL"]

NASTRAN_INSTALL = ("reading Nastran modes needs pyNastran: pip install 'aerowarp[nastran]' "
                   "(pyNastran 1.4 needs numpy < 2: a separate environment is best)")
RIGID_FREQUENCY = 1e-3     # rad/s: below it a mode is a rigid-body mode
MERGE_TOLERANCE = 1e-6     # of the points' extent: GRIDs closer in (x, y) are one point
SYMMETRY_TOLERANCE = 1e-4  # of a shape's largest deflection: its mirror image agrees within


def _pynastran():
    try:
        from pyNastran.op2.op2_geom import read_op2_geom
        from pyNastran.bdf.bdf import read_bdf
    except ImportError:
        raise ModalFormatError(NASTRAN_INSTALL) from None
    return read_op2_geom, read_bdf


def _quiet_log():
    log = logging.getLogger("aerowarp.pynastran")
    log.setLevel(logging.ERROR)
    return log


def _mode_tables(op2, path, subcase=None):
    """The real eigenvector table of the file (of ``subcase`` where given): ``eigenvectors``,
    or ``displacements`` of a real-eigenvalue analysis (analysis code 2)."""
    tables = [t for t in op2.eigenvectors.values() if type(t).__name__ == "RealEigenvectorArray"]
    if not tables:
        tables = [t for t in op2.displacements.values()
                  if getattr(t, "analysis_code", None) == 2 and not t.is_complex]
    if not tables:
        raise ModalFormatError(f"{path}: holds no real eigenvectors (a SOL 103 run writes them "
                               "with DISPLACEMENT = ALL or VECTOR = ALL and PARAM,POST,-1)")
    subcases = sorted({int(t.isubcase) for t in tables})
    if subcase is not None:
        tables = [t for t in tables if int(t.isubcase) == subcase]
        if not tables:
            raise ModalFormatError(f"{path}: has no subcase {subcase} (structure.subcase); "
                                   f"its subcases with real eigenvectors are {subcases}")
    left = sorted({int(t.isubcase) for t in tables})
    if len(left) > 1:
        raise ModalFormatError(f"{path}: holds real eigenvectors of the subcases {left}; "
                               "choose one with structure.subcase (e.g. the symmetric and "
                               "the antisymmetric root conditions of a half-span model)")
    if len(tables) > 1:
        names = ", ".join(str(t.table_name) for t in tables)
        raise ModalFormatError(f"{path}: holds {len(tables)} real eigenvector tables ({names}) "
                               f"of subcase {left[0]}; aerowarp reads a file of one")
    return tables[0]


def _eigenvalue_table(op2, table, index):
    """The real eigenvalue table (LAMA) of ``table``'s modes, or None. pyNastran keys LAMA
    tables by the run's title, not by subcase, so one is taken only where its eigenvalues
    of the kept modes are the eigenvector table's (to float32 round-off)."""
    numbers = np.asarray(table.modes, dtype=int)[index]
    eig = np.asarray(table.eigns, dtype=float)[index]
    for lama in op2.eigenvalues.values():
        if type(lama).__name__ != "RealEigenvalues":
            continue
        lmodes = np.asarray(lama.mode, dtype=int)
        if not all(m in lmodes for m in numbers):
            continue
        at = [int(np.flatnonzero(lmodes == m)[0]) for m in numbers]
        # (rad/s)^2; the absolute floor lets round-off stand for a zero eigenvalue
        if np.allclose(np.asarray(lama.eigenvalues, dtype=float)[at], eig, rtol=1e-5,
                       atol=1e-6 * max(float(np.abs(eig).max()), 1.0)):
            return lama, at
    return None, None


def _positions(op2, ids, path, geometry, read_bdf):
    nodes = op2.nodes
    where = path
    if geometry is not None:
        geometry = Path(geometry)
        if not geometry.is_file():
            raise ModalFormatError(f"{geometry}: no such file (the Nastran bulk data with the "
                                   f"GRID points of {path.name})")
        try:
            nodes = read_bdf(str(geometry), xref=True, punch=None, log=_quiet_log()).nodes
        except Exception as exc:  # pyNastran's own errors: one line naming the file
            raise ModalFormatError(f"{geometry}: not readable Nastran bulk data ("
                                   f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__})"
                                   ) from None
        where = geometry
    if not nodes:
        raise ModalFormatError(f"{path}: holds no GRID points (PARAM,POST,-1 writes them into "
                               "the OP2 file; or give the bulk data file as "
                               "structure.geometry_file)")
    missing = [int(i) for i in ids if int(i) not in nodes]
    if missing:
        raise ModalFormatError(f"{where}: has no GRID {missing[0]} of the eigenvectors "
                               f"({len(missing)} missing)")
    xyz = np.array([nodes[int(i)].get_position() for i in ids], dtype=float)
    cd = np.array([getattr(nodes[int(i)], "cd", 0) or 0 for i in ids])
    return xyz, cd


def _merge(points, shapes, slopes, extent):
    """GRIDs at one (x, y) as one point with their mean motion (points (m, 2), shapes
    (n, m), slopes (n, m, 2)), in the file's order of first appearance."""
    key = np.round(points / (MERGE_TOLERANCE * extent)).astype(np.int64)
    _, first, inverse, count = np.unique(key, axis=0, return_index=True,
                                         return_inverse=True, return_counts=True)
    if count.max() == 1:
        return points, shapes, slopes
    order = np.argsort(first)          # the groups in the file's order
    rank = np.empty_like(first)
    rank[order] = np.arange(first.size)
    group = rank[inverse.ravel()]

    def mean(a):               # over the points of a group, the point axis 1 of (k, m, ...)
        s = np.zeros((a.shape[0], first.size) + a.shape[2:])
        np.add.at(s, (slice(None), group), a)
        return s / count[order].reshape((1, -1) + (1,) * (a.ndim - 2))
    return mean(points.T[..., None])[..., 0].T, mean(shapes), mean(slopes)


def _symmetries(points, shapes, extent):
    """Per mode 'panel' (points on y >= 0 only), else 'symmetric' / 'antisymmetric' where
    the mirror image agrees, else 'asymmetric'."""
    n = shapes.shape[0]
    y = points[:, 1]
    if np.all(y >= -MERGE_TOLERANCE * extent):
        return ("panel",) * n
    from scipy.spatial import cKDTree
    dist, j = cKDTree(points).query(points * np.array([1.0, -1.0]))
    if dist.max() > MERGE_TOLERANCE * extent:      # the points are not mirror images
        return ("asymmetric",) * n
    out = []
    for h in shapes:
        tol = SYMMETRY_TOLERANCE * np.abs(h).max()
        out.append("symmetric" if np.abs(h[j] - h).max() <= tol else
                   "antisymmetric" if np.abs(h[j] + h).max() <= tol else "asymmetric")
    return tuple(out)


def read_nastran_modes(path, *, mode_numbers=None, n_modes: int | None = None, geometry=None,
                       generalized_masses=None, mass_unit: str = "",
                       length_unit: str = "the file's unit", subcase: int | None = None
                       ) -> ModalModel:
    """The normal modes of a Nastran OP2 file as a ModalModel in the file's units.

    subcase             the subcase whose modes are read, for a file of several (a
                        half-span model's symmetric and antisymmetric root conditions)
    mode_numbers        the modes kept, by their Nastran mode number; default the first
                        ``n_modes`` (or all)
    geometry            bulk data file with the GRID points, for an OP2 file without them
    generalized_masses  one per kept mode, for a file without its eigenvalue table (LAMA)
    """
    path = Path(path)
    if not path.is_file():
        raise ModalFormatError(f"{path}: no such file (expected a Nastran OP2 file)")
    read_op2_geom, read_bdf = _pynastran()
    try:
        op2 = read_op2_geom(str(path), debug=None, log=_quiet_log())
    except Exception as exc:  # pyNastran's own errors: one line naming the file
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ModalFormatError(f"{path}: not a readable Nastran OP2 file ({text})") from None
    table = _mode_tables(op2, path, subcase)
    numbers = np.asarray(table.modes, dtype=int)
    if mode_numbers:
        absent = [m for m in mode_numbers if m not in numbers]
        if absent:
            raise ModalFormatError(f"{path}: has no mode {absent[0]}; its modes are "
                                   f"{numbers.min()} to {numbers.max()}")
        index = [int(np.flatnonzero(numbers == m)[0]) for m in mode_numbers]
    else:
        count = numbers.size if n_modes is None else n_modes
        if count > numbers.size:
            raise ModalFormatError(f"{path}: has {numbers.size} modes, {count} asked for")
        index = list(range(count))
    kept = numbers[index]

    lama, at = _eigenvalue_table(op2, table, index)
    if lama is not None:
        omega = np.asarray(lama.radians, dtype=float)[at]
        masses = np.asarray(lama.generalized_mass, dtype=float)[at]
        if generalized_masses:
            raise ModalFormatError(f"{path}: carries its generalized masses (its eigenvalue "
                                   "table); remove structure.generalized_masses")
    else:
        eig = np.asarray(table.eigns, dtype=float)[index]
        omega = np.sqrt(np.maximum(eig, 0.0))
        if not generalized_masses:
            raise ModalFormatError(f"{path}: has no real eigenvalue table (LAMA) of these "
                                   "modes, so no generalized masses: give "
                                   "structure.generalized_masses "
                                   "(1.0 each for Nastran's default mass normalisation, "
                                   "EIGRL NORM = MASS)")
        if len(generalized_masses) != len(kept):
            raise ModalFormatError(f"{path}: {len(generalized_masses)} generalized masses for "
                                   f"{len(kept)} modes kept")
        masses = np.asarray(generalized_masses, dtype=float)
    rigid = np.flatnonzero(omega < RIGID_FREQUENCY)
    if rigid.size:
        raise ModalFormatError(f"{path}: mode {kept[rigid[0]]} has frequency {omega[rigid[0]]:.3g} "
                               "rad/s, a rigid-body mode; keep elastic modes with "
                               "structure.mode_numbers")

    grid = np.asarray(table.node_gridtype)[:, 1] == 1        # GRID points (not scalar points)
    ids = np.asarray(table.node_gridtype)[grid, 0]
    data = np.asarray(table.data, dtype=float)[index][:, grid, :]
    xyz, cd = _positions(op2, ids, path, geometry, read_bdf)
    if not str(table.table_name).startswith("B") and np.any(cd != 0):
        bad = int(np.flatnonzero(cd != 0)[0])
        raise ModalFormatError(f"{path}: GRID {int(ids[bad])} gives its motion in coordinate "
                               f"system {int(cd[bad])} (CD), not the basic system; write the "
                               "modes in the basic system (PARAM,OUGCORD,BASIC)")
    points = xyz[:, :2]
    extent = max(float(np.ptp(points, axis=0).max()), 1e-300)
    shapes = data[:, :, 2]
    slopes = np.stack([-data[:, :, 4], data[:, :, 3]], axis=-1)
    points, shapes, slopes = _merge(points, shapes, slopes, extent)
    return ModalModel(frequencies=omega, generalized_masses=masses, points=points,
                      shapes=shapes, slopes=slopes, symmetry=_symmetries(points, shapes, extent),
                      names=tuple(f"Nastran mode {m}" for m in kept), length_unit=length_unit,
                      mass_unit=mass_unit, source=str(path))

"""Nastran normal modes read through pyNastran (issue 14, item 2).

Two files:

- a real MSC Nastran SOL 145 run's OP2 (pyNastran's models/aero/2_mode_flutter,
  tests/data/nastran/README.md): a 1 m x 10 m aluminium plate tied by an RBE2 to one
  point with a plunge and a pitch spring, two modes. Its frequencies against the
  run's F06 and against the 2 x 2 eigenproblem of that rigid plate (springs 1e5,
  Nastran's lumped plate mass); its shapes against rigid motion and its mass
  normalisation against that lumped mass, so the reading of T3, R2 and the
  generalized masses is checked against physics, not against the reader's own
  assumptions;
- an OP2 written here by pyNastran's writer from the project's plate finite elements
  (a cantilever), read back: frequencies, shapes and slopes as the plate's.

pyNastran 1.4 needs numpy < 2: CI runs this file in an environment of its own (.ci/run,
AEROWARP_REQUIRE_NASTRAN=1, where a missing pyNastran fails instead of skipping); the
main environment (numpy 2) runs only the tests that need no pyNastran.
"""
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import aerowarp.case as C
from aerowarp.structure.modal import ModalModelError
from aerowarp.structure.modal_io import ModalFormatError
from aerowarp.structure.nastran import NASTRAN_INSTALL, read_nastran_modes

DATA = Path(__file__).resolve().parent / "data" / "nastran"
OP2 = DATA / "0012_flutter.op2"

if os.environ.get("AEROWARP_REQUIRE_NASTRAN"):
    import pyNastran  # noqa: F401  (must be there: this environment is for it)
    has_pynastran = True
else:
    try:
        import pyNastran  # noqa: F401
        has_pynastran = True
    except ImportError:
        has_pynastran = False
needs_pynastran = pytest.mark.skipif(not has_pynastran, reason="pyNastran (numpy < 2) absent: "
                                     "run in the nastran environment of .ci/run")

# The run's F06 (MSC.Nastran 2005, R E A L   E I G E N V A L U E S): rad/s, and
# generalized masses 1.000000E+00 (EIGRL's default mass normalisation).
F06_RADIANS = (1.675782e1, 6.677897e1)
F06_CYCLES = (2.667090, 1.062820e1)
# The model (tests/data/nastran/geom.inc, rigid_modes.inc): 116 GRIDs and 84 CQUAD4s
# of a plate on x in [0, 1], y in [0, 10]; PSHELL t 0.01, MAT1 rho 2800; CELAS2 1e5 on
# T3 and R2 of GRID 117 (0, 0, 0), tied to all by an RBE2.
MASS_PER_AREA, SPRING = 2800.0 * 0.01, 1.0e5
CHORD, SPAN = 1.0, 10.0


def _fields(line):
    return [line[i:i + 8].strip() for i in range(0, 72, 8)]


def lumped_plate():
    """x, y and mass of each GRID of the plate, read from the bulk data text itself (8-
    character fields, not through pyNastran): each CQUAD4's mass a quarter at each
    corner (Nastran's default lumped mass)."""
    grids, quads = {}, []
    for line in (DATA / "geom.inc").read_text().splitlines():
        f = _fields(line.ljust(72))
        if f[0] == "GRID":
            grids[int(f[1])] = (float(f[3]), float(f[4]))
        elif f[0] == "CQUAD4":
            quads.append([int(v) for v in f[3:7]])
    ids = sorted(grids)
    where = {g: k for k, g in enumerate(ids)}
    xy = np.array([grids[g] for g in ids])
    mass = np.zeros(len(ids))
    for q in quads:
        c = xy[[where[g] for g in q]]
        area = 0.5 * abs(np.dot(c[:, 0], np.roll(c[:, 1], -1)) - np.dot(c[:, 1], np.roll(c[:, 0], -1)))
        mass[[where[g] for g in q]] += MASS_PER_AREA * area / 4.0
    return xy[:, 0], xy[:, 1], mass


def rigid_plate_modes():
    """omega (rad/s) and mass-normalised (w0, theta) of the rigid plate on the springs:
    w(x) = w0 - theta x (theta about +y by the right-hand rule: nose up, the points aft
    of x = 0 go down)."""
    from scipy.linalg import eigh
    x, _, m = lumped_plate()
    M = np.array([[m.sum(), -(m * x).sum()], [-(m * x).sum(), (m * x * x).sum()]])
    lam, phi = eigh(SPRING * np.eye(2), M)
    return np.sqrt(lam), phi


def test_without_pynastran_the_message_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyNastran", None)
    monkeypatch.setitem(sys.modules, "pyNastran.op2.op2_geom", None)
    with pytest.raises(ModalFormatError) as err:
        read_nastran_modes(OP2, generalized_masses=[1.0, 1.0])
    assert str(err.value) == NASTRAN_INSTALL and "aerowarp[nastran]" in str(err.value)


def _case(tmp_path, structure: str, semispan=SPAN):
    text = f"""
[case]
name = "nastran_plate"
[flow]
mach = 0.7
[wing]
chord_length = 1.0
[wing.right]
root_chord = {CHORD}
tip_chord = {CHORD}
semispan = {semispan}
section = "flat"
thickness = 0.0
[grid]
span = "full"
[structure]
source = "nastran"
modes_file = "{OP2.as_posix()}"
{structure}
"""
    p = tmp_path / "case.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("structure, key", [
    ('mass_unit = "kg"\nmodes_file = "modes.csv"', "structure.modes_file"),  # not an OP2
    ("", "structure.mass_unit"),                       # a Nastran file says no unit
    ('mass_unit = "kg"\nfrequencies = [1.0, 2.0]', "structure.frequencies"),
    ('mass_unit = "kg"\nmode_numbers = [1, 1]', "structure.mode_numbers"),
    ('mass_unit = "kg"\nmode_numbers = [0]', "structure.mode_numbers"),
    ('mass_unit = "kg"\nmode_numbers = [1.5]', "structure.mode_numbers"),
    ('mass_unit = "kg"\nsubcase = -1', "structure.subcase"),
    ('mass_unit = "kg"\nsubcase = "sym"', "structure.subcase"),
])
def test_a_nastran_case_is_refused_before_anything_reads_the_file(tmp_path, structure, key):
    text = _case(tmp_path, structure).read_text()
    if "modes.csv" in structure:          # the second modes_file replaces the first
        text = text.replace(f'modes_file = "{OP2.as_posix()}"\n', "")
    with pytest.raises(C.CaseError) as err:
        C.parse_case(text, str(tmp_path / "case.toml"))
    assert key in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_geometry_file_and_mode_numbers_belong_to_mode_files(tmp_path):
    base = (Path(__file__).resolve().parents[1] / "cases" / "rectangular_wing_ar5.toml").read_text()
    for extra, key in (('[structure]\ngeometry_file = "wing.bdf"\n', "structure.geometry_file"),
                       ('[structure]\nsource = "plate"\nmode_numbers = [1]\n',
                        "structure.mode_numbers"),
                       ('[structure]\nsource = "plate"\nsubcase = 2\n', "structure.subcase")):
        with pytest.raises(C.CaseError) as err:
            C.parse_case(base + "\n" + extra, "c.toml")
        assert key in str(err.value), str(err.value)


@needs_pynastran
def test_a_real_nastran_file_frequencies_against_its_f06_and_the_rigid_plate():
    model = read_nastran_modes(OP2, generalized_masses=[1.0, 1.0], mass_unit="kg")
    # float32 in the file: 1e-6; the F06 prints 7 digits
    np.testing.assert_allclose(model.frequencies, F06_RADIANS, rtol=2e-6)
    np.testing.assert_allclose(model.frequencies_hz, F06_CYCLES, rtol=2e-6)
    omega, _ = rigid_plate_modes()
    np.testing.assert_allclose(model.frequencies, omega, rtol=1e-6)      # 2.5e-8 seen
    assert model.symmetry == ("panel", "panel") and model.mass_unit == "kg"


@needs_pynastran
def test_a_real_nastran_file_shapes_are_the_rigid_plates_mass_normalised_modes():
    model = read_nastran_modes(OP2, generalized_masses=[1.0, 1.0])
    # 117 GRIDs: the RBE2's point (0, 0, 0) is on the plate's GRID 1 and becomes one point
    x, y, m = lumped_plate()
    assert model.n_points == x.size == 116 and abs(m.sum() - MASS_PER_AREA * CHORD * SPAN) < 1e-9
    np.testing.assert_allclose(model.points, np.c_[x, y], atol=1e-6)   # the file's order
    h = model.shapes
    # mass normalised against the lumped plate mass (the F06's generalized mass 1)
    gm = (m * h) @ h.T
    np.testing.assert_allclose(gm, np.eye(2), atol=1e-6)                 # 3e-8 seen
    # each shape is a rigid motion w0 - theta x; dh/dx read from R2 is its gradient
    _, phi = rigid_plate_modes()
    for i in range(2):
        w0, theta = phi[:, i] * np.sign(phi[0, i] * h[i, 0])   # the file's sign
        np.testing.assert_allclose(h[i], w0 - theta * x, atol=2e-6)
        np.testing.assert_allclose(model.slopes[i, :, 0], -theta, rtol=2e-5)
        np.testing.assert_allclose(model.slopes[i, :, 1], 0.0, atol=1e-12)


@needs_pynastran
def test_mode_numbers_pick_modes_and_a_missing_one_is_named():
    m2 = read_nastran_modes(OP2, mode_numbers=[2], generalized_masses=[1.0])
    np.testing.assert_allclose(m2.frequencies, F06_RADIANS[1:], rtol=2e-6)
    assert m2.names == ("Nastran mode 2",)
    with pytest.raises(ModalFormatError, match="has no mode 3; its modes are 1 to 2"):
        read_nastran_modes(OP2, mode_numbers=[3], generalized_masses=[1.0])
    with pytest.raises(ModalFormatError, match="no real eigenvalue table"):
        read_nastran_modes(OP2)


@needs_pynastran
def test_a_corrupt_op2_is_one_line(tmp_path):
    bad = tmp_path / "bad.op2"
    bad.write_bytes(OP2.read_bytes()[:5000])
    with pytest.raises(ModalFormatError) as err:
        read_nastran_modes(bad, generalized_masses=[1.0, 1.0])
    assert str(err.value).startswith(str(bad)) and "\n" not in str(err.value)


@needs_pynastran
def test_a_case_reads_the_nastran_modes_through_its_keys(tmp_path):
    from aerowarp.structure.from_case import modal_model_from_case
    case = C.load_case(_case(tmp_path, 'mass_unit = "kg"\ngeneralized_masses = [1.0, 1.0]\n'
                                       'n_modes = 2'))
    model = modal_model_from_case(case)
    # the panel's modes mirrored to full span (symmetric), masses doubled
    np.testing.assert_allclose(model.frequencies, F06_RADIANS, rtol=2e-6)
    np.testing.assert_allclose(model.generalized_masses, [2.0, 2.0])
    assert model.symmetry == ("symmetric", "symmetric")
    assert model.n_points == 116 + 116 - 4                 # the y = 0 row once
    # structure.subcase reaches the reader: the file's one subcase is 1
    case = C.load_case(_case(tmp_path, 'mass_unit = "kg"\ngeneralized_masses = [1.0, 1.0]\n'
                                       'n_modes = 2\nsubcase = 1'))
    np.testing.assert_array_equal(modal_model_from_case(case).shapes, model.shapes)
    case = C.load_case(_case(tmp_path, 'mass_unit = "kg"\ngeneralized_masses = [1.0, 1.0]\n'
                                       'n_modes = 2\nsubcase = 2'))
    with pytest.raises(ModalModelError, match=r"no subcase 2 .structure.subcase.; .* are \[1\]"):
        modal_model_from_case(case)
    # a wing twice the file's span: the points stop at half of it
    case = C.load_case(_case(tmp_path, 'mass_unit = "kg"\ngeneralized_masses = [1.0, 1.0]\n'
                                       'n_modes = 2', semispan=2 * SPAN))
    with pytest.raises(ModalModelError, match="structure.modes_file.*semispan"):
        modal_model_from_case(case)
    # antisymmetric continuation of plunge and pitch: they move the root
    case = C.load_case(_case(tmp_path, 'mass_unit = "kg"\ngeneralized_masses = [1.0, 1.0]\n'
                                       'n_modes = 2\nsymmetry = "antisymmetric"'))
    with pytest.raises(ModalModelError, match="symmetry plane"):
        modal_model_from_case(case)


# ------------------------------------------------------------ pyNastran's writer
def _plate_op2(tmp_path, with_geometry: bool):
    """The project's plate FE (a cantilever) through pyNastran's OP2 writer: GRIDs 1..m
    at the structural points, T3 = h, R1 = dh/dy, R2 = -dh/dx (right-hand rule), the
    eigenvalues omega^2 in the eigenvector table. (pyNastran 1.4's writer leaves out the
    eigenvalue table LAMA and writes the eigenvectors as displacements of a
    real-eigenvalue analysis: the reader takes both.)"""
    from pyNastran.op2.op2_geom import OP2Geom
    from pyNastran.bdf.bdf import BDF
    from pyNastran.op2.tables.oug.oug_eigenvectors import RealEigenvectorArray
    from aerowarp.structure.plate import Isotropic, PlatePanel, plate_modes
    panel = PlatePanel(0.5, 0.3, 1.5, 20.0, 0.004, Isotropic(70e9, 0.3), 2700.0)
    fe = plate_modes(panel, 4, 8, 4)
    m = fe.n_points
    op2 = OP2Geom(debug=None)
    bdf = BDF(debug=None)
    for i, (x, y) in enumerate(fe.points):
        (op2 if with_geometry else bdf).add_grid(i + 1, [x, y, 0.0])
    data = np.zeros((fe.n_modes, m, 6), dtype=np.float32)
    data[:, :, 2] = fe.shapes
    data[:, :, 3] = fe.slopes[:, :, 1]
    data[:, :, 4] = -fe.slopes[:, :, 0]
    ngt = np.c_[np.arange(1, m + 1), np.ones(m)].astype(np.int32)
    op2.eigenvectors[1] = RealEigenvectorArray.add_modal_case(
        "OUGV1", ngt, data, 1, np.arange(1, fe.n_modes + 1), fe.frequencies ** 2,
        fe.frequencies, title="aerowarp plate FE")
    path = tmp_path / "plate.op2"
    op2.write_op2(str(path), post=-1, endian=b"<", nastran_format="msc")
    geometry = None
    if not with_geometry:
        geometry = tmp_path / "plate.bdf"
        bdf.write_bdf(str(geometry))
    return fe, path, geometry


@needs_pynastran
@pytest.mark.parametrize("with_geometry", [True, False], ids=["grids in the op2", "a bdf"])
def test_the_plate_fe_through_pynastrans_writer_reads_back(tmp_path, with_geometry):
    fe, path, geometry = _plate_op2(tmp_path, with_geometry)
    model = read_nastran_modes(path, geometry=geometry,
                               generalized_masses=list(fe.generalized_masses), mass_unit="kg")
    np.testing.assert_allclose(model.frequencies, fe.frequencies, rtol=1e-6)   # float32
    np.testing.assert_allclose(model.generalized_masses, fe.generalized_masses)
    np.testing.assert_allclose(model.points, fe.points, atol=1e-6)
    scale = np.abs(fe.shapes).max()
    np.testing.assert_allclose(model.shapes, fe.shapes, atol=1e-6 * scale)
    np.testing.assert_allclose(model.slopes, fe.slopes, atol=1e-6 * np.abs(fe.slopes).max())
    assert model.symmetry == ("panel",) * fe.n_modes


@needs_pynastran
def test_without_grids_the_message_names_the_geometry_key(tmp_path):
    fe, path, geometry = _plate_op2(tmp_path, with_geometry=False)
    with pytest.raises(ModalFormatError, match="structure.geometry_file"):
        read_nastran_modes(path, generalized_masses=list(fe.generalized_masses))
    with pytest.raises(ModalFormatError, match="no such file"):
        read_nastran_modes(path, geometry=tmp_path / "nowhere.bdf",
                           generalized_masses=list(fe.generalized_masses))


def _two_subcase_op2(tmp_path):
    """An OP2 of two subcases (as a half-span model's symmetric and antisymmetric root
    conditions give): subcase 1 the plate FE of 4 mm, subcase 2 of 6 mm, 4 modes each,
    without LAMA (pyNastran's writer leaves it out)."""
    from pyNastran.op2.op2_geom import OP2Geom
    from pyNastran.op2.tables.oug.oug_eigenvectors import RealEigenvectorArray
    from aerowarp.structure.plate import Isotropic, PlatePanel, plate_modes
    fes = [plate_modes(PlatePanel(0.5, 0.3, 1.5, 20.0, t, Isotropic(70e9, 0.3), 2700.0), 4, 8, 4)
           for t in (0.004, 0.006)]
    m = fes[0].n_points
    op2 = OP2Geom(debug=None)
    for i, (x, y) in enumerate(fes[0].points):
        op2.add_grid(i + 1, [x, y, 0.0])
    ngt = np.c_[np.arange(1, m + 1), np.ones(m)].astype(np.int32)
    for sub, fe in enumerate(fes, start=1):
        data = np.zeros((fe.n_modes, m, 6), dtype=np.float32)
        data[:, :, 2] = fe.shapes
        data[:, :, 3] = fe.slopes[:, :, 1]
        data[:, :, 4] = -fe.slopes[:, :, 0]
        op2.eigenvectors[sub] = RealEigenvectorArray.add_modal_case(
            "OUGV1", ngt, data, sub, np.arange(1, fe.n_modes + 1), fe.frequencies ** 2,
            fe.frequencies, title="aerowarp plate FE")
    path = tmp_path / "two_subcases.op2"
    op2.write_op2(str(path), post=-1, endian=b"<", nastran_format="msc")
    return fes, path


@needs_pynastran
def test_a_file_of_two_subcases_reads_the_one_asked_for(tmp_path):
    fes, path = _two_subcase_op2(tmp_path)
    with pytest.raises(ModalFormatError, match=r"subcases \[1, 2\]; choose one with "
                                               r"structure.subcase"):
        read_nastran_modes(path, generalized_masses=[1.0] * 4)
    with pytest.raises(ModalFormatError,
                       match=r"no subcase 3 .structure.subcase.; .* are \[1, 2\]"):
        read_nastran_modes(path, subcase=3, generalized_masses=[1.0] * 4)
    # two tables of one subcase (OUGV1 and BOPHIG, say): no subcase to choose, so said so
    import copy
    import aerowarp.structure.nastran as N
    from pyNastran.op2.op2_geom import read_op2_geom
    op2 = read_op2_geom(str(path), debug=None)
    twin = copy.deepcopy(op2.displacements[1])   # (pyNastran's writer: displacements)
    twin.table_name = "BOPHIG"
    op2.displacements["twin"] = twin
    with pytest.raises(ModalFormatError, match=r"2 real eigenvector tables \(OUGV1, BOPHIG\) "
                                               r"of subcase 1; aerowarp reads a file of one"):
        N._mode_tables(op2, path, 1)
    for sub, fe in enumerate(fes, start=1):
        model = read_nastran_modes(path, subcase=sub,
                                   generalized_masses=list(fe.generalized_masses))
        np.testing.assert_allclose(model.frequencies, fe.frequencies, rtol=1e-6)  # float32
        np.testing.assert_allclose(model.shapes, fe.shapes, atol=1e-6 * np.abs(fe.shapes).max())
    # the thicker plate: frequencies 1.5 times the thinner's (D ~ t^3, mass ~ t)
    np.testing.assert_allclose(fes[1].frequencies / fes[0].frequencies, 1.5, rtol=1e-6)


@needs_pynastran
def test_an_eigenvalue_table_of_other_modes_is_not_taken(tmp_path, monkeypatch):
    """A LAMA table whose eigenvalues are not the eigenvector table's (another subcase's:
    pyNastran keeps one LAMA per title) must not lend its generalized masses."""
    from pyNastran.op2.tables.lama_eigenvalues.lama_objects import RealEigenvalues
    fes, path = _two_subcase_op2(tmp_path)
    from pyNastran.op2.op2_geom import read_op2_geom
    op2 = read_op2_geom(str(path), debug=None)
    n = fes[1].n_modes
    lama = RealEigenvalues("aerowarp plate FE", "LAMA", nmodes=n)
    lama.mode[:] = np.arange(n, 0, -1)                        # stored last mode first
    lama.eigenvalues[:] = fes[1].frequencies[::-1] ** 2       # subcase 2's
    lama.radians[:] = fes[1].frequencies[::-1]
    lama.generalized_mass[:] = 4.0 + lama.mode                # mode m: 4 + m
    op2.eigenvalues["aerowarp plate FE"] = lama
    import aerowarp.structure.nastran as N
    table = N._mode_tables(op2, path, 1)
    assert N._eigenvalue_table(op2, table, list(range(n))) == (None, None)
    table = N._mode_tables(op2, path, 2)
    found, at = N._eigenvalue_table(op2, table, list(range(n)))
    assert found is lama and at == list(range(n - 1, -1, -1))
    # the whole read, on this file with its LAMA: subcase 2 takes LAMA's masses, subcase 1
    # asks for its own
    _, read_bdf = N._pynastran()
    monkeypatch.setattr(N, "_pynastran", lambda: (lambda *a, **k: op2, read_bdf))
    model = read_nastran_modes(path, subcase=2)
    np.testing.assert_allclose(model.generalized_masses, 4.0 + np.arange(1, n + 1))
    np.testing.assert_allclose(model.frequencies, fes[1].frequencies, rtol=1e-6)
    model = read_nastran_modes(path, subcase=2, mode_numbers=[4, 2])
    np.testing.assert_allclose(model.generalized_masses, [8.0, 6.0])
    np.testing.assert_allclose(model.frequencies, fes[1].frequencies[[3, 1]], rtol=1e-6)
    np.testing.assert_allclose(model.shapes, fes[1].shapes[[3, 1]],
                               atol=1e-6 * np.abs(fes[1].shapes).max())
    with pytest.raises(ModalFormatError, match="no real eigenvalue table .LAMA. of these modes"):
        read_nastran_modes(path, subcase=1)
    with pytest.raises(ModalFormatError, match="carries its generalized masses"):
        read_nastran_modes(path, subcase=2, generalized_masses=[1.0] * n)

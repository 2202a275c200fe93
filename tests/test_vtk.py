"""ParaView output (aerowarp.vtk, output.vtk / aerowarp run --vtk) read back and compared
with the solver's own arrays: the surfaces (.vtu) through meshio, another library than
the writer (pyevtk); the structured field (.vts, which meshio does not read) through
a reader of the VTK XML appended-raw layout written here from the VTK file-format
specification (header UInt64 byte counts, points x fastest)."""
import dataclasses
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from aerowarp.case import load_case
from aerowarp.grid import build_grid
from aerowarp.run import run_case
from aerowarp.solver import FlowSolver
from aerowarp.vtk import VTKWriter

from conftest import ROOT


def read_vts(path):
    """(points (n, 3), {name: array}, extent) of a VTK XML StructuredGrid in appended raw
    encoding with UInt64 headers (what pyevtk writes)."""
    raw = path.read_bytes()
    start = raw.index(b"<AppendedData")
    head = raw[:start].decode() + "</VTKFile>"
    for tag in ("</StructuredGrid>", "</Piece>"):
        assert tag in head
    root = ET.fromstring(head)
    assert root.get("header_type") == "UInt64" and root.get("byte_order") == "LittleEndian"
    data = raw[raw.index(b"_", start) + 1:]
    arrays = {}
    for da in root.iter("DataArray"):
        off = int(da.get("offset"))
        n = int(np.frombuffer(data[off:off + 8], dtype="<u8")[0])
        assert da.get("type") == "Float64"
        arrays[da.get("Name")] = np.frombuffer(data[off + 8:off + 8 + n], dtype="<f8")
    extent = [int(v) for v in root.find("StructuredGrid").get("WholeExtent").split()]
    shape = (extent[1] + 1, extent[3] + 1, extent[5] + 1)
    return arrays.pop("points").reshape(-1, 3), arrays, shape


def _coarse(name):
    case = load_case(ROOT / "cases" / name)
    return dataclasses.replace(case, grid=dataclasses.replace(
        case.grid, points_on_chord=16, edge_spacing=0.04, upstream=4.0, downstream=4.0,
        vertical=4.0, beyond_tip=2.0))


def test_snapshot_files_hold_the_solver_arrays(tmp_path):
    case = _coarse("rectangular_wing_cylinder_pitch.toml")      # a wing on a body
    grid = build_grid(case)
    s = FlowSolver(case, grid)
    s.steady(200, 1e-6)
    VTKWriter(tmp_path, case, grid).snapshot(s, 0.0)
    L = case.wing.chord_length
    # the field: coordinates in the case's unit, phi, u, cp at every point
    pts, data, shape = read_vts(tmp_path / "vtk" / "field_00000.vts")
    assert shape == grid.shape
    phi = s.phi.numpy()
    np.testing.assert_array_equal(data["phi"].reshape(shape, order="F"), phi)
    x = np.repeat(grid.x[:, :, None], grid.shape[2], axis=2) * L
    np.testing.assert_allclose(pts[:, 0].reshape(shape, order="F"), x, rtol=1e-15)
    np.testing.assert_allclose(pts[:, 2].reshape(shape, order="F")[0, 0], grid.z * L)
    u = np.gradient(phi, grid.xi, axis=0) / grid.chord[None, :, None]
    np.testing.assert_allclose(data["cp"].reshape(shape, order="F"), -2.0 * u, rtol=1e-12)
    # the wing: both sides at the wing points, Cp as surface_cp gives it
    wing = meshio.read(tmp_path / "vtk" / "wing_00000.vtu")
    cpu, cpl = s.surface_cp()
    ii, jj = np.nonzero(grid.wing_mask)
    up = wing.point_data["side"].ravel() > 0
    cp = wing.point_data["cp"].ravel()
    np.testing.assert_allclose(cp[up], cpu[ii, jj], rtol=1e-15)
    np.testing.assert_allclose(cp[~up], cpl[ii, jj], rtol=1e-15)
    np.testing.assert_allclose(wing.points[up, 0], grid.x[ii, jj] * L)
    assert wing.cells_dict["quad"].shape[0] > 0
    # the body: 36 generators, Cp on them as the body read-out gives it (top at +z)
    body = meshio.read(tmp_path / "vtk" / "body_00000.vtu")
    bs = s.body_surface()
    top = np.isclose(body.points[:, 1], 0.0, atol=1e-12) & (body.points[:, 2] > 0)
    cp_top = bs.cp_generator(90.0)
    xs = body.points[top, 0] / L
    ref = np.interp(xs, bs.x, np.nan_to_num(cp_top))
    np.testing.assert_allclose(body.point_data["cp"].ravel()[top], ref, rtol=1e-12, atol=1e-14)


def test_forced_run_writes_a_time_series(tmp_path):
    """aerowarp run with output.vtk: the steady snapshot, one every vtk_every steps of the
    motion, the last step, all listed in run.pvd with their times."""
    case = _coarse("rectangular_wing_alone_pitch.toml")
    case = dataclasses.replace(
        case, motion=dataclasses.replace(case.motion, cycles=1),
        time=dataclasses.replace(case.time, steps_per_cycle=12),
        output=dataclasses.replace(case.output, vtk=True, vtk_every=5, figures=False))
    run_case(case, tmp_path, progress=False)
    pvd = ET.parse(tmp_path / "vtk" / "run.pvd").getroot()
    files = [d.get("file") for d in pvd.iter("DataSet")]
    times = sorted({float(d.get("timestep")) for d in pvd.iter("DataSet")})
    # steady, steps 5 and 10, the last (12): four snapshots of the field and the wing
    assert [f for f in files if f.startswith("field")] == [f"field_{n:05d}.vts" for n in range(4)]
    assert all((tmp_path / "vtk" / f).exists() for f in files)
    dtau = 2 * np.pi / case.motion.reduced_frequency / 12
    assert times == pytest.approx([0.0, 5 * dtau, 10 * dtau, 12 * dtau], rel=1e-9)
    # the wing drawn where the motion has it: pitch A sin(k tau) about the pitch axis
    # (nose up: the leading edge up), h = -(x - x_p) alpha, in the case's length unit
    wing = meshio.read(tmp_path / "vtk" / "wing_00001.vtu")
    alpha = np.radians(case.motion.amplitude) * np.sin(case.motion.reduced_frequency * 5 * dtau)
    x = wing.points[:, 0] / case.wing.chord_length
    ref = -(x - case.motion.pitch_axis) * alpha * case.wing.chord_length
    assert abs(alpha) > 1e-3
    np.testing.assert_allclose(wing.point_data["deflection"].ravel(), ref, rtol=1e-9,
                               atol=1e-12)


def _deflection(case, q):
    """sum q_i h_i on the wing points (h_i the mode shapes on the cut), case length unit."""
    from aerowarp.aeroelastic import from_case
    grid = build_grid(case)
    s = FlowSolver(case, grid)
    from_case(case, s)
    h = np.tensordot(np.asarray(q), s.shape_h.numpy()[:len(q)], axes=1) * case.wing.chord_length
    ii, jj = np.nonzero(grid.wing_mask)
    return h[ii, jj]


def _series(out):
    pvd = ET.parse(out / "vtk" / "run.pvd").getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in pvd.iter("DataSet")
            if d.get("file").startswith("wing")]


def _plate_case(**output):
    from aerowarp.problems import plate_wing
    case = plate_wing("full", "symmetric", steps=20)
    return dataclasses.replace(case, output=dataclasses.replace(
        case.output, vtk=True, vtk_every=10, figures=False, **output))


def test_aeroelastic_run_writes_the_deflection(tmp_path):
    """The coupled run's series starts at its start (the structure at initial_q) and its
    snapshots carry the modal deflection sum q_i h_i of their step. The folder held a
    longer earlier run's series: its snapshots past this run's are gone."""
    import csv
    case = _plate_case(checkpoint_every=0)
    (tmp_path / "vtk").mkdir()
    stale = [tmp_path / "vtk" / f for f in ("field_00007.vts", "wing_00007.vtu", "run.pvd")]
    for f in stale:
        f.write_text("an earlier run's")
    run_case(case, tmp_path, progress=False)
    wings = [f for _, f in _series(tmp_path)]
    assert wings == ["wing_00000.vtu", "wing_00001.vtu", "wing_00002.vtu"]   # start, 10, 20
    assert not stale[0].exists() and not stale[1].exists()
    assert sorted(f.name for f in (tmp_path / "vtk").glob("wing_*")) == wings
    rows = list(csv.DictReader(open(tmp_path / "history.csv")))
    for name, row in ((wings[0], rows[0]), (wings[2], rows[-1])):
        h = meshio.read(tmp_path / "vtk" / name).point_data["deflection"].ravel()
        ref = _deflection(case, [float(row["q1"]), float(row["q2"])])
        assert np.abs(ref).max() > 0.0
        np.testing.assert_allclose(h[:ref.size], ref, rtol=1e-6, atol=1e-9 * np.abs(ref).max())


def test_a_restart_continues_the_vtk_series(tmp_path):
    """Stopped after 15 steps (checkpoint there), then restarted: the series is the
    uninterrupted run's, start, 10, 20, each snapshot once, in order."""
    case = _plate_case(checkpoint_every=5)
    whole = tmp_path / "whole"
    run_case(case, whole, progress=False)
    cut = tmp_path / "cut"
    run_case(case, cut, progress=False, stop_after=15)
    assert [f for _, f in _series(cut)] == ["wing_00000.vtu", "wing_00001.vtu"]
    run_case(case, cut, progress=False, restart=str(cut / "checkpoint.npz"))
    a, b = _series(whole), _series(cut)
    assert [f for _, f in b] == [f for _, f in a]
    np.testing.assert_allclose([t for t, _ in b], [t for t, _ in a], rtol=1e-12)
    last = meshio.read(cut / "vtk" / b[-1][1]).point_data["deflection"]
    ref = meshio.read(whole / "vtk" / a[-1][1]).point_data["deflection"]
    np.testing.assert_array_equal(last, ref)


def test_a_2d_section_is_a_line_of_segments(tmp_path):
    """One station: the wing file holds segments along the chord, each side's Cp."""
    from aerowarp.problems import airfoil_2d
    case = airfoil_2d(0.5, "parabolic_arc", 0.06, points=16, coefficients="ames", far=4.0)
    grid = build_grid(case)
    s = FlowSolver(case, grid)
    s.steady(300, 1e-8)
    VTKWriter(tmp_path, case, grid).snapshot(s, 0.0)
    wing = meshio.read(tmp_path / "vtk" / "wing_00000.vtu")
    n = int(grid.wing_mask.sum())
    assert wing.cells_dict["line"].shape == (2 * (n - 1), 2)
    cpu, _ = s.surface_cp()
    up = wing.point_data["side"].ravel() > 0
    np.testing.assert_allclose(wing.point_data["cp"].ravel()[up], cpu[grid.wing_mask],
                               rtol=1e-15)

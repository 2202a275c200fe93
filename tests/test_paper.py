"""The paper study's configurations (cases/paper/, scripts/reproduce_paper.py): each case's
geometry against the public data it is built from, the stand-in body against the curve it
tabulates, the documented structural design rule, and the full-span wing-body's exact
symmetry (the paper, Figs. 9-10: "slight asymmetries near the body, though pure symmetric
and antisymmetric modes were used", from its grid; the discrete scheme here has none)."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from aerowarp.case import CaseError, load_case, parse_case
from aerowarp.geometry.bodies import BodyOfRevolution

PAPER = Path(__file__).resolve().parents[1] / "cases" / "paper"


def gross_planform(panel, scale=1.0):
    """(span, area, taper, quarter-chord sweep deg) of the trapezoid of ``panel`` carried in
    to the centre line (the way a wing's reference planform is quoted)."""
    tan_le = math.tan(math.radians(panel.sweep_le_deg))
    dc = (panel.tip_chord - panel.root_chord) / panel.semispan
    c0 = panel.root_chord - dc * panel.root_y
    half = panel.root_y + panel.semispan
    area = 2 * half * (c0 + panel.tip_chord) / 2
    sweep_c4 = math.degrees(math.atan(tan_le + 0.25 * dc))
    return 2 * half / scale, area / scale ** 2, panel.tip_chord / c0, sweep_c4


@pytest.mark.parametrize("name, span, area, taper, sweep_c4, tol", [
    # YF-17: span 35 ft (public); area 350 ft^2 (assumed, AR 3.5); F/A-18 taper 0.35 and
    # quarter-chord sweep 20 deg (public, NATOPS / NASA TP-2860)
    ("fighter_wing_body", 35.0, 350.0, 0.35, 20.0, 0.004),
    # RAE Wing A (AGARD-AR-138 B4): AR 6, taper 1/3, span 914.4 mm on a 228.6 mm root chord
    ("rae_wing_body", 4.0, 4.0 ** 2 / 6.0, 1.0 / 3.0, None, 0.002),
    # the paper's rectangular wing: AR 5 on the full span (body included), chord 1
    ("rectangular_wing_body", 5.0, 5.0, 1.0, 0.0, 1e-12),
])
def test_planform_is_the_public_one(name, span, area, taper, sweep_c4, tol):
    case = load_case(PAPER / f"{name}.toml")
    b, s, lam, sw = gross_planform(case.wing.right)
    assert b == pytest.approx(span, rel=tol)
    assert s == pytest.approx(area, rel=tol)
    assert lam == pytest.approx(taper, rel=tol)
    if sweep_c4 is not None:
        assert sw == pytest.approx(sweep_c4, abs=0.15)


def test_rae_wing_a_sweep():
    """Wing A's leading-edge sweep 36.65 deg, its root leading edge on that line."""
    p = load_case(PAPER / "rae_wing_body.toml").wing.right
    assert p.sweep_le_deg == 36.65
    assert p.root_x_le == pytest.approx(p.root_y * math.tan(math.radians(36.65)), abs=1e-4)


def test_stand_in_body_table_is_its_tangent_ogive():
    """The tabulated stand-in body (PCHIP through 14 stations) against the tangent ogive-
    cylinder it was sampled from (aerowarp.geometry.bodies, kind 'ogive_cylinder')."""
    body = load_case(PAPER / "rae_wing_body.toml").body
    table = BodyOfRevolution.from_case(body)
    ogive = BodyOfRevolution("ogive_cylinder", body.length, body.radius, 0.3 * body.length,
                             body.x_nose)
    x = body.x_nose + np.linspace(0.0, body.length, 2001)
    err = np.abs(table.radius_at(x) - ogive.radius_at(x))
    assert err.max() < 2e-3 * body.radius
    assert body.length * 0.48 == pytest.approx(-body.x_nose, abs=1e-3)   # wing LE at 48 %
    # the two rectangular-wing cases sit on the same body
    for name in ("rectangular_wing_body", "rectangular_wing_body_store"):
        assert load_case(PAPER / f"{name}.toml").body == body


def test_rae_kind_is_refused_when_read():
    text = """
[flow]
mach = 0.8
[wing.right]
tip_chord = 1.0
semispan = 2.0
root_y = 0.3
[body]
kind = "rae"
length = 5.0
radius = 0.3
"""
    with pytest.raises(CaseError, match="body.kind.*cases/paper/rae_wing_body.toml"):
        parse_case(text)


def test_plate_meets_its_documented_flutter_estimate():
    """The rectangular wing's plate was chosen (before any flutter run) so that the typical-
    section estimate q_f = V_I^2 w_a^2 m / (2 pi), V_I = 0.40, lands near the paper's
    dynamic pressures (1.1 to 1.4 psi): w_a the plate's first twisting mode (mode 2, its
    chordwise slope dominant), m the panel's mass a unit span."""
    from aerowarp.structure.from_case import modal_model_from_case
    case = load_case(PAPER / "rectangular_wing_body.toml")
    model = modal_model_from_case(case)
    pl = case.structure.plate
    chord_m = 0.3048 * case.wing.chord_length
    m = pl.density * 515.378818 * pl.thickness_ratio * chord_m * chord_m      # kg/m
    w_a = model.frequencies[1]
    q_psi = 0.40 ** 2 * w_a ** 2 * m / (2 * math.pi) / 6894.757
    assert 1.2 < q_psi < 1.5
    # the symmetric and antisymmetric sets: the same frequencies (rigid body, fixed roots)
    anti = modal_model_from_case(dataclasses.replace(case, structure=dataclasses.replace(
        case.structure, symmetry="antisymmetric")))
    np.testing.assert_allclose(anti.frequencies, model.frequencies, rtol=1e-10)


def _tiny_wing_body(symmetry):
    case = load_case(PAPER / "rectangular_wing_body.toml")
    grid = dataclasses.replace(case.grid, points_on_chord=10, edge_spacing=0.06, upstream=3.0,
                               downstream=3.0, vertical=3.0, beyond_tip=2.0,
                               points_on_semispan=8, tip_spacing=0.16, plane_spacing=0.12,
                               max_stretch=1.35)
    st = dataclasses.replace(case.structure, symmetry=symmetry)
    return dataclasses.replace(case, grid=grid, structure=st)


def test_wing_body_twisting_loads_are_exactly_symmetric_or_antisymmetric(device):
    """Figs. 9-10's runs on a tiny grid, transonic (M 0.875, the paper's coefficients): the
    first twisting mode of the symmetric set gives cl(-y) = cl(y), the antisymmetric set
    cl(-y) = -cl(y), to round-off, body and all."""
    from aerowarp.aeroelastic import mode_shapes_on_grid
    from aerowarp.forced import run_forced_motion
    from aerowarp.grid import build_grid
    from aerowarp.solver import FlowSolver
    from aerowarp.structure.from_case import model_length_per_chord, modal_model_from_case
    case = _tiny_wing_body("symmetric")
    g = build_grid(case)
    s = FlowSolver(case, g, device=device)
    s.steady(300, 1e-8)
    base = s.save_state()
    mirror = np.argsort(-g.y)           # the station at -y
    np.testing.assert_allclose(g.y[mirror], -g.y, atol=1e-12)
    for symmetry, sign in (("symmetric", 1.0), ("antisymmetric", -1.0)):
        c = dataclasses.replace(case, structure=dataclasses.replace(case.structure,
                                                                    symmetry=symmetry))
        h, hx = mode_shapes_on_grid(modal_model_from_case(c), g, model_length_per_chord(c))
        s.state.assign(base)
        s.start_from_rest()
        r = run_forced_motion(s, "mode", 0.002 * 0.3048, 0.2, cycles=1, steps_per_cycle=16,
                              subiterations=2, first_guess="old level",
                              mode_shape=(h[1], hx[1]))
        for load in (r.cl_harmonic, r.cm_harmonic):
            scale = np.abs(load).max()
            assert scale > 0.0
            np.testing.assert_allclose(load[mirror], sign * load, atol=1e-9 * scale)


def test_mode_motion_runs_from_a_case(tmp_path):
    """[motion] kind = 'mode' drives the case's own mode; a plate mode is normalised to a
    largest deflection of 1 m, so on the cut h/c peaks at 1 / (chord in m)."""
    from aerowarp.run import _mode_shape
    from aerowarp.grid import build_grid
    case = _tiny_wing_body("symmetric")
    g = build_grid(case)
    from aerowarp.structure.from_case import modal_model_from_case
    from aerowarp.structure.spline import interpolate_modes
    h, hx = _mode_shape(case, g, 1)
    model = modal_model_from_case(case)
    assert np.abs(model.shapes).max() == pytest.approx(1.0)          # metres
    on = g.wing_mask
    xy = np.column_stack([g.x[on], np.broadcast_to(g.y, g.shape[:2])[on]]) * 0.3048
    metres = interpolate_modes(model, xy)[0][0]
    np.testing.assert_allclose(h[on] * 0.3048, metres, rtol=1e-12, atol=1e-15)
    assert 0.9 < np.abs(metres).max() <= 1.0 + 1e-9
    motion = dataclasses.replace(case.motion, kind="mode", mode=9, amplitude=0.001,
                                 reduced_frequency=0.2)
    from aerowarp.run import RunError
    with pytest.raises(RunError, match="motion.mode = 9: the model has 5 modes"):
        _mode_shape(dataclasses.replace(case, motion=motion), g, 9)


@pytest.mark.parametrize("name, shape", [
    ("rectangular_wing_body", (92, 50, 50)), ("rectangular_wing_body_store", (92, 50, 50)),
    ("fighter_wing_body", (82, 52, 50)), ("rae_wing_body", (80, 60, 54))])
def test_shipped_paper_cases_build_their_grids(name, shape):
    """Each case's grid as documented (the paper's 82 x 50 x 40 class, the far cells capped
    for the highest mode's waves), its body points found, and the three structural cases
    runnable as aeroelastic responses from their own free stream."""
    from aerowarp.case import is_aeroelastic
    from aerowarp.grid import build_grid, identify_body_points
    case = load_case(PAPER / f"{name}.toml")
    g = build_grid(case)
    assert g.shape == shape
    body = BodyOfRevolution.from_case(case.body, case.reference_chord)
    assert identify_body_points(g, body).boundary.sum() > 0
    assert is_aeroelastic(case) == (case.structure.source != "none")

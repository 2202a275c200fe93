"""Dimensional free stream and units.

References: NIST SP 811 (2008), App. B: 1 psi = 6.894 757 E+03 Pa, 1 slug = 1.459 390
E+01 kg, 1 ft = 0.3048 m (exact); the U.S. Standard Atmosphere 1976 written out here
for the troposphere (T = 288.15 K - 6.5 K/km x geopotential height, p = 101325 Pa
(T / 288.15 K)^(g0 M / (R* L)), rho = p / (R T), a = sqrt(1.4 R T)), independent of the
`ambiance` package that FreeStream.from_altitude uses.
"""
import math

import pytest

from aerowarp.case import parse_case
from aerowarp.flow import FreeStream
from aerowarp.units import FOOT, PSI, SLUG, SLUG_PER_FT3


def test_unit_constants_against_nist():
    assert FOOT == 0.3048
    assert PSI == pytest.approx(6.894757e3, rel=1e-7)
    assert SLUG == pytest.approx(1.459390e1, rel=1e-6)
    assert SLUG_PER_FT3 == pytest.approx(5.153788e2, rel=1e-6)  # NIST: slug/ft^3 in kg/m^3


def standard_troposphere(h):
    """(rho, a) of the 1976 standard atmosphere at geometric altitude h < 11 km."""
    r0, g0, R = 6356766.0, 9.80665, 287.05287
    H = r0 * h / (r0 + h)
    T = 288.15 - 0.0065 * H
    p = 101325.0 * (T / 288.15) ** (g0 / (R * 0.0065))
    return p / (R * T), math.sqrt(1.4 * R * T)


@pytest.mark.parametrize("altitude_ft", [0.0, 10_000.0, 30_000.0])
def test_free_stream_from_altitude(altitude_ft):
    """M 0.9 at 30 000 ft (the paper's fighter case) and two more altitudes."""
    h = altitude_ft * FOOT
    f = FreeStream.from_altitude(0.9, h)
    rho, a = standard_troposphere(h)
    assert f.density == pytest.approx(rho, rel=2e-5)
    assert f.speed_of_sound == pytest.approx(a, rel=2e-5)
    assert f.velocity == pytest.approx(0.9 * a, rel=2e-5)
    assert f.dynamic_pressure == pytest.approx(0.5 * rho * (0.9 * a) ** 2, rel=5e-5)


def test_free_stream_forms_agree():
    """q and a, U and rho, and the case keys (US units) give the same free stream."""
    q, a = 9000.0, 320.0
    f = FreeStream.from_dynamic_pressure(0.8, q, a)
    assert f.velocity == pytest.approx(256.0) and f.dynamic_pressure == pytest.approx(q)
    g = FreeStream.from_velocity(0.8, f.velocity, f.density)
    assert g.speed_of_sound == pytest.approx(a) and g.dynamic_pressure == pytest.approx(q)
    case = parse_case(f"""[flow]
mach = 0.8
units = "us"
dynamic_pressure = {q / PSI}
speed_of_sound = {a / FOOT}
[wing.right]
tip_chord = 1.0
semispan = 2.0
""")
    h = FreeStream.from_case(case.flow)
    assert h.velocity == pytest.approx(f.velocity, rel=1e-12)
    assert h.density == pytest.approx(f.density, rel=1e-12)
    assert FreeStream.from_case(parse_case(
        "[flow]\nmach = 0.8\n[wing.right]\ntip_chord = 1.0\nsemispan = 2.0\n").flow) is None

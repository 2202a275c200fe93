"""TOML case files -> frozen dataclasses, refused with one clear message.

A case is a TOML file of sections (``[flow]``, ``[wing.right]``, ...). Every key
is declared once here, with its type, unit, default and allowed range; the
loader, the error messages and ``docs/case-format.md`` (see
:func:`case_format_markdown`) all come from these declarations, so they cannot
disagree. Unknown keys, missing required keys, wrong types, values out of range
and inconsistent combinations are refused before anything runs, naming the
file, the key, the value and what is allowed.

Lengths are in reference chords unless a key says otherwise; angles in
degrees; time in tau = t U / c.
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import units
from .geometry.bodies import RAE_BODY_MISSING, BodyOfRevolution

__all__ = [
    "Case", "CaseError", "load_case", "parse_case", "case_format_markdown",
    "Flow", "Panel", "Wing", "Body", "GridSpec", "TimeSpec", "Motion", "Structure", "Plate", "Output",
    "Section", "SpeedIndexReference", "is_aeroelastic", "free_stream_way", "FREE_STREAM_WAYS",
]

_REQUIRED = object()


class CaseError(ValueError):
    """A case file that cannot be run; the message says where and why."""


def param(default=_REQUIRED, *, unit: str = "-", doc: str, low=None, high=None,
          low_open: bool = False, high_open: bool = False, choices=None, kind=None):
    """Declare a case key (metadata read by the loader and the doc generator)."""
    meta = dict(unit=unit, doc=doc, low=low, high=high, low_open=low_open,
                high_open=high_open, choices=tuple(choices) if choices else None, kind=kind)
    if default is _REQUIRED:
        return field(metadata=meta)
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda d=default: type(d)(d), metadata=meta)
    return field(default=default, metadata=meta)


def section(cls, *, doc: str, optional: bool = False):
    """Declare a nested section (a sub-table)."""
    if optional:
        return field(default=None, metadata=dict(section=cls, doc=doc, optional=True))
    return field(default_factory=cls, metadata=dict(section=cls, doc=doc, optional=False))


# ---------------------------------------------------------------- sections
@dataclass(frozen=True, kw_only=True)
class Meta:
    """[case]: what the case is."""
    name: str = param("unnamed", doc="Short name, used in titles and output files.")
    description: str = param("", doc="Free text.")


@dataclass(frozen=True, kw_only=True)
class Flow:
    """[flow]: free stream and the TSP coefficient set."""
    mach: float = param(doc="Free-stream Mach number M.", low=0.0, high=1.3, low_open=True)
    alpha_deg: float = param(0.0, unit="deg", doc="Incidence of the whole configuration.",
                             low=-15.0, high=15.0)
    coefficients: str = param("ames", doc="TSP coefficient set for F, G, H (DESIGN.md section 1).",
                              choices=("ames", "nlr", "linear"))
    gamma: float = param(1.4, doc="Ratio of specific heats.", low=1.0, high=2.0, low_open=True)
    units: str = param("si", doc="Unit system of the dimensional keys: 'si' (m, kg, s, Pa) "
                       "or 'us' (ft, slug, s, psi).", choices=("si", "us"))
    dynamic_pressure: float | None = param(None, unit="Pa or psi",
                                           doc="Free-stream dynamic pressure (aeroelastic runs). "
                                           "Exclusive with altitude.", low=0.0, low_open=True)
    altitude: float | None = param(None, unit="m or ft",
                                   doc="Standard-atmosphere altitude (aeroelastic runs), "
                                   "-500 m to 25 km. Exclusive with dynamic_pressure.")
    speed_of_sound: float | None = param(None, unit="m/s or ft/s",
                                         doc="Free-stream speed of sound; with dynamic_pressure it "
                                         "fixes U and the density.", low=0.0, low_open=True)
    velocity: float | None = param(None, unit="m/s or ft/s", doc="Free-stream speed U; with "
                                   "density, the free stream of an aeroelastic run.",
                                   low=0.0, low_open=True)
    density: float | None = param(None, unit="kg/m^3 or slug/ft^3", doc="Free-stream density "
                                  "(with velocity).", low=0.0, low_open=True)
    speed_index: float | None = param(None, doc="Flutter speed index U / (b omega_alpha "
                                      "sqrt(mu)) of a typical section (structure.source = "
                                      "'section': b the semichord, omega_alpha and mu the "
                                      "section's); fixes U with wing.chord_length.",
                                      low=0.0, low_open=True)


SECTION_TYPES = ("parabolic_arc", "naca4", "naca65a", "naca64a", "flat")


@dataclass(frozen=True, kw_only=True)
class Panel:
    """[wing.right] / [wing.left]: one wing panel, root at the body side."""
    root_chord: float = param(1.0, unit="length", doc="Chord at the root.", low=0.0, low_open=True)
    tip_chord: float = param(unit="length", doc="Chord at the tip.", low=0.0, low_open=True)
    semispan: float = param(unit="length", doc="Span of the panel, root to tip.", low=0.0, low_open=True)
    sweep_le_deg: float = param(0.0, unit="deg", doc="Leading-edge sweep (aft positive).",
                                low=-60.0, high=70.0)
    root_x_le: float = param(0.0, unit="length", doc="x of the root leading edge.")
    root_y: float = param(0.0, unit="length", doc="Distance of the root from y = 0; 0 for a wing alone (the panels meet at "
                          "the centre line); with a body, where the panel meets the body side.",
                          low=0.0)
    section: str = param("parabolic_arc", doc="Streamwise section type.", choices=SECTION_TYPES)
    thickness: float = param(0.06, doc="Thickness-to-chord ratio t/c (0 for 'flat').",
                             low=0.0, high=0.25)
    camber: float = param(0.0, doc="NACA 4-digit maximum camber m (fraction of chord).",
                          low=0.0, high=0.1)
    camber_position: float = param(0.4, doc="NACA 4-digit position p of the maximum camber.",
                                   low=0.0, high=1.0, low_open=True, high_open=True)

    def check(self, where: str, fail) -> None:
        if self.section == "flat" and self.thickness != 0.0:
            fail(f"{where}.thickness", self.thickness, "must be 0 for section = 'flat'")
        if self.section != "flat" and self.thickness == 0.0:
            fail(f"{where}.thickness", self.thickness,
                 f"must be > 0 for section = '{self.section}' (use section = 'flat' for a flat plate)")
        if self.camber != 0.0 and self.section != "naca4":
            fail(f"{where}.camber", self.camber, "camber is only defined for section = 'naca4'")
        te_sweep = math.degrees(math.atan(math.tan(math.radians(self.sweep_le_deg))
                                          + (self.tip_chord - self.root_chord) / self.semispan))
        if abs(te_sweep) > 75.0:
            fail(f"{where}.tip_chord", self.tip_chord,
                 f"gives a trailing-edge sweep of {te_sweep:.1f} deg; allowed |sweep| <= 75 deg")

    # Planform functions of the distance s = |y| - root_y along the panel.
    def x_le(self, s):
        return self.root_x_le + math.tan(math.radians(self.sweep_le_deg)) * s

    def chord(self, s):
        return self.root_chord + (self.tip_chord - self.root_chord) * s / self.semispan


@dataclass(frozen=True, kw_only=True)
class Wing:
    """[wing]: the wing; the left panel mirrors the right one unless [wing.left] is given."""
    reference_chord: float | None = param(None, unit="length", doc="Reference chord c that scales lengths "
                                          "(default: the right root chord).", low=0.0, low_open=True)
    chord_length: float = param(1.0, unit="m or ft", doc="Physical length of the reference chord.",
                                low=0.0, low_open=True)
    right: Panel = section(Panel, doc="Right panel (y > 0).")
    left: Panel | None = section(Panel, doc="Left panel (y < 0); default: the mirror of right.",
                                 optional=True)

    @property
    def left_panel(self) -> Panel:
        return self.right if self.left is None else self.left

    @property
    def is_symmetric(self) -> bool:
        return self.left is None or self.left == self.right


BODY_KINDS = ("ogive_cylinder", "parabolic_nose_cylinder", "ellipsoid", "parabolic_arc_body",
              "table", "rae")


@dataclass(frozen=True, kw_only=True)
class Body:
    """[body]: an optional fuselage, a body of revolution on the x axis (the fuselage issue)."""
    kind: str = param(doc="Body type ('rae' is refused: the RAE body B2's table is not "
                      "public here; cases/paper/rae_wing_body.toml has a stand-in 'table').",
                      choices=BODY_KINDS)
    length: float = param(unit="length", doc="Overall length.", low=0.0, low_open=True)
    radius: float = param(unit="length", doc="Maximum radius.", low=0.0, low_open=True)
    nose_length: float = param(0.0, unit="length", doc="Length of the nose (cylinder types).", low=0.0)
    x_nose: float = param(0.0, unit="length", doc="x of the nose tip.")
    stations: list = param([], unit="length", doc="x stations from the nose (kind = 'table').", kind="floats")
    radii: list = param([], unit="length", doc="Radii at the stations (kind = 'table').", kind="floats")

    def check(self, where: str, fail) -> None:
        if self.kind == "rae":
            fail(f"{where}.kind", self.kind, RAE_BODY_MISSING)
        if self.kind in ("ogive_cylinder", "parabolic_nose_cylinder"):
            if not 0.0 < self.nose_length < self.length:
                fail(f"{where}.nose_length", self.nose_length,
                     f"must be in (0, length = {self.length}) for kind = '{self.kind}'")
        if self.kind == "table":
            if len(self.stations) < 2 or len(self.stations) != len(self.radii):
                fail(f"{where}.radii", self.radii,
                     "needs as many values as stations, at least 2, for kind = 'table'")
            if any(b <= a for a, b in zip(self.stations, self.stations[1:])):
                fail(f"{where}.stations", self.stations, "must increase strictly")
            if any(r < 0 for r in self.radii):
                fail(f"{where}.radii", self.radii, "must be >= 0")
        elif self.stations or self.radii:
            fail(f"{where}.stations", self.stations, "stations/radii are only read for kind = 'table'")


@dataclass(frozen=True, kw_only=True)
class GridSpec:
    """[grid]: the stretched, sheared grid (generated automatically from the geometry)."""
    span: str = param("full", doc="'full' span (both panels), 'half' (right panel and a "
                      "symmetry plane at y = 0; symmetric cases only) or '2d' (one station, "
                      "phi_y = 0: the root section as an airfoil).", choices=("full", "half", "2d"))
    points_on_chord: int = param(30, doc="Grid points on each chord (x).", low=4, high=2000)
    edge_spacing: float = param(0.01, unit="local chords", doc="x spacing across the leading "
                                "and the trailing edge.", low=1e-4, high=0.5)
    upstream: float = param(10.0, unit="local chords", doc="Distance of the upstream boundary "
                            "ahead of the leading edge.", low=0.5, high=1000.0)
    downstream: float = param(10.0, unit="local chords", doc="Distance of the downstream "
                              "boundary behind the trailing edge.", low=0.5, high=1000.0)
    points_on_semispan: int = param(16, doc="Grid points on each panel's semispan (y).",
                                    low=2, high=2000)
    tip_spacing: float = param(0.05, unit="chords", doc="y spacing across each tip and "
                               "root (the same on both panels, so they meet smoothly).",
                               low=1e-4, high=2.0)
    beyond_tip: float = param(5.0, unit="chords", doc="Distance of the spanwise boundary "
                              "outboard of each tip.", low=0.1, high=1000.0)
    plane_spacing: float = param(0.02, unit="chords", doc="z spacing across the mean plane z = 0.",
                                 low=1e-4, high=0.5)
    vertical: float = param(10.0, unit="chords", doc="Distance of the upper and lower boundaries.",
                            low=0.5, high=1000.0)
    max_stretch: float = param(1.2, doc="Largest ratio of neighbouring spacings.",
                               low=1.0, high=2.0, low_open=True)
    far_spacing: float = param(0.0, unit="chords", doc="Largest x and z spacing towards the "
                               "upstream, downstream, upper and lower boundaries (0: no cap, "
                               "the cells grow at max_stretch all the way). A cap keeps the "
                               "pressure waves of high-frequency motion resolved out to the "
                               "non-reflecting boundaries instead of reflected by the coarse "
                               "cells (docs/flow-solver.md).", low=0.0, high=100.0)
    far_field: str = param("nonreflecting", doc="Upper and lower boundaries: 'nonreflecting' "
                           "(phi_z -+ M phi_t = 0, first-order outgoing waves) or 'paper' "
                           "(phi_z = 0, the paper's walls, which reflect unsteady waves back "
                           "to the wing like a wind tunnel's: docs/flow-solver.md). The same "
                           "for steady flow.", choices=("nonreflecting", "paper"))


# Fewer fixed sub-iterations than a whole cycle of the pseudo-time sequence
# (solver.FlowSolver.STEADY_COUNT), started from the quadratic extrapolation, grew without
# bound on the 2-D flat plate: 1 to 4 a step at 64 and at 256 steps a cycle, 5 at 64 (last
# correction 0.19 to 0.25 of the step's change; docs/validation/flow.md, section 6). Case
# files refuse them; FlowSolver.set_time_step warns.
QUADRATIC_MIN_SUBITERATIONS = 6


@dataclass(frozen=True, kw_only=True)
class TimeSpec:
    """[time]: time stepping (second-order backward differences in tau = t U / c)."""
    dt: float | None = param(None, unit="c/U", doc="Time step in tau. With a prescribed motion "
                             "give dt or steps_per_cycle, not both (dt is rounded to a whole "
                             "number of steps a cycle, at least 16; default 64 steps a cycle).",
                             low=0.0, low_open=True, high=10.0)
    steps_per_cycle: int | None = param(None, doc="Time steps in one cycle of the prescribed "
                                        "motion, or, in an aeroelastic run, in one period of "
                                        "the highest in-vacuo mode (default 64 when dt is not "
                                        "given; fewer than 40 draw a warning).",
                                        low=8, high=1_000_000)
    steps: int = param(0, doc="Time steps of an aeroelastic run (0: automatic, "
                       "8 periods of the lowest in-vacuo mode).",
                       low=0, high=10_000_000)
    scheme: str = param("dual", doc="'dual': dual-time sub-iterations, time-accurate to "
                        "second order when converged; 'af': the classic non-iterated AF step "
                        "(one factored iteration with the physical theta), which needs many "
                        "more steps a cycle (docs/flow-solver.md).", choices=("dual", "af"))
    subiterations: int = param(0, doc="Dual-time sub-iterations a step; 0 = automatic: whole "
                               "cycles of the pseudo-time sequence until the last correction "
                               "of phi is below subiteration_tolerance times its change over "
                               "the step (at most max_subiterations). A count that ends above "
                               "the tolerance draws a warning with the error it leaves.",
                               low=0, high=1000)
    subiteration_tolerance: float = param(1e-3, doc="The automatic rule's bound on the last "
                                          "correction, per change of phi over the step.",
                                          low=0.0, low_open=True, high=1.0)
    max_subiterations: int = param(96, doc="Cap of the automatic rule.", low=6, high=1000)
    first_guess: str = param("quadratic", doc="Where a dual-time step's sub-iterations "
                             "start: phi and the wake's Gamma extrapolated from the three "
                             "levels before ('quadratic'), from two ('linear'), or the old "
                             "level ('old level', 0.6.0 and before). Quadratic takes about 2/3 "
                             "of the old level's sub-iterations at the same tolerance "
                             "(docs/flow-solver.md).",
                             choices=("quadratic", "linear", "old level"))
    steady_steps: int = param(2000, doc="Most steps of the steady march.", low=0, high=10_000_000)
    steady_tolerance: float = param(1e-8, doc="Steady march stops when the max residual is below "
                                    "this.", low=0.0, low_open=True)


@dataclass(frozen=True, kw_only=True)
class Motion:
    """[motion]: prescribed motion (flow-solver issue)."""
    kind: str = param("none", doc="Prescribed motion.", choices=("none", "pitch", "plunge", "mode"))
    amplitude: float = param(0.0, unit="deg, chords or -", doc="Pitch amplitude (deg), plunge "
                             "amplitude (chords) or generalized coordinate (mode).", low=0.0)
    reduced_frequency: float = param(0.0, doc="k = omega c / U on the full chord.", low=0.0,
                                     high=20.0)
    pitch_axis: float = param(0.25, unit="chords", doc="x of the pitch axis, also the moment "
                              "axis of cm and CM (reference chords, x as in the grid: the root "
                              "leading edge at wing.right.root_x_le / reference chord).",
                              low=-50.0, high=50.0)
    cycles: int = param(3, doc="Number of motion cycles.", low=1, high=1000)
    mode: int = param(1, doc="Mode number (kind = 'mode'), 1-based.", low=1, high=1000)

    def check(self, where: str, fail) -> None:
        if self.kind != "none" and self.reduced_frequency <= 0.0:
            fail(f"{where}.reduced_frequency", self.reduced_frequency,
                 f"must be > 0 for kind = '{self.kind}'")


@dataclass(frozen=True, kw_only=True)
class Plate:
    """[structure.plate]: a plate finite-element model of each panel (16-DOF Bogner-Fox-Schmit
    elements, root clamped at the rigid body; docs/plate-fe.md)."""
    material: str = param("isotropic", doc="Material law.", choices=("isotropic", "orthotropic"))
    youngs_modulus: float = param(unit="Pa or psi", doc="E (isotropic) or E1 along the fibres "
                                  "(orthotropic).", low=0.0, low_open=True)
    transverse_modulus: float | None = param(None, unit="Pa or psi", doc="E2 across the fibres "
                                             "(orthotropic).", low=0.0, low_open=True)
    shear_modulus: float | None = param(None, unit="Pa or psi", doc="G12 (orthotropic).",
                                        low=0.0, low_open=True)
    poisson_ratio: float = param(0.3, doc="nu (isotropic) or nu12 (orthotropic).", low=0.0,
                                 high=0.5, high_open=True)
    fibre_angle_deg: float = param(90.0, unit="deg", doc="Fibre direction from +x towards +y on "
                                   "the right panel (90: spanwise; mirrored on the left).",
                                   low=-180.0, high=180.0)
    density: float = param(unit="kg/m^3 or slug/ft^3", doc="Plate density.", low=0.0,
                           low_open=True)
    thickness: float = param(0.0, unit="length", doc="Uniform plate thickness (0: use "
                             "thickness_ratio).", low=0.0)
    thickness_ratio: float = param(0.0, doc="Plate thickness as a fraction of the local chord "
                                   "(used when thickness = 0).", low=0.0, high=0.3)
    thickness_from_section: bool = param(False, doc="The plate as thick as the wing's section "
                                         "at every point (a solid wing: t = its t/c(x) times "
                                         "the local chord, at least min_thickness_ratio times "
                                         "the chord); thickness and thickness_ratio unused.")
    min_thickness_ratio: float = param(0.001, doc="Floor of the section-following thickness, "
                                       "per local chord (the section closes to zero at the "
                                       "leading edge).", low=0.0, low_open=True, high=0.1)
    n_chord: int = param(8, doc="Elements along the chord.", low=1, high=100)
    n_span: int = param(8, doc="Elements along the semispan.", low=1, high=200)
    store_mass: float = param(0.0, unit="kg or slug", doc="A point mass (store): on one panel "
                              "with symmetry = 'asymmetric'; mirrored onto both panels (a "
                              "symmetric pair) for 'symmetric' and 'antisymmetric' modes.",
                              low=0.0)
    store_x: float = param(0.0, unit="length", doc="Store x (planform coordinates).")
    store_y: float = param(0.0, unit="length", doc="Store y; its sign picks the panel (left < 0).")

    def check(self, where: str, fail) -> None:
        if self.material == "orthotropic":
            for key in ("transverse_modulus", "shear_modulus"):
                if getattr(self, key) is None:
                    fail(f"{where}.{key}", None, "is required for material = 'orthotropic'")
        if self.thickness_from_section and (self.thickness or self.thickness_ratio):
            fail(f"{where}.thickness_from_section", True, "takes the thickness from the wing's "
                 "section: remove thickness / thickness_ratio")
        if not self.thickness_from_section and self.thickness == 0.0 and \
                self.thickness_ratio == 0.0:
            fail(f"{where}.thickness", self.thickness, "give thickness > 0, thickness_ratio > 0 "
                 "or thickness_from_section = true")
        if self.store_mass > 0.0 and self.store_y == 0.0:
            fail(f"{where}.store_y", self.store_y, "must be nonzero (left < 0, right > 0) "
                 "with a store_mass")


@dataclass(frozen=True, kw_only=True)
class Section:
    """[structure.section]: a 2-D typical section, rigid pitch about an elastic axis and
    plunge (docs/aeroelastic.md; semichords b = c/2)."""
    mass_ratio: float = param(doc="mu = m / (pi rho b^2), m the mass per unit span.", low=0.0,
                              low_open=True)
    elastic_axis: float = param(doc="a: elastic axis in semichords aft of mid-chord "
                                "(-1: leading edge; beyond +-1 the axis lies off the chord, as "
                                "Isogai's case A, a = -2).", low=-5.0, high=5.0)
    static_unbalance: float = param(0.0, doc="x_alpha: centre of mass in semichords aft of the "
                                    "elastic axis.", low=-2.0, high=5.0)
    radius_of_gyration_squared: float = param(doc="r_alpha^2 = I_alpha / (m b^2) about the "
                                              "elastic axis.", low=0.0, low_open=True)
    frequency_plunge: float = param(unit="rad/s", doc="Uncoupled plunge frequency omega_h.",
                                    low=0.0, low_open=True)
    frequency_pitch: float = param(unit="rad/s", doc="Uncoupled pitch frequency omega_alpha.",
                                   low=0.0, low_open=True)

    def check(self, where: str, fail) -> None:
        if self.radius_of_gyration_squared <= self.static_unbalance ** 2:
            fail(f"{where}.radius_of_gyration_squared", self.radius_of_gyration_squared,
                 f"must exceed static_unbalance^2 = {self.static_unbalance ** 2:g} (I_alpha > "
                 "S_alpha^2 / m: a positive definite mass matrix)")


@dataclass(frozen=True, kw_only=True)
class SpeedIndexReference:
    """[structure.speed_index]: what the flutter speed index V_I = U / (b omega_alpha
    sqrt(mu)) of a modal model refers to (a typical section's are its own)."""
    semichord: float = param(unit="length", doc="b: the reference semichord, in the flow's "
                             "units (m or ft; AGARD 445.6: the root semichord).",
                             low=0.0, low_open=True)
    frequency: float = param(unit="rad/s", doc="omega_alpha: the reference (first torsion) "
                             "frequency.", low=0.0, low_open=True)
    mass_ratio: float = param(doc="mu: the mass ratio at the case's density (AGARD 445.6: "
                              "panel mass / (rho V_cone)).", low=0.0, low_open=True)


COUPLINGS = ("predictor", "lagged", "strong")
MASS_UNITS = ("",) + tuple(units.MASS_UNITS)


@dataclass(frozen=True, kw_only=True)
class Structure:
    """[structure]: the modal model and its coupling to the flow."""
    source: str = param("none", doc="Where the modes come from: a mode 'file', a Nastran "
                        "SOL 103 OP2 file ('nastran', through pyNastran: pip install "
                        "'aerowarp[nastran]'), a 'plate' model, or a 2-D typical 'section' "
                        "([structure.section]).",
                        choices=("none", "file", "nastran", "plate", "section"))
    modes_file: str = param("", doc="Mode file (NPZ, CSV or Tecplot; OP2 for source = "
                            "'nastran'), relative to the case file; its lengths in the "
                            "planform's unit.")
    geometry_file: str = param("", doc="Nastran bulk data (.bdf, .dat) with the GRID points of "
                               "an OP2 file that holds none (source = 'nastran'; PARAM,POST,-1 "
                               "writes them into the OP2).")
    subcase: int = param(0, doc="The subcase of an OP2 file of several whose modes are read "
                         "(source = 'nastran': e.g. a half-span model's symmetric and "
                         "antisymmetric root conditions); 0: the file's only one.")
    mode_numbers: list = param([], doc="Modes kept, by their number in the file (1 = the "
                               "first); given, they replace n_modes.", kind="ints")
    frequencies: list = param([], unit="rad/s", doc="Natural frequencies, for a Tecplot file "
                              "(which has none).", kind="floats")
    generalized_masses: list = param([], doc="Generalized masses, for a Tecplot file or an OP2 "
                                     "file without its eigenvalue table (LAMA): 1 each for "
                                     "Nastran's default mass normalisation.", kind="floats")
    symmetry: str = param("symmetric", doc="Full-span modes from one panel's: 'symmetric', "
                          "'antisymmetric', or 'asymmetric' (two independent panels, "
                          "source = 'plate').",
                          choices=("symmetric", "antisymmetric", "asymmetric"))
    n_modes: int = param(4, doc="Number of modes kept.", low=1, high=200)
    damping_ratio: float = param(0.0, doc="Modal damping ratio zeta of every mode.",
                                 low=0.0, high=1.0)
    damping_ratios: list = param([], doc="Damping ratio of each mode (overrides damping_ratio).",
                                 kind="floats")
    mass_unit: str = param("", doc="Unit of a mode file's generalized masses, times its "
                           "length unit squared ('': the file's own unit).", choices=MASS_UNITS)
    initial_q: list = param([], doc="Initial generalized displacements (section: plunge in "
                            "chords up +, pitch in degrees nose up +).", kind="floats")
    initial_q_dot: list = param([], unit="per tau", doc="Initial generalized velocities "
                                "dq/dtau (section: chords and degrees per tau).", kind="floats")
    coupling: str = param("predictor", doc="Flow-structure coupling each step: 'predictor' "
                          "(tangency from the linear-acceleration prediction of q at n+1), "
                          "'lagged' (from q at n: the paper's order), 'strong' (the structure "
                          "re-solved inside the sub-iterations).", choices=COUPLINGS)
    start: str = param("held", doc="How the response starts: 'held' (the steady flow about the "
                       "wing held at initial_q, then released: a smooth start) or 'impulsive' "
                       "(the undeformed wing's steady flow, initial_q applied at once: an "
                       "acoustic pulse that rings in the domain).", choices=("held", "impulsive"))
    speed_index: SpeedIndexReference | None = section(
        SpeedIndexReference, doc="Reference of a modal model's flutter speed index "
        "(flow.speed_index, speed-index sweeps, and V_I and omega_f / omega_alpha in the "
        "flutter outputs).", optional=True)
    plate: Plate | None = section(Plate, doc="Plate model (source = 'plate').", optional=True)
    section: Section | None = section(Section, doc="Typical section (source = 'section').",
                                      optional=True)

    @property
    def modes_kept(self) -> int:
        """How many modes the model keeps: the mode numbers given, else n_modes."""
        return len(self.mode_numbers) if self.mode_numbers else self.n_modes

    def check(self, where: str, fail) -> None:
        if self.source in ("file", "nastran") and not self.modes_file:
            fail(f"{where}.modes_file", self.modes_file,
                 f"is required when source = '{self.source}'")
        if self.source == "nastran":
            if not self.modes_file.lower().endswith(".op2"):
                fail(f"{where}.modes_file", self.modes_file, "source = 'nastran' reads a "
                     "Nastran OP2 file (.op2)")
            if not self.mass_unit:
                fail(f"{where}.mass_unit", self.mass_unit, "a Nastran file does not say its "
                     "units: give the mass unit of its generalized masses, one of "
                     + ", ".join(repr(u) for u in MASS_UNITS if u))
            if self.frequencies:
                fail(f"{where}.frequencies", self.frequencies, "an OP2 file carries its own "
                     "frequencies (its eigenvalues); remove the key")
        elif self.source == "file" and self.modes_file.lower().endswith(".op2"):
            fail(f"{where}.source", self.source, "an OP2 file is read with source = 'nastran'")
        if self.geometry_file and self.source != "nastran":
            fail(f"{where}.geometry_file", self.geometry_file, "is read only with source = "
                 "'nastran'")
        if self.subcase < 0:
            fail(f"{where}.subcase", self.subcase, "a Nastran subcase number >= 1, or 0 for "
                 "the file's only one")
        if self.subcase and self.source != "nastran":
            fail(f"{where}.subcase", self.subcase, "is read only with source = 'nastran'")
        if self.mode_numbers:
            if self.source not in ("file", "nastran"):
                fail(f"{where}.mode_numbers", self.mode_numbers, "select the modes of a mode "
                     "file (source = 'file' or 'nastran')")
            if min(self.mode_numbers) < 1 or len(set(self.mode_numbers)) != len(self.mode_numbers):
                fail(f"{where}.mode_numbers", self.mode_numbers, "must be distinct mode numbers "
                     ">= 1")
        if self.source == "plate" and self.plate is None:
            fail(f"{where}.source", self.source, "needs a [structure.plate] section")
        if self.source == "section" and self.section is None:
            fail(f"{where}.source", self.source, "needs a [structure.section] table")
        if self.section is not None and self.source != "section":
            fail(f"{where}.section", "[table]", "is read only with source = 'section'")
        for key in ("damping_ratios",):
            if any(not 0.0 <= z <= 1.0 for z in getattr(self, key)):
                fail(f"{where}.{key}", getattr(self, key), "each must be in [0, 1]")
        if self.damping_ratios and self.damping_ratio != 0.0:
            fail(f"{where}.damping_ratios", self.damping_ratios, "give damping_ratio or "
                 "damping_ratios, not both")
        if self.symmetry == "asymmetric" and self.source != "plate":
            fail(f"{where}.symmetry", self.symmetry, "'asymmetric' needs source = 'plate' "
                 "(two independent panel models)")
        if self.frequencies and self.generalized_masses and \
                len(self.frequencies) != len(self.generalized_masses):
            fail(f"{where}.generalized_masses", self.generalized_masses,
                 f"needs one value per frequency ({len(self.frequencies)})")


@dataclass(frozen=True, kw_only=True)
class Output:
    """[output]: what is written."""
    directory: str = param("out", doc="Output folder, relative to the working directory.")
    history_every: int = param(1, doc="Steps between history records.", low=1)
    figures: bool = param(True, doc="Write PNG figures.")
    checkpoint_every: int = param(500, doc="Steps between checkpoints of an aeroelastic run "
                                  "(checkpoint.npz, written atomically; 0: none).", low=0)
    vtk: bool = param(False, doc="Write ParaView files (vtk/: the field .vts, the wing and "
                      "body surfaces .vtu, run.pvd; aerowarp run --vtk).")
    vtk_every: int = param(0, doc="Steps between VTK snapshots of a forced or aeroelastic "
                           "run (0: the end of each stage only).", low=0)


@dataclass(frozen=True, kw_only=True)
class Case:
    """A whole case file."""
    case: Meta = section(Meta, doc="What the case is.")
    flow: Flow = section(Flow, doc="Free stream.")
    wing: Wing | None = section(Wing, doc="Wing panels; leave it out for a body alone.",
                                optional=True)
    body: Body | None = section(Body, doc="Fuselage (optional).", optional=True)
    grid: GridSpec = section(GridSpec, doc="Grid generation.")
    time: TimeSpec = section(TimeSpec, doc="Time stepping.")
    motion: Motion = section(Motion, doc="Prescribed motion.")
    structure: Structure = section(Structure, doc="Modal structure.")
    output: Output = section(Output, doc="Outputs.")
    path: str = field(default="<string>", compare=False, metadata=dict(internal=True))
    body_alone: bool = field(default=False, metadata=dict(internal=True))

    @property
    def reference_chord(self) -> float:
        return self.wing.reference_chord or self.wing.right.root_chord


# A body alone has no wing; the grid generator still needs a "chord" to cluster on
# and a Cartesian region across the body. The stand-in wing has the body's length
# as its chord (so lengths are scaled by the body length), no span (no wing points,
# no wake), and its "root" 1.5 body radii out (the uniform stations cover the body).
BODY_ALONE_HALF_WIDTH = 1.5


def _stand_in_wing(body: "Body") -> Wing:
    panel = Panel(root_chord=body.length, tip_chord=body.length, semispan=0.0,
                  root_x_le=body.x_nose, root_y=BODY_ALONE_HALF_WIDTH * body.radius,
                  section="flat", thickness=0.0)
    return Wing(right=panel)


# ---------------------------------------------------------------- loading
def _fmt(value) -> str:
    return repr(value) if isinstance(value, str) else str(value).lower() if isinstance(value, bool) \
        else str(value)


def _allowed(meta, typ) -> str:
    if meta.get("choices"):
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    parts = []
    if meta.get("low") is not None:
        parts.append((">" if meta["low_open"] else ">=") + f" {meta['low']:g}")
    if meta.get("high") is not None:
        parts.append(("<" if meta["high_open"] else "<=") + f" {meta['high']:g}")
    kind = {"float": "a number", "int": "an integer", "str": "a string", "bool": "true or false",
            "floats": "a list of numbers", "ints": "a list of integers"}[typ]
    return kind + (" " + " and ".join(parts) if parts else "")


def _type_name(f) -> str:
    meta = f.metadata
    if meta.get("kind") in ("floats", "ints"):
        return meta["kind"]
    t = f.type if isinstance(f.type, str) else f.type.__name__
    return t.split("|")[0].strip()


def _build(cls, table: dict, where: str, fail):
    if not isinstance(table, dict):
        fail(where, table, "must be a table (a [section])")
    fields = {f.name: f for f in dataclasses.fields(cls) if not f.metadata.get("internal")}
    for key in table:
        if key not in fields:
            fail(f"{where}.{key}" if where else key, table[key],
                 "unknown key; allowed keys here: " + ", ".join(fields))
    values = {}
    for name, f in fields.items():
        key = f"{where}.{name}" if where else name
        meta = f.metadata
        if "section" in meta:
            if name in table:
                values[name] = _build(meta["section"], table[name], key, fail)
            elif not meta["optional"]:
                values[name] = _build(meta["section"], {}, key, fail)
            continue
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                fail(key, "<missing>", "is required: " + meta["doc"])
            continue
        v = table[name]
        typ = _type_name(f)
        ok = {
            "float": isinstance(v, (int, float)) and not isinstance(v, bool),
            "int": isinstance(v, int) and not isinstance(v, bool),
            "str": isinstance(v, str),
            "bool": isinstance(v, bool),
            "floats": isinstance(v, list) and all(isinstance(x, (int, float))
                                                  and not isinstance(x, bool) for x in v),
            "ints": isinstance(v, list) and all(isinstance(x, int) and not isinstance(x, bool)
                                                for x in v),
        }[typ]
        if not ok:
            fail(key, v, "wrong type; must be " + _allowed(meta, typ))
        if typ == "float":
            v = float(v)
            if not math.isfinite(v):
                fail(key, v, "must be finite")
        if typ == "floats":
            v = [float(x) for x in v]
        if meta.get("choices") and v not in meta["choices"]:
            fail(key, v, "must be " + _allowed(meta, typ))
        low, high = meta.get("low"), meta.get("high")
        if typ in ("float", "int") and (
                (low is not None and (v < low or (meta["low_open"] and v == low)))
                or (high is not None and (v > high or (meta["high_open"] and v == high)))):
            fail(key, v, "out of range; must be " + _allowed(meta, typ) + f" ({meta['unit']})")
        values[name] = v
    obj = cls(**values)
    if hasattr(obj, "check"):
        obj.check(where, fail)
    return obj


def _check_time(case: Case, fail) -> None:
    tm, m = case.time, case.motion
    if tm.dt is not None and tm.steps_per_cycle is not None and m.kind != "none":
        fail("time.steps_per_cycle", tm.steps_per_cycle, "give either time.dt or "
             "time.steps_per_cycle for a prescribed motion, not both")
    if tm.steps_per_cycle is not None and m.kind == "none" and not is_aeroelastic(case):
        fail("time.steps_per_cycle", tm.steps_per_cycle, "needs a prescribed [motion] or an "
             "aeroelastic run (a period to divide); give time.dt instead")
    if tm.dt is not None and tm.steps_per_cycle is not None and is_aeroelastic(case):
        fail("time.steps_per_cycle", tm.steps_per_cycle, "give either time.dt or "
             "time.steps_per_cycle, not both")
    if tm.scheme == "af" and tm.subiterations > 0:
        fail("time.subiterations", tm.subiterations, "must be 0 with time.scheme = 'af' (the "
             "non-iterated step takes one iteration; use 'dual' to sub-iterate)")
    if (tm.scheme == "dual" and 0 < tm.subiterations < QUADRATIC_MIN_SUBITERATIONS
            and tm.first_guess == "quadratic"):
        fail("time.subiterations", tm.subiterations, "with time.first_guess = 'quadratic' (the "
             f"default) take 0 (automatic) or at least {QUADRATIC_MIN_SUBITERATIONS} (a whole "
             f"cycle of the pseudo-time sequence): 1 to {QUADRATIC_MIN_SUBITERATIONS - 1} grew "
             "without bound on the 2-D flat "
             "plate (docs/validation/flow.md, section 6); or set time.first_guess = 'linear' or "
             "'old level'")


def _check_case(case: Case, fail) -> None:
    _check_time(case, fail)
    if case.body_alone:
        if case.grid.span == "2d":
            fail("grid.span", case.grid.span, "a body alone needs span = 'full' or 'half'")
        if case.structure.source != "none":
            fail("structure.source", case.structure.source, "a body alone has no wing "
                 "structure; use 'none' (or add a [wing])")
        if case.motion.kind == "mode":
            fail("motion.kind", case.motion.kind, "a body alone moves rigidly only: "
                 "'none', 'pitch' or 'plunge'")
        if case.body.radius <= 0.0:
            fail("body.radius", case.body.radius, "must be > 0")
        return
    w = case.wing
    r, l = w.right, w.left_panel
    if w.left is not None:
        for key in ("root_chord", "root_x_le", "root_y"):
            if getattr(l, key) != getattr(r, key):
                fail(f"wing.left.{key}", getattr(l, key),
                     f"inconsistent planform: must equal wing.right.{key} = {getattr(r, key)} "
                     "(both panels meet the same root section)")
    if case.body is None and r.root_y != 0.0:
        fail("wing.right.root_y", r.root_y, "must be 0 without a [body] (the panels meet at y = 0)")
    if case.grid.span == "half" and not w.is_symmetric:
        fail("grid.span", case.grid.span, "'half' needs a symmetric wing (drop [wing.left] "
             "or use span = 'full')")
    f = case.flow
    if f.altitude is not None:
        metres = f.altitude * (0.3048 if f.units == "us" else 1.0)
        if not -500.0 <= metres <= 25000.0:
            fail("flow.altitude", f.altitude, "out of range; must be -500 m to 25 km "
                 f"({'-1640 to 82021 ft' if f.units == 'us' else '-500 to 25000 m'})")
    if case.body is not None and r.root_y <= 0.0:
        fail("wing.right.root_y", r.root_y, "must be > 0 with a [body]: the panels start at "
             "the body side")
    _check_free_stream(case, fail)
    if case.body is not None and case.body.radius <= 0.0:
        fail("body.radius", case.body.radius, "must be > 0")
    if case.body is not None and case.body.kind != "rae":
        _check_root_outside_body(case, fail)


def _check_root_outside_body(case: Case, fail) -> None:
    """The wing's root must lie on or outside the body along the root chord (the panels
    start at the body side); a body through the wing would swallow wing points."""
    try:
        body = BodyOfRevolution.from_case(case.body)
    except (ValueError, NotImplementedError):
        return   # the body's own keys are refused elsewhere
    for side, panel in (("right", case.wing.right), ("left", case.wing.left)):
        if panel is None:
            continue
        x = panel.root_x_le + np.linspace(0.0, panel.root_chord, 41)
        r = float(np.max(body.radius_at(x)))
        if panel.root_y < r * (1.0 - 1e-9):
            fail(f"wing.{side}.root_y", panel.root_y,
                 f"inside the body: its radius is up to {r:g} along the root chord (x "
                 f"{x[0]:g} to {x[-1]:g}); the root must be at the body side, root_y >= "
                 f"{r:g} (or a smaller body.radius)")


FREE_STREAM_WAYS = ("dynamic_pressure", "altitude", "velocity", "speed_index")


def free_stream_way(flow) -> str | None:
    """Which way [flow] gives the dimensional free stream (FREE_STREAM_WAYS), or None."""
    given = [k for k in FREE_STREAM_WAYS if getattr(flow, k) is not None]
    return given[0] if given else None


def is_aeroelastic(case) -> bool:
    """A structure, no prescribed motion and a free stream: the run is a coupled response."""
    return (case.structure.source != "none" and case.motion.kind == "none"
            and free_stream_way(case.flow) is not None)


def _check_free_stream(case: Case, fail) -> None:
    f, st = case.flow, case.structure
    given = [k for k in FREE_STREAM_WAYS if getattr(f, k) is not None]
    if len(given) > 1:
        fail(f"flow.{given[1]}", getattr(f, given[1]), "the free stream is given twice (flow."
             f"{given[0]} too): give one of dynamic_pressure (with speed_of_sound), altitude, "
             "velocity (with density) or speed_index")
    if f.velocity is not None and f.density is None:
        fail("flow.velocity", f.velocity, "needs flow.density")
    if f.density is not None and f.velocity is None and f.speed_index is None:
        fail("flow.density", f.density, "is read with flow.velocity (or flow.speed_index)")
    if f.speed_of_sound is not None and f.dynamic_pressure is None:
        fail("flow.speed_of_sound", f.speed_of_sound, "is read with flow.dynamic_pressure")
    if f.speed_index is not None and st.source != "section" and st.speed_index is None:
        fail("flow.speed_index", f.speed_index, "needs its reference for a modal model: a "
             "[structure.speed_index] table (semichord, frequency, mass_ratio); or give the "
             "free stream by dynamic_pressure and speed_of_sound, altitude, or velocity and "
             "density")
    if f.speed_index is not None and st.source != "section" and f.density is None:
        fail("flow.speed_index", f.speed_index, "of a modal model needs flow.density (U = V_I "
             "b omega_alpha sqrt(mu))")
    if st.speed_index is not None and st.source == "section":
        fail("structure.speed_index", "(table)", "a typical section's speed index refers to "
             "[structure.section] itself; remove the table")
    if is_aeroelastic(case) and f.dynamic_pressure is not None and f.speed_of_sound is None:
        fail("flow.dynamic_pressure", f.dynamic_pressure, "an aeroelastic run needs "
             "flow.speed_of_sound with it (U = M a, rho = 2 q / U^2)")
    if st.source == "section" and case.grid.span != "2d":
        fail("structure.source", st.source, "a typical section needs grid.span = '2d'")
    if st.source != "section" and case.grid.span == "2d" and is_aeroelastic(case):
        fail("structure.source", st.source, "the 2-D grid (grid.span = '2d') takes a typical "
             "section (structure.source = 'section')")
    if case.grid.span == "half" and st.source != "none" and st.symmetry != "symmetric":
        fail("structure.symmetry", st.symmetry, "a half-span grid carries symmetric modes only; "
             "use grid.span = 'full' for antisymmetric or asymmetric modes")
    n = 2 if st.source == "section" else st.modes_kept
    for key in ("initial_q", "initial_q_dot", "damping_ratios"):
        v = getattr(st, key)
        if v and len(v) != n:
            fail(f"structure.{key}", v, f"needs one value per mode ({n})")


def parse_case(text: str, path: str | Path = "<string>") -> Case:
    """Parse and validate TOML text; ``path`` names it in messages."""
    path = str(path)

    def fail(key, value, allowed):
        raise CaseError(f"{path}: {key} = {_fmt(value)}: {allowed}")

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML: {exc}") from None
    case = _build(Case, data, "", fail)
    case = dataclasses.replace(case, path=path)
    if case.wing is None:
        if case.body is None:
            raise CaseError(f"{path}: no [wing] and no [body]: a case needs a [wing], a [body] "
                            "or both")
        case = dataclasses.replace(case, wing=_stand_in_wing(case.body), body_alone=True)
    _check_case(case, fail)
    return case


def load_case(path: str | Path) -> Case:
    """Read a TOML case file into a frozen :class:`Case` (raises :class:`CaseError`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(f"{p}: cannot read the case file ({exc.strerror})") from None
    return parse_case(text, p)


# ---------------------------------------------------------------- docs
def case_format_markdown() -> str:
    """The reference of every key, written to ``docs/case-format.md``."""
    out = ["# Case file format", "",
           "Generated from `aerowarp/case.py` by `python scripts/make_case_doc.py`;",
           "a test keeps this file and the code in step.", "",
           "A case is a TOML file of the sections below; unknown sections and keys are errors.",
           "Units: keys of unit *length* (planform and body) are in any one unit of your choice;",
           "aerowarp divides them by the reference chord c (`wing.reference_chord`, default the",
           "right root chord), and the solver works in chords. Keys in *chords* are already",
           "scaled. Angles in degrees; time in tau = t U / c; the reduced frequency",
           "k = omega c / U uses the full chord. Dimensional keys (Pa or psi, m or ft) follow",
           "`flow.units`.", ""]

    def walk(cls, prefix):
        fields = [f for f in dataclasses.fields(cls) if not f.metadata.get("internal")]
        plain = [f for f in fields if "section" not in f.metadata]
        if plain:
            what = (cls.__doc__ or "").split(":", 1)[-1].strip()
            out.extend([f"## [{prefix}]", "", what[:1].upper() + what[1:], "",
                        "| key | type | unit | default | allowed | meaning |",
                        "|---|---|---|---|---|---|"])
            for f in plain:
                typ = _type_name(f)
                if f.default is not dataclasses.MISSING:
                    default = "(none)" if f.default is None else f"`{_fmt(f.default)}`"
                elif f.default_factory is not dataclasses.MISSING:
                    default = f"`{f.default_factory()}`"
                else:
                    default = "**required**"
                out.append(f"| `{f.name}` | {typ} | {f.metadata['unit']} | {default} | "
                           f"{_allowed(f.metadata, typ)} | {f.metadata['doc']} |")
            out.append("")
        for f in fields:
            if "section" in f.metadata:
                sub = f"{prefix}.{f.name}" if prefix else f.name
                if f.metadata["optional"]:
                    out.append(f"`[{sub}]` is optional: {f.metadata['doc']}")
                    out.append("")
                walk(f.metadata["section"], sub)

    walk(Case, "")
    out.extend(["## Consistency rules", "",
                "- `[wing.left]`, when given, has the same `root_chord`, `root_x_le` and `root_y` "
                "as `[wing.right]`.",
                "- `root_y` is 0 without a `[body]`.",
                "- Without `[wing]` the case is a body alone (a `[body]` is then required): "
                "lengths are scaled by the body length, which plays the chord's part in "
                "`[grid]` (`points_on_chord`, `edge_spacing` at nose and tail, `upstream`, "
                "`downstream`); the stations are uniform (`tip_spacing`) out to "
                f"{BODY_ALONE_HALF_WIDTH:g} body radii, then stretch out to `beyond_tip`.",
                "- `grid.span = 'half'` needs a symmetric wing.",
                "- The free stream is given one way at most: `flow.dynamic_pressure` (with "
                "`speed_of_sound`), `altitude`, `velocity` (with `density`) or `speed_index` "
                "(a typical section). With a `[structure]`, no `[motion]` and a free stream the "
                "run is aeroelastic (a coupled response); without a free stream it is the "
                "steady flow.",
                "- `structure.source = 'section'` needs `grid.span = '2d'`; a half-span grid "
                "takes symmetric modes only; `initial_q`, `initial_q_dot` and `damping_ratios` "
                "have one value per mode.",
                "- `section = 'flat'` has `thickness = 0`; other sections `thickness > 0`; "
                "`camber` only for `naca4`.",
                "- A `[body]` of a cylinder type has `0 < nose_length < length`; `kind = 'table'` "
                "needs `stations` and `radii` of equal length.",
                "- Prescribed `[motion]` other than `none` needs `reduced_frequency > 0`.",
                "- With a prescribed `[motion]`, `time.dt` and `time.steps_per_cycle` exclude "
                "each other; `steps_per_cycle` needs a motion.",
                "- `time.scheme = 'af'` takes no `subiterations`.",
                "- With `time.first_guess = 'quadratic'` (the default) `subiterations` is 0 "
                f"(automatic) or at least {QUADRATIC_MIN_SUBITERATIONS}.", ""])
    return "\n".join(out)

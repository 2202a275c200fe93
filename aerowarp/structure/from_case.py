"""The modal model of a case's [structure] section (NumPy/SciPy; no Warp).

Units: a plate model is built in SI (metres, kg): planform lengths are scaled by
``wing.chord_length / reference_chord`` (m, or ft converted with 0.3048), moduli in
Pa (psi converted), density kg/m^3 (slug/ft^3 converted), store mass kg (slug
converted). A mode file's lengths are taken in the planform's unit, as given.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from dataclasses import dataclass

from ..units import FOOT, MASS_UNITS, PSI, SLUG, SLUG_PER_FT3, length_to_si
from .equations import StructuralEquations
from .fullspan import FullSpanPlate, full_span_modes
from .modal import ModalModel, ModalModelError
from .modal_io import AGARD445_MODE_FILE, load_modes, read_agard445_modes
from .plate import Isotropic, Orthotropic, PlateFE, PlatePanel, PointMass
from .section import TypicalSection

__all__ = ["modal_model_from_case", "typical_section_from_case", "CaseStructure",
           "structure_from_case", "PSI", "SLUG", "SLUG_PER_FT3", "FOOT"]


def model_length_per_chord(case) -> float:
    """The modal model's length unit per reference chord: a plate model is built in
    metres (its shapes normalised to a largest deflection of 1 m), a file's lengths are the
    planform's."""
    if case.structure.source == "plate":
        return length_to_si(case.wing.chord_length, case.flow.units)
    return case.reference_chord


def modal_model_from_case(case) -> ModalModel:
    """Full-span modes of ``case`` (``structure.source`` 'file' or 'plate').

    The AGARD 445.6 file shipped in ``aerowarp/data`` is read with its published
    frequencies, masses and names unless ``structure.frequencies`` are given."""
    st = case.structure
    if st.source == "none":
        raise ModalModelError(f"{case.path}: structure.source = 'none': no modes to build")
    if st.source == "section":
        raise ModalModelError(f"{case.path}: structure.source = 'section' is a typical section, "
                              "not a modal model")
    model = {"file": _from_file, "nastran": _from_nastran, "plate": _from_plate}[st.source](case)
    model = model.with_damping(np.array(st.damping_ratios) if st.damping_ratios else
                               np.full(model.n_modes, st.damping_ratio))
    if st.initial_q and len(st.initial_q) > model.n_modes:
        raise ModalModelError(f"{case.path}: structure.initial_q has {len(st.initial_q)} values "
                              f"for {model.n_modes} modes")
    return model


def _select(case, model: ModalModel) -> ModalModel:
    numbers = case.structure.mode_numbers
    if numbers:
        if max(numbers) > model.n_modes:
            raise ModalModelError(f"{case.path}: structure.mode_numbers = {numbers}: the file "
                                  f"has {model.n_modes} modes")
        return model.select([m - 1 for m in numbers])
    n = case.structure.n_modes
    if model.n_modes < n:
        raise ModalModelError(f"{case.path}: structure.n_modes = {n}, but the model has only "
                              f"{model.n_modes} modes")
    return model.select(range(n))


def _from_file(case) -> ModalModel:
    st = case.structure
    path = _near(case, st.modes_file)
    if not st.frequencies and path.resolve() == AGARD445_MODE_FILE.resolve():
        # its published facts attached
        return _on_the_wing(case, _select(case, read_agard445_modes(path)))
    kw = {}
    if st.frequencies:
        kw["frequencies"] = st.frequencies
    if st.generalized_masses:
        kw["generalized_masses"] = st.generalized_masses
    return _on_the_wing(case, _select(case, _read(case, load_modes, path, **kw)))


def _from_nastran(case) -> ModalModel:
    from .nastran import read_nastran_modes
    st = case.structure
    return _on_the_wing(case, _read(
        case, read_nastran_modes, _near(case, st.modes_file),
        mode_numbers=st.mode_numbers or None, n_modes=None if st.mode_numbers else st.n_modes,
        geometry=_near(case, st.geometry_file) if st.geometry_file else None,
        generalized_masses=st.generalized_masses or None, mass_unit=st.mass_unit,
        length_unit="the planform's unit", subcase=st.subcase or None))


def _near(case, name: str) -> Path:
    """A file named in the case, relative to the case file."""
    path = Path(name)
    return path if path.is_absolute() else Path(case.path).resolve().parent / path


def _read(case, reader, *args, **kw) -> ModalModel:
    """``reader(*args, **kw)``, its error naming the case and the key that led there."""
    try:
        return reader(*args, **kw)
    except ModalModelError as exc:
        raise ModalModelError(f"{case.path}: structure.modes_file = "
                              f"{case.structure.modes_file!r}: {exc}") from None


def _on_the_wing(case, model: ModalModel) -> ModalModel:
    """A file's modes checked against the case's planform, a panel's mirrored to full span."""
    check_on_planform(case, model)
    if all(s == "panel" for s in model.symmetry):
        return full_span_modes(model, case.structure.symmetry)
    return model


PLANFORM_TOLERANCE = 0.05  # of the root chord: how far a structural point may lie off the wing
PLANFORM_COVERAGE = 0.10   # of the semispan: how far short of the tip the points may stop


def check_on_planform(case, model: ModalModel) -> None:
    """Refuse structural points more than 5 % of the root chord off the case's planform
    (a mode file in another unit, or for another wing); lengths in the planform's unit."""
    w = case.wing
    tol = PLANFORM_TOLERANCE * w.right.root_chord
    worst, where = 0.0, None
    for (x, y) in model.points:
        panel = w.right if y >= 0 else w.left_panel
        s = abs(y) - panel.root_y
        sc = min(max(s, 0.0), panel.semispan)
        x_le, c = panel.x_le(sc), panel.chord(sc)
        off = max(x_le - x, x - (x_le + c), -s, s - panel.semispan, 0.0)
        if off > worst:
            worst, where = off, (x, y)
    if worst > tol:
        raise ModalModelError(
            f"{case.path}: structure.modes_file = {case.structure.modes_file!r}: structural point "
            f"({where[0]:g}, {where[1]:g}) lies {worst:g} off the planform (allowed "
            f"{tol:g}, 5 % of the root chord); the file's lengths must be in the planform's unit "
            "and its points on this wing")
    # the points must also span the panel: beyond them the spline extrapolates the shapes
    y = np.asarray(model.points)[:, 1]
    for side, panel, sign in (("right", w.right, 1.0), ("left", w.left_panel, -1.0)):
        on = sign * y > panel.root_y      # points out on this panel (the root is shared)
        if not on.any():
            continue                       # one panel's modes (mirrored to full span later)
        reach = float(np.max(sign * y[on])) - panel.root_y
        if reach < (1.0 - PLANFORM_COVERAGE) * panel.semispan:
            raise ModalModelError(
                f"{case.path}: structure.modes_file = {case.structure.modes_file!r}: its points "
                f"reach {reach:g} of the {side} panel's semispan {panel.semispan:g} (at least "
                f"{100 * (1 - PLANFORM_COVERAGE):.0f} % wanted: beyond them the mode shapes "
                "would be extrapolated); the file must be for this wing")


def _scales(case):
    us = case.flow.units == "us"
    length = case.wing.chord_length / case.reference_chord * (FOOT if us else 1.0)
    return length, (PSI if us else 1.0), (SLUG_PER_FT3 if us else 1.0), (SLUG if us else 1.0)


def _material(p, modulus):
    if p.material == "isotropic":
        return Isotropic(E=p.youngs_modulus * modulus, nu=p.poisson_ratio)
    return Orthotropic(E1=p.youngs_modulus * modulus, E2=p.transverse_modulus * modulus,
                       G12=p.shear_modulus * modulus, nu12=p.poisson_ratio,
                       angle_deg=p.fibre_angle_deg)


@dataclass(frozen=True)
class _SectionThickness:
    """t(x, y) (m) of a solid wing: the panel's section thickness times the local chord,
    at least ``floor`` chords; physical coordinates in, ``length`` m per planform unit."""
    panel: object
    length: float
    floor: float

    def __call__(self, x, y):
        from ..geometry.sections import make_section
        w = self.panel
        s = np.clip(np.abs(np.asarray(y, float)) / self.length - w.root_y, 0.0, w.semispan)
        c = w.chord(s)
        xi = np.clip((np.asarray(x, float) / self.length - w.x_le(s)) / c, 0.0, 1.0)
        t = np.maximum(2.0 * make_section(w).half_thickness(xi), self.floor)
        return t * c * self.length


def _panel(case, w, side, length, modulus, density, mass) -> PlatePanel:
    p = case.structure.plate
    sign = 1.0 if side == "right" else -1.0
    if p.thickness_from_section:
        thickness = _SectionThickness(w, length, p.min_thickness_ratio)
    elif p.thickness > 0.0:
        thickness = p.thickness * length
    else:  # a fraction of the local chord: linear from root to tip
        thickness = (p.thickness_ratio * w.root_chord * length,
                     p.thickness_ratio * w.tip_chord * length)
    stores = ()
    if p.store_mass > 0.0 and np.sign(p.store_y) == sign:
        dist = abs(p.store_y) - w.root_y
        x_le = w.x_le(min(max(dist, 0.0), w.semispan))
        chord = w.chord(min(max(dist, 0.0), w.semispan))
        if not (0.0 <= dist <= w.semispan and x_le <= p.store_x <= x_le + chord):
            raise ModalModelError(
                f"{case.path}: structure.plate.store_x, store_y = {p.store_x:g}, {p.store_y:g}: "
                f"outside the {side} panel (at that station it runs x = {x_le:g} to "
                f"{x_le + chord:g}; |y| from {w.root_y:g} to {w.root_y + w.semispan:g})")
        stores = (PointMass(x=p.store_x * length, y=p.store_y * length, mass=p.store_mass * mass),)
    material = _material(p, modulus)
    if side == "left":
        material = material.mirrored()
    return PlatePanel(root_chord=w.root_chord * length, tip_chord=w.tip_chord * length,
                      semispan=w.semispan * length, sweep_le_deg=w.sweep_le_deg,
                      thickness=thickness, material=material, density=p.density * density,
                      root_x_le=w.root_x_le * length, root_y=w.root_y * length,
                      point_masses=stores, side=side)


def _from_plate(case) -> ModalModel:
    st, p = case.structure, case.structure.plate
    length, modulus, density, mass = _scales(case)
    right = _panel(case, case.wing.right, "right", length, modulus, density, mass)
    if st.symmetry == "asymmetric":
        left = _panel(case, case.wing.left_panel, "left", length, modulus, density, mass)
        model = FullSpanPlate(right, left, n_chord=p.n_chord, n_span=p.n_span).modes(st.n_modes)
        return model
    if p.store_mass > 0.0 and p.store_y < 0.0:
        raise ModalModelError(f"{case.path}: structure.plate.store_y = {p.store_y:g} puts the store "
                              "on the left panel; symmetric/antisymmetric modes are built from the "
                              "right panel: use symmetry = 'asymmetric'")
    fe = PlateFE(right, p.n_chord, p.n_span)
    model = fe.modal_model(st.n_modes, source=f"{case.path}: BFS plate {p.n_chord}x{p.n_span}")
    return full_span_modes(model, st.symmetry)



def typical_section_from_case(case) -> TypicalSection:
    st, sec = case.structure, case.structure.section
    zeta = tuple(st.damping_ratios) if st.damping_ratios else (st.damping_ratio,) * 2
    return TypicalSection(sec.mass_ratio, sec.elastic_axis, sec.static_unbalance,
                          sec.radius_of_gyration_squared, sec.frequency_plunge,
                          sec.frequency_pitch, zeta)


@dataclass(frozen=True, eq=False)
class CaseStructure:
    """The structure of an aeroelastic case: its equations in tau and what gives its shapes.

    ``model``: a ModalModel or a TypicalSection; ``length_per_chord``: the model's length
    unit per reference chord (modal models); ``q_scale``: the unit of each q in the case
    file's initial values per the equations' unit (a section's pitch in degrees)."""
    equations: StructuralEquations
    model: object
    length_per_chord: float = 1.0
    q_scale: tuple = ()


def structure_from_case(case, free_stream) -> CaseStructure:
    """The case's structural equations at ``free_stream`` (an aerowarp.flow.FreeStream)."""
    st = case.structure
    chord = length_to_si(case.wing.chord_length, case.flow.units)  # the reference chord, m
    if st.source == "section":
        sec = typical_section_from_case(case)
        eq = StructuralEquations.from_section(sec, free_stream.velocity, chord)
        return CaseStructure(eq, sec, 1.0, (1.0, np.pi / 180.0))
    model = modal_model_from_case(case)
    length_per_chord = model_length_per_chord(case)
    if st.source == "plate":       # built in SI: metres, kg
        metres_per_unit, kg = 1.0, 1.0
    else:                          # a file: lengths in the planform's unit
        metres_per_unit = chord / case.reference_chord
        unit = st.mass_unit or model.mass_unit
        if unit not in MASS_UNITS:
            raise ModalModelError(
                f"{case.path}: structure.modes_file = {st.modes_file!r}: its generalized masses "
                f"are in {model.mass_unit!r}, which aerowarp cannot convert; set "
                f"structure.mass_unit to one of {', '.join(repr(u) for u in MASS_UNITS)} (the "
                "masses are then in that unit times the file's length unit squared)")
        kg = MASS_UNITS[unit]
    if not np.isfinite(free_stream.density):
        raise ModalModelError(f"{case.path}: a modal model needs the free-stream density")
    eq = StructuralEquations.from_modal(model, free_stream.velocity, free_stream.density, chord,
                                        mass_scale=kg * metres_per_unit ** 2)
    return CaseStructure(eq, model, length_per_chord, (1.0,) * model.n_modes)

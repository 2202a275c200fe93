"""The example scripts (examples/) on their coarse settings, each against the independent
number it prints beside its own: the vortex lattice, Theodorsen's function, beam
theory, Theodorsen's flutter point (the k method, Hodges & Pierce problem 5.5)."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name, *argv):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.__doc__ and "python examples/" in module.__doc__ and "cost" in module.__doc__
    return module.main(["--coarse", *argv])


def test_every_example_is_run_here():
    tested = {"steady_wing", "forced_pitch", "plate_modes", "section_flutter_point",
              "flutter_boundary"}
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


def test_steady_wing():
    r = run("steady_wing")
    # coarse 16 x 10 half-span grid: within 5 % of the converged vortex lattice (the
    # finer default grid: 1.6 %)
    assert r["lift_slope"] == pytest.approx(r["vlm"], rel=0.05)
    assert r["transonic_converged"]
    assert r["cp_min"] < r["sonic_cp"]          # a supersonic pocket: M 0.875, 6 % arc


def test_forced_pitch():
    r = run("forced_pitch")
    for k, (cl, ref) in r.items():
        assert abs(cl) == pytest.approx(abs(ref), rel=0.03), k
        assert abs(math.degrees(np.angle(cl / ref))) < 1.5, k


def test_plate_modes():
    r = run("plate_modes")
    for f, lo, hi in zip(r["bending"], r["narrow"], r["wide"]):
        assert lo < f < hi                      # between the narrow beam and the wide plate
    assert len(r["hz"]) == 5 and np.all(np.diff(r["hz"]) > 0)


def test_section_flutter_point():
    r = run("section_flutter_point")
    assert r["speed"] == pytest.approx(r["theodorsen"][0], rel=0.02)
    assert r["omega"] == pytest.approx(r["theodorsen"][1], rel=0.02)


def test_flutter_boundary():
    r = run("flutter_boundary", "--jobs", "2")
    assert r[0.1][0] == pytest.approx(2.1839, rel=0.02)          # Theodorsen at M 0.1
    assert r[0.5][0] < r[0.1][0]                                 # compressibility lowers it

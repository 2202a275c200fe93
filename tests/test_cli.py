"""The ``aerowarp`` command: grid report and figure, info, clear errors."""
from pathlib import Path

import pytest

from aerowarp.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_grid_command_writes_png_and_report(tmp_path, capsys):
    out = tmp_path / "grid.png"
    assert main(["grid", str(ROOT / "cases" / "rectangular_wing_ar5.toml"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "grid 82 x 50 x 40 = 164,000 points" in text
    assert "largest stretching ratio" in text and "points on the wing" in text
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_info_lists_cpu(capsys):
    assert main(["info"]) == 0
    text = capsys.readouterr().out
    assert "warp" in text and "cpu" in text and "kernel cache" in text


def test_info_counts_the_compiled_kernel_modules(device, capsys):
    """Once every fixed kernel module is loaded on a device (compiled or taken from the
    cache), `aerowarp info` finds each one's binary in Warp's cache for that device."""
    import importlib

    import warp as wp

    from aerowarp.cli import KERNEL_MODULES, kernels_compiled
    for name in KERNEL_MODULES:
        wp.load_module(importlib.import_module(f"aerowarp.kernels.{name}"), device=device)
    assert kernels_compiled(device) == (len(KERNEL_MODULES), len(KERNEL_MODULES))
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert f"{device}: {len(KERNEL_MODULES)} of {len(KERNEL_MODULES)} kernel modules" in out


def test_bad_case_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[flow]\nmach = 2.5\n[wing.right]\ntip_chord = 1.0\nsemispan = 2.0\n")
    assert main(["grid", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("aerowarp: error: ") and "flow.mach = 2.5" in err[-1]


def test_bad_device_is_refused(capsys):
    assert main(["info", "--device", "tpu"]) == 2
    assert "allowed are 'auto', 'cpu'" in capsys.readouterr().err


RUN_CASE = """
[case]
name = "tiny"
[flow]
mach = 0.5
alpha_deg = 1.0
coefficients = "linear"
[wing.right]
tip_chord = 1.0
semispan = 1.0
section = "flat"
thickness = 0.0
[grid]
span = "2d"
points_on_chord = 16
edge_spacing = 0.04
plane_spacing = 0.04
max_stretch = 1.3
upstream = 5
downstream = 5
vertical = 5
[time]
dt = 0.4
steady_steps = 300
subiterations = 2
first_guess = "old level"   # two sub-iterations: stable from the old level only
[motion]
kind = "plunge"
amplitude = 0.01
reduced_frequency = 1.0
cycles = 1
"""


def test_run_command_writes_every_result(tmp_path, capsys):
    import json
    case = tmp_path / "tiny.toml"
    case.write_text(RUN_CASE)
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("case", "mach", "grid_shape", "device", "steady", "forced", "wall_seconds"):
        assert key in summary
    assert summary["steady"]["CL"] > 0.0 and summary["forced"]["kind"] == "plunge"
    for name in ("surface.npz", "surface.csv", "sections.csv", "history.csv", "convergence.csv",
                 "final_state.npz", "cp_stations.png", "cp_harmonic.png", "convergence.png",
                 "response.png"):
        assert (out / name).stat().st_size > 0, name
    # no temporary files are left behind
    assert not list(out.glob(".*tmp*"))
    assert "forced plunge k = 1" in capsys.readouterr().out


def test_non_finite_run_stops_with_message_and_keeps_last_good_state(tmp_path, monkeypatch):
    import numpy as np

    from aerowarp.case import parse_case
    from aerowarp.run import RunError, run_case
    from aerowarp.solver import FlowSolver

    out = tmp_path / "out"
    out.mkdir()
    (out / "earlier.txt").write_text("kept")
    original = FlowSolver.iterate_block
    count = {"n": 0}

    def failing(self, n):
        original(self, n)
        count["n"] += n
        if count["n"] >= 60:  # the flow blows up between two checks, and again after each
            self.phi.assign(np.full(self.shape, np.nan))  # put-back of the adaptive march

    monkeypatch.setattr(FlowSolver, "iterate_block", failing)
    with pytest.raises(RunError) as info:
        run_case(parse_case(RUN_CASE, "tiny.toml"), out, progress=False)
    msg = str(info.value)
    # the march reads max |R| every 10 iterations (progress every 50): NaN at 60, 70, 80, 90,
    # 100 (theta_max 160 cut to 40, 10, 2.5, 0.625, 0.3, the lowest-residual state put back
    # each time), at 110 with nothing left to cut: the error
    assert "non-finite" in msg and "iteration 110" in msg and "last_good_state.npz" in msg
    state = np.load(out / "last_good_state.npz")
    assert str(state["where"]) == "iteration 50" and np.all(np.isfinite(state["phi"]))
    assert (out / "earlier.txt").read_text() == "kept"


BODY_ALONE = """
[case]
name = "ellipsoid"
[flow]
mach = 0.5
alpha_deg = 2.0
coefficients = "linear"
[body]
kind = "ellipsoid"
length = 1.0
radius = 0.08
[grid]
span = "half"
points_on_chord = 16
edge_spacing = 0.03
tip_spacing = 0.02
plane_spacing = 0.02
upstream = 1.5
downstream = 1.5
vertical = 1.5
beyond_tip = 1.5
max_stretch = 1.3
[time]
steady_steps = 400
steady_tolerance = 1e-6
"""


def test_run_command_on_a_body_alone_writes_body_results(tmp_path, capsys):
    """A closed body at incidence: slender-body theory gives N(x) = 2 alpha S(x) forward
    of every station (so none is left at the tail), here on a coarse grid."""
    import csv
    import json
    import math
    case = tmp_path / "ellipsoid.toml"
    case.write_text(BODY_ALONE)
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steady"]["CL"] is None and summary["body"]["points"]["inside"] > 0
    rows = list(csv.DictReader((out / "body_surface.csv").open()))
    for r in rows:
        if 0.1 < float(r["x"]) < 0.9:
            sbt = 2 * math.radians(2.0) * math.pi * float(r["radius"]) ** 2
            assert abs(float(r["normal_force_forward_of_x"]) / sbt - 1.0) < 0.1, r
    assert (out / "body_cp.png").stat().st_size > 10_000
    assert not (out / "cp_stations.png").exists()             # no wing
    assert "CN on the largest section" in capsys.readouterr().out


SECTION = (ROOT / "cases" / "validation" / "section_hodges_pierce.toml").read_text()


def test_flutter_command_sweeps_the_case_s_own_free_stream(tmp_path, capsys):
    """`aerowarp flutter` on the shipped section (coarsened, short records): the sweep
    variable defaults to the case's speed index; the files come out and the printed
    flutter point lies inside the bracket."""
    import json
    text = SECTION.replace("points_on_chord = 32", "points_on_chord = 16").replace(
        "edge_spacing = 0.015625", "edge_spacing = 0.03125").replace(
        "plane_spacing = 0.015625", "plane_spacing = 0.03125") + "\n[time]\nsteps = 300\n"
    case = tmp_path / "section.toml"
    case.write_text(text)
    out = tmp_path / "fl"
    assert main(["flutter", str(case), "--values", "0.42,0.56", "--jobs", "1", "--refine", "1",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "flutter at speed_index" in printed
    doc = json.loads((out / "flutter.json").read_text())
    assert doc["variable"] == "speed_index" and len(doc["points"]) == 3
    fsi = doc["flutter"][0]["value"]
    assert 0.42 < fsi < 0.56
    assert (out / "vg.png").read_bytes()[:4] == b"\x89PNG"
    assert len((out / "flutter.csv").read_text().splitlines()) == 4


def test_flutter_command_without_a_free_stream_names_the_option(tmp_path):
    case = tmp_path / "plain.toml"
    case.write_text(SECTION.replace("speed_index = 0.4472136\n", ""))
    with pytest.raises(SystemExit, match="--variable"):
        main(["flutter", str(case), "--values", "0.4,0.5", "--jobs", "1"])

"""Faults (issue 14, item 5): what a run leaves when it is killed, stopped, refused or
diverges. The table of docs/reliability.md is these tests."""
import os
import signal
import time

import numpy as np

from aerowarp.cli import main

from test_interrupt import _case_file, _cli, stop_by_signal, wait_for_checkpoint


def test_sigkill_leaves_whole_files_and_a_checkpoint_that_restarts(tmp_path):
    """SIGKILL between two checkpoints (every 20 steps): every file the run had finished
    opens whole, history.csv at the checkpoint's step or one checkpoint before it, and
    `--restart` finishes the run with the uninterrupted run's history."""
    case = _case_file(tmp_path)
    whole = _cli("run", str(case), "--out", str(tmp_path / "whole"), "--quiet")
    assert whole.wait(timeout=300) == 0, whole.stderr.read()
    p = _cli("run", str(case), "--out", str(tmp_path / "cut"), "--quiet")
    ck = tmp_path / "cut" / "checkpoint.npz"
    wait_for_checkpoint(ck, p, rows=40)
    time.sleep(0.3)                        # somewhere between two checkpoints
    p.send_signal(signal.SIGKILL)
    assert p.wait(timeout=60) == -signal.SIGKILL
    out = tmp_path / "cut"
    # a write under way when killed leaves only its temporary (.NAME.tmp-PID), never a
    # half-written file under a result's name; the restart removes it
    temporaries = [f for f in os.listdir(out) if ".tmp-" in f]
    assert all(f.startswith(".") for f in temporaries)
    with np.load(ck) as d:
        done = d["history_q"].shape[0] - 1
        assert np.all(np.isfinite(d["history_q"]))
    assert done % 20 == 0 and 40 <= done < 600
    rows = (out / "history.csv").read_text().splitlines()
    # the readable history is written right after each checkpoint: it stands at the
    # checkpoint's step, or at the one before when the kill fell between the two writes
    assert len(rows) - 2 in (done, done - 20), (len(rows) - 2, done)
    for name in ("summary.json", "final_state.npz", "surface.npz"):   # the steady stage's
        assert (out / name).stat().st_size > 0
    with np.load(out / "final_state.npz") as d:
        assert np.all(np.isfinite(d["phi"]))
    r = _cli("run", "--restart", str(out), "--quiet")
    assert r.wait(timeout=300) == 0, r.stderr.read()
    assert (out / "history.csv").read_text() == (tmp_path / "whole" / "history.csv").read_text()
    assert not [f for f in os.listdir(out) if ".tmp-" in f]


def test_sigterm_writes_a_checkpoint_and_exits(tmp_path):
    """SIGTERM (what a batch system sends): the checkpoint of the step it stopped at,
    not only the last periodic one, and exit status 2 (tests/test_interrupt.py)."""
    stop_by_signal(_case_file(tmp_path), tmp_path / "run", signal.SIGTERM)


def test_an_unwritable_output_folder_is_refused_before_the_run(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    case = _case_file(tmp_path)
    t0 = time.time()
    assert main(["run", str(case), "--out", str(blocker / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "output folder" in err[0] and "cannot be written" in err[0]
    assert str(case) in err[0] and "--out" in err[0]
    assert time.time() - t0 < 5.0            # before any flow work


def test_a_full_disk_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    import shutil
    from collections import namedtuple
    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: usage(10**9, 10**9 - 1000, 1000))
    case = _case_file(tmp_path)
    assert main(["run", str(case), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "MB free" in err[0] and "writes about" in err[0]
    assert not (tmp_path / "out" / "summary.json").exists()      # nothing was run


def test_a_diverging_response_stops_with_its_message(tmp_path, capsys):
    """Far above flutter (the section at twice its flutter speed) the march stops where the
    surface slope leaves small-perturbation theory, long before its 600 steps, saying so;
    the history up to there is written."""
    import re
    text = _case_file(tmp_path).read_text()
    text = re.sub(r"^speed_index = .*$", "speed_index = 1.0", text, flags=re.M)
    case = tmp_path / "fast.toml"
    case.write_text(text)
    assert main(["run", str(case), "--out", str(tmp_path / "fast"), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "the response diverged" in err and "the march stopped there" in err
    rows = (tmp_path / "fast" / "history.csv").read_text().splitlines()
    assert 2 < len(rows) - 1 < 600

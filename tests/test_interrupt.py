"""An aeroelastic run stopped by SIGINT writes a checkpoint and exits with a message;
`aerowarp run --restart DIR` then finishes it with the same history as an
uninterrupted run."""
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


ROOT = Path(__file__).resolve().parents[1]


def _case_file(tmp_path):
    """The shipped Hodges & Pierce section (below flutter), coarsened: 16 points, 600
    steps, a checkpoint every 20."""
    text = (ROOT / "cases" / "validation" / "section_hodges_pierce.toml").read_text()
    for key, value in (("points_on_chord", "16"), ("edge_spacing", "0.03125"),
                       ("plane_spacing", "0.03125")):
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, flags=re.M)
    text += "\n[time]\nsteps = 600\n[output]\nfigures = false\ncheckpoint_every = 20\n"
    path = tmp_path / "section.toml"
    path.write_text(text)
    return path


def _cli(*args, **kw):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "aerowarp.cli", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def wait_for_checkpoint(path, process, rows=0, timeout=120):
    """Wait until the run's checkpoint exists and holds more than ``rows`` steps."""
    t0 = time.time()
    while time.time() - t0 < timeout and process.poll() is None:
        if path.exists():
            try:
                with np.load(path) as d:
                    if d["history_q"].shape[0] - 1 > rows:
                        return
            except (OSError, ValueError, KeyError):   # being replaced: try again
                pass
        time.sleep(0.05)
    raise AssertionError("no checkpoint appeared")


def stop_by_signal(case, out, sig):
    """Start `aerowarp run`, send ``sig`` once it has checkpointed; the run must exit with
    status 2, saying which signal and how to restart, its checkpoint written at the step
    it stopped with history.csv to the same step. Returns the steps done."""
    p = _cli("run", str(case), "--out", str(out), "--quiet")
    ck = out / "checkpoint.npz"
    wait_for_checkpoint(ck, p)
    p.send_signal(sig)
    assert p.wait(timeout=120) == 2
    err = p.stderr.read()
    assert f"stopped by {sig.name}" in err and "--restart" in err, err
    with np.load(ck) as d:
        done = d["history_q"].shape[0] - 1
    assert 0 < done < 600
    # the readable history survives too, up to the checkpoint
    assert len((out / "history.csv").read_text().splitlines()) == done + 2
    return done


def test_sigint_checkpoints_and_restart_finishes_the_same_run(tmp_path):
    case = _case_file(tmp_path)
    whole = _cli("run", str(case), "--out", str(tmp_path / "whole"), "--quiet")
    assert whole.wait(timeout=300) == 0, whole.stderr.read()
    stop_by_signal(case, tmp_path / "cut", signal.SIGINT)
    r = _cli("run", "--restart", str(tmp_path / "cut"), "--quiet")
    assert r.wait(timeout=300) == 0, r.stderr.read()
    assert (tmp_path / "cut" / "history.csv").read_text() == \
        (tmp_path / "whole" / "history.csv").read_text()

"""A batch of coupled responses marched together (aerowarp.flutter.response_points,
aerowarp.aeroelastic.march_together) against the same responses run alone
(response_point): the members are independent (their own flow solvers, streams and
structures), so each must come out as it does alone: bit for bit on the CPU (where the
lockstep only interleaves the work) and to round-off on a GPU (streams side by side).

The batch mixes what a flutter search mixes: two speeds, the symmetric and the
antisymmetric modes, and another Mach number.
"""
import numpy as np
import pytest

from aerowarp.flutter import response_point, response_points, steady_state, sweep_case
from aerowarp.problems import plate_wing


def _members():
    sym = plate_wing("full", "symmetric", steps=24)
    anti = plate_wing("full", "antisymmetric", steps=24)
    faster = sweep_case(sym, "velocity", 170.0, mach=0.6)
    return [(sym, 150.0), (sym, 190.0), (anti, 170.0), (faster, 170.0)]


@pytest.mark.parametrize("member_lines", ["as alone", "shipped"])
def test_batch_members_equal_their_runs_alone(device, member_lines, monkeypatch):
    """``as alone``: the members solve their lines as a lone solver does (on a GPU
    partitioned sweeps where few lines), the same arithmetic: every history and the
    identified damping to round-off. ``shipped``: the members solve Thomas lines
    (flutter.BATCH_PARTITION_AXES) while a lone GPU solver partitions them: the same
    linear systems by two exact methods, so the histories agree to round-off; the
    damping ratio, a fit of 24 steps that amplifies round-off (1.7e-8 relative between
    the two methods on an H100), is compared where the arithmetic is the same."""
    import aerowarp.flutter as F
    if member_lines == "as alone":
        monkeypatch.setattr(F, "BATCH_PARTITION_AXES", None)
    members = _members()
    cases = [c for c, _ in members]
    values = [v for _, v in members]
    steady = {}
    for c in cases:
        key = c.flow.mach
        if key not in steady:
            facts, arrays = steady_state(c, device)
            assert facts["converged"]
            steady[key] = arrays
    steadies = [steady[c.flow.mach] for c in cases]
    alone = [response_point(c, "velocity", v, s, device)
             for c, v, s in zip(cases, values, steadies)]
    together = response_points(cases, "velocity", values, steadies, device, together=True)
    assert [p["batch"] for p in together] == [4] * 4
    # the members differ from each other (else equality would say nothing)
    q = [np.asarray(p["history"]["q"]) for p in alone]
    assert np.abs(q[0] - q[1]).max() > 1e-3 * np.abs(q[0]).max()
    assert np.abs(q[0] - q[2]).max() > 1e-3 * np.abs(q[0]).max()
    assert np.abs(q[2] - q[3]).max() > 1e-3 * np.abs(q[2]).max()
    for a, b in zip(alone, together):
        assert a["steps"] == b["steps"] == 24
        for key in ("q", "force", "CL", "CM", "subiterations"):
            x, y = np.asarray(a["history"][key]), np.asarray(b["history"][key])
            if device == "cpu":
                np.testing.assert_array_equal(y, x, err_msg=key)
            else:
                np.testing.assert_allclose(y, x, rtol=1e-10, atol=1e-12 * np.abs(x).max(),
                                           err_msg=key)
        assert (a["damping_ratio"] is None) == (b["damping_ratio"] is None)
        same_arithmetic = device == "cpu" or member_lines == "as alone"
        if a["damping_ratio"] is not None and same_arithmetic:
            assert b["damping_ratio"] == pytest.approx(a["damping_ratio"], rel=1e-9, abs=1e-12)

"""MuJoCo runs segslip's gait: over 10 strides from the fixed point's apex, at a small
segment mass ratio and stiff contact, MuJoCo's apex height and speed stay within 1 % of
segslip's fixed point and its stance time within 2 % (issue 27), for the straight and the
linear-knee legs.

Independent route: MuJoCo is another simulator (its own multibody dynamics, contact
solver and integrator), not written here; the only thing it shares with segslip is the
design exported to it, whose parameters tests/export/test_mjcf.py checks against the
closed forms of docs/model.md.

The designs are self-stable gaits (|eigenvalue| 0.49 and 0.34 at speed 2.4, height
1.05): a gait that is not would carry MuJoCo's first-stride difference away from the
fixed point by its eigenvalue each stride, whatever the simulator. damping_ratio 0: the
passive gait's damper does not act (docs/model.md "Dampers"); in MuJoCo it would.
"""

from __future__ import annotations

import pytest
from _page import check_row

import segslip
from segslip.export import simulate_mujoco
from segslip.model import Ground, build_leg

pytest.importorskip("mujoco")

ROBOT = segslip.Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0)
#: the stiff contact and light segments of docs/validation.md's agreement rows (each run ~10 s)
STIFF = Ground(stiffness_ratio=1e6)
LIGHT = 1e-5
#: issue 27's tolerances (the page's rows M1, M2 quote the tighter bounds measured)
APEX_TOLERANCE, STANCE_TOLERANCE = 0.01, 0.02


def _run(kind):
    leg = build_leg({"leg": kind, "stiffness": ROBOT.relative_stiffness, "damping_ratio": 0.0})
    gait = segslip.fixed_point(leg, speed=2.4, height=1.05, ground=STIFF)
    assert gait.ok and gait.stable, gait.reason
    return gait, simulate_mujoco(leg, ROBOT, gait, STIFF, segment_mass_ratio=LIGHT, strides=10)


def _check_ten_strides(kind):
    """Run ``kind`` and assert issue 27's tolerances; the worst relative differences."""
    gait, run = _run(kind)
    assert run.status == "ok", run.reason
    assert len(run.strides) == 10
    # segslip's numbers, labelled and in SI, straight from its fixed point
    assert run.segslip["apex_height_m"] == pytest.approx(1.05 * ROBOT.leg_length, rel=1e-12)
    assert run.segslip["stance_time_s"] == pytest.approx(gait.stride.stance_time * ROBOT.time_scale, rel=1e-12)
    for row in run.strides:
        assert row["apex_height_m"] == pytest.approx(run.segslip["apex_height_m"], rel=APEX_TOLERANCE)
        assert row["apex_speed_mps"] == pytest.approx(run.segslip["apex_speed_mps"], rel=APEX_TOLERANCE)
        assert row["stance_time_s"] == pytest.approx(run.segslip["stance_time_s"], rel=STANCE_TOLERANCE)
    # the differences the run reports are these rows' own (MuJoCo's minus segslip's)
    worst = max((row["apex_height_m"] / run.segslip["apex_height_m"] - 1 for row in run.strides), key=abs)
    assert run.difference["apex_height_m"] == pytest.approx(worst, rel=1e-12)
    return [abs(run.difference[key]) for key in ("apex_height_m", "apex_speed_mps", "stance_time_s")]


def test_mujoco_runs_the_straight_legs_gait():
    check_row("M1", *_check_ten_strides("straight"))


def test_mujoco_runs_the_linear_knee_legs_gait():
    check_row("M2", *_check_ten_strides("linear-knee"))

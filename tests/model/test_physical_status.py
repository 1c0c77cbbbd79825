"""A completed stride is "ok" only when what it reports is physically valid (issue 22,
items 8 and 9): losses above the gait's energy are ``losses_exceed_energy`` and an
overflow is ``non_finite``, in the API, the batch calls and the sweep store alike; the
settings whose extremes overflowed are bounded.

Independent routes: the energy balance E = v^2/2 + h against the reported losses (an
identity of the model, computed here), the rigid-ground law of the ground loss
(proportional to ratio^-3/2 once the ground's time constant is far below the stance
time), and hand-built core output vectors for the overflow.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest

import segslip
from segslip._core import stance as st
from segslip.model import Status, options, physical_codes
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters, result_from_core
from segslip.sweep import SweepSpec, run_sweep

SOFT = segslip.Ground(stiffness_ratio=0.05)  # the case: ground loss 5.10 against E = 2.33
GAIT = {"speed": 1.6, "height": 1.05}
ENERGY = 0.5 * 1.6**2 + 1.05


def _exceeds(leg_loss, ground_loss) -> bool:
    return leg_loss + ground_loss > ENERGY


def test_soft_ground_stride_is_not_ok():
    result = segslip.stride(segslip.LinearKneeLeg(), 1.05, 1.6, 27.0, SOFT)
    assert _exceeds(result.leg_loss, result.ground_loss)
    assert result.status == "losses_exceed_energy" and not result.ok and result.losses_exceed_energy
    assert result.reason.startswith(Status.LOSSES_EXCEED_ENERGY.message)


def test_soft_ground_gait_has_the_status_on_every_surface():
    leg = segslip.LinearKneeLeg()
    gait = segslip.fixed_point(leg, ground=SOFT, **GAIT)
    assert _exceeds(gait.stride.leg_loss, gait.stride.ground_loss)
    assert gait.status == "losses_exceed_energy" and not gait.ok
    code = Status.LOSSES_EXCEED_ENERGY.code
    p = core_parameters(leg, SOFT, DEFAULT_TOLERANCES, sensitivity=True)
    assert segslip.fixed_point_batch(p[None, :], np.array([1.6]), np.array([1.05]))["status"].tolist() == [code]
    grid = segslip.fixed_point_grid(leg, ground=SOFT, **GAIT)
    assert int(grid.status) == code
    rows = segslip.strides(leg, touchdown_angle=27.0, ground=SOFT, **GAIT)
    assert int(rows.status) == code


def test_default_gait_stays_ok():
    gait = segslip.fixed_point(segslip.LinearKneeLeg(), **GAIT)
    assert gait.ok and not _exceeds(gait.stride.leg_loss, gait.stride.ground_loss)


def test_sweep_store_keeps_the_invalid_cell_out_of_the_index():
    spec = SweepSpec.create("linear-knee", fixed=GAIT, axes={"ground_stiffness_ratio": [0.05, 100.0]})
    data = run_sweep(spec, None, workers=1, progress=False).dataset
    assert data.status.values.tolist() == [Status.LOSSES_EXCEED_ENERGY.code, Status.OK.code]
    assert math.isnan(float(data.performance_index[0])) and math.isnan(float(data.cost_of_locomotion[0]))
    assert math.isfinite(float(data.performance_index[1]))


def _completed_out(slot: int, value: float) -> np.ndarray:
    """A core output of the default stride with one slot overwritten."""
    leg = segslip.StraightLeg(20.0)
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES)
    out = np.empty(st.N_OUT)
    st.stride_kernel(p, 1.05, 1.6, math.radians(27.0), out, np.empty((0, st.N_TRAJ_COLS)), 0)
    assert out[st.O_STATUS] == st.OK
    out[slot] = value
    return out


@pytest.mark.parametrize("slot", [st.O_GROUND_DAMPING_LOSS, st.O_GROUND_STORED, st.O_LEG_LOSS, st.O_APEX_HEIGHT])
@pytest.mark.parametrize("value", [math.inf, math.nan])
def test_an_overflow_is_a_named_status(slot, value):
    out = _completed_out(slot, value)
    inputs = {"height": 1.05, "speed": 1.6, "touchdown_angle_deg": 27.0}
    result = result_from_core(out, segslip.StraightLeg(20.0), segslip.Ground(), inputs, {})
    assert result.status == "non_finite" and result.cost_of_locomotion is None and result.ground_loss is None
    codes = physical_codes([st.OK], [out[st.O_LEG_LOSS]], [out[st.O_GROUND_DAMPING_LOSS] + out[st.O_GROUND_STORED]],
                           [ENERGY], [out[st.O_APEX_HEIGHT]])
    assert codes.tolist() == [Status.NON_FINITE.code]


@pytest.mark.parametrize("name, value", [("ground_stiffness_ratio", 1e200), ("ground_stiffness_ratio", 1e21),
                                         ("stiffness", 1e-320), ("stiffness", 1e13)])
def test_uncomputable_settings_are_refused_by_name(name, value):
    setting = options.SETTINGS[name]
    with pytest.raises(ValueError, match=rf"^{name} must be in {re.escape(setting.range_text)}, got"):
        options.check(name, value)


def test_stiffest_ground_accepted_is_rigid_to_double_precision():
    leg = segslip.StraightLeg(20.0)
    top = options.GROUND_STIFFNESS_RATIO_MAX
    stiff, stiffer = (segslip.stride(leg, 1.05, 1.6, 27.0, segslip.Ground(stiffness_ratio=r)) for r in (1e16, top))
    assert stiffer.ok
    # rigid-ground law: loss ~ ratio^-3/2 (deflection F/rg, damper 2 zeta sqrt(rg)); between 1e16 and the
    # bound the law's next term is ~ratio^-1/2 ~ 1e-8 relative, so 1e-7 checks the law and not noise
    assert stiffer.ground_loss * top**1.5 == pytest.approx(stiff.ground_loss * 1e16**1.5, rel=1e-7)
    # e* is then the leg's alone to double precision: the ground loss is below eps (2.2e-16) of the leg's
    assert stiffer.ground_loss < 1e-16 * stiffer.leg_loss


@pytest.mark.parametrize("argv, flag", [(["stride", "--ground-stiffness-ratio", "1e200"], "--ground-stiffness-ratio"),
                                        (["fixedpoint", "--ground-stiffness-ratio", "1e200"],
                                         "--ground-stiffness-ratio"),
                                        (["stride", "--stiffness", "1e-320"], "--stiffness")])
def test_cli_refuses_in_one_line(argv, flag):
    run = subprocess.run([sys.executable, "-m", "segslip.cli", *argv], capture_output=True, text=True)
    assert run.returncode == 2, run.stderr
    assert run.stderr.count("\n") == 1 and flag in run.stderr and "Traceback" not in run.stderr
    assert "ground stiffness_ratio" not in run.stderr or flag == "--ground-stiffness-ratio"




"""docs/model.md's statements a reimplementer relies on, evaluated against the code.

Independent route: each test writes out the formula or rule as the page states it (and
checks that the page still states it), computes it by hand, and compares with what the
package does. Where the page's formula is the code's own arithmetic (apex, scan range,
clamp) the comparison is to a few ulps; elsewhere the tolerance is given where used.
"""

import math
from pathlib import Path

import numpy as np
import pytest

import segslip
from segslip._core import events, fixedpoint, legforce, stance
from segslip.model import options

PAGE = (Path(__file__).resolve().parents[2] / "docs" / "model.md").read_text()
ULPS = 1e-14  # the page's formula and the code's, the same operations in another order


def _says(*texts: str) -> None:
    flat = " ".join(PAGE.split())
    missing = [text for text in texts if " ".join(text.split()) not in flat]
    assert not missing, f"docs/model.md no longer states: {missing}"


def test_the_damper_does_not_act_on_the_passive_gait():
    _says("**The damper does not act on the passive gait.**", "no damper term enters the stance equations")
    light = segslip.stride(segslip.LinearKneeLeg(damping_ratio=0.0), 1.05, 1.6, 25.0)
    # zeta = 0.3: a heavy damper whose loss still stays below the gait's energy (at zeta = 1
    # it exceeds it, and the stride is losses_exceed_energy rather than ok)
    heavy = segslip.stride(segslip.LinearKneeLeg(damping_ratio=0.3), 1.05, 1.6, 25.0)
    assert light.ok and heavy.ok
    # the same motion: the loss integral is under error control, so the steps differ and the
    # apex agrees to the hip's tolerance (rtol 1e-11 / 10); a damper acting on the motion at
    # zeta = 0.3 would move the apex by about a percent
    for name in ("apex_height", "apex_speed", "stance_time"):
        assert getattr(light, name) == pytest.approx(getattr(heavy, name), rel=1e-11)
    assert light.leg_loss == 0.0 < heavy.leg_loss


@pytest.mark.parametrize("kind", ["linear-knee", "rotational-knee"])
def test_r_in_the_damping_and_ground_rules_is_the_touchdown_stiffness(kind):
    _says(r"\(r\) is the leg's *touchdown stiffness* \(r_{td} = -dF/dl\,|_{l=1}\)")
    zeta, ratio, zeta_g = 0.1, 100.0, 0.5
    leg = segslip.build_leg({"leg": kind, "stiffness": 20.0, "normalization": "knee", "damping_ratio": zeta})
    l1, l2 = leg.segment_lengths
    phi0 = math.radians(leg.knee_angle)
    if kind == "linear-knee":
        p1, p2 = leg.attachment
        a, c = p1 * l1, p2 * l2
        lk0 = math.sqrt(a * a + c * c - 2.0 * a * c * math.cos(phi0))
        rate = p1 * p2 / lk0  # dlk/dl at l = 1
        r_td = 20.0 * rate**2
    else:
        rate = 1.0 / (l1 * l2 * math.sin(phi0))  # dphi/dl at l = 1
        r_td = 20.0 * rate**2
    # the page's formulas against the packed leg: rounding of a few operations
    assert leg.touchdown_stiffness == pytest.approx(r_td, rel=1e-12)
    assert leg.damper_coefficient == pytest.approx(2.0 * zeta * math.sqrt(r_td) / rate**2, rel=1e-12)
    p = leg.packed(segslip.Ground(stiffness_ratio=ratio, damping_ratio=zeta_g))
    rg = ratio * r_td
    assert p[legforce.P_GROUND_STIFFNESS] == pytest.approx(rg, rel=1e-12)
    assert p[legforce.P_GROUND_DAMPER] == pytest.approx(2.0 * zeta_g * math.sqrt(rg), rel=1e-12)
    if kind == "linear-knee":  # the page's example of the wrong reading
        wrong = 2.0 * zeta * math.sqrt(20.0) / rate**2
        _says(rf"\(r_{{td}} = {r_td:.4f}\)", f"the wrong damper is {wrong / leg.damper_coefficient:.3f} times")


def test_a_stride_runs_apex_to_apex():
    _says(r"h' = Y_{lo} + \tfrac12 \dot Y_{lo}^2, \qquad v' = \dot X_{lo}",
          r"\text{stride length} = x_f + X_{lo} + \dot X_{lo}\, t_r")
    height, speed, angle = 1.05, 1.6, 25.0
    result = segslip.stride(segslip.LinearKneeLeg(), height, speed, angle)
    fall = math.sqrt(2.0 * (height - math.cos(math.radians(angle))))
    foot = speed * fall + math.sin(math.radians(angle))
    lo = result.liftoff  # x in the apex's frame: x_f + X_lo
    assert result.apex_height == pytest.approx(lo["y"] + 0.5 * lo["yd"] ** 2, rel=ULPS)
    assert result.apex_speed == lo["xd"]
    assert result.rise_time == lo["yd"]
    assert result.stride_time == pytest.approx(fall + result.stance_time + lo["yd"], rel=ULPS)
    assert result.stride_length == pytest.approx(lo["x"] + lo["xd"] * lo["yd"], rel=ULPS)
    assert result.touchdown["x"] + math.sin(math.radians(angle)) == pytest.approx(foot, rel=ULPS)
    assert result.mean_speed == pytest.approx(result.stride_length / result.stride_time, rel=ULPS)


def test_which_status_wins():
    _says("**Which status wins**", "an exact tie goes to the first of that order (liftoff, hip, fold, overextension)",
          "a liftoff with both is `liftoff_descending`")
    # the documented tie order is the core's event order (the lower index keeps a tie)
    assert events.EV_LIFTOFF < events.EV_HIP_GROUND < events.EV_FOLD < events.EV_OVEREXTEND
    for event, status in ((events.EV_LIFTOFF, stance.OK), (events.EV_HIP_GROUND, stance.HIP_HITS_GROUND),
                          (events.EV_FOLD, stance.LEG_FOLDED), (events.EV_OVEREXTEND, stance.LEG_OVEREXTENDED)):
        assert events.terminal_status.py_func(event) == status
    leg = segslip.StraightLeg(20.0)
    assert segslip.stride(leg, 0.8, 1.6, 30.0).status == "no_touchdown"  # apex below cos 30 deg
    vertical = segslip.stride(leg, 1.2, 0.0, 0.0)
    assert vertical.status == "bounces_backward" and vertical.liftoff["xd"] == 0.0 < vertical.liftoff["yd"]


def test_the_rotational_force_law_past_the_fold():
    _says(r"\phi_c = \arccos(1 - 10^{-15})", r"F(l) = c\,(\phi_0 - \phi_c)\,\frac{l}{l_1 l_2 \sin\phi_c}")
    leg = segslip.RotationalKneeLeg(20.0, 2.0, 110.0)
    l1, l2 = leg.segment_lengths
    c, phi0 = leg.spring_constant, math.radians(110.0)
    cos_c = 1.0 - 1e-15
    phi_c = math.acos(cos_c)
    sin_c = math.sqrt((1.0 - cos_c) * (1.0 + cos_c))
    for l in (abs(l1 - l2) * 0.99, abs(l1 - l2) * 0.5):
        assert leg.force(l) == pytest.approx(c * (phi0 - phi_c) * l / (l1 * l2 * sin_c), rel=ULPS)
    assert round(phi_c, 9) == 4.5e-8 and round(1.0 / sin_c / 1e7, 1) == 2.2  # the page's "about" values
    _says(r"about \(2.2\cdot 10^{7}\,c\,\phi_0\,l/(l_1 l_2)\)")


@pytest.mark.parametrize("height", [0.9, 1.0, 1.05, 1.5])
def test_the_touchdown_angle_scan_range(height):
    _says(r"\theta_{td} \in \big[\max(10^{-7},\ \arccos h + 10^{-9}),\ \ \pi/2 - 10^{-7}\big]")
    lower = max(1e-7, math.acos(height) + 1e-9) if height < 1.0 else 1e-7
    assert fixedpoint.angle_range.py_func(height) == (lower, math.pi / 2 - 1e-7)


def test_the_attachment_range_is_the_options():
    for name in ("p1", "p2"):
        assert options.SETTINGS[name].range_text == "[0.001, 1]"
    _says(r"\(p_1, p_2 \in [0.001, 1]\)")
    assert r"(0, 1]" not in PAGE


def test_the_actuated_gait_balances_its_energy():
    """ActuatedStride: apex energy change = positive - negative actuator work - the four
    losses (the page's balance), for every actuator the page's table lists; to 1e-9 of
    the losses, the actuated integrator's rtol 1e-10 over a stride."""
    _says(r"\[ \Delta E = W^+ - W^- - (E_{leg} + E_{g,damper} + \tfrac12 r_g l_g^2 + V(l)\big|_{liftoff}) , \]",
          "| `hip_torque` (default) |", "| `leg_thrust` | gain: \\(g = 1 + u\\) |", "| `rest_length` |")
    leg = segslip.StraightLeg(20.0)
    for actuator, magnitude in (("hip_torque", 0.0), ("hip_torque", 0.1), ("leg_thrust", 0.1),
                                ("rest_length", 0.02)):
        result = segslip.cost.actuated_stride(leg, 1.05, 1.6, 27.0, magnitude, actuator=actuator)
        assert result.ok
        assert (result.positive_work == 0.0) == (magnitude == 0.0)
        net = result.positive_work - result.negative_work
        assert result.actuator_work == net
        assert result.energy_change == pytest.approx(net - result.total_loss, abs=1e-9 * result.total_loss)
    assert np.isfinite(result.stride_length)

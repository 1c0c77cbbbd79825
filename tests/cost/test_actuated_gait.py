"""The actuated gait (issue 25; docs/model.md "Actuated gait"): the lossy runner, its
damper and the ground acting on the motion, made periodic by an actuator."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp  # the peaks' reference scan

import segslip
from segslip import cost

LEGS = [segslip.StraightLeg(20.0, damping_ratio=0.1),
        segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1),
        segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1)]
ACTUATORS = ("hip_torque", "leg_thrust", "rest_length")


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_no_damping_and_a_stiffening_ground_tend_to_the_passive_gait(actuator):
    """Limit: without a leg damper the only losses are the ground's, which vanish as it
    stiffens: the actuator's magnitude and work and the shift of the touchdown angle from
    the passive gait's all fall toward 0, by about 30 (rg^-1.5) per decade of rg."""
    rows = []
    for ratio in (1e2, 1e3, 1e4):
        gait = segslip.actuated_gait(segslip.StraightLeg(20.0, damping_ratio=0.0), actuator=actuator,
                                     ground=segslip.Ground(ratio, 0.5))
        assert gait.ok, gait.reason
        rows.append((abs(gait.magnitude), gait.positive_work,
                     abs(gait.touchdown_angle_deg - gait.passive_touchdown_angle_deg)))
    for stiffer, softer in zip(rows[1:], rows):
        for small, big in zip(stiffer, softer):
            assert small < big / 8.0  # a decade of rg cuts each by ~10-30 (measured 10-31)
    assert rows[-1][1] < 3e-6 and rows[-1][2] < 2e-3


def test_hip_torque_work_is_torque_times_sweep():
    """Identity of a constant torque: its work is tau* times the leg angle swept, positive
    when the torque turns the leg the way it sweeps, negative otherwise."""
    leg = segslip.LinearKneeLeg(20.0, damping_ratio=0.1)
    for torque in (0.2, -0.05):
        stride = cost.actuated_stride(leg, 1.05, 1.6, 30.0, torque, actuator="hip_torque")
        assert stride.ok, stride.reason
        net = stride.positive_work - stride.negative_work
        # the sweep is read at liftoff (to ~1e-12); the work integrated at rtol 1e-10
        assert net == pytest.approx(torque * math.radians(stride.leg_sweep_deg), rel=1e-8)
        assert (stride.negative_work == 0.0) == (torque > 0.0)
        assert stride.peak_actuator == pytest.approx(abs(torque), rel=1e-15)  # constant: its own value


def test_full_regeneration_pays_exactly_the_losses():
    """Identity of the definitions: with eta = 1, actuated_cost_regen is the net work per
    distance, which a periodic gait's energy balance makes the losses per distance."""
    leg = segslip.LinearKneeLeg(20.0, damping_ratio=0.1)
    full = segslip.actuated_gait(leg, regeneration_efficiency=1.0)
    none = segslip.actuated_gait(leg)
    assert full.ok and none.ok
    assert full.actuated_cost_regen == pytest.approx(full.total_loss / full.stride_length, rel=1e-9)
    assert none.actuated_cost_regen == none.actuated_cost  # eta = 0: nothing recovered
    assert full.options["regeneration_efficiency"] == 1.0 and none.options["regeneration_efficiency"] == 0.0


@pytest.mark.parametrize("actuator", ACTUATORS)
def test_compiled_newton_equals_scipy_root(actuator):
    """Independent route: scipy's hybrid Powell root (``periodic_actuated_gait``) on the
    same strides finds the same touchdown angle and magnitude."""
    leg = LEGS[1]
    gait = segslip.actuated_gait(leg, actuator=actuator)
    angle, magnitude, stride, miss = cost.periodic_actuated_gait(
        leg, 1.6, 1.05, None, (gait.passive_touchdown_angle_deg, gait.magnitude * 0.9), actuator=actuator)
    assert miss < 1e-9
    # both solve the same smooth 2x2 system to an apex miss < 1e-9: the unknowns agree to ~1e-8
    assert angle == pytest.approx(gait.touchdown_angle_deg, abs=1e-6)
    assert magnitude == pytest.approx(gait.magnitude, rel=1e-6)


@pytest.mark.parametrize("actuator", ("leg_thrust", "rest_length"))
def test_peaks_against_a_fine_scan(actuator):
    """Independent route: the largest force and power over 200,001 points of a scipy
    DOP853 solution (rtol 1e-13) of the same right-hand side."""
    from segslip._core import actuated as ac
    from segslip.cost._actuated import ACTUATORS as TABLE
    from segslip.cost._actuated import _drive

    leg, ground = segslip.StraightLeg(20.0, damping_ratio=0.1), segslip.Ground(stiffness_ratio=100.0)
    magnitude = {"leg_thrust": 0.1, "rest_length": 0.02}[actuator]
    p, a = leg.packed(ground), _drive(TABLE[actuator], magnitude, 0.1)
    angle = math.radians(26.0)
    z = np.zeros(ac.N_STATE)
    z[:4] = (-math.sin(angle), math.cos(angle), 1.6, -math.sqrt(2.0 * (1.05 - math.cos(angle))))
    buffer, best = np.empty(ac.N_STATE), [0.0, 0.0]
    for phase in (0.0, 1.0):
        z[ac.S_CLOCK] = 0.0

        def rhs(t, state):
            ac.actuated_rhs(state, p, a, phase, buffer)
            return buffer.copy()

        def turn(t, state):
            return state[0] * state[2] + state[1] * state[3]

        def liftoff(t, state):
            return ac.liftoff_value(state, p, a, phase)

        turn.terminal, turn.direction, liftoff.terminal, liftoff.direction = True, 1, True, -1
        solution = solve_ivp(rhs, (0.0, 5.0), z, method="DOP853", rtol=1e-13, atol=1e-14,
                             events=[liftoff] + ([turn] if phase == 0.0 else []), dense_output=True)
        end = min(times[0] for times in solution.t_events if len(times))
        states = solution.sol(np.linspace(0.0, end, 200_001))
        for state in states.T:
            output, power, _ = ac.peaks_at(state, p, a, phase)
            best = [max(best[0], abs(output)), max(best[1], power)]
        z = solution.sol(end).copy()
    stride = cost.actuated_stride(leg, 1.05, 1.6, 26.0, magnitude, ground, actuator=actuator)
    # 16 Hermite samples a step: measured within 4e-5 of the scan
    assert stride.peak_actuator == pytest.approx(best[0], rel=1e-4)
    assert stride.peak_actuator_power == pytest.approx(best[1], rel=1e-4)


def test_si_companions_are_the_unit_definitions():
    """docs/model.md "Units": energy m g l0, torque m g l0, power m g sqrt(g l0)."""
    robot = segslip.Robot(20.0, 0.5, 7848.0)
    gait = segslip.actuated_gait(segslip.LinearKneeLeg(robot.relative_stiffness), robot=robot)
    m, g, l0 = 20.0, 9.81, 0.5
    # one multiplication each: rounding
    assert gait.si["magnitude_nm"] == pytest.approx(gait.magnitude * m * g * l0, rel=1e-12)
    assert gait.si["positive_work_j"] == pytest.approx(gait.positive_work * m * g * l0, rel=1e-12)
    assert gait.si["peak_actuator_power_w"] == pytest.approx(gait.peak_actuator_power * m * g * math.sqrt(g * l0),
                                                             rel=1e-12)
    assert gait.options["robot"]["mass_kg"] == 20.0


# ------------------------------------------------------------------ bad input
def test_an_unknown_actuator_is_refused_by_name():
    with pytest.raises(ValueError, match="actuator must be one of 'hip_torque', 'leg_thrust', 'rest_length'"):
        segslip.actuated_gait(segslip.StraightLeg(20.0), actuator="knee_motor")


@pytest.mark.parametrize("eta", [-0.1, 1.5, float("nan")])
def test_regeneration_efficiency_outside_its_range_is_refused(eta):
    with pytest.raises(ValueError, match="regeneration_efficiency"):
        segslip.actuated_gait(segslip.StraightLeg(20.0), regeneration_efficiency=eta)


@pytest.mark.parametrize("actuator,bound", [("hip_torque", "[-1, 1] m g l0"), ("leg_thrust", "[0, 5]")])
def test_a_gait_no_magnitude_can_hold_is_a_named_status(actuator, bound):
    """Route: a leg damped at twice critical loses about 7.9 m g l0 a stride on the
    passive motion, more than its whole energy (2.33); a hip torque of at most m g l0
    over a sweep of ~1 rad, or a thrust of at most 5 times the spring force, cannot
    return that."""
    gait = segslip.actuated_gait(segslip.StraightLeg(20.0, damping_ratio=2.0), actuator=actuator)
    assert gait.status == "no_actuated_gait" and not gait.ok
    assert bound in gait.reason and gait.actuated_cost is None and gait.magnitude is None


def test_the_command_prints_the_gait_and_refuses_bad_input():
    from typer.testing import CliRunner

    from segslip.cli import app

    runner = CliRunner()
    result = runner.invoke(app, ["actuated", "--leg", "straight", "--actuator", "leg_thrust", "--json"])
    assert result.exit_code == 0, result.output
    import json

    data = json.loads(result.stdout)
    api = segslip.actuated_gait(segslip.StraightLeg(20.0, damping_ratio=0.1), actuator="leg_thrust")
    assert data["actuated_cost"] == pytest.approx(api.actuated_cost, rel=1e-12)  # the same call
    for args, message in ((["--actuator", "knee"], "--actuator must be one of"),
                          (["--regeneration-efficiency", "2"], "regeneration_efficiency must be in [0, 1]"),
                          (["--thrust-time", "0"], "--thrust-time"),
                          (["--ground-damping-ratio", "0"], "--ground-damping-ratio")):
        bad = runner.invoke(app, ["actuated", *args])
        assert bad.exit_code == 2 and message in bad.stderr and "Traceback" not in bad.output


def test_two_actuators_pay_for_their_own_losses():
    """Same physics, two actuators (energy conservation): a hip torque and a series
    actuator drive different gaits with different losses, and each delivers exactly the
    net work its own losses take; so their net works differ by their losses' difference,
    and with the losses equal (vanishing damping and a stiff ground) both tend to the
    same passive gait's losses."""
    leg = segslip.LinearKneeLeg(20.0, damping_ratio=0.1)
    torque = segslip.actuated_gait(leg, actuator="hip_torque")
    series = segslip.actuated_gait(leg, actuator="rest_length")
    net = {g.actuator: g.positive_work - g.negative_work for g in (torque, series)}
    # each balance holds to ~1e-10 of losses of ~0.35 (row A1 of docs/validation.md)
    assert net["hip_torque"] - net["rest_length"] == pytest.approx(torque.total_loss - series.total_loss, abs=1e-9)
    ground = segslip.Ground(stiffness_ratio=1e4, damping_ratio=0.5)
    light = [segslip.actuated_gait(segslip.LinearKneeLeg(20.0, damping_ratio=1e-3), actuator=name, ground=ground)
             for name in ("hip_torque", "rest_length")]
    works = [g.positive_work - g.negative_work for g in light]
    # both replace the same O(zeta) loss of the passive gait, to first order: measured
    # 0.3 % apart at zeta = 1e-3
    assert works[0] == pytest.approx(works[1], rel=0.02)


def test_peak_knee_speed_from_the_law_of_cosines():
    """Independent route: the knee angle of the two-segment leg from the law of cosines,
    cos phi = (l1^2 + l2^2 - l^2) / (2 l1 l2), differentiated in time along a scipy DOP853
    solution (rtol 1e-13) of the hip-torque stance, its largest |phi_dot| over 200,001
    points; and 0 on a straight leg."""
    from segslip._core import actuated as ac
    from segslip.cost._actuated import ACTUATORS as TABLE
    from segslip.cost._actuated import _drive

    leg, ground = segslip.LinearKneeLeg(20.0, 1.2, 110.0, damping_ratio=0.1), segslip.Ground()
    l1, l2 = leg.segment_lengths
    p, a = leg.packed(ground), _drive(TABLE["hip_torque"], 0.3, 0.1)
    angle = math.radians(30.0)
    z = np.zeros(ac.N_STATE)
    z[:4] = (-math.sin(angle), math.cos(angle), 1.6, -math.sqrt(2.0 * (1.05 - math.cos(angle))))
    buffer = np.empty(ac.N_STATE)

    def rhs(t, state):
        ac.actuated_rhs(state, p, a, 0.0, buffer)
        return buffer.copy()

    def liftoff(t, state):
        return ac.liftoff_value(state, p, a, 0.0)

    liftoff.terminal, liftoff.direction = True, -1
    solution = solve_ivp(rhs, (0.0, 5.0), z, method="DOP853", rtol=1e-13, atol=1e-14, events=liftoff,
                         dense_output=True)
    times = np.linspace(0.0, solution.t_events[0][0], 200_001)
    states = solution.sol(times)
    length = np.hypot(states[0], states[1]) + states[4]
    phi = np.arccos((l1 * l1 + l2 * l2 - length**2) / (2.0 * l1 * l2))
    expected = np.max(np.abs(np.gradient(phi, times)))
    stride = cost.actuated_stride(leg, 1.05, 1.6, 30.0, 0.3, ground, actuator="hip_torque")
    # the scan's second-order differences on a 200,001-point grid: ~1e-7 relative
    assert stride.peak_knee_speed == pytest.approx(expected, rel=1e-4)
    straight = cost.actuated_stride(segslip.StraightLeg(20.0), 1.05, 1.6, 30.0, 0.3, actuator="hip_torque")
    assert straight.peak_knee_speed == 0.0

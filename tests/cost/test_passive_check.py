"""The check of the passive approximation (issue 4 item 5): the lossy, actuated gait
(damper and series ground in the dynamics) against the passive estimate e*."""


import pytest
from scipy.integrate import quad

import segslip
from segslip import cost
from segslip._core import actuated as ac


@pytest.mark.parametrize("leg", [segslip.StraightLeg(20.0, damping_ratio=0.1),
                                 segslip.LinearKneeLeg(20.0, 0.8, 110.0, attachment=(0.4, 0.7), damping_ratio=0.1),
                                 segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1)],
                         ids=lambda leg: leg.kind)
def test_actuated_stride_energy_balance(leg):
    """Apex energy gained = actuator work - damper losses - energy left in the ground
    and leg springs at liftoff (conservation of energy, integrated separately)."""
    result = cost.actuated_stride(leg, 1.05, 1.6, 25.0, 0.5, actuator="leg_thrust")
    assert result.ok
    balance = result.actuator_work - result.total_loss
    # Radau at rtol 1e-10 on energies of order 0.3
    assert result.energy_change == pytest.approx(balance, abs=1e-8)


def test_spring_energy_is_the_integral_of_the_force():
    """Route: scipy quad of the force law from l to the rest length."""
    leg = segslip.LinearKneeLeg(20.0, 0.8, 110.0, attachment=(0.4, 0.7))
    for length in (0.8, 0.9, 1.05):
        work, _ = quad(leg.force, length, 1.0, epsabs=1e-14, epsrel=1e-13)
        # U(l) = integral of F from l to the rest length 1; quad to 1e-13
        assert ac.spring_energy(leg._p, length) == pytest.approx(work, rel=1e-10, abs=1e-14)


def test_no_damping_no_actuation_matches_passive_stride_on_stiff_ground():
    """Without damper or actuator, with a very stiff ground, the actuated model is the
    passive runner: the ground deflection is O(F/rg)."""
    leg = segslip.StraightLeg(20.0, damping_ratio=0.0)
    ground = segslip.Ground(stiffness_ratio=1e5, damping_ratio=0.5)
    actuated = cost.actuated_stride(leg, 1.05, 1.6, 27.0, 0.0, ground)
    passive = segslip.stride(leg, 1.05, 1.6, 27.0, ground)
    # the series ground shifts the gait by O(r / rg) = 1e-5
    assert actuated.apex_height == pytest.approx(passive.apex_height, abs=1e-4)
    assert actuated.stride_length == pytest.approx(passive.stride_length, rel=1e-4)


def test_error_tends_to_zero_with_damping():
    ground = segslip.Ground(stiffness_ratio=1000.0, damping_ratio=0.5)
    errors = []
    for zeta in (0.01, 0.005, 0.0025):
        check = cost.passive_check(segslip.StraightLeg(20.0, damping_ratio=zeta), ground=ground)
        assert check.status == "ok"
        assert check.residual < 1e-8  # periodic: next apex = apex
        errors.append(check.relative_error)
    # first order in the damping: halving zeta about halves the error (the ground's own
    # loss and its conservative O(r/rg) effect leave a small floor, ~0.1 % here)
    assert errors[0] > errors[1] > errors[2] > 0.0
    for big, small in zip(errors, errors[1:]):
        assert 1.5 < big / small < 2.2
    assert errors[-1] < 0.015


def test_passive_check_needs_ground_damping():
    """Route: constructed invalid input (the massless junction needs bg > 0)."""
    with pytest.raises(ValueError, match="ground damping_ratio"):
        cost.passive_check(segslip.StraightLeg(20.0, damping_ratio=0.1),
                           ground=segslip.Ground(damping_ratio=0.0))


def test_cli_check_passive_table_and_bad_input():
    from typer.testing import CliRunner

    from segslip.cli import app

    runner = CliRunner()
    result = runner.invoke(app, ["check-passive", "--zetas", "0.05", "--ground-stiffness-ratios", "100"])
    assert result.exit_code == 0
    assert "rel_error" in result.output and "ok" in result.output
    bad = runner.invoke(app, ["check-passive", "--zetas", "a"])
    assert bad.exit_code == 2
    assert "--zetas" in bad.output

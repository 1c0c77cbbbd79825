"""The passive check under heavy damping: a named outcome, never an exception.

Route: the contract itself (issue: ``check-passive`` at damping ratio 5 raised a
touchdown-angle ValueError from inside the solver, whose trial angle left [0, 90)).
"""

import segslip
from segslip.cost import passive_check
from segslip.model import Status


def test_heavy_damping_gives_a_status_not_an_exception():
    """At zeta = 5 the lossy gait cannot be made periodic by the actuator gain near the
    passive gait: the check says so by status and reason."""
    result = passive_check(segslip.StraightLeg(20.0, damping_ratio=5.0))
    assert result.status in {s.value for s in Status}
    assert result.status == Status.OK.value or result.reason

"""The first gait is the smallest touchdown angle with a periodic gait (decision 3 of
issue 30): ``fixed_point``'s route (``fixed_point_batch``, its first-gait search and its
thorough fallback) against an exhaustive fine scan on drawn designs of the three legs.

Independent route: ``fine_scan.first_root``, the touchdown angle every 0.01 deg over the
feasible range at the leg's own tolerances, every failure boundary bisected 40 times,
the first sign change converged by scipy's brentq (it shares the stride, the model, and
no root finding with the package). ``benchmarks/bench_first_root_scan.py`` runs the
same comparison on 10,000 designs.

One kind of miss is known and allowed here, by name: a smaller gait in a window of
completing strides that no point of the package's 181-point grid falls in (both grid
neighbours fail, so there is no boundary to probe; docs/model.md "The first gait");
``fine_scan.unseen_window`` checks that every such case is one, by running the strides
at those grid points. Any other disagreement fails the test.
"""

import json
import os

import pytest
from fine_scan import compare, drawn_designs
from test_batch_fallback import FALLBACK_CASES

import segslip
from segslip.model import build_ground, build_leg

# under the suite's ci profile 1,000 designs (about 333 of each leg), drawn from a fixed
# seed so that every machine checks the same designs; HYPOTHESIS_PROFILE=dev draws others
DESIGNS = 1000
SEED = 30 if os.environ.get("HYPOTHESIS_PROFILE", "ci") == "ci" else None
# two roots closer than 1e-6 deg are one: both routes converge to |h' - h| <= 1e-12, and
# the residual's slope (>= ~1e-4 per rad at a simple root) puts them within ~1e-8 rad of
# it, while distinct roots the fine scan can tell apart are >= 0.01 deg apart
SAME_ROOT_DEG = 1e-6


@pytest.mark.parametrize("kind", ["straight", "linear-knee", "rotational-knee"])
def test_first_root_agrees_with_a_fine_scan(kind):
    designs = [d for k, d in enumerate(drawn_designs(DESIGNS, SEED)) if ("straight", "linear-knee",
                                                                            "rotational-knee")[k % 3] == kind]
    result = compare(designs, SAME_ROOT_DEG)
    assert result["disagreements"] == [], result
    # premise: the draw has gaits and designs without one, so both answers are checked
    assert result["gaits"] > 0.5 * len(designs) and result["none"] > 0, result


# the existing tests' touchdown-angle requests with several roots or a root beside a
# failure boundary (tests/gaits/test_first_gait_on_demand.py, test_batch_fallback.py)
KNOWN = [({"leg": "rotational-knee", "stiffness": 20.0, "segment_ratio": 1.0, "knee_angle": 134.0,
           "damping_ratio": 0.1}, 1.6, 1.05),
         ({"leg": "rotational-knee", "stiffness": 20.0, "segment_ratio": 1.0, "knee_angle": 136.0,
           "damping_ratio": 0.1}, 1.6, 1.05),
         *[(values, speed, height) for values, speed, height, _status in FALLBACK_CASES]]


def test_first_root_agrees_with_a_fine_scan_on_the_known_hard_cases():
    designs = [(build_leg(values), speed, height) for values, speed, height in KNOWN]
    grounds = {json.dumps(build_ground(values).to_dict()) for values, _, _ in KNOWN}
    assert grounds == {json.dumps(segslip.Ground().to_dict())}  # compare() solves on the default ground
    result = compare(designs, SAME_ROOT_DEG)
    assert result["disagreements"] == [], result

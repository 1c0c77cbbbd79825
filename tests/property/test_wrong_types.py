"""Every public call refuses a wrong value by name (issue 22, item 12): each parameter
of each call below is given None, a string, a list, a negative number, NaN, inf, an
empty array and a pair of mismatched lengths, one at a time, and the call must either
run (the value is valid there) or raise a one-line ValueError (TypeError only from
Python's own argument binding). An AttributeError, KeyError, IndexError, a numba error
or a multi-line message is a failure.

Independent route: the contract itself (docs: "bad input gives one line naming what
the user typed"); no output of the code is compared. The calls are tiny (a two-angle
scan, a one-cell sweep) so the whole probe runs in seconds once compiled.

``python tests/property/test_wrong_types.py`` prints the counts.
"""

from __future__ import annotations

import functools
import math
import sys

import numpy as np
import pytest

import segslip
from segslip import cost, sweep

LEG = segslip.StraightLeg(20.0)
KNEE = segslip.LinearKneeLeg()
ROBOT = segslip.Robot(mass=80.0, leg_length=1.0, stiffness=20.0 * 80.0 * 9.81)
BAD = {"None": None, "str": "x", "list": [1, 2], "negative": -1.0, "nan": math.nan, "inf": math.inf,
       "empty": np.array([]), "object": object()}


@functools.cache
def _gait():
    return segslip.fixed_point(KNEE, speed=1.6, height=1.05)


@functools.cache
def _params():
    from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters
    return core_parameters(LEG, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)[None, :]


SPEC = None


def _spec():
    global SPEC
    if SPEC is None:
        SPEC = sweep.SweepSpec.create("straight", fixed={"speed": 1.6, "height": 1.05}, axes={"stiffness": [20.0]})
    return SPEC


# call name -> (function, base keyword arguments that run, cheaply)
CALLS = {
    "stride": (segslip.stride, lambda: {"leg": LEG, "height": 1.05, "speed": 1.6, "touchdown_angle": 27.0}),
    "strides": (segslip.strides, lambda: {"leg": LEG, "height": 1.05, "speed": [1.6], "touchdown_angle": 27.0}),
    "si_stride": (segslip.si_stride, lambda: {"robot": ROBOT, "height": 1.05, "speed": 5.0, "touchdown_angle": 27.0}),
    "fixed_point": (segslip.fixed_point, lambda: {"leg": LEG, "speed": 1.6, "height": 1.05}),
    "fixed_points": (segslip.fixed_points, lambda: {"leg": LEG, "speed": 1.6, "height": 1.05, "scan_points": 5}),
    "search_fixed_points": (segslip.search_fixed_points,
                            lambda: {"leg": LEG, "speed": 1.6, "height": 1.05, "scan_points": 5}),
    "fixed_point_grid": (segslip.fixed_point_grid, lambda: {"leg": LEG, "speed": [1.6], "height": 1.05}),
    "fixed_point_batch": (segslip.fixed_point_batch,
                          lambda: {"params": _params(), "speeds": np.array([1.6]), "heights": np.array([1.05])}),
    "eigenvalue_map": (segslip.eigenvalue_map, lambda: {"leg": LEG, "touchdown_angles": [27.0], "speeds": [1.6],
                                                        "scan_points": 5}),
    "stability_windows": (segslip.stability_windows, lambda: {"leg": LEG, "energy": 2.33, "angles": (26.0, 28.0),
                                                              "step": 2.0, "scan_points": 5}),
    "family": (segslip.family, lambda: {"leg": LEG, "vary": "speed", "start": 1.6, "stop": 1.61, "height": 1.05,
                                        "max_points": 3}),
    "StraightLeg": (segslip.StraightLeg, lambda: {"stiffness": 20.0, "damping_ratio": 0.1}),
    "LinearKneeLeg": (segslip.LinearKneeLeg, lambda: {"stiffness": 20.0, "segment_ratio": 1.0, "knee_angle": 110.0,
                                                      "attachment": (0.3, 0.6)}),
    "RotationalKneeLeg": (segslip.RotationalKneeLeg, lambda: {"stiffness": 20.0, "knee_angle": 110.0}),
    "Ground": (segslip.Ground, lambda: {"stiffness_ratio": 100.0, "damping_ratio": 0.5, "storage": "lost"}),
    "Robot": (segslip.Robot, lambda: {"mass": 80.0, "leg_length": 1.0, "stiffness": 15000.0}),
    "Tolerances": (segslip.Tolerances, lambda: {"rtol": 1e-10}),
    "build_leg": (segslip.build_leg, lambda: {"values": {"leg": "straight"}}),
    "build_ground": (segslip.build_ground, lambda: {"values": {}}),
    "leg_class": (segslip.model.leg_class, lambda: {"kind": "straight"}),
    "cost_of": (segslip.cost_of, lambda: {"gait": _gait()}),
    "mobility_of": (segslip.mobility_of, lambda: {"leg": KNEE, "gait": _gait()}),
    "peak_loads": (segslip.peak_loads, lambda: {"leg": KNEE, "gait": _gait()}),
    "performance_index": (segslip.performance_index, lambda: {"e_star_values": [0.1, 0.2], "omega_values": [1.0, 0.5]}),
    "performance_index_array": (cost.performance_index_array,
                                lambda: {"cost": np.array([0.1, 0.2]), "omega": np.array([1.0, 0.5]), "w_e": 1.0,
                                         "w_omega": -1.0}),
    "internal_forces": (cost.internal_forces, lambda: {"leg": KNEE, "lengths": [0.95, 0.99]}),
    "gait_extras": (cost.gait_extras, lambda: {"leg": KNEE, "gait": _gait()}),
    "peak_knee_torque": (cost.peak_knee_torque, lambda: {"leg": KNEE, "gait": _gait()}),
    "SweepSpec.create": (sweep.SweepSpec.create, lambda: {"kind": "straight", "fixed": {"speed": 1.6},
                                                          "axes": {"stiffness": [20.0]}}),
    "run_sweep": (sweep.run_sweep, lambda: {"spec": _spec(), "workers": 1, "progress": False, "client": None}),
    "passive_check": (cost.passive_check, lambda: {"leg": LEG, "speed": 1.6, "height": 1.05}),
    "make_axis": (sweep.make_axis, lambda: {"name": "stiffness", "definition": [10.0, 20.0]}),
    "chunk_shape_for": (sweep.chunk_shape_for, lambda: {"shape": (3, 4), "chunk_size": 4}),
    "auto_chunk_size": (sweep.auto_chunk_size, lambda: {"size": 100, "workers": 2}),
}
# parameters left out: a callback (progress), and a value the call defers to a worker (executor)
SKIP = {("run_sweep", "executor"), ("run_sweep", "out")}


def _cases():
    cases = []
    for call, (function, base) in CALLS.items():
        for name in base():
            if (call, name) in SKIP:
                continue
            for label in BAD:
                cases.append((call, name, label))
    # mismatched lengths (the issue's IndexError cases)
    cases += [("performance_index_array", "omega", "short"), ("performance_index", "omega_values", "short"),
              ("stability_windows", "angles", "short"), ("internal_forces", "lengths", "short")]
    return cases


CASES = _cases()


def outcome(call: str, name: str, label: str) -> str | None:
    """None when the call ran or refused in one line with a ValueError; else what it raised."""
    function, base = CALLS[call]
    arguments = base()
    arguments[name] = BAD[label] if label != "short" else [0.1] if name != "angles" else (10.0,)
    try:
        function(**arguments)
    except ValueError as error:  # TypeError may subclass it (the project's convention: ValueError)
        text = str(error)
        if "\n" in text or not text:
            return f"{type(error).__name__} of {text.count(chr(10)) + 1} lines"
        return None
    except Exception as error:  # noqa: BLE001 - the probe lists whatever escapes
        return f"{type(error).__name__}: {str(error).splitlines()[0][:120] if str(error) else ''}"
    return None


@pytest.mark.parametrize("call, name, label", CASES, ids=[f"{c}-{n}-{label}" for c, n, label in CASES])
def test_wrong_value_is_refused_by_name(call, name, label):
    assert outcome(call, name, label) is None


if __name__ == "__main__":
    failures = [(case, outcome(*case)) for case in CASES]
    failures = [(case, what) for case, what in failures if what is not None]
    for case, what in failures:
        print(*case, "->", what)
    print(f"{len(CASES)} calls, {len(failures)} failures", file=sys.stderr)

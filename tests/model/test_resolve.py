"""``options.resolve`` checks the defaults once and each given value on every call: its
result must equal checking every setting on its own (``Setting.check``), whatever is
given and in whatever order, and a bad value must still be refused by name."""

import math
import re

import pytest

from segslip.model import options


def _checked_one_by_one(values):
    """The independent route: every setting's value (given, else its default) checked by
    ``Setting.check`` alone, in the order ``SETTINGS`` declares them."""
    out = {}
    for name, setting in options.SETTINGS.items():
        value = values.get(name, setting.default)
        out[name] = None if value is None else setting.check(value)
    return out


@pytest.mark.parametrize("values", [
    {},
    {"leg": "linear-knee", "knee_angle": 120, "segment_ratio": 1.25},
    {"segment_ratio": 0.8, "leg": "rotational-knee", "stiffness": 30.0, "ground_storage": "returned"},
    {"damper": None, "speed": 2, "height": 1.1, "require_stable": True},
])
def test_resolve_equals_checking_each_setting(values):
    resolved = options.resolve(values)
    assert resolved == _checked_one_by_one(values)
    assert list(resolved) == list(options.SETTINGS)  # the declared order, whatever the given order
    assert all(type(resolved[name]) is type(_checked_one_by_one(values)[name]) for name in resolved)


def test_resolve_does_not_share_its_result():
    first = options.resolve({"stiffness": 15.0})
    first["stiffness"] = -1.0  # a caller's edit must not leak into the next call's defaults
    assert options.resolve({})["stiffness"] == options.SETTINGS["stiffness"].default


@pytest.mark.parametrize("bad, message", [
    ({"stiffness": math.nan}, "stiffness must be finite"),
    ({"stiffness": math.inf}, "stiffness must be finite"),
    ({"stiffness": -2.0}, "stiffness must be in [0.01, 1e+12], got -2.0"),
    ({"knee_angle": 200.0}, "knee_angle must be in (0, 180)"),
    ({"stiffness": True}, "stiffness must be a real number"),
])
def test_a_bad_float_is_still_refused_by_name(bad, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        options.resolve(bad)

"""The registry of leg kinds (``segslip.model.LEGS``) and the contract a kind fulfils.

Independent routes: the settings a kind takes are read here from ``options.SETTINGS``
by their ``legs=`` (the one declaration of every setting); the core code from the packed
vector the compiled core reads; ``segmented`` from whether a leg has segment lengths;
and a deliberately incomplete class must be refused with every gap named.
"""

from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

import numpy as np
import pytest

from segslip._core import legforce as core
from segslip.model import LEGS, build_leg, contract_gaps, leg_class, options, register_leg
from segslip.model import legs as legs_module


@pytest.mark.parametrize("kind", options.LEG_KINDS)
def test_every_kind_on_the_command_line_is_a_complete_registered_leg(kind):
    cls = LEGS[kind]
    assert cls.kind == kind and leg_class(kind) is cls
    assert contract_gaps(cls) == []
    declared = tuple(s.name for s in options.SETTINGS.values() if s.group == "leg" and s.name != "leg"
                     and kind in s.legs)
    assert cls.settings == declared
    leg = build_leg({"leg": kind})
    assert type(leg) is cls
    assert leg.packed()[core.P_KIND] == cls.code
    assert cls.segmented == (leg.segment_lengths is not None)
    assert (cls.knee_spring is None) == (not cls.segmented)


def test_the_registry_holds_exactly_the_command_lines_kinds_with_distinct_codes():
    assert tuple(LEGS) == options.LEG_KINDS
    assert len({cls.code for cls in LEGS.values()}) == len(LEGS)


def test_the_spring_load_is_a_torque_exactly_when_the_spring_coordinate_is_an_angle():
    """A torque spring's own coordinate is the knee angle phi (radians: phi0 at l = 1);
    a force spring's is a length (the leg l, or the knee spring's lk)."""
    for kind, cls in LEGS.items():
        leg = build_leg({"leg": kind})
        at_rest = leg.spring_coordinate(1.0)
        if cls.spring_load == "torque":
            assert at_rest == pytest.approx(np.radians(leg.knee_angle), rel=1e-12)
        else:
            assert cls.spring_load == "force" and at_rest != pytest.approx(np.radians(110.0))


@dataclass(frozen=True)
class _HalfLeg(legs_module._Leg):
    """A new kind half written: a name and one capability, nothing else."""

    stiffness: float = 20.0

    kind: ClassVar[str] = "half"
    segmented: ClassVar[bool] = True


def test_an_incomplete_kind_is_refused_naming_everything_it_lacks():
    gaps = contract_gaps(_HalfLeg)
    text = "\n".join(gaps)
    for missing in ("options.LEG_KINDS", "code", "knee_spring", "spring_load", "settings", "_p",
                    "segment_lengths"):
        assert missing in text, missing
    assert not any(gap.startswith("segmented") for gap in gaps)  # what it has is not named
    with pytest.raises(TypeError, match="_HalfLeg") as refused:
        register_leg(_HalfLeg)
    for gap in gaps:
        assert gap in str(refused.value)
    assert "half" not in LEGS


def test_a_taken_code_and_an_unknown_capability_value_are_named():
    @dataclass(frozen=True)
    class Twin(LEGS["straight"]):
        kind: ClassVar[str] = "twin"
        code: ClassVar[int] = LEGS["linear-knee"].code
        spring_load: ClassVar[str] = "pressure"

    text = "\n".join(contract_gaps(Twin))
    assert f"code {Twin.code} is taken by 'linear-knee'" in text
    assert "spring_load = 'pressure'" in text


def test_a_complete_fourth_kind_registers(monkeypatch):
    """Everything the contract lists, and nothing more, makes a kind: with its name added to
    the command line's kinds, a class declaring the capabilities and ``_p`` registers."""
    monkeypatch.setattr(legs_module, "LEG_KINDS", (*options.LEG_KINDS, "stiff-straight"))
    # as if options.SETTINGS named it in the legs= of the straight leg's settings
    straight = options.leg_settings("straight")
    declared = options.leg_settings
    monkeypatch.setattr(options, "leg_settings", lambda kind: straight if kind == "stiff-straight" else declared(kind))

    @dataclass(frozen=True)
    class StiffStraight(legs_module._Leg):
        stiffness: float = 40.0
        damping_ratio: float = 0.1
        damping: str = "reflected"
        damper: float | None = None

        kind: ClassVar[str] = "stiff-straight"
        code: ClassVar[int] = 99
        segmented: ClassVar[bool] = False
        knee_spring: ClassVar[str | None] = None
        spring_load: ClassVar[str] = "force"

        @cached_property
        def _p(self) -> np.ndarray:
            p = np.zeros(core.N_PARAMS)
            p[core.P_KIND] = self.code
            return p

    try:
        assert contract_gaps(StiffStraight) == []
        assert register_leg(StiffStraight) is StiffStraight and LEGS["stiff-straight"] is StiffStraight
        assert StiffStraight.settings == straight
        assert StiffStraight.from_settings(options.resolve({})).stiffness == 20.0  # the settings' default
    finally:
        LEGS.pop("stiff-straight", None)
    assert tuple(LEGS) == options.LEG_KINDS

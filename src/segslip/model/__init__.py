"""The model's parameter objects: legs, the ground, robot units and result statuses.

See ``docs/model.md`` for the equations each object implements. Loaded lazily (SPEC 1):
``import segslip.model`` is cheap, and numba loads only when a leg is first used, so the
command line's ``--help`` never pays for it.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submodules=["files", "legs", "options", "status", "units", "validate"],
    submod_attrs={
        "legs": ["DAMPING_RULES", "GROUND_STORAGE", "LEG_KINDS", "NORMALIZATIONS", "Ground", "Leg",
                 "LEGS", "LinearKneeLeg", "RotationalKneeLeg", "StraightLeg", "build_ground", "build_leg",
                 "contract_gaps", "leg_class", "leg_types", "register_leg"],
        "status": ["Status", "StatusRecord", "physical_codes", "physical_status"],
        "units": ["QUANTITIES", "SI_COMPANIONS", "Robot", "design_in_si", "model_values", "robot_from_settings",
                  "si_companions"],
    },
)

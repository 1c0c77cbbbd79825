"""One apex-to-apex stride (docs/model.md "Bodies and phases", "Losses"): the compiled
route and the scipy reference route, and the result record with its keys. Each name is
imported from the module that defines it."""

from ._batch import STATUS_TABLE, STRIDE_FIELDS, broadcast_inputs, check_values, status_attributes, stride_fields, strides
from ._checks import DEFAULT_TOLERANCES, TOUCHDOWN_ANGLE_RANGE, Tolerances, check_apex, check_ground, check_leg, check_tolerances
from ._checks import core_parameters, packed_for
from ._losses import cost_of_locomotion, ground_loss
from ._records import DERIVED_FIELDS, KNEE_FIELDS, OK_FIELDS, REACHED_FIELDS, STRIDE_KEYS, ApexMap, StrideResult
from ._records import public_jacobian, result_from_core
from ._reference import REFERENCE_ATOL, REFERENCE_LOSS_ATOL, REFERENCE_RTOL, stride_reference
from ._stride import BACKENDS, si_stride, stride

__all__ = sorted(name for name in dir() if not name.startswith("_") and name not in {"annotations"})

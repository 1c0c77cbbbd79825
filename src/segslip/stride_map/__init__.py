"""One apex-to-apex stride (docs/model.md "Bodies and phases", "Losses"): the compiled
route and the scipy reference route, and the result record with its keys."""

from ._batch import (
    STATUS_TABLE,
    STRIDE_FIELDS,
    broadcast_inputs,
    check_values,
    status_attributes,
    stride_fields,
    strides,
)
from ._losses import cost_of_locomotion, ground_loss
from ._records import DERIVED_FIELDS, KNEE_FIELDS, OK_FIELDS, REACHED_FIELDS
from ._reference import REFERENCE_ATOL, REFERENCE_LOSS_ATOL, REFERENCE_RTOL, stride_reference
from ._stride import (
    BACKENDS,
    ApexMap,
    DEFAULT_TOLERANCES,
    STRIDE_KEYS,
    StrideResult,
    Tolerances,
    check_apex,
    check_ground,
    check_leg,
    check_tolerances,
    core_parameters,
    packed_for,
    public_jacobian,
    result_from_core,
    si_stride,
    stride,
)

__all__ = ["DERIVED_FIELDS", "KNEE_FIELDS", "OK_FIELDS", "REACHED_FIELDS", "STATUS_TABLE", "STRIDE_FIELDS", "broadcast_inputs", "check_values", "status_attributes",
           "stride_fields", "strides", "ApexMap", "BACKENDS", "DEFAULT_TOLERANCES", "REFERENCE_ATOL", "REFERENCE_LOSS_ATOL", "REFERENCE_RTOL",
           "STRIDE_KEYS", "StrideResult", "Tolerances", "check_apex", "check_ground", "check_leg", "check_tolerances",
           "core_parameters", "cost_of_locomotion", "ground_loss", "packed_for", "public_jacobian", "result_from_core", "si_stride", "stride", "stride_reference"]

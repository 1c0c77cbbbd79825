"""What a gait costs: losses and e*, mobility (eq. 18), the performance index (eq. 19),
internal forces, and the check of the passive approximation (docs/model.md "Losses and
cost of locomotion", "Mobility and performance index")."""

from ._cost import (
    ACTUATED_ATOL,
    ACTUATED_RTOL,
    OMEGA_AT,
    OMEGA_UNITS,
    PEAK_KEYS,
    PI_FORMS,
    ActuatedStride,
    CostRecord,
    PassiveCheck,
    PerformanceIndex,
    actuated_stride,
    cost_of,
    find_fixed_point,
    gait_extras,
    internal_forces,
    knee_angle_load_table,
    mobility_of,
    passive_check,
    passive_check_table,
    peak_internal_forces,
    peak_knee_torque,
    performance_index,
    periodic_actuated_gait,
)

__all__ = ["ACTUATED_ATOL", "ACTUATED_RTOL", "OMEGA_AT", "OMEGA_UNITS", "PEAK_KEYS", "PI_FORMS", "ActuatedStride",
           "CostRecord", "PassiveCheck", "PerformanceIndex", "actuated_stride", "cost_of", "find_fixed_point",
           "gait_extras", "internal_forces", "knee_angle_load_table", "mobility_of", "passive_check",
           "passive_check_table", "peak_internal_forces", "peak_knee_torque", "performance_index",
           "periodic_actuated_gait"]

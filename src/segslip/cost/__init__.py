"""What a gait costs: losses and e*, mobility (eq. 18), the performance index (eq. 19),
internal forces, and the check of the passive approximation (docs/model.md "Losses and
cost of locomotion", "Mobility and performance index").

Modules: ``_gait`` (what is read from a gait), ``_losses`` (``CostRecord``, ``cost_of``, and
eqs. 15 and 17, ``ground_loss`` and ``cost_of_locomotion``, which a stride's record needs and
so are defined in ``segslip.stride_map``, the lowest layer that uses them),
``_mobility`` (eqs. 18-19, one implementation for one gait and for arrays), ``_forces``
(internal forces and their peaks), ``_actuated`` (the actuated gait: its actuators, one
stride, the periodic gait and what the motors pay), ``_passive`` (the check of the
passive premise, a view of the actuated gait).
"""

from ._forces import (
    LOAD_PEAKS,
    PEAK_KEYS,
    gait_extras,
    internal_forces,
    knee_angle_load_table,
    peak_internal_forces,
    peak_knee_torque,
    peak_loads,
    peak_loads_array,
)
from ._gait import find_fixed_point
from ._losses import cost_of_locomotion, ground_loss  # eqs. 17 and 15, defined in segslip.stride_map
from ._losses import CostRecord, cost_of
from ._mobility import (
    OMEGA_AT,
    OMEGA_UNITS,
    PI_FORMS,
    PerformanceIndex,
    mobility_array,
    mobility_of,
    performance_index,
    performance_index_array,
)
from ._actuated import (
    ACTUATED_ATOL,
    ACTUATED_RTOL,
    ACTUATORS,
    ActuatedGait,
    ActuatedStride,
    Actuator,
    actuated_gait,
    actuated_stride,
    periodic_actuated_gait,
    solve_actuated,
)
from ._passive import PassiveCheck, passive_check, passive_check_table

__all__ = ["ACTUATED_ATOL", "ACTUATED_RTOL", "ACTUATORS", "ActuatedGait", "Actuator", "actuated_gait", "LOAD_PEAKS", "OMEGA_AT", "OMEGA_UNITS", "PEAK_KEYS", "PI_FORMS", "ActuatedStride",
           "CostRecord", "PassiveCheck", "PerformanceIndex", "actuated_stride", "cost_of", "cost_of_locomotion", "find_fixed_point",
           "gait_extras", "ground_loss", "internal_forces", "knee_angle_load_table", "mobility_array", "mobility_of",
           "passive_check", "passive_check_table", "peak_internal_forces", "peak_knee_torque", "peak_loads",
           "peak_loads_array", "performance_index",
           "performance_index_array", "periodic_actuated_gait", "solve_actuated"]

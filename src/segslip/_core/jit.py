"""The one decorator of the compiled core.

``error_model="numpy"``: a division by zero gives inf/NaN (caught by the step-size
control and the event logic) instead of raising, which also drops a branch per division
from the hot loops. ``cache=True`` keeps the compiled code on disk between processes.
"""

from numba import njit

jit = njit(cache=True, error_model="numpy")
jit_inline = njit(cache=True, error_model="numpy", inline="always")
jit_parallel = njit(cache=True, error_model="numpy", parallel=True)

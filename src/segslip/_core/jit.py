"""The decorators of the compiled core.

``error_model="numpy"``: a division by zero gives inf/NaN (caught by the step-size
control and the event logic) instead of raising, which also drops a branch per division
from the hot loops. ``cache=True`` keeps the compiled code on disk between processes.

``jit_inline`` inlines a helper into its caller at numba's IR level (one role per
function, no call). ``jit_no_refcount`` compiles without numba's reference counting
(``_nrt=False``) for the step loops, which only touch arrays their caller allocated: with
it on, each inlined helper that binds an array costs an atomic incref/decref pair per
call, about 40 % of an apex-only stride (measured with perf; ``benchmarks/bench_stride.py``).
Such a function cannot allocate (numba refuses it at compile time).
"""

from numba import njit

jit = njit(cache=True, error_model="numpy")
jit_inline = njit(cache=True, error_model="numpy", inline="always")
jit_no_refcount = njit(cache=True, error_model="numpy", _nrt=False)
jit_parallel = njit(cache=True, error_model="numpy", parallel=True)

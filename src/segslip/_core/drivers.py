"""Many independent requests of the compiled core at once, rows in parallel or on one thread.

Each row depends only on its own inputs, so a batch's rows equal single calls bit for bit
whatever the batch size or threading. The first-gait batches are in ``firstgait``.
"""

import numpy as np
from numba import prange

from . import fixedpoint as fp
from . import stance as st
from .jit import jit, jit_parallel


@jit_parallel
def solve_batch(params, modes, a_values, b_values, lowers, uppers, n_scan, n_boundary, roots,
                summaries, first_outs):
    """``solve`` for many independent requests (maps, windows), rows in parallel."""
    for i in prange(a_values.shape[0]):
        fp.solve(params[i], fp.loose_copy(params[i]), modes[i], a_values[i], b_values[i], lowers[i], uppers[i],
                 n_scan, n_boundary, fp.MAX_ROOTS, roots[i], summaries[i], first_outs[i])


@jit_parallel
def stride_rows_parallel(params, heights, speeds, touchdown_angles, out):
    """Many strides, rows in parallel (``stance`` has the serial loop,
    ``stride_batch_serial``); ``params`` has one row (one leg for all) or one per row."""
    for i in prange(heights.shape[0]):
        traj = np.empty((0, st.N_TRAJ_COLS))
        p = params[i] if params.shape[0] > 1 else params[0]
        st.stride_kernel(p, heights[i], speeds[i], touchdown_angles[i], out[i], traj, st.NO_SAMPLES)


@jit
def stride_rows_serial(params, heights, speeds, touchdown_angles, out):
    """The same as ``stride_rows_parallel`` on one thread."""
    traj = np.empty((0, st.N_TRAJ_COLS))
    for i in range(heights.shape[0]):
        p = params[i] if params.shape[0] > 1 else params[0]
        st.stride_kernel(p, heights[i], speeds[i], touchdown_angles[i], out[i], traj, st.NO_SAMPLES)

"""The compiled stride kernel's memory discipline (``segslip._core.stance``)."""

import json
import os
import subprocess
import sys

_SCRIPT = """
import json
import numpy as np
from numba.core.runtime import rtsys
import segslip
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

legs = [segslip.StraightLeg(20.0, damping_ratio=0.1),
        segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1),
        segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1)]
cases = [core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=sens, losses=losses)
         for leg in legs for sens in (False, True) for losses in (False, True)]
out = np.empty(st.N_OUT)
traj = np.empty((64, st.N_TRAJ_COLS))
# apex states that complete, bounce backward at liftoff and never touch down
requests = [(1.05, 1.6, 0.44), (1.3, 0.3, 0.2), (0.5, 1.6, 0.44)]

def run():
    statuses = set()
    for p in cases:
        for height, speed, angle in requests:
            st.stride_kernel(p, height, speed, angle, out, traj, 3)
            statuses.add(int(out[st.O_STATUS]))
    return statuses

run()  # load the compiled code first
before = rtsys.get_allocation_stats()
statuses = run()
after = rtsys.get_allocation_stats()
print(json.dumps({"alloc": after.alloc - before.alloc, "free": after.free - before.free,
                  "mi_alloc": after.mi_alloc - before.mi_alloc, "mi_free": after.mi_free - before.mi_free,
                  "statuses": sorted(statuses)}))
"""


def test_stride_kernel_frees_every_allocation():
    """Independent route: numba's own allocation counters (``NUMBA_NRT_STATS``), in a
    fresh process. The step loop runs without reference counting, so a missing or extra
    release would show as a difference between allocations and frees; every stride must
    free what it allocated, whether it completes, fails or never touches down."""
    env = {**os.environ, "NUMBA_NRT_STATS": "1"}
    run = subprocess.run([sys.executable, "-c", _SCRIPT], env=env, capture_output=True, text=True, check=True)
    counts = json.loads(run.stdout.strip().splitlines()[-1])
    assert counts["alloc"] > 0  # the counters saw the strides
    assert counts["alloc"] == counts["free"]
    assert counts["mi_alloc"] == counts["mi_free"]
    assert len(counts["statuses"]) == 3  # ok, a failure and no touchdown were all exercised

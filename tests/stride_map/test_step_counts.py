"""``StrideResult.steps`` (accepted integrator steps) counted independently.

Independent route: a counting wrapper around the kernel's single-step function
(``_core.stance.rk_step``, one DOP853 step attempt), installed with numba's JIT disabled
in a subprocess so that the stance loop calls it through the module: accepted steps are
the attempts minus the kernel's rejected count, and a stride that never touches down
attempts none. Cases: the three legs at a running gait, with and without losses, and a
stride whose apex is below the touchdown height.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

_COUNTING = textwrap.dedent("""
    import json, math
    import numpy as np
    import segslip
    from segslip._core import stance

    attempts = [0]
    step = stance.rk_step

    def counting(*args):
        attempts[0] += 1
        return step(*args)

    stance.rk_step = counting  # the stance loop calls it through the module (JIT off)
    kernel = stance.stride_kernel
    rejected = [0]

    def recording(p, height, speed, angle, out, traj, samples):
        kernel(p, height, speed, angle, out, traj, samples)
        rejected[0] = int(out[stance.O_REJECTED])

    stance.stride_kernel = recording
    legs = [segslip.StraightLeg(20.0, damping_ratio=0.1),
            segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1),
            segslip.RotationalKneeLeg(20.0, 1.0, 110.0, damping_ratio=0.1)]
    rows = []
    for leg in legs:
        for height, losses in ((1.05, True), (1.05, False), (0.8, True)):
            attempts[0] = 0
            result = segslip.stride(leg, height, 1.6, 30.0, losses=losses)
            rows.append({"status": result.status, "steps": result.steps, "attempts": attempts[0],
                         "rejected": rejected[0]})
    print(json.dumps(rows))
""")


def test_accepted_steps_are_the_attempts_minus_the_rejected():
    """Route: the counting wrapper above (every attempt of a step goes through it)."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run([sys.executable, "-c", _COUNTING], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = json.loads(done.stdout.strip().splitlines()[-1])
    assert len(rows) == 9
    for row in rows:
        if row["status"] == "no_touchdown":  # apex 0.8 < cos 30 deg: no stance, no step
            assert row["steps"] == 0 and row["attempts"] == 0
        else:
            assert row["status"] == "ok" and row["attempts"] > 0
            assert row["steps"] == row["attempts"] - row["rejected"], row
    assert sum(row["status"] == "no_touchdown" for row in rows) == 3  # premise: each leg once

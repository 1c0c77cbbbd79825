"""The private numba option ``_nrt=False`` behind ``jit_no_refcount`` (segslip/_core/jit.py).

It carries much of the kernel's speed (``benchmarks/bench_stride.py`` prints how much), and
numba does not promise to keep it. These tests fail, naming the option, the day a numba
release stops accepting or honouring it; the fallback keeps the package working then.

Route: numba's own record of how it compiled a function (its target context's
``enable_nrt``) and its refusal to allocate without reference counting; the fallback by a
subprocess in which numba's option parser is made to reject ``_nrt``.
"""

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from numba.core.errors import TypingError

from segslip._core import ground, jit, stance

REASON = "numba no longer accepts or honours the private option _nrt=False used by segslip._core.jit.jit_no_refcount"


def test_numba_accepts_the_private_option_nrt():
    assert jit.no_refcount_accepted(), REASON


def test_numba_honours_nrt_false_in_a_compiled_function():
    @jit.jit_no_refcount
    def add_one(x):
        return x + 1.0

    @jit.jit_no_refcount
    def allocate(n):
        return np.empty(n)

    assert add_one(1.0) == 2.0
    compiled = add_one.overloads[add_one.signatures[0]]
    assert compiled.target_context.enable_nrt is False, REASON
    with pytest.raises(TypingError):  # without reference counting numba cannot allocate
        allocate(3)


def test_the_step_loops_are_compiled_without_reference_counting():
    for dispatcher in (stance.integrate_stance, stance.dop853_step, ground.ground_advance):
        assert dispatcher.targetoptions.get("_nrt") is False, (dispatcher.__name__, REASON)


FALLBACK = textwrap.dedent("""
    import warnings
    import numpy as np
    from numba.core import cpu

    parse = cpu.CPUTargetOptions.parse_as_flags.__func__

    def reject_nrt(cls, flags, options):
        if "_nrt" in options:
            raise KeyError("Unrecognized options: {'_nrt'}")  # what numba raises for an unknown option
        return parse(cls, flags, options)

    cpu.CPUTargetOptions.parse_as_flags = classmethod(reject_nrt)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        import segslip
        from segslip._core import jit, stance
    nrt = [str(w.message) for w in caught if "_nrt" in str(w.message)]
    assert len(nrt) == 1, nrt
    assert not jit.no_refcount_accepted()
    assert "_nrt" not in stance.integrate_stance.targetoptions

    @jit.jit_no_refcount
    def allocate(n):
        return np.empty(n)  # compiles now: jit_no_refcount is plain jit

    assert allocate(3).shape == (3,)
    result = segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 25.0)
    print(result.status, repr(result.apex_height), repr(result.apex_speed))
""")


def test_without_the_option_the_package_falls_back_to_plain_jit_and_works(tmp_path):
    script = tmp_path / "fallback.py"  # a file, so that numba can cache what it compiles
    script.write_text(FALLBACK)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    import segslip

    expected = segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 25.0)
    # the same stride in this process: reference counting changes no arithmetic, so the
    # numbers agree to the last bit (repr round-trips a float exactly)
    assert done.stdout.split() == [expected.status, repr(expected.apex_height), repr(expected.apex_speed)]

"""The vendored DOP853 tableau (``segslip._core.dop853_tableau``) and the core's fast start."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate._ivp import dop853_coefficients as scipy_tableau

from segslip._core import dop853, dop853_tableau


@pytest.mark.parametrize("name", ["A", "B", "C", "D", "E3", "E5"])
def test_vendored_tableau_equals_scipy_bit_for_bit(name):
    """Independent route: scipy's own ``dop853_coefficients`` module, read here at test
    time. Exact equality of the float64 bytes (no tolerance: the vendored literals are
    ``repr`` round trips, so any difference is a transcription error)."""
    expected = np.asarray(getattr(scipy_tableau, name), dtype=np.float64)
    vendored = np.array(getattr(dop853_tableau, name), dtype=np.float64)
    assert vendored.shape == expected.shape
    assert vendored.tobytes() == expected.tobytes()
    # and the arrays the compiled helpers read are those numbers
    assert getattr(dop853, name).tobytes() == expected.tobytes()


def test_vendored_stage_counts_equal_scipy():
    """Independent route: scipy's stage counts and interpolant degree (exact integers)."""
    assert dop853_tableau.N_STAGES == scipy_tableau.N_STAGES
    assert dop853_tableau.N_STAGES_EXTENDED == scipy_tableau.N_STAGES_EXTENDED
    assert dop853_tableau.INTERPOLATOR_POWER == scipy_tableau.INTERPOLATOR_POWER


def _scipy_modules_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print(' '.join(m for m in sys.modules if m.split('.')[0] == 'scipy'))"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(run.stdout.split())


def test_importing_the_core_imports_no_scipy_module():
    """Independent route: the interpreter's own ``sys.modules`` in a fresh process. The
    compiled core loads no scipy module of its own: numba's import-time version check
    loads the bare ``scipy`` package (about 10 ms), so the scipy modules present after
    importing every core module are exactly those present after ``import numba`` alone,
    and ``scipy.integrate`` (0.45 s) is not among them."""
    core = ("import segslip._core, segslip._core.stance, segslip._core.dop853, segslip._core.legforce, "
            "segslip._core.fixedpoint, segslip._core.actuated, segslip._core.jit")
    loaded = _scipy_modules_after(core)
    assert "scipy.integrate" not in loaded
    assert loaded == _scipy_modules_after("import numba")

"""The compiled core's cache directory is keyed by all of its sources, so an edit to a
callee (which numba's own per-file check misses) can never run stale compiled code."""

import shutil

import numba

from segslip._core import jit, stance


def test_an_edit_to_any_core_file_moves_the_cache(tmp_path):
    """Route: a copy of the core's sources, one byte changed in one file (the kind of edit
    numba's per-file check misses when the file only holds callees)."""
    copy = tmp_path / "core"
    shutil.copytree(jit._HERE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = jit.cache_directory(copy)
    assert jit.cache_directory(copy) == before  # unchanged sources find their cache again
    legforce = copy / "legforce.py"
    legforce.write_text(legforce.read_text() + "\n# an edit\n")
    after = jit.cache_directory(copy)
    assert after != before
    assert before.parent == after.parent == copy / "__pycache__"


def test_a_user_cache_dir_is_honoured(tmp_path):
    """Route: the directory the user names in NUMBA_CACHE_DIR holds the keyed one."""
    found = jit.cache_directory(jit._HERE, str(tmp_path))
    assert found.parent == tmp_path
    assert found.name == f"segslip-{jit.source_hash()}"


def test_compiled_functions_cache_in_the_keyed_directory_only():
    """Route: numba's own record of where a dispatcher caches, and its global setting
    after the core was imported (other libraries' caches stay where numba puts them)."""
    dispatcher = stance.stride_kernel if hasattr(stance, "stride_kernel") else next(
        value for value in vars(stance).values() if isinstance(value, numba.core.registry.CPUDispatcher))
    assert str(dispatcher._cache._cache_path).startswith(jit.CACHE_DIR)
    assert numba.config.CACHE_DIR in ("", None) or not numba.config.CACHE_DIR.startswith(jit.CACHE_DIR)

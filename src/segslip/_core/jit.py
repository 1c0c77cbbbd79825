"""The decorators of the compiled core.

``nogil=True``: a compiled call releases the GIL, so that a thread of the calling
process (the watchdog that ends a command on a signal, the thread that checks that a
worker's parent is alive: ``segslip._process``) runs while a long search computes.

``error_model="numpy"``: a division by zero gives inf/NaN (caught by the step-size
control and the event logic) instead of raising, which also drops a branch per division
from the hot loops. ``cache=True`` keeps the compiled code on disk between processes.

``jit_inline`` inlines a helper into its caller at numba's IR level (one role per
function, no call). numba types and compiles the inlined body again at every call site,
and every compiled caller of a function optimises again all the code it links, so a
large body called from several sites (the DOP853 step with its right-hand side) is a
called ``jit_no_refcount`` function instead: compiled once, and a call per step costs
nothing beside the step. The reverse
holds for the searches' helpers that have one or two callers (``firstgait._scan_upto``,
``_batch_row``, ...): compiled on their own, each would link and optimise the whole
stride kernel once more, so they are inlined.

``jit_no_refcount`` compiles without numba's reference counting (``_nrt=False``) for the
step loops, which only touch arrays their caller allocated: with it on, each inlined
helper that binds an array costs an atomic incref/decref pair per call, a large share of
an apex-only stride (``benchmarks/bench_stride.py`` prints the speed-up the option buys).
Such a function cannot allocate (numba refuses it at compile time). ``_nrt`` is a private
numba option: if a numba release stops accepting it, ``jit_no_refcount`` is plain ``jit``
(a warning says so, once) and only the speed is lost; ``tests/core/test_no_refcount.py``
fails, naming the option, as soon as that happens.

Where the cache lives: numba invalidates a cached function only when the file that
defines it changes, not when a function it calls or inlines from another file does
(``stance`` inlines ``legforce``, ``firstgait`` calls ``fixedpoint``). After an edit or a
``git pull`` that touched only a callee, a stale entry would run the old code and give
old numbers. So every compiled function of this package is cached in a directory named
by a hash of all of ``_core``'s sources (``cache_directory``): any change to any of them
starts a fresh cache, and an unchanged core finds its cache again. The directory is
``_core/__pycache__/numba-<hash>`` when that is writable, else
``$XDG_CACHE_HOME/segslip/numba-<hash>`` (``~/.cache`` by default); a ``NUMBA_CACHE_DIR``
set by the user holds it as ``segslip-<hash>``. numba's global setting is changed only
while a function of this package is being decorated, so other libraries' caches stay
where numba puts them.
"""

import functools
import hashlib
import os
import warnings
from pathlib import Path

from numba import config, njit

_HERE = Path(__file__).resolve().parent


def source_hash(directory: Path = _HERE) -> str:
    """A short SHA-256 of every ``.py`` file of the compiled core (names and bytes).

    Parameters
    ----------
    directory : Path
        The core's folder.

    Returns
    -------
    str
        16 hex digits; it changes whenever any core source changes.
    """
    digest = hashlib.sha256()
    for path in sorted(directory.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _writable(directory: Path) -> bool:
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(directory, os.W_OK)


def cache_directory(directory: Path = _HERE, user_cache_dir: str = "") -> Path:
    """Where this package's compiled functions are cached (see the module docstring).

    Parameters
    ----------
    directory : Path
        The core's folder (its sources are hashed).
    user_cache_dir : str
        ``NUMBA_CACHE_DIR`` as the user set it ("" when unset).

    Returns
    -------
    Path
    """
    name = source_hash(directory)
    if user_cache_dir:
        return Path(user_cache_dir) / f"segslip-{name}"
    local = directory / "__pycache__" / f"numba-{name}"
    if _writable(local):
        return local
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(home) / "segslip" / f"numba-{name}"


CACHE_DIR = str(cache_directory(user_cache_dir=config.CACHE_DIR or ""))


def no_refcount_accepted() -> bool:
    """Whether numba still accepts its private option ``_nrt`` and reads it as the flag
    that switches reference counting off (numba's own option parser, no compilation)."""
    try:
        from numba.core.compiler import Flags
        from numba.core.cpu import CPUTargetOptions

        return CPUTargetOptions.parse_as_flags(Flags(), {"_nrt": False}).nrt is False
    except Exception:  # an unknown option (KeyError), a moved module or a renamed flag
        return False


def _without_rejected_nrt(factory):
    """Drop ``_nrt`` from a decorator's options when numba no longer accepts it, with one
    warning: the core then compiles with reference counting, slower but the same numbers."""

    @functools.wraps(factory)
    def wrapped(**options):
        if "_nrt" in options and not no_refcount_accepted():
            warnings.warn("numba rejects the private option _nrt=False: segslip's step loops compile "
                          "with reference counting (same results, slower); see segslip/_core/jit.py",
                          RuntimeWarning, stacklevel=2)
            options = {key: value for key, value in options.items() if key != "_nrt"}
        return factory(**options)

    return wrapped


@_without_rejected_nrt
def _cached(**options):
    """``njit(cache=True, error_model="numpy", nogil=True, **options)`` cached in ``CACHE_DIR`` (numba
    picks a function's cache locator when the function is decorated)."""
    decorate = njit(cache=True, error_model="numpy", nogil=True, **options)

    def apply(function):
        previous = config.CACHE_DIR
        config.CACHE_DIR = CACHE_DIR
        try:
            return decorate(function)
        finally:
            config.CACHE_DIR = previous

    return apply


jit = _cached()
jit_inline = _cached(inline="always")
jit_no_refcount = _cached(_nrt=False)
jit_parallel = _cached(parallel=True)

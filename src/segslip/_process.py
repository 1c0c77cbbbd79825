"""The lifetime of segslip's processes: no worker outlives the command that started it,
no worker holds a lock it did not take, and every termination signal ends a command
within a bounded time.

Three rules, each applied in one place:

* **Workers watch their parent** (``watch_parent``, the initialiser of every worker
  process: the sweeps' and the study's pool, explore's plane worker, a local Dask
  cluster's workers). On Linux the kernel kills the worker when its parent dies
  (``prctl(PR_SET_PDEATHSIG, SIGKILL)``); everywhere a daemon thread also checks every
  ``PARENT_POLL`` seconds that the parent is still the one that started it. The compiled
  kernels release the GIL (``_core.jit``), so that thread runs while a chunk computes.
* **Inherited locks are dropped.** A forked worker inherits every open file description
  of its parent, the store's ``flock`` among them, and would keep the store locked after
  the parent died. Locks taken through ``hold_lock`` are closed in each worker at start.
* **Signals end the command.** ``install_signal_handlers`` (called once by the CLI's
  entry point) turns SIGTERM and SIGHUP into ``Terminated``, a ``KeyboardInterrupt``, so
  they unwind exactly as Ctrl-C does: finished work is kept, one line is printed, and the
  exit code is 128 + the signal's number (130 for SIGINT, 143 for SIGTERM, 129 for
  SIGHUP). A watchdog thread, woken by the signal itself (``signal.set_wakeup_fd``),
  ends the process ``DEADLINE`` seconds later if the unwinding has not finished, with
  the same line and code: a command never hangs on a signal.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
from typing import Callable, Iterator

#: seconds between a worker's checks that its parent is alive (where the kernel cannot
#: be asked to kill it): how long an orphan can live at most
PARENT_POLL = 0.25
#: seconds from a termination signal to the forced end of a command that is still
#: unwinding (under the 3 s a scheduler's stop or a user's patience allows)
DEADLINE = 2.0
#: the signals that end a command, and their names in messages
TERMINATING = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM", signal.SIGHUP: "SIGHUP"}
_PR_SET_PDEATHSIG = 1

_held_locks: set[int] = set()
_note: list[Callable[[], str] | None] = [None]
_said = threading.Event()
_signalled: list[int] = []
_installed: list[bool] = []
_received: list[int] = []


class Terminated(KeyboardInterrupt):
    """A termination signal (SIGTERM, SIGHUP) raised where Ctrl-C would be, so every
    ``except KeyboardInterrupt`` cleans up for it too; ``signum`` says which."""

    def __init__(self, signum: int) -> None:
        super().__init__(TERMINATING.get(signum, str(signum)))
        self.signum = signum


def exit_code(error: BaseException | None = None) -> int:
    """The exit code of a command ended by ``error`` (a KeyboardInterrupt): 128 + the
    signal's number.

    Examples
    --------
    >>> exit_code(KeyboardInterrupt())
    130
    >>> exit_code(Terminated(15))
    143
    """
    return 128 + int(getattr(error, "signum", signal.SIGINT))


# ------------------------------------------------------------------ locks
def hold_lock(fd: int) -> None:
    """Register ``fd`` as a lock this process took (workers forked later close it)."""
    _held_locks.add(fd)


def drop_lock(fd: int) -> None:
    """Forget ``fd`` (its lock is being released)."""
    _held_locks.discard(fd)


# ------------------------------------------------------------------ workers
def _die_with_parent() -> bool:
    """Ask the kernel to SIGKILL this process when its parent dies (Linux)."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _poll_parent(parent: int) -> None:
    while True:
        if os.getppid() != parent:
            os._exit(1)  # the parent is gone: nothing of this worker's is wanted any more
        time.sleep(PARENT_POLL)


def watch_parent(parent: int) -> None:
    """Initialiser of every worker process: die with ``parent``, drop the parent's locks,
    and leave the termination signals to the parent (which ends its workers itself).

    Parameters
    ----------
    parent : int
        The pid of the process that owns the pool (``os.getpid()`` there).
    """
    for fd in list(_held_locks):
        with contextlib.suppress(OSError):
            os.close(fd)  # this process's reference only: the parent still holds the lock
    _held_locks.clear()
    for signum in TERMINATING:
        signal.signal(signum, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, tuple(TERMINATING))  # blocked by start_workers
    _die_with_parent()
    if os.getppid() != parent:  # the parent died before the kernel was asked
        os._exit(1)
    threading.Thread(target=_poll_parent, args=(parent,), name="segslip-parent-watch", daemon=True).start()


@contextlib.contextmanager
def signals_blocked() -> Iterator[None]:
    """The termination signals held back in this thread for the block: a process forked
    or spawned inside it starts with them blocked, so that it cannot be interrupted
    before its initialiser ignores them (``watch_parent`` unblocks them)."""
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, tuple(TERMINATING))
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _nothing() -> None:
    return None


def start_workers(pool) -> None:
    """Start the processes of a ``ProcessPoolExecutor`` now, with the termination signals
    blocked (``signals_blocked``): a signal that arrives while a worker starts reaches
    only the parent, which ends the workers itself."""
    with signals_blocked():
        pool.submit(_nothing)


def _quiet_broken_pool(args) -> None:
    """``threading.excepthook`` that drops the one error CPython 3.11's process pool
    raises when its workers are killed while some of its futures are cancelled
    (``terminate_broken`` sets an exception on a cancelled future; CPython 3.12 ignores
    it there), and passes every other error on."""
    from concurrent.futures import InvalidStateError

    if isinstance(args.exc_value, InvalidStateError) and type(args.thread).__name__ == "_ExecutorManagerThread":
        return
    _previous_hook(args)


_previous_hook = threading.excepthook


def end_workers(processes) -> None:
    """SIGKILL the given worker processes (``multiprocessing.Process`` objects) and reap
    them: a worker's unfinished chunk is not wanted once the command is ending."""
    if threading.excepthook is not _quiet_broken_pool:
        threading.excepthook = _quiet_broken_pool
    for process in list(processes):
        with contextlib.suppress(Exception):
            process.kill()
    for process in list(processes):
        with contextlib.suppress(Exception):
            process.join(1.0)


# ------------------------------------------------------------------ signals
def set_note(note: Callable[[], str] | None) -> None:
    """The line to print if a signal ends the command (e.g. a sweep's exact resume
    command); None: ``segslip: interrupted``."""
    _note[0] = note


def interrupted_line(error: BaseException | None = None) -> str:
    """The one line printed when a signal ends a command."""
    signum = int(getattr(error, "signum", _signalled[0] if _signalled else signal.SIGINT))
    name = TERMINATING.get(signum, f"signal {signum}")
    note = _note[0]
    text = note() if note is not None else ""
    return f"segslip: interrupted ({name})" + (f"; {text}" if text else "")


def interrupted() -> bool:
    """Whether this command was ended by a signal and has said so."""
    return _said.is_set()


def say_interrupted(error: BaseException | None = None) -> None:
    """Print the interrupted line once (the watchdog then prints nothing more)."""
    if not _said.is_set():
        _said.set()
        with contextlib.suppress(Exception):
            print(interrupted_line(error), file=sys.stderr, flush=True)


def _raise_terminated(signum, frame) -> None:
    _received.append(signum)
    raise Terminated(signum)


def _raise_interrupt(signum, frame) -> None:
    _received.append(signum)
    raise KeyboardInterrupt


def received_signal() -> int | None:
    """The first termination signal this process received (recorded by its handler, in
    the main thread, before it raises), or None."""
    return _received[0] if _received else None


def as_interrupt(error: BaseException) -> BaseException:
    """The interrupt a termination signal raised, whatever the exception that reached
    the top: code that runs while the signal arrives may turn its KeyboardInterrupt into
    another error (an extension module's import reports "failed to import"), which is
    then the signal's, not a failure of the command. Other errors are returned as they are."""
    signum = received_signal()
    if signum is None or isinstance(error, KeyboardInterrupt):
        return error
    return Terminated(signum)


def _watchdog(read_fd: int) -> None:
    while True:
        try:
            data = os.read(read_fd, 16)
        except OSError:
            return
        signums = [b for b in data if b in TERMINATING]
        if not signums:
            continue
        _signalled.append(signums[0])
        time.sleep(DEADLINE)
        code = 128 + signums[0]
        if not _said.is_set():
            _said.set()
            with contextlib.suppress(Exception):
                sys.stderr.write(interrupted_line(Terminated(signums[0])) + "\n")
                sys.stderr.flush()
        exit_now(code)


def exit_now(code: int) -> None:
    """End the process now, without waiting for its threads: its workers are killed,
    the pools' named semaphores released (what a normal exit does, so the resource
    tracker has nothing to clean up and warn about), stdio flushed. For a command whose
    threads hold nothing to keep (a server's request threads, a stuck unwinding)."""
    with contextlib.suppress(Exception):
        import multiprocessing
        from multiprocessing import util

        end_workers(multiprocessing.active_children())
        util._run_finalizers(0)
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def install_signal_handlers() -> None:
    """SIGTERM and SIGHUP raise ``Terminated`` in the main thread (SIGINT keeps raising
    KeyboardInterrupt), and a watchdog ends the process ``DEADLINE`` s after any of them
    if the command has not ended by then. Call from the main thread, once."""
    if threading.current_thread() is not threading.main_thread() or _installed:
        return
    _installed.append(True)
    # the watchdog and the wakeup descriptor first, the handlers last: a signal arriving
    # while this runs finds either the default action or the whole arrangement
    read_fd, write_fd = os.pipe()
    os.set_blocking(write_fd, False)
    threading.Thread(target=_watchdog, args=(read_fd,), name="segslip-signal-watchdog", daemon=True).start()
    signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)
    for signum in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, _raise_terminated)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not when SIGINT is ignored (nohup, &)
        signal.signal(signal.SIGINT, _raise_interrupt)


@contextlib.contextmanager
def noted(note: Callable[[], str] | None) -> Iterator[None]:
    """``set_note(note)`` for the block; a signal that ends the block prints its line
    (with the note) there, before the note is gone."""
    previous = _note[0]
    set_note(note)
    try:
        yield
    except KeyboardInterrupt as error:
        say_interrupted(error)
        raise
    finally:
        set_note(previous)

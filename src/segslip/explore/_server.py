"""The local server of ``segslip explore``: Panel on a Bokeh (tornado) server, bound to
127.0.0.1 only, one process pool for live planes shared by every tab."""

from __future__ import annotations

import socket
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass, field

HOST = "127.0.0.1"


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the OS picks it).

    Examples
    --------
    >>> 0 < free_port() < 65536
    True
    """
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind((HOST, 0))
        return int(probe.getsockname()[1])


def _process_pool() -> ProcessPoolExecutor:
    """One worker process (spawned: the server has threads, so no fork) for planes; it
    dies with the server (``segslip.sweep.worker_context``)."""
    from .._process import start_workers
    from ..sweep import worker_context

    context, initializer, initargs = worker_context("spawn")
    pool = ProcessPoolExecutor(max_workers=1, mp_context=context, initializer=initializer, initargs=initargs)
    start_workers(pool)
    return pool


def _warm_up() -> None:
    """Solve and draw one design, so the imports and compiled kernels are loaded (the
    PNG: a pinned design's card draws one)."""
    from ._design import DesignControls, solve_design
    from ._figures import animation_view_data, gait_png, gait_view_data

    try:
        result = solve_design(DesignControls(), 1.0, 110.0)
        gait_view_data(result)
        animation_view_data(result)
        gait_png(result)
    except Exception:  # only a warm-up: the first real click reports any problem itself
        pass


def _prefetched_planes(pool, live_axes: dict | None, cold: bool):
    """The live planes (``SharedPlanes`` in ``pool``), the page's default plane started
    now and, once it is done, the other leg kind's (a change of kind then finds it)."""
    from ._design import PLANE_KINDS, DesignControls
    from ._plane import PAPER_AXES, SharedPlanes

    planes = SharedPlanes(pool, cold=cold)
    axes = live_axes or PAPER_AXES  # the page's default resolution is the paper's plane
    first = planes.get(DesignControls(), axes)
    others = [kind for kind in PLANE_KINDS if kind != DesignControls().kind]

    def then(future) -> None:
        if not future.cancelled() and future.exception() is None:
            for kind in others:
                planes.prefetch(DesignControls(kind=kind), axes)

    first.future.add_done_callback(then)
    planes.first = first
    return planes


def _submit_quietly(workers, function) -> None:
    try:
        workers.submit(function)
    except RuntimeError:  # the server stopped first: nothing to warm up
        pass


def _wait_listening(port: int, seconds: float = 20.0) -> None:
    """Return once the server accepts connections (so the printed URL works)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            with socket.create_connection((HOST, port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.05)
    raise OSError(f"the server did not start listening on {HOST}:{port} within {seconds:g} s")


@dataclass
class Running:
    """A started server: its URL, the sessions it made, and ``stop()``."""

    url: str
    port: int
    server: object
    sessions: list = field(default_factory=list)
    pools: tuple = ()
    stopping: threading.Event = field(default_factory=threading.Event)

    def stop(self) -> None:
        """Stop the server and its pools."""
        self.stopping.set()  # first: work that the pools' shutdown breaks is then dropped quietly
        previous = threading.excepthook

        def quiet(args) -> None:
            # the server's thread (panel's) can raise from a loop stopped under it, once seen
            # after a Ctrl-C on loaded cores: the command has said it stopped, and the
            # process ends; a traceback there would only be noise
            if not self.stopping.is_set():
                previous(args)

        threading.excepthook = quiet
        try:
            self.server.stop()
        finally:
            # queued work is dropped and the plane worker is killed (a plane being computed
            # is not wanted once the server stops); threads are not waited for here
            from ..sweep import stop_pool

            for pool in self.pools:
                if isinstance(pool, ProcessPoolExecutor):
                    stop_pool(pool, wait_for_running=False)
                elif hasattr(pool, "prefetch"):  # the shared planes
                    pool.shutdown()
                else:
                    pool.shutdown(wait=False, cancel_futures=True)


def start(store=None, *, port: int | None = None, open_browser: bool = False, threaded: bool = True,
          live_axes: dict | None = None) -> Running:
    """Start the page's server (in a thread with ``threaded=True``; the caller's loop otherwise).

    Parameters
    ----------
    store : path, optional
        A sweep store (``segslip.sweep.open_store``) over segment_ratio x knee_angle;
        None computes the plane live from the controls.
    port : int, optional
        TCP port on 127.0.0.1 (default: a free one).
    open_browser : bool
        Open the page in the default browser.

    Returns
    -------
    Running
    """
    from ._plane import open_plane

    plane = open_plane(store) if store is not None else None
    port = free_port() if port is None else int(port)
    if not 0 < port < 65536:
        raise ValueError(f"port must be in 1..65535, got {port}")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:  # taken: OSError here, not in the thread
        probe.bind((HOST, port))
    pool = planes = None
    if plane is None:
        # the worker starts, and computes the default plane, while this process loads
        # Panel and the browser opens the page: the first map is then done or under way
        from ._plane import compiled_functions

        cold = compiled_functions() == 0  # before the worker starts filling the cache
        pool = _process_pool()
        planes = _prefetched_planes(pool, live_axes, cold)
    import panel as pn

    from ._app import create_app
    workers = ThreadPoolExecutor(2, thread_name_prefix="segslip-explore")
    if planes is None:
        workers.submit(_warm_up)  # the first click should not pay for loading matplotlib and scipy
    else:  # after the first map: on a busy machine it would take the plane's core
        planes.first.future.add_done_callback(lambda _: _submit_quietly(workers, _warm_up))
    sessions: list = []
    stopping = threading.Event()
    app = create_app(plane, process_pool=pool, workers=workers, sessions=sessions, live_axes=live_axes,
                     stopping=stopping, planes=planes)
    server = pn.serve({"/": app}, port=port, address=HOST, websocket_origin=[f"{HOST}:{port}", f"localhost:{port}"],
                      show=open_browser, start=True, threaded=threaded, title="segslip explore",
                      print_url=False, verbose=False)
    url = f"http://{HOST}:{port}/"
    if threaded:
        _wait_listening(port)
    return Running(url, port, server, sessions, tuple(p for p in (pool, workers, planes) if p is not None), stopping)

"""The map's data: the segment-ratio x knee-angle plane, from a sweep store or computed
live with ``segslip.sweep.run_sweep`` (docs/model.md "Mobility and performance index").

A live plane runs its chunks in a process pool (the compiled core holds the GIL, so a
worker thread would freeze the page's server); progress is counted as chunks finish.
"""

from __future__ import annotations

import dataclasses
import json
import math
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..cost import peak_loads_array
from ..model import Status
from ..sweep import OPTIONAL_OUTPUTS

#: the outputs of the actuated gait: those enabled as its status is (one computation, sweep._outputs)
ACTUATED_OUTPUTS = tuple(name for name, output in OPTIONAL_OUTPUTS.items()
                         if output.enabled_by is OPTIONAL_OUTPUTS["actuated_status"].enabled_by)
from ._design import MAP_QUANTITIES, PLANE_KINDS, DesignControls

PLANE_AXES = ("segment_ratio", "knee_angle")
#: the paper's plane (its Fig. 2): lambda log-spaced 0.4..2.5, phi0 60..170 deg
PAPER_AXES = {"segment_ratio": {"start": 0.4, "stop": 2.5, "num": 40, "scale": "log"},
              "knee_angle": {"start": 60.0, "stop": 170.0, "num": 45}}


@dataclass
class Plane:
    """One map: axes, one (knee_angle, segment_ratio) array per quantity, per-cell status.

    Attributes
    ----------
    segment_ratios, knee_angles : ndarray
        The axes (x and y of the map).
    values : dict
        ``MAP_QUANTITIES`` key -> float array of shape (len(knee_angles), len(segment_ratios)),
        NaN where the cell has no gait.
    reasons : ndarray of str
        Empty where a gait exists, else the status message.
    controls : DesignControls
        What a clicked cell is solved with.
    pi_reference : dict
        min(e*), max(omega) and the weights of eq. 19 over the plane.
    title : str
        Where the plane comes from.
    """

    segment_ratios: np.ndarray
    knee_angles: np.ndarray
    values: dict
    reasons: np.ndarray
    controls: DesignControls
    pi_reference: dict
    title: str
    x_scale: str = "log"
    y_scale: str = "linear"
    seconds: float = 0.0
    generation: int = 0

    def optimum(self, quantity: str) -> tuple[int, int] | None:
        """(row, column) of the best cell of ``quantity`` (its optimum sense), or None."""
        sense = MAP_QUANTITIES[quantity][2]
        data = self.values.get(quantity)
        if sense is None or data is None or not np.any(np.isfinite(data)):
            return None
        flat = np.nanargmin(data) if sense == "min" else np.nanargmax(data)
        return tuple(int(i) for i in np.unravel_index(flat, data.shape))  # type: ignore[return-value]

    def cell(self, row: int, column: int) -> tuple[float, float]:
        """(segment_ratio, knee_angle) of a cell."""
        return float(self.segment_ratios[column]), float(self.knee_angles[row])

    @property
    def quantities(self) -> list[str]:
        """The map quantities this plane has (the stable window only where stored)."""
        return [key for key in MAP_QUANTITIES if key in self.values]


def _reasons(status: np.ndarray) -> np.ndarray:
    messages = {member.code: f"{member.value}: {member.message}" for member in Status}
    ok = Status.OK.code
    return np.vectorize(lambda code: "" if int(code) == ok else messages.get(int(code), f"status {int(code)}"),
                        otypes=[object])(status)


def _peak_knee_torque(controls: DesignControls, segment_ratios, knee_angles, min_length) -> np.ndarray:
    """max |tau(l)| over l in [min leg length, 1] per cell (docs/model.md "Internal forces":
    the massless leg's torque depends on l alone, and the stance sweeps that range), by
    the sweeps' own ``segslip.cost.peak_loads_array`` (compiled: a grid refined around
    its largest value), so a map and a sweep with ``internal_loads`` agree."""
    out = np.full(min_length.shape, np.nan)
    cells = [(row, column) for row in range(len(knee_angles)) for column in range(len(segment_ratios))
             if math.isfinite(min_length[row, column])]
    if cells:
        legs = np.array([controls.leg(float(segment_ratios[column]), float(knee_angles[row])).packed()
                         for row, column in cells])
        shortest = np.array([min_length[cell] for cell in cells])
        peaks = peak_loads_array(legs, shortest, ("peak_knee_torque",))["peak_knee_torque"]
        for cell, peak in zip(cells, peaks):
            out[cell] = peak
    return out


def _controls_from_spec(spec_data: dict) -> DesignControls:
    fixed = spec_data["fixed"]
    names = {f for f in DesignControls.__dataclass_fields__}
    values = {k: v for k, v in fixed.items() if k in names}
    values.update({k: v for k, v in spec_data.get("options", {}).items() if k in ("omega_at", "omega_units")})
    robot = spec_data.get("robot")
    if robot:  # the store's [robot]: the SI values are for the robot it was swept for
        values.update(robot_mass=float(robot["mass"]), robot_leg_length=float(robot["leg_length"]),
                      robot_gravity=float(robot.get("gravity", DesignControls().robot_gravity)))
    return DesignControls(kind=spec_data["kind"], **values)


def plane_from_dataset(dataset, controls: DesignControls | None = None, *, title: str = "",
                       seconds: float = 0.0) -> Plane:
    """A Plane from a sweep dataset (``segslip.sweep.open_store`` or ``run_sweep``).

    The dataset must sweep ``segment_ratio`` and ``knee_angle`` of a knee leg; any other
    axis is held at its first value (said in the title). Raises ValueError otherwise.

    Examples
    --------
    >>> from segslip.sweep import SweepSpec, run_sweep
    >>> spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [0.8, 1.2], "knee_angle": [100, 120]})
    >>> plane_from_dataset(run_sweep(spec, workers=1).dataset).values["e*"].shape
    (2, 2)
    """
    spec_data = json.loads(dataset.attrs["spec"])
    if spec_data["kind"] not in PLANE_KINDS:
        raise ValueError(f"the store is a sweep of a {spec_data['kind']} leg: the map needs a knee leg "
                         f"({', '.join(PLANE_KINDS)})")
    missing = [name for name in PLANE_AXES if name not in dataset.dims]
    if missing:
        raise ValueError(f"the store does not sweep {', '.join(missing)} (its axes: {', '.join(dataset.dims)}); "
                         "the map is the segment_ratio x knee_angle plane")
    others = {name: 0 for name in dataset.dims if name not in PLANE_AXES}
    held = ", ".join(f"{name} = {float(dataset[name].values[0]):g}" for name in others)
    if controls is None:
        controls = _controls_from_spec(spec_data)
        if others:
            controls = controls.replace(**{name: float(dataset[name].values[0]) for name in others})
    data = dataset.isel(others).transpose("knee_angle", "segment_ratio")
    ratios = np.asarray(data["segment_ratio"].values, dtype=float)
    angles = np.asarray(data["knee_angle"].values, dtype=float)
    status = np.asarray(data["status"].values)
    values = {}
    # an actuated output means something only where the actuated gait is ok too
    actuated_ok = (np.asarray(data["actuated_status"].values) == Status.OK.code
                   if "actuated_status" in data.data_vars else None)
    for key, (variable, _, _) in MAP_QUANTITIES.items():
        if variable in data.data_vars:
            ok = status == Status.OK.code
            if actuated_ok is not None and variable in ACTUATED_OUTPUTS:
                ok = ok & actuated_ok
            values[key] = np.where(ok, np.asarray(data[variable].values, dtype=float), np.nan)
    if "peak knee torque" not in values:  # a sweep with internal_loads stored it (the same function)
        values["peak knee torque"] = _peak_knee_torque(controls, ratios, angles,
                                                       np.where(status == Status.OK.code,
                                                                np.asarray(data["min_leg_length"].values, float),
                                                                np.nan))
    options = spec_data.get("options", {})
    usable = np.isfinite(values["e*"]) & np.isfinite(values["mobility"])
    reference = {"w_e": float(options.get("w_e", 1.0)), "w_omega": float(options.get("w_omega", -1.0)),
                 "min_cost": float(np.min(values["e*"][usable])) if usable.any() else None,
                 "max_omega": float(np.max(values["mobility"][usable])) if usable.any() else None}
    scales = ["log" if dataset[name].attrs.get("scale") == "log" else "linear" for name in PLANE_AXES]
    heading = title or f"{spec_data['kind']} leg, r = {controls.stiffness:g}, apex {controls.height:g} l0 " \
                       f"at {controls.speed:g} sqrt(g l0)"
    if held:
        heading += f" ({held})"
    return Plane(ratios, angles, {k: values[k] for k in MAP_QUANTITIES if k in values}, _reasons(status),
                 controls, reference, heading, scales[0], scales[1], seconds)


class _CountingExecutor:
    """An executor that reports finished chunks (``run_sweep`` submits one task per chunk)."""

    def __init__(self, inner, on_done: Callable[[int], None]) -> None:
        self._inner = inner
        self._on_done = on_done
        self._lock = threading.Lock()
        self._done = 0

    def submit(self, function, task):
        future = self._inner.submit(function, task)
        points = int(np.prod([s.stop - s.start for s in task[2]]))

        def finished(done_future):
            if done_future.cancelled() or done_future.exception() is not None:
                return
            with self._lock:
                self._done += points
                count = self._done
            self._on_done(count)

        future.add_done_callback(finished)
        return future


@dataclass
class PlaneJob:
    """A live plane being computed: progress and the outcome (plane or error)."""

    total: int
    done: int = 0
    plane: Plane | None = None
    error: str = ""
    started: float = field(default_factory=time.perf_counter)

    @property
    def fraction(self) -> float:
        """Share of the points computed, 0..1."""
        return self.done / self.total if self.total else 1.0


def plane_spec(controls: DesignControls, axes: dict | None = None):
    """The sweep spec of the live plane: the controls' fixed values over the plane's axes."""
    from ..sweep import SweepSpec

    controls.validate()
    return SweepSpec.create(controls.kind, fixed=controls.fixed(), axes=axes or PAPER_AXES,
                            options=controls.options())


def compute_plane(controls: DesignControls, *, axes: dict | None = None, executor=None,
                  progress: Callable[[int, int], None] | None = None, chunk_size: int = 120) -> Plane:
    """Compute the plane for ``controls`` (``segslip.sweep.run_sweep``, in memory).

    Parameters
    ----------
    controls : DesignControls
        The fixed values; a bad one raises the library's ValueError before any work.
    axes : dict, optional
        ``segment_ratio`` and ``knee_angle`` axes in the spec's layout (default: the paper's).
    executor : concurrent.futures.Executor, optional
        Where the chunks run (default: this process).
    progress : callable, optional
        ``progress(points_done, points_total)`` as chunks finish.

    Returns
    -------
    Plane
    """
    from ..sweep import run_sweep

    spec = plane_spec(controls, axes)
    start = time.perf_counter()
    wrapped = None
    if executor is not None:
        wrapped = _CountingExecutor(executor, lambda done: progress(done, spec.size) if progress else None)
    run = run_sweep(spec, workers=1, chunk_size=chunk_size, executor=wrapped, progress=False)
    if progress:
        progress(spec.size, spec.size)
    return plane_from_dataset(run.dataset, controls, seconds=time.perf_counter() - start)


def open_plane(path) -> Plane:
    """The plane of a sweep store (``segslip.sweep.open_store``); ValueError if it is not one."""
    from ..sweep import open_store

    start = time.perf_counter()
    dataset = open_store(path)
    plane = plane_from_dataset(dataset)
    plane.title = f"store {path}: {plane.title}"
    plane.seconds = time.perf_counter() - start
    return plane


def describe(plane: Plane) -> dict[str, Any]:
    """Counts of the plane for the status line."""
    ok = int(np.sum(plane.reasons == ""))
    return {"cells": int(plane.reasons.size), "with_gait": ok, "without": int(plane.reasons.size) - ok}


def compiled_functions() -> int:
    """How many compiled functions the numba cache of the core holds (its index files):
    0 on a cold cache, where the first plane waits for the one-time compile."""
    from pathlib import Path

    from .._core.jit import CACHE_DIR

    return sum(1 for _ in Path(CACHE_DIR).rglob("*.nbi"))


class _Job:
    """One plane computed for every tab that asks for it: its future, the points done,
    and who to tell (``listen``) as chunks finish and, every second, while it runs."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.done = 0
        self.started = time.perf_counter()
        self.future: Any = None
        self._listeners: list[Callable[["_Job"], None]] = []
        self._lock = threading.Lock()

    def listen(self, listener: Callable[["_Job"], None]) -> None:
        with self._lock:
            self._listeners.append(listener)

    def tell(self) -> None:
        with self._lock:
            listeners = list(self._listeners)
        for listener in listeners:
            listener(self)

    @property
    def seconds(self) -> float:
        return time.perf_counter() - self.started


class SharedPlanes:
    """Live planes by their controls and axes, each computed once for every tab (the
    last ``size`` kept): a tab that asks for a plane another tab or the server's start
    already asked for waits for the same computation. ``prefetch`` starts planes before
    anyone asks (the default plane, and the other leg kind's), so the first map and a
    change of leg kind find them done or under way.

    Examples
    --------
    >>> planes = SharedPlanes(executor=None)
    >>> axes = {"segment_ratio": [0.8, 1.2], "knee_angle": [100.0, 120.0]}
    >>> job = planes.get(DesignControls(), axes)
    >>> job.future.result().values["e*"].shape, planes.get(DesignControls(), axes) is job
    ((2, 2), True)
    """

    def __init__(self, executor=None, *, size: int = 8, cold: bool | None = None) -> None:
        from collections import OrderedDict
        from concurrent.futures import ThreadPoolExecutor

        self._executor = executor
        self._drivers = ThreadPoolExecutor(2, thread_name_prefix="segslip-explore-plane")
        self._jobs: "OrderedDict[str, _Job]" = OrderedDict()
        self._lock = threading.Lock()
        self._size = size
        # whether the numba cache was empty before any plane ran (its worker then compiles the
        # core first); looked up by the caller before starting the worker, or here
        self.cold = compiled_functions() == 0 if cold is None else cold
        self.first: _Job | None = None  # the plane started first (the server sets it)

    def get(self, controls: DesignControls, axes: dict | None = None) -> _Job:
        """The job of this plane: found, or started now (a bad control raises ValueError)."""
        spec = plane_spec(controls, axes)  # validates first
        # numbers as floats: a control typed as 20.0 asks for the plane of the default 20
        values = {name: float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v
                  for name, v in dataclasses.asdict(controls).items()}
        key = json.dumps([values, axes or PAPER_AXES], sort_keys=True, default=str)
        with self._lock:
            job = self._jobs.get(key)
            if job is not None and not (job.future.done() and job.future.exception() is not None):
                self._jobs.move_to_end(key)
                return job
            job = _Job(spec.size)

            def progress(done: int, total: int) -> None:
                job.done = done
                job.tell()

            job.future = self._drivers.submit(self._compute, job, controls, axes, progress)
            self._jobs[key] = job
            while len(self._jobs) > self._size:
                self._jobs.popitem(last=False)
        return job

    def _compute(self, job: _Job, controls, axes, progress) -> Plane:
        ticking = threading.Event()

        def tick() -> None:  # a word every second while it runs (a cold compile says nothing else)
            while not ticking.wait(1.0):
                job.tell()

        threading.Thread(target=tick, daemon=True, name="segslip-explore-tick").start()
        try:
            return compute_plane(controls, axes=axes, executor=self._executor, progress=progress)
        finally:
            ticking.set()
            job.tell()

    def prefetch(self, controls: DesignControls, axes: dict | None = None) -> None:
        """Start a plane nobody asked for yet (errors are the asker's, later)."""
        try:
            self.get(controls, axes)
        except (ValueError, RuntimeError):  # a bad control; or the server stopped (no new work)
            pass

    def shutdown(self) -> None:
        """Drop queued planes; running ones are not waited for."""
        self._drivers.shutdown(wait=False, cancel_futures=True)

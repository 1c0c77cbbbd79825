"""Design sweeps (docs/model.md "Return map and fixed points" at every grid point).

Modules: ``_spec`` (``Axis``, ``SweepSpec``, ``load_spec``: validation through
``segslip.model.options``), ``_outputs`` (what is stored: the standard and the optional
outputs, the dataset), ``_evaluate`` (points and their outputs), ``_chunks`` (how a grid is cut), ``_execute``
(``run_sweep``: in-process, a process pool, or Dask), the resumable, verified Zarr
store: ``_store`` (creating, resuming, writing chunks), ``_ownership`` (what is
segslip's, the lock, no link followed), ``_verify`` (SHA-256 checks), ``_read`` (the
verifying reader), ``_layout`` (its Zarr v3 arrays); ``_files`` (durable writes that
follow no link), ``_optimize`` (the bounded optimiser), ``_nothing`` (why nothing is
admissible), ``_robust`` (the robustness outputs), ``_constraints`` (the limitable
quantities and the constraints), ``_front`` (the trade-off front), ``_refine_front``
(its refinement by NSGA-II).
"""

from ._chunks import DEFAULT_CHUNK_SIZE, auto_chunk_size, chunk_blocks, chunk_shape_for
from ._constraints import CONSTRAINTS, QUANTITIES, Constraint, Quantity, with_constraints
from ._evaluate import mobility_from, performance_index_array, rest_knee_angles, with_options
from ._execute import (SweepRun, WorkerLost, limit_threads, local_workers, process_pool, run_sweep, stop_pool,
                       worker_context)
from ._front import DEFAULT_OBJECTIVES, Front, check_objectives, front_of, non_dominated, pareto_front, spec_of
from ._front import OBJECTIVES as FRONT_OBJECTIVES
from ._optimize import OBJECTIVES, OptimumResult, optimize, refine_optimum
from ._outputs import OPTIONAL_OUTPUTS, OUTPUTS, SI_OUTPUTS, OptionalOutput, make_dataset, outputs_for
from ._si import optimum_in_si
from ._spec import (MAX_AXIS_VALUES, MAX_GRID_POINTS, MAX_SPEC_BYTES, ROBUSTNESS_SCAN, Axis, SweepSpec, load_spec,
                    make_axis, max_grid_points, step_threshold)
from ._files import read_plain, sha256_of, write_new
from ._ownership import BOOKKEEPING, check_removable, chunk_name
from ._read import open_store
from ._store import SweepStore, check_target
from ._verify import StoreReport, verify_store

__all__ = ["CONSTRAINTS", "DEFAULT_OBJECTIVES", "FRONT_OBJECTIVES", "QUANTITIES", "Constraint", "Front", "Quantity",
           "check_objectives", "front_of", "non_dominated", "pareto_front", "spec_of", "with_constraints",
           "BOOKKEEPING", "DEFAULT_CHUNK_SIZE", "MAX_AXIS_VALUES", "MAX_GRID_POINTS", "MAX_SPEC_BYTES", "OBJECTIVES",
           "OPTIONAL_OUTPUTS", "OUTPUTS", "ROBUSTNESS_SCAN", "SI_OUTPUTS", "Axis", "OptimumResult", "OptionalOutput", "StoreReport",
           "SweepRun", "SweepSpec", "SweepStore", "WorkerLost", "auto_chunk_size", "check_removable", "check_target",
           "chunk_blocks", "chunk_name", "chunk_shape_for", "limit_threads", "load_spec", "local_workers",
           "make_axis", "make_dataset", "max_grid_points", "mobility_from", "open_store", "optimize",
           "optimum_in_si", "outputs_for", "performance_index_array", "process_pool", "read_plain", "refine_optimum",
           "rest_knee_angles", "run_sweep", "sha256_of", "step_threshold", "stop_pool", "verify_store", "with_options",
           "worker_context", "write_new"]

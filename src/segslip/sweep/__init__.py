"""Design sweeps: the spec, chunked execution (local processes or Dask), the resumable
Zarr store and the bounded optimiser."""

from ._store import BOOKKEEPING, SweepStore, chunk_name, open_store
from ._sweep import (
    DEFAULT_CHUNK_SIZE,
    OBJECTIVES,
    OUTPUTS,
    Axis,
    OptimumResult,
    SweepRun,
    SweepSpec,
    chunk_blocks,
    chunk_shape_for,
    limit_threads,
    load_spec,
    local_workers,
    make_dataset,
    mobility_from,
    optimize,
    performance_index_array,
    refine_optimum,
    rest_knee_angles,
    run_sweep,
    with_options,
)

__all__ = ["BOOKKEEPING", "DEFAULT_CHUNK_SIZE", "OBJECTIVES", "OUTPUTS", "Axis", "OptimumResult", "SweepRun",
           "SweepSpec", "SweepStore", "chunk_blocks", "chunk_name", "chunk_shape_for", "limit_threads", "load_spec",
           "local_workers", "make_dataset", "mobility_from", "open_store", "optimize", "performance_index_array",
           "refine_optimum", "rest_knee_angles", "run_sweep", "with_options"]

"""Design sweeps (docs/model.md "Return map and fixed points" at every grid point).

Modules: ``_spec`` (``Axis``, ``SweepSpec``, ``load_spec``: validation through
``segslip.model.options``), ``_outputs`` (what is stored, the dataset), ``_evaluate``
(points and their outputs), ``_chunks`` (how a grid is cut), ``_execute``
(``run_sweep``: in-process, a process pool, or Dask), ``_store`` (the resumable,
verified Zarr store), ``_layout`` (its Zarr v3 files), ``_files`` (durable writes that
follow no link), ``_optimize`` (the bounded optimiser).

Loaded lazily: ``segslip verify`` and the store checks read a store without loading
numba.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "_chunks": ["DEFAULT_CHUNK_SIZE", "auto_chunk_size", "chunk_blocks", "chunk_shape_for"],
        "_evaluate": ["mobility_from", "performance_index_array", "rest_knee_angles", "with_options"],
        "_execute": ["SweepRun", "limit_threads", "local_workers", "process_pool", "run_sweep"],
        "_optimize": ["OBJECTIVES", "OptimumResult", "optimize", "refine_optimum"],
        "_outputs": ["OUTPUTS", "make_dataset"],
        "_spec": ["MAX_GRID_POINTS", "Axis", "SweepSpec", "load_spec", "make_axis", "max_grid_points"],
        "_store": ["BOOKKEEPING", "StoreReport", "SweepStore", "check_target", "chunk_name", "open_store",
                   "verify_store"],
    },
)

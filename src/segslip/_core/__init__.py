"""The compiled core of segslip: numba functions on plain floats and arrays.

Nothing in this sub-package imports from the layers above it (legs, stride, gaits,
sweep, store, plots, cli); the import-linter contract in ``pyproject.toml`` enforces it.

One concept a module:

- ``jit``: the decorators every compiled function uses (caching, inlining, no GIL);
- ``layouts``: the flat arrays' slots, the status codes and the stance state's layout,
  each declared once;
- ``legforce``: the legs' force laws on the packed parameter vector;
- ``ground``: the ground spring-damper's exact propagator over a step;
- ``dop853``, ``dop853_tableau``: the Dormand-Prince 8(5,3) steps, as code and as data;
- ``illinois``: the steps of every bracketed root search;
- ``events``: the stance's events, where a stance ends and how it is located;
- ``stance``: one passive stride, apex to apex (flight, stance, liftoff, losses);
- ``drivers``: many strides at once, in parallel or on one thread;
- ``fixedpoint``, ``firstgait``: the apex return map's fixed points;
- ``loads``: a segmented leg's internal loads over a stance;
- ``actuated``, ``actuated_stance``: the lossy, actuated stance of the passive check.
"""

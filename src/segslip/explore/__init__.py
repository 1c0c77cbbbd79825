"""``segslip explore``: the design plane in the browser (Panel on a local Bokeh server).

A top layer beside the command line: it imports the library and nothing imports it.
The command reaches it through the ``segslip.commands`` entry point
(``segslip.explore._command:register``), which imports only typer, so ``segslip --help``
never loads Panel, Bokeh or numba. Names load on first use (SPEC 1 lazy loading).

- ``DesignControls``: the values of the page's controls (leg, gait, ground, options),
  validated like the command line's flags.
- ``solve_design``: one clicked design's gait, numbers, SI values and downloads.
- ``Plane``: a map of the segment-ratio x knee-angle plane (from a store or live).
- ``create_app`` / ``serve``: the Panel page and the local server.

See ``docs/explore.md``.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "_design": ["DesignControls", "DesignResult", "MAP_QUANTITIES", "design_json", "design_toml",
                    "solve_design"],
        "_plane": ["Plane", "PlaneJob", "compute_plane", "plane_from_dataset"],
        "_app": ["ExploreSession", "create_app"],
        "_server": ["free_port", "serve"],
    },
)

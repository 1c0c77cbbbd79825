"""Studies built on sweeps: ``paper`` reproduces and extends Chatzakos & Papadopoulos.

Modules: ``paper`` (``segslip paper``: what is run, and the summary), ``_tasks`` (its
units of work, each run whole in one pool worker), ``_figures``, ``_summary``
(summary.md), ``_words`` (the modelling choices in words).
"""

from .paper import run_paper

__all__ = ["run_paper"]

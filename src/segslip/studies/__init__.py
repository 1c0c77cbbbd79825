"""Studies built on sweeps: ``paper`` reproduces and extends Chatzakos & Papadopoulos."""

from .paper import run_paper

__all__ = ["run_paper"]

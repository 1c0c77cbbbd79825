"""A leg design in a robot simulator: export to MuJoCo (MJCF) and run it there.

``to_mjcf`` writes the planar model of a design in SI (needs nothing beyond segslip);
``simulate_mujoco`` runs it in MuJoCo from the fixed point's apex and reports, stride by
stride, what MuJoCo's simulation gives beside segslip's own fixed point (needs the
optional extra ``segslip[mujoco]``). docs/simulator.md describes the model, the mapping
of the ground to MuJoCo's contact and the agreement measured.
"""

from ._figure import run_figure
from ._mjcf import MjcfDesign, mjcf_design, to_mjcf
from ._render import render_frames, write_video
from ._simulate import MujocoRun, require_mujoco, simulate_mujoco

__all__ = ["MjcfDesign", "MujocoRun", "mjcf_design", "render_frames", "require_mujoco", "run_figure",
           "simulate_mujoco", "to_mjcf", "write_video"]

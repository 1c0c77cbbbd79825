"""Run an exported design in MuJoCo from its fixed point's apex: ``simulate_mujoco``.

Every number of a run's strides is measured on MuJoCo's own simulation (``MjData``);
segslip's fixed point is carried beside it under ``segslip``, labelled, never mixed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import Ground, options
from ..model.units import Robot
from ._mjcf import SERVO_GROUP, mjcf_design, to_mjcf

#: the keys of one stride of a run (MuJoCo's numbers) and of segslip's fixed point beside it
STRIDE_KEYS = ("apex_height_m", "apex_speed_mps", "stance_time_s", "peak_force_n", "energy_lost_j")
#: the keys compared relatively: the energy lost is not (segslip's passive gait loses none
#: to its motion; its leg and ground losses are measured along it, docs/model.md "Dampers")
COMPARED = ("apex_height_m", "apex_speed_mps", "stance_time_s", "peak_force_n")
#: a stride longer than this many time units sqrt(l0/g) has no apex (segslip's stance
#: bound is 50; a flight to an apex takes a few)
STRIDE_TIME_BOUND = 60.0
#: the foot's bottom this far above the floor [l0] has left it (MuJoCo's light foot
#: vibrates on the leg spring by ~ l0 sqrt(ratio / r) dl/dt, 1e-3 l0 at ratio 1e-4)
LIFTOFF_CLEARANCE = 5e-3
#: the hip below this height [l0] has hit the ground (segslip's hip_hits_ground is Y = 0;
#: MuJoCo's body has a drawn radius of 0.08 l0 and nothing to collide with)
HIP_FLOOR = 0.02


def require_mujoco():
    """The ``mujoco`` module, or an error naming the extra that installs it.

    Returns
    -------
    module

    Raises
    ------
    ModuleNotFoundError
        When MuJoCo is not installed (``pip install 'segslip[mujoco]'``).

    Examples
    --------
    >>> require_mujoco().__name__
    'mujoco'
    """
    try:
        import mujoco
    except ImportError:
        raise ModuleNotFoundError("MuJoCo is not installed: install the optional extra with "
                                  "pip install 'segslip[mujoco]'", name="mujoco") from None
    return mujoco


@dataclass(frozen=True)
class MujocoRun:
    """A design run in MuJoCo, stride by stride, beside segslip's fixed point.

    Attributes
    ----------
    status, reason : str
        ``ok`` when every stride requested reached its apex; otherwise the failure
        (``no_fixed_point``: the design has no gait to start from; ``hip_hits_ground``,
        ``liftoff_descending``, ``bounces_backward``, ``no_liftoff``, ``no_touchdown``,
        ``non_finite``:
        what MuJoCo's run did) and why.
    strides : tuple of dict
        One per completed stride, measured in MuJoCo: ``stride`` (1, 2, ...) and the
        ``STRIDE_KEYS`` (apex height [m] and speed [m/s] at the stride's end, stance time
        [s], peak ground force [N], mechanical energy lost from apex to apex [J]), and
        ``max_penetration_m`` (the foot's deepest contact) and ``foot_slip_m`` (how far
        the contact point moved during the stance).
    segslip : dict
        segslip's fixed point in SI under the same keys (``energy_lost_j``: its leg and
        ground losses, measured along the passive gait, where they do not act).
    difference : dict
        For apex height, apex speed, stance time and peak force (``COMPARED``), the
        relative difference (MuJoCo - segslip) / segslip of largest size over the strides.
    options : dict
        What produced the run: the leg, ground, robot, segment_mass_ratio, MuJoCo's time
        step and version, strides requested.
    trajectory : dict
        Time [s], hip x and z [m] and MuJoCo's qpos, every few steps (for figures).
    xml : str
        The model run.
    """

    status: str
    reason: str
    strides: tuple
    segslip: dict
    difference: dict
    options: dict
    trajectory: dict = field(repr=False, default_factory=dict)
    xml: str = field(repr=False, default="")

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: status, reason, the strides (MuJoCo), segslip's fixed point, the
        differences and the options (not the trajectory nor the XML)."""
        return {"status": self.status, "reason": self.reason, "mujoco_strides": [dict(s) for s in self.strides],
                "segslip_fixed_point": dict(self.segslip), "relative_difference": dict(self.difference),
                "options": dict(self.options)}


def _segslip_in_si(gait, robot: Robot) -> dict[str, float | None]:
    if gait is None or gait.status != "ok":
        return {}
    s = gait.stride
    return {"apex_height_m": robot.to_si(gait.apex_height, "length"),
            "apex_speed_mps": robot.to_si(gait.apex_speed, "speed"),
            "stance_time_s": robot.to_si(s.stance_time, "time"),
            "peak_force_n": robot.to_si(s.peak_force, "force"),
            "energy_lost_j": None if s.leg_loss is None else robot.to_si(s.leg_loss + s.ground_loss, "energy"),
            "touchdown_angle_deg": gait.touchdown_angle_deg}


def simulate_mujoco(leg, robot: Robot, gait=None, ground: Ground | None = None, *,
                    segment_mass_ratio: float | None = None, strides: int = 20,
                    record_every: int = 0) -> MujocoRun:
    """Run the exported design in MuJoCo from its fixed point's apex.

    The model of ``to_mjcf`` starts at the keyframe ``apex`` (the gait's apex height and
    speed, the leg at the touchdown angle and at rest). In flight the position servo
    ``hip_servo`` holds the touchdown angle; from the step the foot touches the floor to
    the step it leaves it, the servo's actuator group is disabled, so that the stance is
    passive. A stride ends at the next apex (the body's vertical speed crossing zero;
    the apex height is that step's height plus its vertical speed squared over 2 g).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The design (its stiffness the robot's relative stiffness).
    robot : segslip.Robot
        The robot in SI.
    gait : FixedPoint, optional
        segslip's gait of the design (default: ``segslip.fixed_point`` at the default
        apex, speed 1.6 and height 1.05). Without a gait (status not ``ok``) the run is
        ``no_fixed_point``, with the gait's reason.
    ground : Ground, optional
        The ground, mapped to the foot's contact (default ``Ground()``).
    segment_mass_ratio : float, optional
        Each segment's mass over the body's (default 1e-4).
    strides : int
        Strides to run (default 20).
    record_every : int
        Keep the state every this many steps in ``trajectory`` (0: about 200 per stride).

    Returns
    -------
    MujocoRun

    Examples
    --------
    >>> import segslip
    >>> leg, robot = segslip.StraightLeg(20.0, damping_ratio=0.0), segslip.Robot(20.0, 0.5, 7848.0)
    >>> ground = segslip.Ground(stiffness_ratio=1e4)  # stiff contact (docs/simulator.md "The ground")
    >>> gait = segslip.fixed_point(leg, speed=2.4, height=1.05, ground=ground)
    >>> run = simulate_mujoco(leg, robot, gait, ground, segment_mass_ratio=1e-3, strides=2)
    >>> run.status, len(run.strides)
    ('ok', 2)
    >>> abs(run.strides[0]["apex_height_m"] / run.segslip["apex_height_m"] - 1) < 0.01
    True
    """
    from ..gaits import fixed_point

    mujoco = require_mujoco()
    strides = int(strides)
    if not 1 <= strides <= 10_000:
        raise ValueError(f"strides must be in [1, 10000], got {strides}")
    ground = Ground() if ground is None else ground
    ratio = options.SETTINGS["segment_mass_ratio"].default if segment_mass_ratio is None else segment_mass_ratio
    if gait is None:
        gait = fixed_point(leg, **options.DEFAULT_GAIT, ground=ground)
    design = mjcf_design(leg, robot, None, ground, ratio)
    run_options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "robot": robot.si_record(),
                   "segment_mass_ratio": float(ratio), "timestep_s": design.timestep,
                   "mujoco_version": mujoco.__version__, "strides": strides}
    if gait.status != "ok":
        return MujocoRun("no_fixed_point", f"the design has no gait to start from ({gait.status}: {gait.reason})",
                         (), {}, {}, run_options)
    xml = to_mjcf(leg, robot, gait, ground, segment_mass_ratio=ratio)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("apex").id)
    mujoco.mj_forward(model, data)
    segslip_si = _segslip_in_si(gait, robot)
    status, reason, rows, trajectory = _run(mujoco, model, data, design, robot, gait, strides, record_every)
    difference = {}
    for key in COMPARED:
        ref = segslip_si.get(key)
        values = [row[key] for row in rows]
        if ref and values:
            difference[key] = max(((v - ref) / ref for v in values), key=abs)
    return MujocoRun(status, reason, tuple(rows), segslip_si, difference, run_options, trajectory, xml)


def _energy(mujoco, model, data) -> float:
    mujoco.mj_forward(model, data)  # the energy of the state held, not of the step before
    return float(data.energy[0] + data.energy[1])


def _run(mujoco, model, data, design, robot: Robot, gait, strides: int, record_every: int):
    """Step MuJoCo stride by stride; return (status, reason, rows, trajectory)."""
    foot = model.geom("foot").id
    z_adr = model.joint("rootz").qposadr[0]
    x_adr = model.joint("rootx").qposadr[0]
    vz_adr, vx_adr = model.joint("rootz").dofadr[0], model.joint("rootx").dofadr[0]
    dt, g, l0 = model.opt.timestep, robot.gravity, robot.leg_length
    time_unit = robot.time_scale
    servo_off = 1 << SERVO_GROUP
    no_contact = int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    # the foot's centre this high above the floor: the foot has left it
    clearance = float(model.geom_size[foot][0]) + LIFTOFF_CLEARANCE * l0
    data.ctrl[model.actuator("hip_servo").id] = math.radians(gait.touchdown_angle_deg)
    model.opt.disableactuator = 0
    every = record_every or max(1, int(gait.stride.stride_time * time_unit / dt / 200))
    trajectory: dict[str, list] = {"time_s": [], "x_m": [], "z_m": [], "qpos": [], "in_stance": []}
    rows: list[dict] = []
    force = np.zeros(6)
    energy_start = _energy(mujoco, model, data)
    step = 0
    for number in range(1, strides + 1):
        t_start = data.time
        touchdown = liftoff = last_contact = None
        peak = depth = 0.0
        contact_start = contact_point = None
        was_rising = False
        while True:
            mujoco.mj_step(model, data)
            step += 1
            in_contact = any(data.contact[i].geom1 == foot or data.contact[i].geom2 == foot
                             for i in range(data.ncon))
            if in_contact:
                if touchdown is None:
                    touchdown = data.time
                    model.opt.disableactuator = servo_off
                    contact_start = data.contact[0].pos.copy()
                for i in range(data.ncon):
                    mujoco.mj_contactForce(model, data, i, force)
                    peak = max(peak, float(np.linalg.norm(force[:3])))
                    depth = max(depth, -float(data.contact[i].dist))
                contact_point = data.contact[0].pos.copy()
                last_contact = data.time
            elif touchdown is not None and liftoff is None and data.geom_xpos[foot][2] > clearance:
                # the foot has left the floor: MuJoCo's contact of a light foot flickers for
                # a step at a time (its penetration relaxes to the leak's 1e-5 l0), so
                # contact alone does not end the stance; the stance ended at the last contact
                liftoff = last_contact
                model.opt.disableactuator = 0
                # the leg swings forward under a hip lower than l0: its foot would scuff the
                # floor, which the SLIP's massless leg never does; contacts wait for the apex
                model.opt.disableflags |= no_contact
                if data.qvel[vz_adr] <= 0.0:
                    return "liftoff_descending", f"stride {number}: the foot left the floor with the hip moving " \
                        "down (MuJoCo)", rows, trajectory
                if data.qvel[vx_adr] <= 0.0:
                    return "bounces_backward", f"stride {number}: the foot left the floor moving backwards " \
                        "(MuJoCo)", rows, trajectory
            if step % every == 0:
                trajectory["time_s"].append(float(data.time))
                trajectory["x_m"].append(float(data.qpos[x_adr]))
                trajectory["z_m"].append(float(data.qpos[z_adr]))
                trajectory["qpos"].append(data.qpos.copy())
                trajectory["in_stance"].append(bool(in_contact))
            if not np.all(np.isfinite(data.qpos)) or data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
                return "non_finite", f"stride {number}: MuJoCo's state became non-finite", rows, trajectory
            if data.qpos[z_adr] < HIP_FLOOR * l0:
                return "hip_hits_ground", f"stride {number}: the hip reached the floor (MuJoCo)", rows, trajectory
            if data.time - t_start > STRIDE_TIME_BOUND * time_unit:
                what = "no_liftoff" if touchdown is not None and liftoff is None else "no_touchdown"
                return what, f"stride {number}: no apex within {STRIDE_TIME_BOUND:g} time units (MuJoCo)", \
                    rows, trajectory
            vz = data.qvel[vz_adr]
            if liftoff is not None:
                if vz > 0.0:
                    was_rising = True
                elif was_rising:  # the apex: vz crossed zero in this step
                    break
        # just past the apex: on the flight's parabola (ballistic to O(segment mass)) the top
        # is vz^2 / 2g above the height reached
        apex_height = float(data.qpos[z_adr] + vz * vz / (2.0 * g))
        model.opt.disableflags &= ~no_contact
        energy_end = _energy(mujoco, model, data)
        rows.append({"stride": number, "apex_height_m": apex_height, "apex_speed_mps": float(data.qvel[vx_adr]),
                     "stance_time_s": float(liftoff - touchdown), "peak_force_n": peak,
                     "energy_lost_j": energy_start - energy_end, "max_penetration_m": depth,
                     "foot_slip_m": float(np.linalg.norm(contact_point[:2] - contact_start[:2]))})
        energy_start = energy_end
    return "ok", "", rows, trajectory

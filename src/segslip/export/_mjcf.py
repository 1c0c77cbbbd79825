"""A leg design as a MuJoCo model (MJCF): ``to_mjcf`` and the numbers it is built from.

The model is planar and in SI (docs/simulator.md "The exported model"): the body on
slide joints ``rootx`` and ``rootz``, a hinge ``hip``, and the leg of the design, with
its spring, its damper and a foot ``foot`` on a compliant floor. Everything is written
from ``segslip.model.design_in_si`` and the leg's own numbers, so the file and segslip's
model cannot drift apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from ..model import Ground, options
from ..model.units import Robot, design_in_si

#: the foot's contact sphere, in leg lengths. The contact is at its bottom, so at a
#: touchdown angle theta the foot lands ``radius (1 - cos theta)`` early and rolls by
#: ``radius`` per radian of shank rotation: 2e-3 keeps both about 0.2 % of l0 or less.
FOOT_RADIUS = 2e-3
#: MuJoCo's constraint impedance of the foot's contact (solimp dmin = dmax). Measured
#: (docs/simulator.md "The ground"): 0.99 ran every test design for 10 strides; 0.999,
#: 0.9999 and 1 / (1 + segment_mass_ratio) (the value whose impedance leak would give the
#: ground's own static deflection) let the light foot chatter and some runs fall.
CONTACT_IMPEDANCE = 0.99
#: steps per contact time constant: MuJoCo asks for timeconst >= 2 timesteps
STEPS_PER_CONTACT_TIME = 4
#: Coulomb friction of the foot: segslip's foot is pinned. In the stance the tangential
#: over the normal force is tan(leg angle), 1.2 at 50 deg, but the light foot's impact at
#: touchdown needs more: at 2 the rotational knee's foot (landing at 53 deg) slid and the
#: free hip let the leg kick forward off the floor; 5 holds it (docs/validation.md).
FOOT_FRICTION = 5.0
#: the hip servo's natural frequency in sqrt(g/l0): critically damped, it settles in
#: about 5/30 of a time unit, a third of the shortest flight of the study's gaits.
SERVO_FREQUENCY = 30.0
#: steps per period of the fastest oscillation of the model (a segment ringing on the leg
#: spring, or the servo); MuJoCo's semi-implicit Euler needs omega dt well below 1.
STEPS_PER_PERIOD = 60
#: MuJoCo's actuator group of the hip servo: ``simulate_mujoco`` disables the group
#: in stance (``opt.disableactuator``), so that the stance stays passive.
SERVO_GROUP = 1


@dataclass(frozen=True)
class MjcfDesign:
    """What ``to_mjcf`` writes, in SI: the numbers a reader of the file finds in it.

    Attributes
    ----------
    kind : str
        The leg kind.
    mass, leg_length, gravity : float
        Body mass [kg], free leg length [m], g [m/s^2].
    segment_mass : float
        Mass of each leg segment [kg] (``segment_mass_ratio`` x mass).
    thigh, shank : float or None
        Segment lengths [m] (knee legs).
    knee_angle : float or None
        Rest internal knee angle phi0 [rad] (knee legs).
    spring_ends : tuple or None
        Distances of the linear knee spring's ends from the knee [m].
    spring, damper : float
        The leg's spring and damper on its own coordinate (N/m and N s/m, or N m/rad and
        N m s/rad for the rotational knee).
    spring_rest : float or None
        The linear knee spring's rest length [m].
    contact_time : float
        The contact's time constant [s] (solref, critically damped): the ground's
        natural time under the body, sqrt(m / k_g) (docs/simulator.md "The ground").
    contact_impedance : float
        MuJoCo's impedance d of the contact (solimp dmin = dmax, ``CONTACT_IMPEDANCE``).
    timestep : float
        MuJoCo's time step [s].
    servo_kp, servo_kv : float
        The hip servo's gains [N m/rad], [N m s/rad].
    touchdown_angle : float or None
        The gait's touchdown angle [rad] (the servo's target), None without a gait.
    """

    kind: str
    mass: float
    leg_length: float
    gravity: float
    segment_mass: float
    thigh: float | None
    shank: float | None
    knee_angle: float | None
    spring_ends: tuple[float, float] | None
    spring: float
    damper: float
    spring_rest: float | None
    contact_time: float
    contact_impedance: float
    timestep: float
    servo_kp: float
    servo_kv: float
    touchdown_angle: float | None


def _check_robot(leg, robot) -> None:
    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a segslip.Robot (mass, leg_length, leg_stiffness), got {robot!r}: "
                         "the simulator model is in SI")
    r = robot.relative_stiffness
    if not math.isclose(leg.stiffness, r, rel_tol=1e-9):
        raise ValueError(f"leg stiffness {leg.stiffness!r} disagrees with the robot's r = k l0/(m g) = {r!r} "
                         "(give the leg the robot's relative stiffness)")


def mjcf_design(leg, robot: Robot, gait=None, ground: Ground | None = None,
                segment_mass_ratio: float | None = None) -> MjcfDesign:
    """The numbers of the exported model, in SI (see ``MjcfDesign``).

    Parameters
    ----------
    leg, robot, gait, ground, segment_mass_ratio
        As ``to_mjcf``.

    Returns
    -------
    MjcfDesign

    Examples
    --------
    >>> from segslip import Robot, StraightLeg
    >>> design = mjcf_design(StraightLeg(20.0), Robot(20.0, 0.5, 7848.0))
    >>> round(design.spring, 6), round(design.segment_mass, 12)
    (7848.0, 0.002)
    """
    _check_robot(leg, robot)
    ground = Ground() if ground is None else ground
    ratio = options.check("segment_mass_ratio",
                          options.SETTINGS["segment_mass_ratio"].default if segment_mass_ratio is None
                          else segment_mass_ratio, "segment_mass_ratio")
    angle = _touchdown_angle(gait)
    si = design_in_si(robot, leg)
    l0 = robot.leg_length
    thigh = shank = phi0 = ends = rest = None
    if leg.segment_lengths is not None:
        thigh, shank = si["thigh_mm"] / 1000.0, si["shank_mm"] / 1000.0
        phi0 = leg.rest_knee_angle
    if leg.kind == "straight":
        spring, damper = si["leg_spring_n_per_m"], si["leg_damper_ns_per_m"]
    elif leg.spring_load == "torque":
        spring, damper = si["knee_spring_nm_per_rad"], si["knee_damper_nms_per_rad"]
    else:
        spring, damper = si["knee_spring_n_per_m"], si["knee_damper_ns_per_m"]
        ends = (si["spring_thigh_end_mm"] / 1000.0, si["spring_shank_end_mm"] / 1000.0)
        rest = math.sqrt(ends[0] ** 2 + ends[1] ** 2 - 2.0 * ends[0] * ends[1] * math.cos(phi0))
    rg, _ = ground.constants(leg.touchdown_stiffness)
    rate = 1.0 / robot.time_scale  # sqrt(g/l0) [1/s]
    contact_time = 1.0 / math.sqrt(rg) / rate
    # the fastest oscillation: a segment on the leg spring, or the servo
    fastest = max(math.sqrt(leg.touchdown_stiffness / ratio), SERVO_FREQUENCY) * rate
    segment_mass = ratio * robot.mass
    inertia = _leg_inertia(leg, l0, segment_mass)
    servo = SERVO_FREQUENCY * rate
    return MjcfDesign(kind=leg.kind, mass=robot.mass, leg_length=l0, gravity=robot.gravity,
                      segment_mass=segment_mass, thigh=thigh, shank=shank, knee_angle=phi0, spring_ends=ends,
                      spring=spring, damper=damper, spring_rest=rest, contact_time=contact_time,
                      contact_impedance=CONTACT_IMPEDANCE,
                      timestep=min(2.0 * math.pi / fastest / STEPS_PER_PERIOD, contact_time / STEPS_PER_CONTACT_TIME),
                      servo_kp=inertia * servo**2, servo_kv=2.0 * inertia * servo, touchdown_angle=angle)


def _touchdown_angle(gait) -> float | None:
    if gait is None:
        return None
    status = getattr(gait, "status", "ok")
    angle = getattr(gait, "touchdown_angle_deg", None)
    if status != "ok" or angle is None:
        reason = getattr(gait, "reason", "")
        raise ValueError(f"gait: the design has no gait to export ({status}{': ' + reason if reason else ''})")
    return math.radians(angle)


def _leg_inertia(leg, l0: float, segment_mass: float) -> float:
    """The leg's moment of inertia about the hip at rest [kg m^2]: thin rods."""
    if leg.segment_lengths is None:
        return segment_mass * l0**2 / 3.0
    l1, l2 = (length * l0 for length in leg.segment_lengths)
    # thigh about its end; shank about its centre, at the distance of its centre from the hip
    knee_x, knee_z, foot_z = _knee_point(l1, l2, l0)
    centre_sq = (knee_x / 2.0) ** 2 + ((knee_z + foot_z) / 2.0) ** 2
    return segment_mass * (l1**2 / 3.0 + l2**2 / 12.0 + centre_sq)


def _knee_point(l1: float, l2: float, l0: float) -> tuple[float, float, float]:
    """The knee (x, z) and the foot's z in the hip's frame with the leg at rest and
    vertical, knee ahead of the hip-foot line (law of cosines, docs/model.md "Legs")."""
    cos_hip = (l1**2 + l0**2 - l2**2) / (2.0 * l1 * l0)
    return l1 * math.sqrt(max(0.0, 1.0 - cos_hip**2)), -l1 * cos_hip, -l0


def _f(value: float) -> str:
    return repr(float(value))


def _v(*values: float) -> str:
    return " ".join(_f(v) for v in values)


def to_mjcf(leg, robot: Robot, gait=None, ground: Ground | None = None, *,
            segment_mass_ratio: float | None = None) -> str:
    """The leg design as a planar MuJoCo model (MJCF XML), in SI.

    Bodies and names (docs/simulator.md "The exported model"): the body of the robot's
    mass on slide joints ``rootx`` and ``rootz``; a hinge ``hip`` (positive: foot ahead);
    for knee legs the bodies ``thigh`` and ``shank`` with the segment lengths of
    ``design_in_si`` and a hinge ``knee`` whose position is the internal knee angle
    (ref = springref = phi0); for the straight leg a slide joint ``leg`` (its position is
    the change of leg length) with the spring as joint stiffness; the linear knee spring
    as the spatial tendon ``knee_spring`` between the sites ``thigh_spring`` and
    ``shank_spring``; the rotational knee spring as the ``knee`` joint's stiffness; the
    damper as the spring's tendon or joint damping; the foot geom ``foot``; the ground as
    the contact's solref/solimp; and the position actuator ``hip_servo`` on the hip.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The design (its stiffness must be the robot's relative stiffness).
    robot : segslip.Robot
        The robot in SI.
    gait : FixedPoint, optional
        The gait: its touchdown angle is the servo's target and its apex the keyframe
        ``apex``. A gait whose status is not ``ok`` is refused, naming its reason.
    ground : Ground, optional
        The ground (default ``Ground()``), mapped to the foot's contact.
    segment_mass_ratio : float, optional
        Each segment's mass over the body's (the setting; default 1e-4).

    Returns
    -------
    str
        The MJCF document.

    Examples
    --------
    >>> from segslip import Robot, StraightLeg
    >>> xml = to_mjcf(StraightLeg(20.0), Robot(20.0, 0.5, 7848.0))
    >>> 'joint name="leg" type="slide"' in xml and 'name="hip_servo"' in xml
    True
    """
    d = mjcf_design(leg, robot, gait, ground, segment_mass_ratio)
    l0, ms = d.leg_length, d.segment_mass
    radius = FOOT_RADIUS * l0
    rod = 0.01 * l0  # drawn radius of the segments (no collision, no mass)
    solref = _v(d.contact_time, 1.0)
    solimp = _v(d.contact_impedance, d.contact_impedance, 0.001 * l0, 0.5, 2.0)
    angle = 0.0 if d.touchdown_angle is None else d.touchdown_angle
    tiny = 1e-9 * d.mass * l0**2  # inertia of the body about its (locked) pitch axes
    lines = [
        f'<mujoco model={quoteattr("segslip " + d.kind + " leg")}>',
        f'  <!-- {_provenance(leg, robot, gait, ground, d)} -->',
        '  <compiler angle="radian" autolimits="true"/>',
        # noslip: MuJoCo's soft friction lets a light foot creep by millimetres per stance,
        # which cost 0.3 % of the gait's energy per stride; the segslip foot is pinned
        f'  <option timestep="{_f(d.timestep)}" gravity="0 0 {_f(-d.gravity)}" integrator="implicitfast" '
        'cone="elliptic" noslip_iterations="10">',
        '    <flag energy="enable"/>',
        '  </option>',
        '  <visual><global offwidth="1280" offheight="720"/></visual>',
        '  <asset>',
        '    <texture name="grid" type="2d" builtin="checker" rgb1=".85 .85 .85" rgb2=".7 .7 .7" '
        'width="300" height="300"/>',
        f'    <material name="grid" texture="grid" texrepeat="{_v(1 / l0, 1 / l0)}" texuniform="true"/>',
        '  </asset>',
        '  <worldbody>',
        '    <light pos="0 -2 4" dir="0 0.5 -1" directional="true"/>',
        f'    <geom name="floor" type="plane" size="0 0 {_f(0.05 * l0)}" material="grid" contype="0" '
        'conaffinity="0"/>',
        # the body at the hip: rootz is the hip's height above the floor
        '    <body name="body" pos="0 0 0">',
        '      <joint name="rootx" type="slide" axis="1 0 0"/>',
        '      <joint name="rootz" type="slide" axis="0 0 1"/>',
        f'      <inertial pos="0 0 0" mass="{_f(d.mass)}" diaginertia="{_v(tiny, tiny, tiny)}"/>',
        f'      <geom name="body" type="sphere" size="{_f(0.08 * l0)}" rgba=".2 .4 .8 1" contype="0" '
        'conaffinity="0" mass="0"/>',
    ]
    if d.kind == "straight":
        lines += [
            # the upper half of the leg turns with the hip; the lower half slides in it
            '      <body name="leg_upper" pos="0 0 0">',
            '        <joint name="hip" type="hinge" axis="0 -1 0"/>',
            f'        <inertial pos="0 0 {_f(-l0 / 4)}" mass="{_f(ms / 2)}" '
            f'diaginertia="{_v(ms / 2 * l0**2 / 48, ms / 2 * l0**2 / 48, 1e-9 * ms * l0**2)}"/>',
            f'        <geom type="capsule" fromto="0 0 0 0 0 {_f(-l0 / 2)}" size="{_f(rod * 1.6)}" '
            'rgba=".3 .3 .3 1" contype="0" conaffinity="0" mass="0"/>',
            '        <body name="leg_lower" pos="0 0 0">',
            f'          <joint name="leg" type="slide" axis="0 0 -1" stiffness="{_f(d.spring)}" springref="0" '
            f'damping="{_f(d.damper)}"/>',
            f'          <inertial pos="0 0 {_f(-3 * l0 / 4)}" mass="{_f(ms / 2)}" '
            f'diaginertia="{_v(ms / 2 * l0**2 / 48, ms / 2 * l0**2 / 48, 1e-9 * ms * l0**2)}"/>',
            f'          <geom type="capsule" fromto="0 0 {_f(-l0 / 2)} 0 0 {_f(-l0 + radius)}" size="{_f(rod)}" '
            'rgba=".5 .5 .5 1" contype="0" conaffinity="0" mass="0"/>',
            f'          <geom name="foot" type="sphere" pos="0 0 {_f(-l0 + radius)}" size="{_f(radius)}" '
            'rgba=".8 .2 .2 1" contype="0" conaffinity="0" mass="0"/>',
            '        </body>',
            '      </body>',
        ]
    else:
        l1, l2, phi0 = d.thigh, d.shank, d.knee_angle
        kx, kz, fz = _knee_point(l1, l2, l0)
        # thigh: hip -> knee; shank: knee -> foot, in the frame of the body at rest
        ux, uz = -kx / l1, -kz / l1  # unit vector knee -> hip
        wx, wz = -kx / l2, (fz - kz) / l2  # unit vector knee -> foot
        rot_stiffness = f' stiffness="{_f(d.spring)}" springref="{_f(phi0)}" damping="{_f(d.damper)}"' \
            if d.kind == "rotational-knee" else ""
        lines += [
            '      <body name="thigh" pos="0 0 0">',
            '        <joint name="hip" type="hinge" axis="0 -1 0"/>',
            f'        <inertial pos="{_v(kx / 2, 0, kz / 2)}" mass="{_f(ms)}" fullinertia="'
            f'{_rod_inertia(ms, l1, kx / l1, kz / l1)}"/>',
            f'        <geom type="capsule" fromto="0 0 0 {_v(kx, 0, kz)}" size="{_f(rod * 1.6)}" '
            'rgba=".3 .3 .3 1" contype="0" conaffinity="0" mass="0"/>',
        ]
        if d.spring_ends is not None:
            a, c = d.spring_ends
            lines.append(f'        <site name="thigh_spring" pos="{_v(kx + a * ux, 0, kz + a * uz)}" '
                         f'size="{_f(rod * 1.5)}" rgba=".9 .6 0 1"/>')
        lines += [
            f'        <body name="shank" pos="{_v(kx, 0, kz)}">',
            # position = the internal knee angle phi (axis: phi opens with it); at qpos0 = ref the
            # leg is at rest, so the tendon's and the joint's spring references are phi0
            f'          <joint name="knee" type="hinge" axis="0 -1 0" ref="{_f(phi0)}"{rot_stiffness}/>',
            f'          <inertial pos="{_v(l2 * wx / 2, 0, l2 * wz / 2)}" mass="{_f(ms)}" fullinertia="'
            f'{_rod_inertia(ms, l2, wx, wz)}"/>',
            f'          <geom type="capsule" fromto="0 0 0 {_v(l2 * wx, 0, l2 * wz)}" size="{_f(rod)}" '
            'rgba=".5 .5 .5 1" contype="0" conaffinity="0" mass="0"/>',
        ]
        if d.spring_ends is not None:
            lines.append(f'          <site name="shank_spring" pos="{_v(c * wx, 0, c * wz)}" '
                         f'size="{_f(rod * 1.5)}" rgba=".9 .6 0 1"/>')
        # the contact sphere's bottom is the foot point when the leg stands vertical
        lines += [
            f'          <geom name="foot" type="sphere" pos="{_v(l2 * wx, 0, l2 * wz + radius)}" '
            f'size="{_f(radius)}" rgba=".8 .2 .2 1" contype="0" conaffinity="0" mass="0"/>',
            '        </body>',
            '      </body>',
        ]
    lines += ['    </body>', '  </worldbody>']
    if d.spring_ends is not None:
        lines += [
            '  <tendon>',
            f'    <spatial name="knee_spring" stiffness="{_f(d.spring)}" springlength="{_f(d.spring_rest)}" '
            f'damping="{_f(d.damper)}" width="{_f(rod * 0.8)}" rgba=".9 .6 0 1">',
            '      <site site="thigh_spring"/>',
            '      <site site="shank_spring"/>',
            '    </spatial>',
            '  </tendon>',
        ]
    lines += [
        '  <contact>',
        f'    <pair name="foot_floor" geom1="foot" geom2="floor" condim="3" '
        f'friction="{_v(FOOT_FRICTION, FOOT_FRICTION, 0.005, 0.0001, 0.0001)}" solref="{solref}" '
        f'solimp="{solimp}"/>',
        '  </contact>',
        '  <actuator>',
        # a position servo holding the touchdown angle in flight; switched off in stance
        f'    <position name="hip_servo" joint="hip" group="{SERVO_GROUP}" kp="{_f(d.servo_kp)}" '
        f'kv="{_f(d.servo_kv)}" ctrlrange="{_v(-math.pi / 2, math.pi / 2)}"/>',
        '  </actuator>',
    ]
    if gait is not None:
        lines += _keyframe(d, gait, leg, angle)
    lines.append('</mujoco>')
    return "\n".join(lines) + "\n"


def _provenance(leg, robot: Robot, gait, ground: Ground | None, d: MjcfDesign) -> str:
    """What produced the model, as JSON for an XML comment (every result records its options)."""
    import json

    from .._version import __version__

    record = {"segslip": __version__, "leg": leg.to_dict(), "ground": (ground or Ground()).to_dict(),
              "robot": robot.si_record(), "segment_mass_ratio": d.segment_mass / d.mass,
              "gait": None if gait is None else {"touchdown_angle_deg": gait.touchdown_angle_deg,
                                                 "apex_height": gait.apex_height, "apex_speed": gait.apex_speed}}
    return json.dumps(record, default=float).replace("--", "- -")  # "--" may not appear in a comment


def _rod_inertia(mass: float, length: float, ex: float, ez: float) -> str:
    """Full inertia (ixx iyy izz ixy ixz iyz) of a thin rod along (ex, 0, ez) about its centre."""
    i = mass * length**2 / 12.0
    eps = 1e-9 * mass * length**2  # along the rod: positive, as MuJoCo requires
    # I = i (1 - e e^T) + eps e e^T
    ixx = i * (1 - ex * ex) + eps * ex * ex
    izz = i * (1 - ez * ez) + eps * ez * ez
    ixz = (eps - i) * ex * ez
    return _v(ixx, i, izz, 0.0, ixz, 0.0)


def _keyframe(d: MjcfDesign, gait, leg, angle: float) -> list[str]:
    """The gait's apex: the hip at the apex height, moving at the apex speed, the leg at
    the touchdown angle and at rest."""
    l0 = d.leg_length
    rate = math.sqrt(d.gravity * l0)
    qpos = [0.0, gait.apex_height * l0, angle]
    qvel = [gait.apex_speed * rate, 0.0, 0.0]
    if d.kind == "straight":
        qpos.append(0.0)
    else:
        qpos.append(d.knee_angle)
    qvel.append(0.0)
    return ['  <keyframe>',
            f'    <key name="apex" qpos="{_v(*qpos)}" qvel="{_v(*qvel)}" ctrl="{_f(angle)}"/>',
            '  </keyframe>']

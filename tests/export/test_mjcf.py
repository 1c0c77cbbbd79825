"""The exported MuJoCo model compiles, and its parameters read back from ``MjModel``
equal the design in SI.

Independent route: every expected value is computed here from the closed forms of
docs/model.md ("Legs", "Stiffness normalisation", "Dampers", "Units"), from the leg's
settings alone, not from the exporter nor from ``design_in_si``; the geometry is read
from MuJoCo's own kinematics (``mj_forward``), not from the XML text.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import segslip
from segslip.export import to_mjcf
from segslip.model import Ground, build_leg

mujoco = pytest.importorskip("mujoco")

ROBOT = segslip.Robot(mass=20.0, leg_length=0.5, leg_stiffness=7848.0)  # the tutorial's robot, r = 20
R = ROBOT.relative_stiffness
M, L0, G = ROBOT.mass, ROBOT.leg_length, ROBOT.gravity
#: the model is written with repr() of each float: read back to the last bits (a few
#: roundings in MuJoCo's compiler and in the closed forms here)
RTOL = 1e-12
#: geometry goes through MuJoCo's kinematics (quaternions, sums of frame offsets)
GEOMETRY_RTOL = 1e-9

DESIGNS = [
    ("straight", {}),
    ("linear-knee", {"normalization": "touchdown"}),
    ("linear-knee", {"normalization": "knee", "segment_ratio": 0.8, "knee_angle": 120.0, "p1": 0.4, "p2": 0.7}),
    ("rotational-knee", {"normalization": "touchdown", "segment_ratio": 1.2, "knee_angle": 100.0}),
    ("rotational-knee", {"normalization": "knee", "knee_angle": 115.0}),
]
IDS = [f"{kind}-{extra.get('normalization', 'none')}" for kind, extra in DESIGNS]


def _leg(kind, extra):
    return build_leg({"leg": kind, "stiffness": R, "damping_ratio": 0.15, **extra})


def _compiled(kind, extra, ratio=2e-3, ground=None):
    leg = _leg(kind, extra)
    xml = to_mjcf(leg, ROBOT, None, ground, segment_mass_ratio=ratio)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)  # at qpos0: the leg at rest and vertical
    return leg, model, data


def _closed_forms(kind, extra):
    """The design in l0 units from docs/model.md, from the settings alone."""
    values = {"segment_ratio": 1.0, "knee_angle": 110.0, "p1": 0.3, "p2": 0.6, "normalization": "touchdown",
              **extra}
    lam, phi0 = values["segment_ratio"], math.radians(values["knee_angle"])
    l2 = 1.0 / math.sqrt(lam**2 + 1.0 - 2.0 * lam * math.cos(phi0))
    l1 = lam * l2
    out = {"l1": l1, "l2": l2, "phi0": phi0}
    zeta = 0.15
    if kind == "linear-knee":
        a, c = values["p1"] * l1, values["p2"] * l2
        lk0 = math.sqrt(a * a + c * c - 2 * a * c * math.cos(phi0))
        rate = values["p1"] * values["p2"] / lk0  # dlk/dl at l = 1 = a c / (l1 l2 lk0)
        rk = R / rate**2 if values["normalization"] == "touchdown" else R
        r_td = rk * rate**2
        out.update(a=a, c=c, lk0=lk0, spring=rk, damper=2 * zeta * math.sqrt(r_td) / rate**2)
    elif kind == "rotational-knee":
        lever = l1 * l2 * math.sin(phi0)  # 1 / (dphi/dl at l = 1)
        spring = R * lever**2 if values["normalization"] == "touchdown" else R
        r_td = spring / lever**2
        out.update(spring=spring, damper=2 * zeta * math.sqrt(r_td) * lever**2)
    else:
        out.update(spring=R, damper=2 * zeta * math.sqrt(R))
    return out


@pytest.mark.parametrize("kind, extra", DESIGNS, ids=IDS)
def test_the_model_compiles_with_the_named_parts(kind, extra):
    _, model, _ = _compiled(kind, extra)
    names = {"rootx", "rootz", "hip"} | ({"leg"} if kind == "straight" else {"knee"})
    for name in names:
        assert model.joint(name).id >= 0
    assert model.geom("foot").id >= 0 and model.actuator("hip_servo").id >= 0
    if kind == "linear-knee":
        assert model.tendon("knee_spring").id >= 0
        assert {model.site("thigh_spring").id, model.site("shank_spring").id} == {0, 1}
    assert model.nu == 1 and model.nq == 4 and model.nv == 4  # planar: x, z, hip, leg or knee


@pytest.mark.parametrize("kind, extra", DESIGNS, ids=IDS)
def test_parameters_read_back_equal_the_design_in_si(kind, extra):
    ratio = 2e-3
    leg, model, data = _compiled(kind, extra, ratio)
    expect = _closed_forms(kind, extra)
    force, length, time = M * G, L0, math.sqrt(L0 / G)
    # the body's mass, and each segment's = segment_mass_ratio x the body's
    assert model.body("body").mass[0] == pytest.approx(M, rel=RTOL)
    segments = ["leg_upper", "leg_lower"] if kind == "straight" else ["thigh", "shank"]
    masses = [model.body(name).mass[0] for name in segments]
    if kind == "straight":  # one segment, its two halves
        assert sum(masses) == pytest.approx(ratio * M, rel=RTOL)
    else:
        assert masses == pytest.approx([ratio * M, ratio * M], rel=RTOL)
    # the leg at qpos0 is at rest and vertical: the foot's bottom is l0 below the hip
    hip = data.xanchor[model.joint("hip").id]
    foot = data.geom_xpos[model.geom("foot").id] - np.array([0.0, 0.0, model.geom("foot").size[0]])
    assert np.linalg.norm(foot - hip) == pytest.approx(L0, rel=GEOMETRY_RTOL)
    assert foot[0] == pytest.approx(hip[0], abs=1e-12 * L0)
    if kind == "straight":
        joint = model.joint("leg")
        assert joint.stiffness[0] == pytest.approx(expect["spring"] * force / length, rel=RTOL)
        assert ROBOT.leg_stiffness == pytest.approx(joint.stiffness[0], rel=RTOL)
        assert model.qpos_spring[joint.qposadr[0]] == 0.0
        assert model.dof_damping[joint.dofadr[0]] == pytest.approx(expect["damper"] * M / time, rel=RTOL)
        return
    knee = data.xanchor[model.joint("knee").id]
    assert np.linalg.norm(knee - hip) == pytest.approx(expect["l1"] * L0, rel=GEOMETRY_RTOL)
    assert np.linalg.norm(foot - knee) == pytest.approx(expect["l2"] * L0, rel=GEOMETRY_RTOL)
    joint = model.joint("knee")
    # the knee's position is the internal angle: phi0 at qpos0
    assert model.qpos0[joint.qposadr[0]] == pytest.approx(expect["phi0"], rel=RTOL)
    if kind == "linear-knee":
        tendon = model.tendon("knee_spring")
        thigh_end = data.site_xpos[model.site("thigh_spring").id]
        shank_end = data.site_xpos[model.site("shank_spring").id]
        assert np.linalg.norm(thigh_end - knee) == pytest.approx(expect["a"] * L0, rel=GEOMETRY_RTOL)
        assert np.linalg.norm(shank_end - knee) == pytest.approx(expect["c"] * L0, rel=GEOMETRY_RTOL)
        assert data.ten_length[tendon.id] == pytest.approx(expect["lk0"] * L0, rel=GEOMETRY_RTOL)
        # springlength is a dead band [low, high] in MuJoCo 3; both ends are the rest length
        assert list(model.tendon_lengthspring[tendon.id]) == pytest.approx([expect["lk0"] * L0] * 2, rel=RTOL)
        assert model.tendon_stiffness[tendon.id] == pytest.approx(expect["spring"] * force / length, rel=RTOL)
        assert model.tendon_damping[tendon.id] == pytest.approx(expect["damper"] * M / time, rel=RTOL)
        assert joint.stiffness[0] == 0.0 and model.dof_damping[joint.dofadr[0]] == 0.0
    else:
        assert joint.stiffness[0] == pytest.approx(expect["spring"] * force * length, rel=RTOL)
        assert model.qpos_spring[joint.qposadr[0]] == pytest.approx(expect["phi0"], rel=RTOL)
        # N m s/rad: torque per angular speed, m g l0 sqrt(l0/g)
        assert model.dof_damping[joint.dofadr[0]] == pytest.approx(expect["damper"] * force * length * time,
                                                                   rel=RTOL)


@pytest.mark.parametrize("kind, extra", DESIGNS[1:2] + DESIGNS[3:4], ids=["linear-knee", "rotational-knee"])
def test_the_knee_opens_with_its_position_by_the_law_of_cosines(kind, extra):
    """Moving the knee joint by delta changes the hip-foot distance to l(phi0 + delta)."""
    _, model, data = _compiled(kind, extra)
    expect = _closed_forms(kind, extra)
    knee = model.joint("knee")
    for delta in (-0.3, 0.2):
        data.qpos[:] = model.qpos0
        data.qpos[knee.qposadr[0]] += delta
        mujoco.mj_kinematics(model, data)
        # the point of the shank at distance l2 from the knee (the foot point of the leg at rest)
        foot_centre = data.geom_xpos[model.geom("foot").id]
        radius = model.geom("foot").size[0]
        shank_axis = data.geom_xmat[model.geom("foot").id].reshape(3, 3) @ np.array([0.0, 0.0, -radius])
        hip = data.xanchor[model.joint("hip").id]
        length = np.linalg.norm(foot_centre + shank_axis - hip)
        phi = expect["phi0"] + delta
        l1, l2 = expect["l1"], expect["l2"]
        assert length == pytest.approx(L0 * math.sqrt(l1**2 + l2**2 - 2 * l1 * l2 * math.cos(phi)), rel=1e-9)


def test_the_gait_sets_the_keyframe_and_the_servo_target():
    leg = _leg("straight", {})
    gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
    model = mujoco.MjModel.from_xml_string(to_mjcf(leg, ROBOT, gait))
    key = model.key("apex")
    angle = math.radians(gait.touchdown_angle_deg)
    # qpos: rootx, rootz [m], hip [rad], leg; qvel: the apex speed in m/s
    assert list(key.qpos) == pytest.approx([0.0, 1.05 * L0, angle, 0.0], rel=RTOL)
    assert list(key.qvel) == pytest.approx([1.6 * math.sqrt(G * L0), 0.0, 0.0, 0.0], rel=RTOL)
    assert key.ctrl[0] == pytest.approx(angle, rel=RTOL)


def test_the_ground_sets_the_contact_time_constant():
    """solref = (sqrt(m / k_g), critically damped), k_g = rg/r x r_td x m g / l0."""
    ground = Ground(stiffness_ratio=400.0)
    _, model, _ = _compiled("straight", {}, ground=ground)
    k_g = 400.0 * R * M * G / L0
    assert list(model.pair_solref[0]) == pytest.approx([math.sqrt(M / k_g), 1.0], rel=RTOL)
    assert model.opt.timestep <= math.sqrt(M / k_g) / 2  # MuJoCo asks for timeconst >= 2 timesteps


def test_a_design_without_a_gait_is_refused_with_its_reason():
    leg = _leg("straight", {})
    none = segslip.fixed_point(leg, speed=1.6, height=0.5)
    assert none.status != "ok"
    with pytest.raises(ValueError, match=r"^gait: the design has no gait to export \(no_fixed_point: "):
        to_mjcf(leg, ROBOT, none)


def test_a_leg_of_another_stiffness_than_the_robot_is_refused():
    with pytest.raises(ValueError, match="disagrees with the robot's r"):
        to_mjcf(segslip.StraightLeg(25.0), ROBOT)


def test_segment_mass_ratio_is_the_declared_setting():
    from segslip.model import options

    setting = options.SETTINGS["segment_mass_ratio"]
    _, model, _ = _compiled("linear-knee", {}, ratio=None)
    assert model.body("thigh").mass[0] == pytest.approx(setting.default * M, rel=RTOL)
    with pytest.raises(ValueError, match=r"segment_mass_ratio must be in \(0, 0.5\], got 0.7"):
        to_mjcf(_leg("straight", {}), ROBOT, segment_mass_ratio=0.7)


def test_the_file_records_what_produced_it():
    """Every result records its options: the XML's comment holds the leg, ground, robot and
    segment mass ratio as JSON, the leg's equal to the design's own record."""
    import json
    import re

    leg = _leg("linear-knee", {})
    xml = to_mjcf(leg, ROBOT, None, Ground(stiffness_ratio=1e4), segment_mass_ratio=3e-4)
    record = json.loads(re.search(r"<!-- (.*) -->", xml).group(1))
    assert record["leg"] == json.loads(json.dumps(leg.to_dict()))
    assert record["ground"]["stiffness_ratio"] == 1e4 and record["segment_mass_ratio"] == pytest.approx(3e-4)
    assert record["robot"] == ROBOT.si_record()

"""A robot in the sweep spec: the gait given in SI, converted once, and the SI companions
of the stored outputs (issue 12, item 2).

Independent routes: the conversions are written here from their definitions (docs/model.md
"Units": length l0, time sqrt(l0/g), speed sqrt(g l0), force m g, energy m g l0, power
m g sqrt(g l0), r = k l0/(m g)), never read from segslip. The "binary robot" below has a
mass, leg length and gravity that are powers of two (0.5 kg, 0.25 m, 16 m/s^2), so every
unit is a power of two and every conversion is exact in floating point: its SI spec and
its dimensionless twin must give bit-equal stores, and its companions must convert back
bit for bit.
"""

import json
import math

import numpy as np
import pytest

from segslip.model import Robot
from segslip.sweep import SweepSpec, load_spec, open_store, run_sweep

# the binary robot: r = k l0/(m g) = 640 * 0.25 / (0.5 * 16) = 20 exactly
MASS, LEG, GRAVITY, K = 0.5, 0.25, 16.0, 640.0
BINARY_ROBOT = {"mass": MASS, "leg_length": LEG, "leg_stiffness": K, "gravity": GRAVITY}
SPEED_MPS, HEIGHT_M = 3.2, 0.2625  # 1.6 sqrt(g l0) and 1.05 l0
AXES = {"segment_ratio": [0.8, 1.25], "knee_angle": [100.0, 125.0]}

# the tutorial's robot (docs/tutorial.md): nothing about it is a power of two
TUTORIAL = {"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0}


def units_from_definitions(mass, leg_length, gravity):
    """The SI value of one model unit of each quantity (docs/model.md "Units")."""
    return {"length": leg_length, "time": math.sqrt(leg_length / gravity), "speed": math.sqrt(gravity * leg_length),
            "force": mass * gravity, "energy": mass * gravity * leg_length,
            "power": mass * gravity * math.sqrt(gravity * leg_length), "torque": mass * gravity * leg_length}


#: every SI companion a sweep stores -> (its dimensionless output, its quantity), written out here
COMPANIONS = {
    "apex_height_m": ("apex_height", "length"), "apex_speed_mps": ("apex_speed", "speed"),
    "fall_time_s": ("fall_time", "time"), "stance_time_s": ("stance_time", "time"),
    "rise_time_s": ("rise_time", "time"), "stride_time_s": ("stride_time", "time"),
    "stride_length_m": ("stride_length", "length"), "mean_speed_mps": ("mean_speed", "speed"),
    "peak_force_n": ("peak_force", "force"), "min_leg_length_m": ("min_leg_length", "length"),
    "thigh_length_m": ("thigh_length", "length"), "shank_length_m": ("shank_length", "length"),
    "leg_loss_j": ("leg_loss", "energy"), "ground_damping_loss_j": ("ground_damping_loss", "energy"),
    "ground_stored_j": ("ground_stored", "energy"), "ground_work_j": ("ground_work", "energy"),
    "ground_loss_j": ("ground_loss", "energy"),
}
DERIVED = ("energy_per_stride_j", "mean_power_w")


def si_table(**gait):
    return {"robot": dict(BINARY_ROBOT), "leg": {"kind": "linear-knee", "damping_ratio": 0.1}, "gait": gait,
            "axes": dict(AXES)}


@pytest.fixture(scope="module")
def twin_stores(tmp_path_factory):
    """The binary robot's SI spec and its dimensionless twin, each run into a store."""
    folder = tmp_path_factory.mktemp("robot")
    si_spec = SweepSpec.from_dict(si_table(speed_mps=SPEED_MPS, height_m=HEIGHT_M))
    # the twin, converted here: speed / sqrt(g l0), height / l0, r = k l0 / (m g)
    twin = SweepSpec.from_dict({"leg": {"kind": "linear-knee", "damping_ratio": 0.1,
                                        "stiffness": K * LEG / (MASS * GRAVITY)},
                                "gait": {"speed": SPEED_MPS / math.sqrt(GRAVITY * LEG), "height": HEIGHT_M / LEG},
                                "axes": dict(AXES)})
    run_sweep(si_spec, folder / "si.zarr", workers=1, progress=False)
    run_sweep(twin, folder / "twin.zarr", workers=1, progress=False)
    return si_spec, twin, open_store(folder / "si.zarr"), open_store(folder / "twin.zarr")


def test_si_spec_converts_the_gait_once_to_the_twins_values(twin_stores):
    """The SI spec's dimensionless gait and r equal the twin's, converted in this test
    from the definitions (exact for the binary robot: every unit is a power of two)."""
    si_spec, twin, _, _ = twin_stores
    assert si_spec.fixed_values["speed"] == twin.fixed_values["speed"] == 1.6
    assert si_spec.fixed_values["height"] == twin.fixed_values["height"] == 1.05
    assert si_spec.fixed_values["stiffness"] == twin.fixed_values["stiffness"] == 20.0
    assert si_spec.point((1, 1)) == twin.point((1, 1))


def test_si_store_and_twin_store_have_bit_equal_dimensionless_variables(twin_stores):
    """Every variable of the twin's store is in the SI store, bit for bit (same inputs,
    same solver); the SI store adds exactly the SI companions."""
    _, _, si_data, twin_data = twin_stores
    assert int((twin_data["status"].values == 0).sum()) == 4  # every design has its gait
    for name in twin_data.data_vars:
        np.testing.assert_array_equal(si_data[name].values, twin_data[name].values, err_msg=name)
    for axis in twin_data.coords:
        np.testing.assert_array_equal(si_data[axis].values, twin_data[axis].values)
    assert set(si_data.data_vars) - set(twin_data.data_vars) == set(COMPANIONS) | set(DERIVED)


def test_si_companions_convert_back_exactly(twin_stores):
    """Each companion divided by its unit (from the definitions) is its dimensionless
    output bit for bit; energy per stride is the stride's loss (leg + ground, eq. 17's
    numerator) in m g l0, mean power that loss over the stride time in m g sqrt(g l0)."""
    _, _, si_data, _ = twin_stores
    unit = units_from_definitions(MASS, LEG, GRAVITY)
    for si_name, (name, quantity) in COMPANIONS.items():
        np.testing.assert_array_equal(si_data[si_name].values / unit[quantity], si_data[name].values, err_msg=si_name)
        assert si_data[si_name].attrs["units"] in {"m", "s", "m/s", "N", "J"}
    loss = si_data["leg_loss"].values + si_data["ground_loss"].values
    np.testing.assert_array_equal(si_data["energy_per_stride_j"].values / unit["energy"], loss)
    np.testing.assert_array_equal(si_data["mean_power_w"].values / unit["power"], loss / si_data["stride_time"].values)
    assert si_data["mean_power_w"].attrs["units"] == "W"


def test_store_records_the_robot_and_the_si_inputs(twin_stores):
    """The store's attributes carry the robot (settings by their names) and the gait as
    given in SI; a spec without a robot records none (its canonical form, and so its
    hash, is what it was before robots existed)."""
    _, twin, si_data, twin_data = twin_stores
    settings = json.loads(si_data.attrs["options"])
    assert {k: settings[k] for k in BINARY_ROBOT} == BINARY_ROBOT
    assert settings["speed_mps"] == SPEED_MPS and settings["height_m"] == HEIGHT_M
    spec = json.loads(si_data.attrs["spec"])
    assert spec["robot"] == BINARY_ROBOT and spec["si_gait"] == {"speed_mps": SPEED_MPS, "height_m": HEIGHT_M}
    assert "robot" not in json.loads(twin_data.attrs["spec"]) and "mass" not in json.loads(twin_data.attrs["options"])
    assert "robot" not in twin.to_dict() and "si_gait" not in twin.to_dict()


def test_tutorial_robot_companions_match_the_definitions():
    """For a robot whose units are not exact in binary, each companion equals its output
    times the unit from the definitions to rounding: segslip's unit is a product of
    powers (up to 3 roundings), the test's another (up to 3), the product one more, so
    they agree to 8 eps < 2e-15 relative."""
    spec = SweepSpec.create(fixed={"speed_mps": 3.5, "height_m": 0.525}, axes={"knee_angle": [105.0]},
                            robot=TUTORIAL)
    data = run_sweep(spec, None, workers=1, progress=False).dataset
    unit = units_from_definitions(20.0, 0.5, 9.81)
    assert data["status"].values[0] == 0
    for si_name, (name, quantity) in COMPANIONS.items():
        np.testing.assert_allclose(data[si_name].values, data[name].values * unit[quantity], rtol=2e-15, atol=0,
                                   err_msg=si_name)
    # the fixed point keeps its apex: the apex speed in SI is the speed asked for
    np.testing.assert_allclose(data["apex_speed_mps"].values, 3.5, rtol=1e-11)  # the fixed point's 1e-11


#: the internal loads' SI companions -> (their dimensionless output, quantity), written out here
LOAD_COMPANIONS = {"peak_knee_torque_nm": ("peak_knee_torque", "torque"),
                   "peak_thigh_axial_n": ("peak_thigh_axial", "force"),
                   "peak_shank_axial_n": ("peak_shank_axial", "force")}


def test_internal_loads_have_si_companions_in_a_robot_store(tmp_path):
    """Issue 28 item 6: a robot store swept with the internal loads stores each load in SI
    too; for the binary robot every unit is a power of two, so each companion divided by
    its unit from the definitions (torque m g l0, force m g) is the load bit for bit. The
    store is read through the verifying reader."""
    spec = SweepSpec.from_dict({**si_table(speed_mps=SPEED_MPS, height_m=HEIGHT_M),
                                "options": {"internal_loads": True}})
    run_sweep(spec, tmp_path / "loads.zarr", workers=1, progress=False)
    data = open_store(tmp_path / "loads.zarr")
    unit = units_from_definitions(MASS, LEG, GRAVITY)
    assert int((data["status"].values == 0).sum()) == 4
    for si_name, (name, quantity) in LOAD_COMPANIONS.items():
        assert np.isfinite(data[name].values).all(), name
        np.testing.assert_array_equal(data[si_name].values / unit[quantity], data[name].values, err_msg=si_name)
        assert data[si_name].attrs["units"] == {"torque": "N m", "force": "N"}[quantity]
    # without the loads asked for, no load companion is stored
    plain = SweepSpec.from_dict(si_table(speed_mps=SPEED_MPS, height_m=HEIGHT_M))
    assert not set(LOAD_COMPANIONS) & set(plain.outputs)


def test_si_axes_are_converted_value_by_value():
    """An axis given in SI becomes the dimensionless axis, each value divided by its unit
    (the binary robot: exactly); the axis as given is recorded."""
    spec = SweepSpec.create(fixed={"height_m": HEIGHT_M}, axes={"speed_mps": [2.0, 3.2, 4.0]}, robot=BINARY_ROBOT)
    assert spec.axis_names == ("speed",)
    assert spec.axes[0].values == tuple(v / math.sqrt(GRAVITY * LEG) for v in (2.0, 3.2, 4.0)) == (1.0, 1.6, 2.0)
    assert dict(spec.si_gait)["speed_mps"].values == (2.0, 3.2, 4.0)
    assert spec.settings()["speed_mps"] == "axis"
    # replace() keeps the robot and passes the SI inputs on as given
    again = spec.replace(options={"form": "literal"})
    assert again.robot == spec.robot and again.si_gait == spec.si_gait and again.axes == spec.axes


def test_the_robot_from_a_toml_file(tmp_path):
    """load_spec reads [robot] and the SI gait (the tutorial's robot: r = 7848 * 0.5 /
    (20 * 9.81) = 20 to rounding, gravity defaulting to 9.81)."""
    path = tmp_path / "robot.toml"
    path.write_text("[robot]\nmass = 20.0\nleg_length = 0.5\nleg_stiffness = 7848.0\n"
                    "[gait]\nspeed_mps = 3.5\nheight_m = 0.525\n[axes]\nknee_angle = [100, 110]\n")
    spec = load_spec(path)
    assert spec.robot == Robot(20.0, 0.5, 7848.0, 9.81)
    assert math.isclose(spec.fixed_values["stiffness"], 7848.0 * 0.5 / (20.0 * 9.81), rel_tol=1e-15)
    assert math.isclose(spec.fixed_values["speed"], 3.5 / math.sqrt(9.81 * 0.5), rel_tol=4e-16)  # 2 roundings
    assert math.isclose(spec.fixed_values["height"], 1.05, rel_tol=2.3e-16)  # one rounding


@pytest.mark.parametrize("table,message", [
    ({"robot": {**TUTORIAL, "leg_length": 0}},
     r"^\[robot\] leg_length must be > 0, got 0 \(valid range: \(0, inf\)\)$"),
    ({"robot": {**TUTORIAL, "mass": -1}}, r"^\[robot\] mass must be > 0, got -1"),
    ({"gait": {"speed_mps": 3.5}}, r"^\[gait\] speed_mps is in m/s and needs a robot"),
    ({"axes": {"height_m": [0.5, 0.6]}}, r"^\[axes\] height_m is in m and needs a robot"),
    ({"robot": TUTORIAL, "gait": {"speed": 1.5, "speed_mps": 3.5}},
     r"^give either \[gait\] speed or \[gait\] speed_mps, not both"),
    ({"robot": TUTORIAL, "gait": {"height_m": 0.5}, "axes": {"height": [1.0, 1.1]}},
     r"^give either \[axes\] height or \[gait\] height_m, not both"),
    ({"robot": TUTORIAL, "leg": {"stiffness": 25.0}},
     r"^\[leg\] stiffness = 25 disagrees with the robot's \[robot\] leg_stiffness: r = k l0/\(m g\) = 20"),
    ({"robot": {"mass": 20.0}}, r"^\[robot\] mass is given but the robot also needs leg_length, leg_stiffness"),
    ({"robot": {**TUTORIAL, "weight": 3}}, r"^\[robot\] unknown key\(s\) \['weight'\]"),
    ({"robot": TUTORIAL, "axes": {"stiffness": [10, 20]}}, r"^\[axes\] stiffness cannot be swept with a robot"),
    ({"robot": TUTORIAL, "leg": {"kind": "rotational-knee", "normalization": "knee"}},
     r"^\[robot\] leg_stiffness \[N/m\] cannot give a rotational knee spring's own constant"),
])
def test_bad_robot_input_names_what_was_typed(table, message):
    """Bad robot input: one ValueError naming the TOML key(s) as typed and what is valid."""
    with pytest.raises(ValueError, match=message):
        SweepSpec.from_dict(table)


def test_robot_settings_belong_to_the_robot_argument():
    """A robot setting given as a fixed value or an axis is refused by name (it is the
    robot's, not the leg's), and so is a robot of the wrong type."""
    with pytest.raises(ValueError, match=r"^mass is a setting of the robot: give it in \[robot\]"):
        SweepSpec.create(fixed={"mass": 20.0})
    with pytest.raises(ValueError, match=r"^robot must be a segslip.Robot or a mapping"):
        SweepSpec.create(robot=20.0)
    assert SweepSpec.create(robot=Robot(20.0, 0.5, 7848.0)).robot == Robot(20.0, 0.5, 7848.0)


def test_a_robot_over_a_spec_warns_of_each_si_gait_value_it_makes_another(tmp_path):
    """Route: the units from their definitions: the tutorial's height_m = 0.525 m is
    1.05 l0 for its 0.5 m leg and 0.525/0.45 for the 12 kg robot's 0.45 m leg; its
    speed 3.5 m/s is 3.5/sqrt(g l0) for each. A mass alone changes neither unit (no
    warning); a value given with the new robot is the user's own (no warning for it)."""
    from segslip.sweep._spec import StaleSIWarning

    spec_path = "examples/tutorial_20kg_robot.toml"
    new = {"mass": 12.0, "leg_length": 0.45, "leg_stiffness": 9000.0}
    with pytest.warns(StaleSIWarning) as caught:
        spec = load_spec(spec_path, overrides={"robot": new})
    lines = sorted(str(w.message) for w in caught)
    assert len(lines) == 2
    height, speed = lines[0], lines[1]
    assert height.startswith("[gait] height_m = 0.525 m is the spec's") and "[gait] height_m" in height
    assert f"height {0.525 / 0.45:.4g} leg lengths instead of the spec's {0.525 / 0.5:.4g}" in height
    assert f"speed {3.5 / math.sqrt(9.81 * 0.45):.4g} sqrt(g l0) instead of the spec's " \
           f"{3.5 / math.sqrt(9.81 * 0.5):.4g}" in speed
    # the value used is the one the warning names: the spec's SI value in the new robot's units
    assert spec.fixed_values["height"] == pytest.approx(0.525 / 0.45, rel=1e-15)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_spec(spec_path, overrides={"robot": {"mass": 12.0}})
        with pytest.warns(StaleSIWarning) as caught:
            load_spec(spec_path, overrides={"robot": new, "gait": {"height_m": 0.4725}})
    assert [str(w.message).split()[1] for w in caught] == ["speed_mps"]
    # a spec whose [robot] has no leg length of its own: its SI values meant nothing before
    # the command line's robot, so nothing went stale (and nothing fails)
    partial = tmp_path / "partial.toml"
    partial.write_text('[robot]\nmass = 20.0\n[leg]\nkind = "straight"\n[gait]\nspeed_mps = 3.5\nheight_m = 0.525\n'
                       "[axes]\ndamping_ratio = [0.1, 0.2]\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        spec = load_spec(partial, overrides={"robot": {"leg_length": 0.5, "leg_stiffness": 7848.0}})
    assert spec.fixed_values["height"] == pytest.approx(0.525 / 0.5, rel=1e-15)

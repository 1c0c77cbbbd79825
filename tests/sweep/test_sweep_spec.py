"""Sweep specs: TOML and Python forms agree; every bad spec is refused up front with a
clear one-line error naming the culprit, and nothing is written (segslip.sweep)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from segslip.cli import app
from segslip.sweep import SweepSpec, load_spec

GOOD = """
[leg]
kind = "linear-knee"
stiffness = 20.0
attachment = [0.3, 0.6]
damping_ratio = 0.1
[gait]
speed = 1.6
height = 1.05
[axes]
segment_ratio = { start = 0.5, stop = 2.0, num = 3, scale = "log" }
knee_angle = { start = 80, stop = 140, num = 4 }
"""


def test_toml_equals_python_object(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(GOOD)
    from_toml = load_spec(path)
    direct = SweepSpec.create("linear-knee", fixed={"stiffness": 20.0, "p1": 0.3, "p2": 0.6, "damping_ratio": 0.1,
                                                    "speed": 1.6, "height": 1.05},
                              axes={"segment_ratio": {"start": 0.5, "stop": 2.0, "num": 3, "scale": "log"},
                                    "knee_angle": {"start": 80, "stop": 140, "num": 4}})
    assert from_toml == direct
    assert from_toml.spec_hash() == direct.spec_hash()
    assert from_toml.shape == (3, 4)
    # log axis: geometric spacing, exact ends (closed form of geomspace)
    ratios = np.asarray(from_toml.axes[0].values)
    assert ratios[0] == 0.5 and ratios[-1] == 2.0
    assert ratios[1] == pytest.approx(1.0, rel=1e-15)  # sqrt(0.5 * 2); one rounding of exp/log
    canonical = json.loads(from_toml.canonical_json())
    assert canonical["fixed"]["ground_stiffness_ratio"] == 100.0  # defaults are filled in and recorded


def test_list_axis_and_changed_spec_changes_hash():
    a = SweepSpec.create("straight", axes={"damping_ratio": [0.05, 0.1, 0.2]})
    b = SweepSpec.create("straight", axes={"damping_ratio": [0.05, 0.1, 0.3]})
    assert a.axes[0].values == (0.05, 0.1, 0.2)
    assert a.spec_hash() != b.spec_hash()


BAD = [
    ('[legs]\nkind = "straight"', "unknown section"),
    ('[leg]\nkind = "tripod"', "leg kind"),
    ('[leg]\nkind = "straight"\nsegment_ratio = 1.0', "unknown key 'segment_ratio'"),
    ('[leg]\nkind = "linear-knee"\n[axes]\nheigth = [1.0, 1.1]', "unknown axis 'heigth'"),
    ('[leg]\nkind = "linear-knee"\n[axes]\nknee_angle = { start = 100, stop = 100, num = 5 }', "empty range"),
    ('[leg]\nkind = "linear-knee"\n[axes]\nknee_angle = { start = 100, stop = 120, num = 0 }', "num must be"),
    ('[leg]\nkind = "linear-knee"\n[axes]\nknee_angle = []', "empty list"),
    ('[leg]\nkind = "linear-knee"\n[axes]\nsegment_ratio = { start = -1, stop = 2, num = 3, scale = "log" }',
     "log scale"),
    ('[leg]\nkind = "linear-knee"\n[axes]\nknee_angle = { start = 100, stop = 190, num = 3 }', "knee_angle must be in"),
    ('[leg]\nkind = "linear-knee"\nattachment = [0.3, 1.5]', "attachment p2"),
    ('[leg]\nkind = "linear-knee"\n[gait]\nheight = -1.0', "height must be > 0"),
    ('[leg]\nkind = "linear-knee"\n[options]\nomega_at = "liftoff"', "omega_at"),
    ('[leg]\nkind = "linear-knee"\n[options]\nform = "literal"\nw_omega = -1.0', "w_omega (literal form)"),
    ('[leg]\nkind = "linear-knee"\nknee_angle = 100\n[axes]\nknee_angle = [90, 100]', "both a fixed value"),
    ('[leg]\nkind = "linear-knee"\n[axes]\ndamping = [1, 2]', "only numeric"),
    ('[leg]\nkind = "linear-knee"\n[axes]\nknee_angle = { start = 1, stop = 2, num = 3, step = 1 }', "unknown key"),
    ('[leg\nkind = "straight"', "not valid TOML"),
    ('[ground]\nstiffness_ratio = 0.0', "[ground] stiffness_ratio must be in (0, 1e+20], got 0.0"),
]


@pytest.mark.parametrize("text, message", BAD)
def test_bad_spec_clear_error_nothing_written(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=None) as error:
        load_spec(path)
    assert message in str(error.value)
    store = tmp_path / "out.zarr"
    result = CliRunner().invoke(app, ["sweep", str(path), "--out", str(store)])
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("segslip: error:") and message in lines[0]
    assert not store.exists()


def test_missing_spec_file(tmp_path):
    result = CliRunner().invoke(app, ["sweep", str(tmp_path / "none.toml"), "--out", str(tmp_path / "s.zarr")])
    assert result.exit_code == 2 and "does not exist" in result.stderr
    assert not (tmp_path / "s.zarr").exists()

"""Figures (segslip.plots and ``segslip plot ...``): the data drawn is the data computed,
the geometry drawn obeys the leg's closed forms, and every command writes an image of
the size asked for. Headless: the figures are plain ``matplotlib.figure.Figure``s on the
Agg canvas, and the CLI forces Agg, so no window can open."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

import segslip
from segslip import plots
from segslip.cli import app
from segslip.model import Status

runner = CliRunner()


@pytest.fixture(scope="module")
def knee_leg():
    return segslip.LinearKneeLeg(stiffness=20.0, segment_ratio=1.0, knee_angle=110.0, attachment=(0.3, 0.6),
                                 damping_ratio=0.1)


@pytest.fixture(scope="module")
def knee_stride(knee_leg):
    result = segslip.stride(knee_leg, 1.05, 1.6, 25.0, trajectory=True)
    assert result.ok
    return result


def _line(fig, gid):
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_gid() == gid:
                return line
    raise AssertionError(f"no line with gid {gid!r}")


def test_import_segslip_does_not_import_matplotlib():
    code = "import sys, segslip; sys.exit(1 if 'matplotlib' in sys.modules else 0)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


# ---------------------------------------------------------------- gait

def test_gait_lines_are_the_trajectory(knee_leg, knee_stride):
    fig = plots.plot_gait(knee_leg, knee_stride)
    trajectory = knee_stride.trajectory
    # the arrays are drawn as given: exact equality
    np.testing.assert_array_equal(_line(fig, "hip_path").get_xydata(),
                                  np.column_stack([trajectory["x"], trajectory["y"]]))
    for gid, key in (("leg_force", "leg_force"), ("knee_angle", "knee_angle_deg"), ("knee_torque", "knee_torque")):
        np.testing.assert_array_equal(_line(fig, gid).get_xydata(), np.column_stack([trajectory["t"], trajectory[key]]))
    assert len(fig.axes) == 4
    assert fig.axes[0].get_xlabel() == "x [l0]" and "mg" in fig.axes[1].get_ylabel()


def test_gait_leg_drawing_obeys_the_leg_geometry(knee_leg, knee_stride):
    """Drawn thigh and shank have lengths l1, l2; the angle between them is the knee
    angle of the law of cosines (legs.knee_angle_at); the knee is ahead of the hip-foot
    line; the spring ends sit p1 l1 and p2 l2 from the knee (docs/model.md "Legs" 2)."""
    fig = plots.plot_gait(knee_leg, knee_stride)
    l1, l2 = knee_leg.segment_lengths
    a, c = knee_leg.attachment_lengths
    for name in ("touchdown", "mid-stance", "liftoff"):
        hip, knee = _line(fig, f"leg_{name}:thigh").get_xydata()
        knee2, foot = _line(fig, f"leg_{name}:shank").get_xydata()
        np.testing.assert_allclose(knee, knee2, atol=0)
        # circle intersection in double precision: 1e-12 on lengths of order 0.7
        assert np.hypot(*(knee - hip)) == pytest.approx(l1, abs=1e-12)
        assert np.hypot(*(foot - knee)) == pytest.approx(l2, abs=1e-12)
        u, v = hip - knee, foot - knee
        drawn = math.degrees(math.acos(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v))))
        # acos near 80-110 deg is well conditioned: 1e-8 deg covers the rounding
        assert drawn == pytest.approx(float(knee_leg.knee_angle_at(np.hypot(*(foot - hip)))), abs=1e-8)
        # forward: the knee is on the +x side of the hip-foot line (cross product sign)
        along = foot - hip
        assert along[0] * (knee - hip)[1] - along[1] * (knee - hip)[0] > 0
        spring = _line(fig, f"leg_{name}:spring").get_xydata()
        assert np.hypot(*(spring[0] - knee)) == pytest.approx(a, abs=1e-12)  # rounding only
        assert np.hypot(*(spring[-1] - knee)) == pytest.approx(c, abs=1e-12)  # rounding only


def test_knee_side_backward_mirrors_the_knee():
    hip, foot = np.array([0.0, 1.0]), np.array([0.2, 0.1])
    forward = plots.knee_position(hip, foot, 0.6, 0.6, "forward")
    backward = plots.knee_position(hip, foot, 0.6, 0.6, "backward")
    # mirror images in the hip-foot line: their midpoint is on it (exact up to rounding)
    middle = (forward + backward) / 2
    along = foot - hip
    assert abs(along[0] * (middle - hip)[1] - along[1] * (middle - hip)[0]) < 1e-14
    assert forward[0] > backward[0]
    with pytest.raises(ValueError, match="knee side"):
        plots.knee_position(hip, foot, 0.6, 0.6, "sideways")


def test_gait_of_a_straight_leg_shows_leg_length():
    leg = segslip.StraightLeg(20.0)
    result = segslip.stride(leg, 1.05, 1.6, 25.0, trajectory=True)
    fig = plots.plot_gait(leg, result)
    np.testing.assert_array_equal(_line(fig, "leg_length").get_ydata(), result.trajectory["leg_length"])
    # the straight leg is drawn as one bar of the leg length (no knee)
    hip, foot = _line(fig, "leg_touchdown:leg").get_xydata()
    # touchdown happens at free length 1 (docs/model.md); 1e-9 covers the event location
    assert np.hypot(*(hip - foot)) == pytest.approx(1.0, abs=1e-9)


def test_gait_into_given_axes(knee_leg, knee_stride):
    from matplotlib.figure import Figure

    fig = Figure()
    axes = fig.subplots(2, 2)
    assert plots.plot_gait(knee_leg, knee_stride, axes=axes) is fig
    single = Figure().subplots()
    assert plots.plot_gait(knee_leg, knee_stride, axes=single) is single.figure


def test_gait_without_trajectory_is_bad_input(knee_leg):
    result = segslip.stride(knee_leg, 1.05, 1.6, 25.0)
    with pytest.raises(ValueError, match="trajectory"):
        plots.plot_gait(knee_leg, result)


# ---------------------------------------------------------------- legs

def test_legs_curves_are_the_force_law_and_its_slope(knee_leg):
    legs = [segslip.StraightLeg(20.0), knee_leg, segslip.RotationalKneeLeg(20.0, 1.0, 110.0)]
    fig = plots.plot_legs(legs)
    for i, leg in enumerate(legs):
        lengths, forces = leg.force_length_curve(300)
        np.testing.assert_array_equal(_line(fig, f"force:{i}").get_xydata(), np.column_stack([lengths, forces]))
        drawn = _line(fig, f"stiffness:{i}").get_xydata()
        # independent route: central differences of the force law, step 1e-6, error ~ h^2 F''' ~ 1e-9
        h = 1e-6
        inner = lengths[1:-1]
        slope = -(np.asarray(leg.force(inner + h)) - np.asarray(leg.force(inner - h))) / (2 * h)
        np.testing.assert_allclose(drawn[1:-1, 1], slope, rtol=1e-6, atol=1e-6)  # FD truncation+rounding
    # touchdown normalisation: every design has -dF/dl = r at l = 1 (docs/model.md)
    for i in range(3):
        assert _line(fig, f"stiffness:{i}").get_ydata()[-1] == pytest.approx(20.0, rel=1e-9)  # closed form


# ---------------------------------------------------------------- families

def _fold_family():
    """A family in segslip's own columns (``FAMILY_COLUMNS``) through a fold: the
    varied speed u^2 + 1 turns back at u = 0 (the row marked ``point = "fold"``);
    eigenvalue 0.5 + u (stable for u < 0.5); one row marked as a period doubling."""
    from segslip.gaits import FAMILY_COLUMNS, GaitTable

    rows = []
    for k, u in enumerate(np.linspace(-1.0, 1.0, 21)):
        row = dict.fromkeys(FAMILY_COLUMNS)
        row.update(branch=0, point="fold" if k == 10 else ("period_doubling" if k == 3 else "regular"),
                   parameter="speed", value=1.0 + u * u, apex_height=1.0 + u, touchdown_angle_deg=20 + 5 * u,
                   energy=2.33, eigenvalue=0.5 + u, stable=bool(abs(0.5 + u) < 1.0))
        rows.append(row)
    meta = {"leg": segslip.LinearKneeLeg(20.0).to_dict(), "given": {"energy": 2.33}}
    return GaitTable(tuple(FAMILY_COLUMNS), tuple(rows), meta)


def test_family_branches_and_marked_points():
    """The drawn points are the rows given (exact); markers sit on the rows whose
    ``point`` column names them; the title names the leg and the energy."""
    table = _fold_family()
    rows = table.to_rows()
    fig = plots.plot_family(table)
    # the fold row is u = 0: speed 1, height 1 (exact grid point)
    np.testing.assert_array_equal(_line(fig, "fold").get_xydata(), [[1.0, 1.0]])
    np.testing.assert_array_equal(_line(fig, "period_doubling").get_xydata(),
                                  [[rows[3]["value"], rows[3]["apex_height"]]])
    stable_points, unstable_points = set(), set()
    for line in fig.axes[0].get_lines():
        gid = line.get_gid() or ""
        if gid.startswith("branch:stable"):
            assert line.get_linestyle() == "-"
            stable_points |= {tuple(p) for p in line.get_xydata()}
        elif gid.startswith("branch:unstable"):
            assert line.get_linestyle() == "--"
            unstable_points |= {tuple(p) for p in line.get_xydata()}
    for row in rows:
        assert (row["value"], row["apex_height"]) in (stable_points if row["stable"] else unstable_points)
    np.testing.assert_array_equal(_line(fig, "eigenvalue").get_ydata(), [r["eigenvalue"] for r in rows])
    title = fig.get_suptitle()
    assert "linear knee leg" in title and "r = 20" in title and "E = 2.33" in title
    assert "speed" in fig.axes[0].get_xlabel()


def test_family_eigenvalue_ticks_are_plain_numbers():
    """Past |eig| = 10 the eigenvalue axis is symlog; its tick labels are the tick
    values written as plain numbers (no "10^0" mathtext)."""
    table = _fold_family()
    rows = [dict(r, eigenvalue=-(10.0 ** (k / 4))) for k, r in enumerate(table.to_rows())]
    fig = plots.plot_family(rows)
    ax = fig.axes[1]
    assert ax.get_yscale() == "symlog"
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert labels and all("^" not in text and "$" not in text for text in labels)
    for tick, text in zip(ax.get_yticks(), (t.get_text() for t in ax.get_yticklabels())):
        if text:
            assert float(text.replace("\u2212", "-")) == pytest.approx(tick)  # the label is the value


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_read_family_reads_what_segslip_family_writes(tmp_path, suffix):
    """Round trip through the gaits writer (``GaitTable.to_csv``/``to_json``): every
    row comes back with its type (CSV keeps 17 significant digits: exact floats)."""
    table = _fold_family()
    path = tmp_path / f"family{suffix}"
    (table.to_csv if suffix == ".csv" else table.to_json)(path)
    back = plots.read_family(path)
    assert back.rows == table.rows
    assert back.meta == (table.meta if suffix == ".json" else {})
    fig = plots.plot_family(back, y="touchdown_angle_deg")
    np.testing.assert_array_equal(_line(fig, "fold").get_xydata(), [[1.0, 20.0]])
    out = tmp_path / "family.png"
    done = runner.invoke(app, ["plot", "family", str(path), "-o", str(out), "--width", "5", "--fig-height", "2.5",
                               "--dpi", "80"])
    assert done.exit_code == 0, done.output
    assert Image.open(out).size == (400, 200)


def test_read_family_refuses_other_formats(tmp_path):
    """Files no segslip writer produces are refused by name, not guessed at."""
    foreign_csv = tmp_path / "foreign.csv"
    foreign_csv.write_text("speed,apex_height\n1,2\n")
    foreign_json = tmp_path / "foreign.json"
    foreign_json.write_text(json.dumps({"rows": [{"speed": 1.0, "apex_height": 2.0}]}))
    text = tmp_path / "family.txt"
    text.write_text("x")
    for path, message in ((foreign_csv, "family columns"), (foreign_json, "not a segslip family"),
                          (text, "must end in .csv or .json")):
        with pytest.raises(ValueError, match=message):
            plots.read_family(path)
    done = runner.invoke(app, ["plot", "family", str(foreign_csv), "-o", str(tmp_path / "f.png")])
    assert done.exit_code == 2 and "family columns" in done.output


# ---------------------------------------------------------------- sweeps

def _sweep_dataset():
    import xarray

    ratio = np.array([0.5, 0.75, 1.0, 1.25, 1.5])
    knee = np.array([70.0, 90.0, 110.0, 130.0, 150.0, 170.0])
    speed = np.array([1.2, 1.6])
    r, k, s = np.meshgrid(ratio, knee, speed, indexing="ij")
    cost = 0.1 + (r - 1.0) ** 2 + ((k - 110.0) / 40.0) ** 2 + 0.01 * s
    status = np.full(cost.shape, Status.OK.code)
    failed = k >= 150.0
    status[failed] = Status.LEG_FOLDED.code
    cost[failed] = np.nan
    # a failed cell whose stored value is finite must still count as failed
    status[0, 0, :] = Status.LIFTOFF_DESCENDING.code
    mobility = np.sin(np.radians(k)) * np.exp(-((r - 0.75) ** 2))
    return xarray.Dataset(
        {"cost_of_locomotion": (("segment_ratio", "knee_angle", "speed"), cost),
         "mobility": (("segment_ratio", "knee_angle", "speed"), mobility),
         "status": (("segment_ratio", "knee_angle", "speed"), status)},
        coords={"segment_ratio": ratio, "knee_angle": knee, "speed": speed})


def test_sweep_heatmap_values_failures_and_optimum():
    ds = _sweep_dataset()
    fig = plots.plot_sweep(ds, "cost_of_locomotion", x="segment_ratio", y="knee_angle", at={"speed": 1.6})
    ax = fig.axes[0]
    meshes = {c.get_gid(): c for c in ax.collections}
    expected = ds["cost_of_locomotion"].sel(speed=1.6).transpose("knee_angle", "segment_ratio").values
    failed = (ds["status"].sel(speed=1.6).transpose("knee_angle", "segment_ratio").values != Status.OK.code)
    drawn = np.ma.masked_array(meshes["values"].get_array()).reshape(expected.shape)
    np.testing.assert_array_equal(np.ma.getmaskarray(drawn), failed)
    np.testing.assert_array_equal(drawn.compressed(), expected[~failed])
    failure = np.ma.masked_array(meshes["failures"].get_array()).reshape(expected.shape)
    np.testing.assert_array_equal(~np.ma.getmaskarray(failure), failed)
    # the minimum of the synthetic cost is at lambda = 1, phi0 = 110 (a grid point)
    np.testing.assert_allclose(_line(fig, "optimum").get_xydata(), [[1.0, 110.0]], atol=0)
    legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert "leg_folded" in legend and "liftoff_descending" in legend
    assert "segment ratio" in ax.get_xlabel() and "[deg]" in ax.get_ylabel()


def test_sweep_mobility_marks_the_maximum_and_contours_work():
    ds = _sweep_dataset()
    fig = plots.plot_sweep(ds, "mobility", at={"speed": 1.2}, kind="contour")
    values = ds["mobility"].sel(speed=1.2).where(ds["status"].sel(speed=1.2) == Status.OK.code)
    best = values.where(values == values.max(), drop=True)
    x, y = _line(fig, "optimum").get_xydata()[0]
    assert (x, y) == (float(best.segment_ratio[0]), float(best.knee_angle[0]))


def test_sweep_needs_the_other_axes_fixed():
    with pytest.raises(ValueError, match="--at"):
        plots.plot_sweep(_sweep_dataset(), "cost_of_locomotion", x="segment_ratio", y="knee_angle")
    with pytest.raises(ValueError, match="not in the store"):
        plots.plot_sweep(_sweep_dataset(), "nope", at={"speed": 1.2})


def test_cli_plot_sweep_reads_a_zarr_store(tmp_path):
    from segslip.sweep import SweepSpec, run_sweep

    store = tmp_path / "sweep.zarr"
    spec = SweepSpec.create(axes={"segment_ratio": [0.8, 1.2], "knee_angle": [100.0, 120.0], "speed": [1.4, 1.6]})
    run_sweep(spec, store, workers=1, progress=False)  # plot sweep reads verified segslip stores only
    plain = tmp_path / "plain.zarr"
    _sweep_dataset().to_zarr(plain, consolidated=False)
    refused = runner.invoke(app, ["plot", "sweep", str(plain), "cost_of_locomotion", "--at", "speed=1.6"])
    assert refused.exit_code == 2 and "not a segslip sweep store" in refused.output
    out = tmp_path / "sweep.png"
    done = runner.invoke(app, ["plot", "sweep", str(store), "cost_of_locomotion", "--at", "speed=1.6",
                               "-o", str(out), "--width", "4", "--fig-height", "3", "--dpi", "100"])
    assert done.exit_code == 0, done.output
    assert Image.open(out).size == (400, 300)
    bad = runner.invoke(app, ["plot", "sweep", str(store), "cost_of_locomotion", "--at", "speed"])
    assert bad.exit_code == 2 and "name=value" in bad.output


# ---------------------------------------------------------------- CLI gait / legs

def test_cli_plot_gait_at_a_given_angle(tmp_path):
    out = tmp_path / "gait.png"
    done = runner.invoke(app, ["plot", "gait", "--angle", "25", "-o", str(out), "--width", "6", "--fig-height", "4",
                               "--dpi", "50"])
    assert done.exit_code == 0, done.output
    image = Image.open(out)
    assert image.size == (300, 200)
    assert np.asarray(image.convert("L")).std() > 0  # not a blank canvas


def test_cli_plot_gait_defaults_to_the_periodic_gait(tmp_path, monkeypatch):
    pytest.importorskip("segslip.gaits")
    drawn = {}
    original = plots.plot_gait

    def spy(leg, result, **kwargs):
        drawn["result"] = result
        return original(leg, result, **kwargs)

    monkeypatch.setattr(plots, "plot_gait", spy)
    out = tmp_path / "gait.png"
    done = runner.invoke(app, ["plot", "gait", "--speed", "1.6", "--height", "1.05", "-o", str(out), "--dpi", "40"])
    assert done.exit_code == 0, done.output
    result = drawn["result"]
    # a fixed point maps the apex to itself (docs/model.md eq. 12): 1e-8 is the solver's tolerance scale
    assert result.apex_height == pytest.approx(1.05, abs=1e-8)
    assert result.apex_speed == pytest.approx(1.6, abs=1e-8)
    assert Image.open(out).size == (280, 200)  # default 7 x 5 in at 40 dpi


def test_cli_plot_legs_and_bad_input(tmp_path):
    out = tmp_path / "legs.png"
    done = runner.invoke(app, ["plot", "legs", "--design", "straight", "--design", "linear-knee:p1=0.3,p2=0.6",
                               "--design", "rotational-knee:knee_angle=120", "-o", str(out), "--dpi", "50"])
    assert done.exit_code == 0, done.output
    assert Image.open(out).size == (350, 180)  # default 7 x 3.6 in at 50 dpi
    for args, message in ((["plot", "legs", "--design", "foo"], "kind must be"),
                          (["plot", "legs", "--design", "linear-knee:p1=2"], "p1"),
                          (["plot", "legs", "-o", str(tmp_path / "x.txt")], "must end in"),
                          (["plot", "gait", "--angle", "95"], "touchdown_angle"),
                          (["plot", "family", str(tmp_path / "missing.csv")], "does not exist")):
        bad = runner.invoke(app, args)
        assert bad.exit_code == 2, (args, bad.output)
        assert message in bad.output
        assert "Traceback" not in bad.output


def test_family_from_segslip_gaits_table(tmp_path):
    gaits = pytest.importorskip("segslip.gaits")
    if not hasattr(gaits, "family"):
        pytest.skip("segslip.gaits.family not available")
    table = gaits.family(segslip.StraightLeg(20.0), "touchdown_angle", 15.0, 35.0, energy=2.33)
    rows = table.to_rows()
    fig = plots.plot_family(rows)
    # the marked points are the rows the family flags (its "point" column), drawn at (value, apex_height)
    for kind in ("fold", "period_doubling"):
        flagged = [(r["value"], r["apex_height"]) for r in rows if r["point"] == kind]
        if flagged:
            np.testing.assert_array_equal(_line(fig, kind).get_xydata(), flagged)
    path = tmp_path / "family.json"
    table.to_json(path)
    out = tmp_path / "family.png"
    done = runner.invoke(app, ["plot", "family", str(path), "-o", str(out), "--dpi", "40"])
    assert done.exit_code == 0, done.output
    assert Image.open(out).size == (280, 128)  # default 7 x 3.2 in at 40 dpi (room for the title)

"""Sweep maps that do not mislead (log axes drawn as log, nearly flat fields labelled
with their spread, ties called ties) and size limits refused before anything is drawn."""

from __future__ import annotations

import numpy as np
import pytest

import segslip
from segslip import plots
from segslip.model import Status


def _dataset(values, xs, ys, x_scale="linear"):
    import xarray

    return xarray.Dataset(
        {"mobility": (("x", "y"), np.asarray(values, float)),
         "status": (("x", "y"), np.full(np.shape(values), Status.OK.code))},
        coords={"x": ("x", np.asarray(xs, float), {"scale": x_scale}), "y": ("y", np.asarray(ys, float))})


def test_log_axis_is_drawn_log_with_geometric_cells():
    """Route: a log-spaced axis (scale attribute "log", as the sweep store writes it) is
    a log axis; each cell's edges are the geometric midpoints of its neighbours, so on
    that axis every cell of an evenly log-spaced grid is equally wide."""
    xs = np.geomspace(0.4, 2.5, 5)
    ds = _dataset(np.arange(15.0).reshape(5, 3), xs, [1.0, 2.0, 3.0], x_scale="log")
    fig = plots.plot_sweep(ds, "mobility", x="x", y="y", optimum=None)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "linear"
    mesh = next(c for c in ax.collections if c.get_gid() == "values")
    edges = np.unique(mesh.get_coordinates()[..., 0])
    widths = np.diff(np.log(edges))
    # geomspace: equal log steps; the edges' log widths are equal to rounding
    np.testing.assert_allclose(widths, widths[0], rtol=1e-12)
    np.testing.assert_allclose(np.sqrt(edges[1:-1] * edges[1:-1]), np.sqrt(xs[:-1] * xs[1:]), rtol=1e-12)
    linear = plots.plot_sweep(_dataset(np.arange(15.0).reshape(5, 3), xs, [1.0, 2.0, 3.0]), "mobility", x="x",
                              y="y", optimum=None)
    assert linear.axes[0].get_xscale() == "linear"


def test_nearly_flat_field_is_labelled_with_its_spread():
    """Route: the field's own least and largest values (0.917 and 0.940, a 2.5 % spread as max/min - 1,
    as on the paper's p1 x p2 mobility map) are printed on the colour bar, and its
    colours span at least FLAT_COLOUR_SPAN of the values, not the whole map."""
    values = np.linspace(0.917, 0.940, 12).reshape(4, 3)
    fig = plots.plot_sweep(_dataset(values, [1, 2, 3, 4], [1, 2, 3]), "mobility", x="x", y="y", optimum=None)
    colorbar_label = fig.axes[1].get_ylabel()
    assert "nearly flat: 0.917 to 0.94 (spread 2.5 %)" in colorbar_label  # 0.940/0.917 - 1
    mesh = next(c for c in fig.axes[0].collections if c.get_gid() == "values")
    span = mesh.norm.vmax - mesh.norm.vmin
    assert span == pytest.approx(0.10 * 0.940, rel=1e-12)  # FLAT_COLOUR_SPAN of the largest |value|
    assert mesh.norm.vmin < 0.917 and mesh.norm.vmax > 0.940
    spread = np.linspace(0.5, 0.9, 12).reshape(4, 3)  # a 44 % spread is not flat: full colour map
    fig = plots.plot_sweep(_dataset(spread, [1, 2, 3, 4], [1, 2, 3]), "mobility", x="x", y="y", optimum=None)
    assert "flat" not in fig.axes[1].get_ylabel()


def test_ties_are_called_ties_not_starred():
    """Route: three cells set to the same largest value in the test; the map dots
    exactly those cells and says "ties"; a single best cell gets the star."""
    values = np.full((4, 3), 0.5)
    tied = [(0, 0), (2, 1), (3, 2)]
    for i, j in tied:
        values[i, j] = 0.9
    xs, ys = np.array([1.0, 2.0, 3.0, 4.0]), np.array([10.0, 20.0, 30.0])
    fig = plots.plot_sweep(_dataset(values, xs, ys), "mobility", x="x", y="y")
    ax = fig.axes[0]
    gids = [line.get_gid() for line in ax.get_lines()]
    assert "optimum" not in gids
    dots = next(line for line in ax.get_lines() if line.get_gid() == "ties").get_xydata()
    assert sorted(map(tuple, dots)) == sorted((xs[i], ys[j]) for i, j in tied)
    assert "ties: 3 cells" in " ".join(t.get_text() for t in ax.get_legend().get_texts())
    values[0, 0] = 0.95
    fig = plots.plot_sweep(_dataset(values, xs, ys), "mobility", x="x", y="y")
    star = next(line for line in fig.axes[0].get_lines() if line.get_gid() == "optimum")
    np.testing.assert_array_equal(star.get_xydata(), [[1.0, 10.0]])


def test_at_must_name_a_finite_grid_value():
    """Route: ``--at knee_angle=nan`` (issue: a traceback) is a ValueError naming it."""
    ds = _dataset(np.ones((2, 2)), [1, 2], [1, 2])
    with pytest.raises(ValueError, match="--at x=nan"):
        plots.sweep_slice(ds, "mobility", at={"x": float("nan")})


@pytest.fixture(scope="module")
def stride():
    leg = segslip.LinearKneeLeg(20.0)
    result = segslip.stride(leg, 1.05, 1.6, 25.0, trajectory=True)
    assert result.ok
    return leg, result


@pytest.mark.parametrize("keywords, names", [
    ({"strides": 200}, ("strides = 200", "limit of 50", "LIMITS['strides']")),
    ({"frames_per_stride": 100000}, ("frames_per_stride = 100000", "LIMITS['frames_per_stride']")),
    ({"strides": 40, "frames_per_stride": 400}, ("frames = strides x frames_per_stride = 40 x 400",
                                                 "LIMITS['frames']")),
    ({"dpi": 5000}, ("pixels", "dpi", "LIMITS['pixels']")),
    ({"dpi": 100000, "size": (4.0, 2.0)}, ("pixels", "LIMITS['pixels']")),
])
def test_animation_limits_are_named_and_checked_first(tmp_path, stride, keywords, names):
    """Route: each limit of ``plots.LIMITS`` exceeded by one keyword; the ValueError
    names the parameter, the limit and how to raise it, and no file is written."""
    leg, result = stride
    path = tmp_path / "run.gif"
    with pytest.raises(ValueError) as error:
        plots.animate(leg, result, path, **keywords)
    for name in names:
        assert name in str(error.value)
    assert not path.exists()


def test_save_refuses_too_many_pixels_and_limits_can_be_raised(tmp_path, monkeypatch):
    """Route: a 1e6-inch-wide figure (issue: ``plot gait --width 1e6``) is refused by
    ``save`` before rendering; raising ``LIMITS["pixels"]`` lets a large figure through."""
    fig = plots.new_figure((2.0, 1.0))
    fig.set_size_inches(1e6, 1.0)
    with pytest.raises(ValueError, match=r"pixels = .* exceeds the limit of .* pixels \(raise segslip\.plots\.LIMITS\['pixels'\]"):
        plots.save(fig, tmp_path / "wide.png", dpi=100)
    assert not (tmp_path / "wide.png").exists()
    fig.set_size_inches(2.0, 1.0)
    monkeypatch.setitem(plots.LIMITS, "pixels", 100)
    with pytest.raises(ValueError, match="limit of 100 pixels"):
        plots.save(fig, tmp_path / "small.png", dpi=100)
    monkeypatch.setitem(plots.LIMITS, "pixels", 20_000)
    plots.save(fig, tmp_path / "small.png", dpi=100)  # 200 x 100 = 20 000 pixels: at the limit, allowed
    assert (tmp_path / "small.png").stat().st_size > 0


def test_cli_refuses_huge_output_with_exit_2(tmp_path):
    """Route: the command line refuses an oversized animation in one line, exit 2,
    naming the flag (its own bounds agree with ``plots.LIMITS``)."""
    from typer.testing import CliRunner

    from segslip.cli import app

    done = CliRunner().invoke(app, ["animate", "--angle", "25", "--strides", "200", "-o", str(tmp_path / "a.gif")])
    assert done.exit_code == 2 and "--strides" in done.output and "limit" in done.output
    assert len(done.output.strip().splitlines()) == 1 and "Traceback" not in done.output


def test_the_self_stable_region_is_hatched_and_bounded_on_the_map():
    """Route: the cells with |eigenvalue| >= 1 counted in the test: exactly those cells
    are hatched (gid ``unstable``), the boundary |eigenvalue| = 1 is drawn (gid
    ``stable_boundary``) and the legend states the count."""
    import xarray

    values = np.linspace(1.0, 2.0, 20).reshape(5, 4)
    eig = np.linspace(0.5, 1.5, 20).reshape(5, 4)  # 9 of 20 cells at |eig| >= 1
    ds = _dataset(values, [1, 2, 3, 4, 5], [1, 2, 3, 4])
    ds["eigenvalue"] = (("x", "y"), eig)
    fig = plots.plot_sweep(ds, "mobility", x="x", y="y", optimum=None)
    ax = fig.axes[0]
    hatched = next(c for c in ax.collections if c.get_gid() == "unstable")
    assert hatched.get_hatch() == "////"
    drawn = np.ma.count(hatched.get_array())  # the unmasked (hatched) cells
    assert drawn == int((np.abs(eig) >= 1.0).sum()) == 10
    assert any(getattr(c, "get_gid", lambda: None)() == "stable_boundary" for c in ax.collections) or \
        any(a.get_gid() == "stable_boundary" for a in ax.get_children())
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "hatched: not self-stable, 10 of 20" in labels and "|eig| = 1" in labels
    none = _dataset(values, [1, 2, 3, 4, 5], [1, 2, 3, 4])
    none["eigenvalue"] = (("x", "y"), np.full((5, 4), 0.5))
    labels = [t.get_text() for t in plots.plot_sweep(none, "mobility", x="x", y="y").axes[0].get_legend().get_texts()]
    assert "all 20 gaits self-stable" in labels
    del xarray


def test_outliers_are_clipped_to_a_stated_robust_range_and_a_narrow_range_states_its_spread():
    """Route: numpy's percentiles of the same values: colours span the 2nd-98th
    percentile range when a few outliers would stretch it, the bar says so and counts
    the cells beyond, and is extended; a field spanning 8.9 % says "spread 8.9 %"."""
    rng = np.random.default_rng(0)
    values = rng.uniform(1.0, 2.0, 100)
    values[[3, 57]] = [40.0, 60.0]  # two outliers beside a no-gait band
    ds = _dataset(values.reshape(10, 10), np.arange(10), np.arange(10))
    fig = plots.plot_sweep(ds, "mobility", x="x", y="y", optimum=None)
    low, high = np.percentile(values, (2.0, 98.0), method="nearest")
    mesh = next(c for c in fig.axes[0].collections if c.get_gid() == "values")
    assert (mesh.norm.vmin, mesh.norm.vmax) == pytest.approx((low, high), rel=1e-12)
    beyond = int((values < low).sum() + (values > high).sum())
    label = fig.axes[1].get_ylabel()
    assert f"clipped to the 2-98 percentile range [{low:.4g}, {high:.4g}]: {beyond} cells beyond" in label
    assert mesh.colorbar.extend in ("both", "max")
    narrow = _dataset(np.linspace(0.1396, 0.152, 12).reshape(4, 3), [1, 2, 3, 4], [1, 2, 3])
    label = plots.plot_sweep(narrow, "mobility", x="x", y="y", optimum=None).axes[1].get_ylabel()
    assert f"(spread {100 * (0.152 / 0.1396 - 1):.2g} %)" in label and "8.9 %" in label


def test_a_loads_figure_title_says_what_it_shows():
    """Route: the map title of the same plane: the loads title keeps the plane and gait
    line, drops the mobility and PI definitions (no such panel), and names its panels."""
    from segslip.studies._summary import MAP_DEFINITIONS, loads_title, plane_title

    gait = {"stiffness": 20.0, "speed": 1.6, "height": 1.05, "damping_ratio": 0.1}
    title = loads_title(plane_title("linear_lambda_phi0", gait))
    assert MAP_DEFINITIONS not in title and "PI" not in title
    assert title.startswith("Internal loads of each design's passive gait: Linear knee spring")
    assert "peak knee torque" in title and "axial" in title

"""What the paper's figures draw, read back from the figure objects: each panel's colour
mesh holds the dataset's values in the cell around each grid point, failed cells are
exactly the grey ones, and each option panel of the dynamics figure shows its own sweep;
the saved plane figure's PNG size and the PDF's images (read from its bytes).

Independent route: the QuadMesh's colour array and cell corners
(``get_array``/``get_coordinates``) compared, grid point by grid point, with the sweep's
stored values and status, located by the grid value (not by array order); cell edges on
a log axis against the geometric midpoints computed here. The sweeps are the study's own
planes (``paper.plane_definitions``) on its small grid.
"""

from __future__ import annotations

import itertools
import math
import re

import matplotlib
import numpy as np
import pytest

import segslip
from segslip.studies import paper
from segslip.studies._words import DAMPING_WORDS, NORMALIZATION_WORDS  # the words the titles use
from segslip.sweep import SweepSpec, run_sweep

matplotlib.use("Agg")


def _sweep(plane: str, damping: str = "reflected", normalization: str = "touchdown"):
    kind, fixed, axes = paper.plane_definitions(paper.GRIDS["small"], damping, normalization)[plane]
    spec = SweepSpec.create(kind, fixed=fixed, axes=axes)
    run = run_sweep(spec, None, workers=1, progress=False)
    return spec, run.dataset, run.counts


@pytest.fixture(scope="module")
def rotational():
    """The rotational-knee plane: its phi0 >= 140 deg cells have no gait (docs/model.md)."""
    return _sweep("rotational_lambda_phi0")[1]


def _mesh(ax, gid: str):
    """The collection of that gid; None when the panel has none (no failed cell)."""
    return next((c for c in ax.collections if c.get_gid() == gid), None)


def _cell_value(mesh, x: float, y: float):
    """The mesh's colour value (masked or not) in the cell whose corners enclose (x, y)."""
    corners = mesh.get_coordinates()  # (ny + 1, nx + 1, 2)
    xs, ys = corners[0, :, 0], corners[:, 0, 1]
    i = int(np.searchsorted(xs, x)) - 1
    j = int(np.searchsorted(ys, y)) - 1
    assert xs[i] < x < xs[i + 1] and ys[j] < y < ys[j + 1]  # the grid value is inside one cell
    array = mesh.get_array()
    return array.reshape(len(ys) - 1, len(xs) - 1)[j, i]


def _assert_mesh_shows(ax, dataset, variable: str, x: str, y: str) -> None:
    values = _mesh(ax, "values")
    grey = _mesh(ax, "failures")
    shown = dataset[variable].transpose(x, y).values
    ok = dataset["status"].transpose(x, y).values == segslip.Status.OK.code
    for (i, xv), (j, yv) in itertools.product(enumerate(dataset[x].values), enumerate(dataset[y].values)):
        colour = _cell_value(values, float(xv), float(yv))
        failed = np.ma.masked if grey is None else _cell_value(grey, float(xv), float(yv))
        good = bool(ok[i, j]) and math.isfinite(shown[i, j])
        if good:
            # drawn from the same float64 array: exactly the stored value
            assert colour is not np.ma.masked and float(colour) == shown[i, j], (variable, xv, yv)
            assert failed is np.ma.masked
        else:
            assert colour is np.ma.masked and failed is not np.ma.masked, (variable, xv, yv)


def test_plane_figure_draws_every_panels_values_and_failures(rotational):
    """Each of the three maps (e*, mobility, PI): every ok cell coloured with the stored
    value, every failed cell grey and uncoloured; some cells of this plane fail and
    some succeed (premise)."""
    status = rotational["status"].values
    assert (status == 0).any() and (status != 0).any()  # premise
    fig = paper.plane_figure(rotational, {}, "t")
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(axes) == len(paper.PANELS) == 3
    for ax, variable in zip(axes, paper.PANELS):
        _assert_mesh_shows(ax, rotational, variable, "segment_ratio", "knee_angle")


def test_plane_figure_cells_are_centred_on_the_grid(rotational):
    """lambda is log-spaced: the inner cell edges are the geometric means of neighbouring
    grid values, phi0's the arithmetic means (computed here; 1e-12 relative: rounding of
    exp(log) round trips)."""
    fig = paper.plane_figure(rotational, {}, "t")
    corners = _mesh(fig.axes[0], "values").get_coordinates()
    lam = rotational["segment_ratio"].values
    phi = rotational["knee_angle"].values
    np.testing.assert_allclose(corners[0, 1:-1, 0], np.sqrt(lam[1:] * lam[:-1]), rtol=1e-12)
    np.testing.assert_allclose(corners[1:-1, 0, 1], 0.5 * (phi[1:] + phi[:-1]), rtol=1e-12)
    assert fig.axes[0].get_xscale() == "log" and fig.axes[0].get_yscale() == "linear"


def test_dynamics_figure_panels_show_their_own_option_sweep():
    """Four sweeps of the linear-knee plane (damping x normalisation); each panel, found
    by the option words in its title, shows its own sweep's e* cell by cell (a swapped
    panel would show another sweep's values: the four differ, premise)."""
    datasets = {}
    for damping, normalization in itertools.product(paper.DAMPING, paper.NORMALIZATION):
        datasets[("linear_lambda_phi0", damping, normalization)] = _sweep("linear_lambda_phi0", damping,
                                                                          normalization)
    costs = [np.nan_to_num(d["cost_of_locomotion"].values) for _s, d, _c in datasets.values()]
    assert all(not np.array_equal(a, b) for a, b in itertools.combinations(costs, 2))  # premise
    fig = paper.dynamics_figure(datasets, "t")
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(panels) == 4
    for (_plane, damping, normalization), (_spec, dataset, _counts) in datasets.items():
        titled = [ax for ax in panels if DAMPING_WORDS[damping] in ax.get_title()
                  and NORMALIZATION_WORDS[normalization] in ax.get_title()]
        assert len(titled) == 1, (damping, normalization)
        _assert_mesh_shows(titled[0], dataset, "cost_of_locomotion", "segment_ratio", "knee_angle")


def test_plane_figure_files_png_size_and_pdf_images_only_for_the_maps(rotational, tmp_path):
    """The saved plane figure (``figure_plane``, PNG and PDF with one layout): the PNG is
    13.5 x 4.2 in at 150 dpi = 2025 x 630 px; the PDF's images, read from its bytes, are
    the three maps (each its coloured and grey cells in one opaque image: no soft mask)
    and the three colour bars' strips, each as large as its Axes at 150 dpi to within
    1 px (the raster is cut to whole pixels around the Axes' edges); its text is text
    (a font object)."""
    from PIL import Image

    from segslip.studies import _figures

    files = _figures.figure_plane(tmp_path, "rotational_lambda_phi0", rotational, {}, "t", 0.15)
    assert [p.name for p in files] == ["fig_rotational_lambda_phi0.png", "fig_rotational_lambda_phi0.pdf"]
    with Image.open(files[0]) as image:
        assert image.size == (2025, 630)
    data = files[1].read_bytes()
    assert data[:5] == b"%PDF-" and b"/Type /Font" in data
    images = re.findall(rb"/Subtype /Image /Width (\d+) /Height (\d+)\s*/ColorSpace (/DeviceGray|\[ /Indexed)", data)
    assert not [i for i in images if i[2] == b"/DeviceGray"]  # no soft mask: every map image is opaque
    fig = paper.plane_figure(rotational, {}, "t", 0.15)  # the same figure, laid out as the files were
    fig.savefig(tmp_path / "layout.png", dpi=150)
    expected = sorted((ax.get_position().width * 2025, ax.get_position().height * 630) for ax in fig.axes)
    found = sorted((int(w), int(h)) for w, h, _space in images)
    assert len(found) == len(expected) == 6
    for (w, h), (ew, eh) in zip(found, expected):
        assert abs(w - ew) <= 1.0 and abs(h - eh) <= 1.0

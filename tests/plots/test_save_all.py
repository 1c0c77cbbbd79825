"""One figure saved to PNG and PDF with one layout (``plots.save_all``).

Independent routes: matplotlib's own ``Figure.savefig`` of an identically built figure
(it lays the figure out in a draw of its own, then draws it again for the file), the
PNG's size in pixels from the figure size times the dpi, and the PDF's image objects
read from its bytes (each rasterised map is an image as large as its panel at the dpi,
which holds only if the PDF is drawn at the laid-out positions).
"""

from __future__ import annotations

import re

import matplotlib
import numpy as np
import pytest
from PIL import Image

from segslip import plots
from segslip.model import Status

matplotlib.use("Agg")

DPI = 150


def _map_figure():
    """A two-panel sweep map with a log axis, failed cells and colour bars, laid out by
    the constrained layout (``plots.new_figure``)."""
    import xarray

    xs, ys = np.geomspace(0.4, 2.5, 7), np.linspace(60.0, 170.0, 9)
    values = np.add.outer(np.log(xs), ys / 100.0)
    status = np.where(np.add.outer(np.zeros_like(xs), ys) > 150.0, Status.NO_TOUCHDOWN.code, Status.OK.code)
    ds = xarray.Dataset({"mobility": (("segment_ratio", "knee_angle"), values),
                         "cost_of_locomotion": (("segment_ratio", "knee_angle"), values ** 2),
                         "status": (("segment_ratio", "knee_angle"), status)},
                        coords={"segment_ratio": ("segment_ratio", xs, {"scale": "log"}), "knee_angle": ys})
    fig = plots.new_figure((8.0, 3.5))
    for ax, variable in zip(fig.subplots(1, 2), ("mobility", "cost_of_locomotion")):
        plots.plot_sweep(ds, variable, x="segment_ratio", y="knee_angle", ax=ax, title=variable)
    fig.suptitle("two maps")
    return fig


def _pdf_images(path) -> list[tuple[int, int, bytes]]:
    """(width, height, colour space) of each image object of a PDF written by matplotlib
    (object dictionaries are not compressed there; soft masks are DeviceGray)."""
    found = re.findall(rb"/Subtype /Image /Width (\d+) /Height (\d+)\s*/ColorSpace (/DeviceGray|/DeviceRGB|\[ /Indexed)", path.read_bytes())
    return [(int(w), int(h), space) for w, h, space in found]


def test_png_is_the_savefig_png_and_layout_of_the_figure(tmp_path):
    """The PNG: figure size x dpi pixels (8 x 3.5 in at 150 dpi = 1200 x 525), and pixel
    for pixel what ``savefig`` writes for the same figure (exact: the same Agg renderer
    and the same layout algorithm on the same inputs); every Axes (panels and colour
    bars) at the position ``savefig``'s layout gives it (exact, for the same reason).
    An animated line is drawn in both (premise: it changes the pixels)."""
    reference, fig = _map_figure(), _map_figure()
    for figure in (reference, fig):  # an animated artist: savefig draws it, so must save_all
        figure.axes[0].plot([0.5, 2.0], [80.0, 160.0], color="red", lw=3, animated=True)
    reference.savefig(tmp_path / "reference.png", dpi=DPI)
    files = plots.save_all(fig, [tmp_path / "map.png", tmp_path / "map.pdf"], dpi=DPI)
    assert [p.name for p in files] == ["map.png", "map.pdf"]
    with Image.open(tmp_path / "map.png") as image, Image.open(tmp_path / "reference.png") as expected:
        assert image.size == (1200, 525)
        assert np.array_equal(np.asarray(image), np.asarray(expected))
        plain = _map_figure()
        plain.savefig(tmp_path / "plain.png", dpi=DPI)
        with Image.open(tmp_path / "plain.png") as without:
            assert not np.array_equal(np.asarray(without), np.asarray(expected))  # premise
    assert [ax.get_position().bounds for ax in fig.axes] == [ax.get_position().bounds for ax in reference.axes]
    assert fig.get_layout_engine() is not None  # the figure lays itself out again if it is changed


def test_pdf_is_drawn_at_the_layout_with_only_the_maps_rasterised(tmp_path):
    """The PDF: vector text (a font object), and images only where an artist is
    rasterised: the maps' cells (set here) and the colour bars' colour strips
    (matplotlib rasterises those itself). Each image is as large as its Axes at the
    layout's positions at 150 dpi, to within 1 px (the raster is cut to whole pixels
    around the Axes' edges); the positions before the layout would give other sizes."""
    fig = _map_figure()
    for ax in fig.axes:
        for mesh in ax.collections:
            if mesh.get_gid() in ("values", "failures"):
                mesh.set_rasterized(True)
    plots.save_all(fig, [tmp_path / "map.png", tmp_path / "map.pdf"], dpi=DPI)
    pdf = tmp_path / "map.pdf"
    assert pdf.read_bytes()[:5] == b"%PDF-" and b"/Type /Font" in pdf.read_bytes()
    colour = sorted((w, h) for w, h, space in _pdf_images(pdf) if space != b"/DeviceGray")
    width, height = fig.get_size_inches() * DPI
    expected = sorted((ax.get_position().width * width, ax.get_position().height * height) for ax in fig.axes)
    assert len(colour) == len(expected) == 4  # two maps (cells and failed cells as one image each), two bars
    for (w, h), (ew, eh) in zip(colour, expected):
        assert w == pytest.approx(ew, abs=1.0) and h == pytest.approx(eh, abs=1.0)
    before = _map_figure()  # the same figure before any layout: other Axes sizes
    assert any(abs(ax.get_position().width - laid.get_position().width) * width > 5
               for ax, laid in zip(before.axes, fig.axes))


def test_single_save_is_one_file_of_each_format(tmp_path):
    """``save`` (one file) gives the same PNG as ``save_all`` (exact: same route), and a
    PDF on its own; the figure size x dpi check still refuses huge figures first."""
    one, two = _map_figure(), _map_figure()
    plots.save(one, tmp_path / "one.png", dpi=DPI)
    plots.save_all(two, [tmp_path / "two.png"], dpi=DPI)
    with Image.open(tmp_path / "one.png") as a, Image.open(tmp_path / "two.png") as b:
        assert np.array_equal(np.asarray(a), np.asarray(b))
    assert plots.save(_map_figure(), tmp_path / "alone.pdf").read_bytes()[:5] == b"%PDF-"
    with pytest.raises(ValueError, match="pixels"):
        plots.save_all(_map_figure(), [tmp_path / "huge.png"], dpi=5000)

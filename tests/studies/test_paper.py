"""`segslip paper` on the reduced grid (test-only ``--grid small``) writes every file
its manifest lists, the summary covers every option combination, and the figures and
stores are readable."""

import json
import math

import pytest
from PIL import Image
from typer.testing import CliRunner

from segslip.cli import app
from segslip.studies.paper import DAMPING, NORMALIZATION, OMEGA_AT, OMEGA_UNITS, WEIGHTS


@pytest.fixture(scope="module")
def paper_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "paper-out"
    result = CliRunner().invoke(app, ["paper", "--out", str(out), "--grid", "small", "--processes", "2"])
    assert result.exit_code == 0, result.output
    return out, result


def test_every_file_is_produced(paper_out):
    out, result = paper_out
    manifest = json.loads((out / "paper-manifest.json").read_text())
    expected = {"summary.md", "summary.json", "paper-manifest.json"}
    for plane in ("linear_lambda_phi0", "linear_p1_p2", "rotational_lambda_phi0"):
        expected |= {f"fig_{plane}.png", f"fig_{plane}.pdf", f"stores/{plane}.zarr"}
    assert expected <= set(manifest["files"])
    for name in manifest["files"]:
        path = out / name
        assert path.exists(), name
        if path.is_file():
            assert path.stat().st_size > 0, name
    with Image.open(out / "fig_linear_lambda_phi0.png") as image:
        assert image.size == (2025, 630)  # 13.5 x 4.2 in at 150 dpi
    assert (out / "fig_linear_p1_p2.pdf").read_bytes()[:5] == b"%PDF-"


def test_summary_covers_every_option_combination(paper_out):
    out, result = paper_out
    summary = json.loads((out / "summary.json").read_text())
    combos = len(OMEGA_AT) * len(OMEGA_UNITS) * len(WEIGHTS) * len(DAMPING) * len(NORMALIZATION)
    assert combos == 48
    for plane in ("linear_lambda_phi0", "linear_p1_p2", "rotational_lambda_phi0"):
        rows = [c for c in summary["optima"] if c["plane"] == plane]
        assert len(rows) == combos
        assert len({(c["omega_at"], c["omega_units"], c["weights"], c["damping"], c["normalization"])
                    for c in rows}) == combos
    assert {r["varied"] for r in summary["sensitivity"]} == {"default", "speed", "height", "damping_ratio",
                                                            "ground_stiffness_ratio"}
    # docs/model.md identity: with p1 = p2 the leg is a straight leg of stiffness p^2 rk, so e* is the
    # same at every lambda, phi0 (spread at the integrator's loss tolerance, 1e-9 relative)
    assert summary["facts"]["p1_equals_p2"]["relative_spread"] < 1e-7
    assert summary["headline"] in (out / "summary.md").read_text()
    assert summary["headline"] in result.stdout
    assert "110 deg" in summary["headline"]
    default = summary["default_optimum"]["linear_lambda_phi0"]
    assert math.isfinite(default["performance_index"])


def test_store_opens_with_xarray_and_plots(paper_out, tmp_path):
    import xarray as xr

    out, _ = paper_out
    with xr.open_zarr(out / "stores" / "linear_lambda_phi0.zarr") as data:
        assert set(data.dims) == {"segment_ratio", "knee_angle"}
        assert "performance_index" in data
    target = tmp_path / "pi.png"
    result = CliRunner().invoke(app, ["plot", "sweep", str(out / "stores" / "linear_lambda_phi0.zarr"),
                                      "performance_index", "--output", str(target)])
    assert result.exit_code == 0, result.output
    assert target.stat().st_size > 0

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
    """Route: the manifest against the files on disk (existence, size, image format)."""
    out, result = paper_out
    manifest = json.loads((out / "paper-manifest.json").read_text())
    expected = {"summary.md", "summary.json", "paper-manifest.json"}
    for plane in ("linear_lambda_phi0", "linear_p1_p2", "rotational_lambda_phi0"):
        expected |= {f"fig_{plane}.png", f"fig_{plane}.pdf", f"stores/{plane}.zarr"}
    expected |= {f"fig_{name}.{suffix}" for name in ("linear_cost_by_option", "passive_premise",
                                                                  "linear_lambda_phi0_loads")
                 for suffix in ("png", "pdf")}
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
    """Route: the option product counted in the test; the p1 = p2 identity of docs/model.md."""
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
                                                            "ground_stiffness_ratio", "stiffness", "p2"}
    # docs/model.md identity: with p1 = p2 the leg is a straight leg of stiffness p^2 rk, so e* is the
    # same at every lambda, phi0 (spread at the integrator's loss tolerance, 1e-9 relative)
    assert summary["facts"]["p1_equals_p2"]["relative_spread"] < 1e-7
    assert summary["headline"] in (out / "summary.md").read_text()
    assert summary["headline"] in result.stdout
    default = summary["default_optimum"]["linear_lambda_phi0"]
    assert math.isfinite(default["performance_index"])


def test_headline_counts_the_optima_that_land_near_equal_segments_and_110_deg(paper_out):
    """Route: the emergence criterion (lambda in [0.9, 1.1], phi0 in [100, 120] deg) applied
    in the test to every refined linear-leg optimum of summary.json; the headline must
    state that count, and the default optimum's own coordinates."""
    out, _ = paper_out
    summary = json.loads((out / "summary.json").read_text())
    linear = [c for c in summary["optima"] if c["plane"] == "linear_lambda_phi0"]
    near = [c for c in linear
            if 0.9 <= c["optimum"].get("segment_ratio", math.nan) <= 1.1
            and 100.0 <= c["optimum"].get("knee_angle", math.nan) <= 120.0]
    headline = summary["headline"]
    if near:
        assert f"under {len(near)} of {len(linear)} option combinations" in headline
    else:
        assert f"does not emerge for the linear knee leg under any of the {len(linear)}" in headline
    where = summary["default_optimum"]["linear_lambda_phi0"]["optimum"]
    assert f"lambda = {where['segment_ratio']:.3g}, phi0 = {where['knee_angle']:.3g} deg" in headline


def test_default_grid_optimum_is_the_least_index_in_the_store(paper_out):
    """Route: the least performance index of the default-options store, found by numpy in
    the test, is the grid cell the summary reports (least PI is best, eq. 19)."""
    import numpy as np
    import xarray as xr

    out, _ = paper_out
    summary = json.loads((out / "summary.json").read_text())
    grid = summary["default_optimum"]["linear_lambda_phi0"]["grid_optimum"]
    with xr.open_zarr(out / "stores" / "linear_lambda_phi0.zarr") as data:
        index = data["performance_index"].values
        i, j = np.unravel_index(int(np.nanargmin(index)), index.shape)
        assert float(data["segment_ratio"][i]) == pytest.approx(grid["segment_ratio"], rel=1e-12)
        assert float(data["knee_angle"][j]) == pytest.approx(grid["knee_angle"], rel=1e-12)


def test_store_opens_with_xarray_and_plots(paper_out, tmp_path):
    """Route: an independent reader (xarray) opens the store; the CLI plots it."""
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


def test_internal_loads_of_the_recommended_plane(paper_out):
    """Route: the loads at the plane's grid optimum against ``segslip.cost.peak_loads`` of an
    independent ``fixed_point`` call at that cell (the same leg built in the test), and the
    store's load map against the figure file and the summary's range."""
    import numpy as np
    import xarray as xr

    import segslip
    from segslip.cost import peak_loads
    from segslip.studies.paper import DEFAULT_ATTACHMENT, DEFAULT_GAIT

    out, _ = paper_out
    summary = json.loads((out / "summary.json").read_text())
    loads = summary["internal_loads"]
    cell = loads["grid_optimum"]
    leg = segslip.LinearKneeLeg(DEFAULT_GAIT["stiffness"], cell["segment_ratio"], cell["knee_angle"],
                                attachment=DEFAULT_ATTACHMENT, damping_ratio=DEFAULT_GAIT["damping_ratio"])
    ground = segslip.Ground(DEFAULT_GAIT["ground_stiffness_ratio"], DEFAULT_GAIT["ground_damping_ratio"],
                            storage=DEFAULT_GAIT["ground_storage"])
    gait = segslip.fixed_point(leg, speed=DEFAULT_GAIT["speed"], height=DEFAULT_GAIT["height"], ground=ground)
    direct = peak_loads(leg, gait)
    for name, value in loads["at_grid_optimum"].items():
        # the sweep's gait equals fixed_point's to 1e-9 deg; the peak is exact to rounding (docs/model.md)
        assert value == pytest.approx(direct[name], rel=1e-9), name
    with xr.open_zarr(out / "stores" / "linear_lambda_phi0.zarr") as store:
        torque = store["peak_knee_torque"].values
    finite = torque[np.isfinite(torque)]
    assert loads["range"]["peak_knee_torque"] == pytest.approx([finite.min(), finite.max()], rel=0, abs=0)
    assert (out / "fig_linear_lambda_phi0_loads.png").exists()
    assert "Internal loads" in (out / "summary.md").read_text()


def test_robustness_section_against_the_public_calls(paper_out):
    """Route: ``segslip.robustness`` called here on legs built in the test (the straight
    leg, the recommended design, each plane's most robust cell) on the section's viability
    grid; the counts against the straight leg recomputed from the plane's best and median
    as reported; the figure and the words in summary.md."""
    import numpy as np

    import segslip
    from segslip.studies._robustness import MEASURES, ROBUST_GRIDS
    from segslip.studies.paper import DEFAULT_ATTACHMENT, DEFAULT_GAIT

    out, _ = paper_out
    summary = json.loads((out / "summary.json").read_text())
    section = summary["robustness"]
    grid = ROBUST_GRIDS["small"]
    angles = np.linspace(-10.0, 70.0, grid["angles"])

    def public(leg):
        ground = segslip.Ground(DEFAULT_GAIT["ground_stiffness_ratio"], DEFAULT_GAIT["ground_damping_ratio"],
                                storage=DEFAULT_GAIT["ground_storage"])
        found = segslip.robustness(leg, speed=DEFAULT_GAIT["speed"], height=DEFAULT_GAIT["height"], ground=ground,
                                   viability_heights=grid["heights"], viability_angles=angles)
        return {"max_step_down": found.max_step_down, "max_step_up": found.max_step_up,
                "viability_measure": found.measure, "viable_fraction": found.viable_fraction}

    def knee(point):
        return segslip.LinearKneeLeg(DEFAULT_GAIT["stiffness"], point["segment_ratio"], point["knee_angle"],
                                     attachment=DEFAULT_ATTACHMENT, damping_ratio=DEFAULT_GAIT["damping_ratio"])

    straight = public(segslip.StraightLeg(DEFAULT_GAIT["stiffness"], damping_ratio=DEFAULT_GAIT["damping_ratio"]))
    assert all(section["straight"][name] == straight[name] for name in MEASURES)  # the same call: equal exactly
    recommended = section["recommended"]
    assert recommended["point"] == summary["recommendation"]["point"]
    by_hand = public(knee(recommended["point"]))
    assert all(recommended[name] == by_hand[name] for name in MEASURES)
    best = section["planes"]["linear-knee"]["max_step_down"]
    # the plane's best cell is a grid design: its public call gives the reported best value
    assert public(knee(best["best"]))["max_step_down"] == best["best_value"]
    assert best["min"] <= best["median"] <= best["max"] == best["best_value"]
    assert section["verdict"]["linear-knee"]["overall"] in ("holds", "does not hold", "mixed")
    manifest = json.loads((out / "paper-manifest.json").read_text())
    assert {"fig_robustness.png", "fig_robustness.pdf"} <= set(manifest["files"])
    text = (out / "summary.md").read_text()
    assert "## Robustness: are segmented legs more robust?" in text and "**Robustness:**" in text
    assert "Rummel & Seyfarth's claim" in text


# ------------------------------------------------------------------ --out writes only its own files
def _paper(out):
    return CliRunner().invoke(app, ["paper", "--out", str(out), "--grid", "small", "--processes", "2"])


def _refused(result, *needles):
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.exit_code == 2, result.output
    assert len(lines) == 1 and "--out" in lines[0], result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_out_refuses_a_users_folder_and_never_writes_through_a_link(tmp_path):
    """Route: the user's files are made by the test; their bytes and the folder's listing
    are compared with what the test wrote (the refusal comes before any computing)."""
    victim = tmp_path / "victim.txt"
    victim.write_text("the user's words")
    linked = tmp_path / "linked"
    linked.mkdir()
    (linked / "fig_linear_p1_p2.png").symlink_to("../victim.txt")
    _refused(_paper(linked), "fig_linear_p1_p2.png")
    assert victim.read_text() == "the user's words"
    assert [p.name for p in linked.iterdir()] == ["fig_linear_p1_p2.png"]

    users = tmp_path / "users"
    users.mkdir()
    (users / "summary.md").write_text("my summary")
    _refused(_paper(users), "summary.md")
    assert (users / "summary.md").read_text() == "my summary"
    assert [p.name for p in users.iterdir()] == ["summary.md"]


def test_out_reruns_into_its_own_folder_and_refuses_what_changed(paper_out, tmp_path):
    """Route: the manifest and the files of the module's run, copied; the test changes one
    file, plants a link and a stranger, and checks each is refused by name up front."""
    import shutil

    out = tmp_path / "again"
    shutil.copytree(paper_out[0], out, symlinks=True)
    summary = (out / "summary.md").read_bytes()
    (out / "summary.md").write_text("edited by hand")
    _refused(_paper(out), "summary.md")
    assert (out / "summary.md").read_text() == "edited by hand"
    (out / "summary.md").write_bytes(summary)
    victim = tmp_path / "victim.txt"
    victim.write_text("the user's words")
    (out / "fig_linear_p1_p2.png").unlink()
    (out / "fig_linear_p1_p2.png").symlink_to(victim)
    _refused(_paper(out), "fig_linear_p1_p2.png", "symbolic link")
    (out / "fig_linear_p1_p2.png").unlink()
    (out / "notes.txt").write_text("mine")
    _refused(_paper(out), "notes.txt")
    (out / "notes.txt").unlink()
    assert victim.read_text() == "the user's words"

    result = _paper(out)
    assert result.exit_code == 0, result.output
    manifest = json.loads((out / "paper-manifest.json").read_text())
    assert (out / "fig_linear_p1_p2.png").is_file() and not (out / "fig_linear_p1_p2.png").is_symlink()
    import hashlib
    for name, digest in manifest["sha256"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, name
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no figure folder or temporary left

"""Silent or misleading answers of issue 22, item 13, each refused or fixed:
two TOML spellings of one ground setting, a vanishing stiffness, a rotational knee
near 180 deg, an empty --out, a figure cut short by a full disk, and the version.

Independent routes: the closed form of the rotational knee's touchdown stiffness
(r under touchdown normalisation, by definition of the normalisation), a write that
is made to fail part way (the disk-full case), and the package metadata.
"""

from __future__ import annotations

import errno
import importlib.metadata
import subprocess
import sys

import pytest

import segslip
from segslip.model import options
from segslip.sweep import SweepSpec


def test_two_spellings_of_one_ground_setting_are_refused():
    data = {"ground": {"stiffness_ratio": 100, "ground_stiffness_ratio": 50}, "axes": {"stiffness": [20.0]}}
    with pytest.raises(ValueError, match=r"^\[ground\] stiffness_ratio and \[ground\] ground_stiffness_ratio are the "
                                         r"same setting: give one of them$"):
        SweepSpec.from_dict(data)


def test_vanishing_stiffness_is_named_itself():
    with pytest.raises(ValueError, match=r"^stiffness must be in \[0\.01, 1e\+12\], got 1e-320$"):
        segslip.StraightLeg(1e-320)


@pytest.mark.parametrize("angle", [170.0, 179.0, options.ROTATIONAL_KNEE_ANGLE_MAX])
def test_rotational_knee_touchdown_stiffness_up_to_its_bound(angle):
    # normalisation "touchdown" makes -dF/dl at l = 1 equal r = 20 by definition; the law of cosines
    # loses digits as eps / (180 - phi0)^2 (~2e-16 / 3e-6 rad^2 ~ 1e-10 at the bound), so 1e-9
    leg = segslip.RotationalKneeLeg(stiffness=20.0, knee_angle=angle)
    assert leg.touchdown_stiffness == pytest.approx(20.0, rel=1e-9)


@pytest.mark.parametrize("angle", [179.99999, 179.9999999])
def test_rotational_knee_past_its_bound_is_refused(angle):
    with pytest.raises(ValueError, match=rf"^knee_angle must be in \(0, {options.ROTATIONAL_KNEE_ANGLE_MAX:g}\] for a "
                                         "rotational-knee leg"):
        segslip.RotationalKneeLeg(knee_angle=angle)


def test_empty_out_is_named():
    from segslip.cli._io import check_output_folder
    with pytest.raises(ValueError, match=r"^--out is empty: give the path of a folder or store to write$"):
        check_output_folder("--out", "")


def test_a_figure_cut_short_leaves_no_file(tmp_path, monkeypatch):
    from segslip.plots import new_figure, save_all

    target = tmp_path / "gait.pdf"
    target.write_bytes(b"the user's old figure")
    fig = new_figure((2.0, 1.0))
    fig.subplots().plot([0, 1], [1, 0])

    def full_disk(self, path, **kwargs):
        with open(path, "wb") as handle:
            handle.write(b"%PDF-1.4 trunc")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(type(fig), "savefig", full_disk)
    with pytest.raises(OSError):
        save_all(fig, [target], dpi=50)
    assert target.read_bytes() == b"the user's old figure"  # untouched until a whole new file exists
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gait.pdf"]  # no temporary left behind


def test_version_is_bumped_everywhere():
    assert segslip.__version__ == "0.2.0" == importlib.metadata.version("segslip")
    run = subprocess.run([sys.executable, "-m", "segslip.cli", "--version"], capture_output=True, text=True)
    assert run.returncode == 0 and "0.2.0" in run.stdout

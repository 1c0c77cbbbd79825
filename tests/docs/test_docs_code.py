"""Every code block of the README, docs/index.md and docs/tutorial.md runs, and the
numbers the pages quote are the numbers the code gives.

Independent route: the pages themselves. Each quoted number is rendered from the
value the page's own code computes, formatted to the digits the page shows, and must
appear verbatim in the page; so a changed default or result fails here until the page
is updated with the measured number. (The README's set-up command, pip install and
``segslip paper``, is what CI itself runs: tests/test_readme.py checks that.)
"""

import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
TUTORIAL = (ROOT / "docs" / "tutorial.md").read_text()
INDEX = (ROOT / "docs" / "index.md").read_text()


def _blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)


def _run_python(blocks, workdir: Path) -> dict:
    namespace: dict = {}
    cwd = os.getcwd()
    os.chdir(workdir)
    try:
        for number, block in enumerate(blocks):
            exec(compile(block, f"<block {number}>", "exec"), namespace)
    finally:
        os.chdir(cwd)
    return namespace


def _segslip_commands(block: str) -> list[str]:
    """The commands of a bash block (continuation lines joined, comments dropped)."""
    joined = block.replace("\\\n", " ")
    return [line.split("  #")[0].strip() for line in joined.splitlines() if line.strip().startswith("segslip")]


def _run_segslip(command: str, workdir: Path) -> str:
    executable = Path(sys.executable).with_name("segslip")
    result = subprocess.run([str(executable), *command.split()[1:]], cwd=workdir, capture_output=True, text=True)
    assert result.returncode == 0, (command, result.stderr[-2000:])
    return result.stdout


def _flat(text: str) -> str:
    return " ".join(text.split())  # line breaks and indentation of the page do not matter


def _assert_quoted(page: str, *texts: str) -> None:
    missing = [text for text in texts if _flat(text) not in _flat(page)]
    assert not missing, f"the page does not quote these measured values: {missing}"


def _assert_rounds_to(got: str, want: str) -> None:
    """``got`` printed in full equals ``want`` to the digits ``want`` shows."""
    try:
        value = float(got)
    except ValueError:
        assert got == want
        return
    digits = len(want.split(".")[1]) if "." in want else 0
    # "0.9396..." reads as "begins with these digits", "27.9244..." as rounded: either
    truncated = math.floor(value * 10**digits) / 10**digits
    assert abs(value - float(want)) <= 0.5 * 10.0**-digits or math.isclose(truncated, float(want)), (got, want)


# ---------------------------------------------------------------- README, index


def test_readme_python_blocks_run_and_print_what_the_readme_says(tmp_path, capsys):
    """The worked example's printed numbers start with the digits its comments quote."""
    blocks = _blocks(README, "python")
    assert blocks
    for block in blocks:
        _run_python([block], tmp_path)
        printed = capsys.readouterr().out.split("\n")
        quoted = [line.strip()[1:].split() for line in block.splitlines() if line.strip().startswith("# ")
                  and "..." in line]
        for out_line, expected in zip([p for p in printed if p], quoted):
            for got, want in zip(out_line.split(), expected):
                _assert_rounds_to(got, want.rstrip("."))


def test_readme_shell_example_runs(tmp_path):
    """The README's one-line shell example (in the worked example's text) runs and gives
    the gait the Python example gives."""
    command = re.search(r"`(segslip fixedpoint [^`]*)`", README).group(1)
    data = json.loads(_run_segslip(command, tmp_path))
    namespace = _run_python(_blocks(README, "python")[:1], tmp_path)
    assert data["touchdown_angle_deg"] == pytest.approx(namespace["gait"].touchdown_angle_deg, abs=1e-9)


def test_getting_started_blocks_run(tmp_path, capsys):
    """docs/index.md: the first-gait block prints what the README's example prints."""
    _run_python(_blocks(INDEX, "python"), tmp_path)
    printed = capsys.readouterr().out.split()
    readme = _run_python(_blocks(README, "python")[:1], tmp_path)
    capsys.readouterr()
    assert float(printed[0]) == pytest.approx(readme["gait"].touchdown_angle_deg, abs=1e-3)
    for command in _segslip_commands("\n".join(_blocks(INDEX, "bash")[1:])):
        json.loads(_run_segslip(command, tmp_path))


# ---------------------------------------------------------------- the tutorial


@pytest.fixture(scope="module")
def tutorial(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("tutorial")
    return _run_python(_blocks(TUTORIAL, "python"), workdir)


def test_tutorial_blocks_print_what_the_page_shows(tmp_path, capsys):
    """Every tutorial code block followed by a text block prints exactly that text: the
    page shows the output a reader gets, not a number copied by hand."""
    pairs = re.findall(r"```python\n(.*?)```\n\n```text\n(.*?)```", TUTORIAL, flags=re.S)
    assert len(pairs) == 6
    blocks = _blocks(TUTORIAL, "python")
    namespace: dict = {}
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        for number, block in enumerate(blocks):
            capsys.readouterr()
            exec(compile(block, f"<block {number}>", "exec"), namespace)
            shown = [text for code, text in pairs if code == block]
            if shown:
                assert capsys.readouterr().out == shown[0], f"block {number} prints other text than the page shows"
    finally:
        os.chdir(cwd)


def test_tutorial_units_and_straight_leg(tutorial):
    """Sections 1-2: the robot in model units and the straight-leg reference."""
    t = tutorial
    gait, cost = t["gait"], t["cost"]
    _assert_quoted(TUTORIAL,
                   f"`r = {t['r']:.3f}`", f"`speed = {t['speed']:.4f}`", f"`height = {t['height']:.4f}`",
                   f"`sqrt(l0/g) = {t['robot'].time_scale:.4f} s`",
                   f"touchdown angle of {gait.touchdown_angle_deg:.3f} deg",
                   f"eigenvalue is\n{gait.eigenvalue:.4f}", f"e* = {cost.cost_of_locomotion:.5f}",
                   f"{cost.si['mean_power_w']:.1f} W", f"{cost.si['energy_per_stride_j']:.2f} J lost per stride")
    assert not gait.stable


def _rows(t):
    return [d for d in t["designs"] if d[2] is not None]


def test_tutorial_design_loop(tutorial):
    """Section 3: counts, the p1 = p2 designs, the spread of e*, the cheapest stable
    design and the eight best rows of the table."""
    t = tutorial
    designs, pi = t["designs"], t["pi"]
    stable = _rows(t)
    all_designs = len(designs)
    gaits_found = sum(1 for d in designs if d[1].ok)
    costs = [d[2] for d in stable]
    _assert_quoted(TUTORIAL, f"All {all_designs} designs have a periodic gait", f"{len(stable)} of them are\nself-stable",
                   f"from {min(costs):.5f}\nto {max(costs):.5f} ({(max(costs) / min(costs) - 1) * 100:.1f} %)")
    assert gaits_found == all_designs
    straight = t["gait"]
    for leg, point, _, _ in designs:
        if leg.attachment == (0.5, 0.5):  # the docs/model.md identity: the straight leg's gait
            assert point.touchdown_angle_deg == pytest.approx(straight.touchdown_angle_deg, abs=1e-6)
    cheapest = min(range(len(designs)), key=lambda i: designs[i][2] if designs[i][2] is not None else math.inf)
    leg, point, cost, omega = designs[cheapest]
    _assert_quoted(TUTORIAL, f"(lambda = {leg.segment_ratio:g}, phi0 = {leg.knee_angle:g} deg, p = {leg.attachment}, "
                             f"e* = {cost:.5f}) has\nomega = {omega:.4f}", f"(PI {pi.values[cheapest]:.4f})")
    order = sorted((i for i, v in enumerate(pi.values) if v is not None), key=lambda i: pi.values[i])
    for rank, i in enumerate(order[:8], start=1):
        leg, point, cost, omega = designs[i]
        # mirror designs (the docs/model.md symmetry) tie to rounding: their order is
        # arbitrary, so the row is matched without its rank
        row = (f" | {leg.segment_ratio:g} | {leg.knee_angle:g} | {leg.attachment[0]:g} | {leg.attachment[1]:g} "
               f"| {point.touchdown_angle_deg:.3f} | {point.eigenvalue:.4f} | {cost:.5f} | {omega:.4f} | "
               f"{pi.values[i]:.4f} |")
        _assert_quoted(TUTORIAL, row)
    gap = pi.values[order[2]] - pi.values[order[0]]
    _assert_quoted(TUTORIAL, f"by a PI difference of {gap:.3f}")


def test_tutorial_recommended_leg_in_si(tutorial):
    """Section 4: the recommended leg's SI table."""
    t = tutorial
    robot, leg, point, record = t["robot"], t["best_leg"], t["best_point"], t["record"]
    l1, l2 = (robot.to_si(x, "length") * 1000 for x in leg.segment_lengths)
    a, c = (robot.to_si(x, "length") * 1000 for x in leg.attachment_lengths)
    spring = robot.to_si(leg.spring_constant, "stiffness")
    damper = robot.to_si(leg.damper_coefficient, "damping")
    force = robot.to_si(point.stride.peak_force, "force")
    _assert_quoted(TUTORIAL, f"{l1:.1f} mm / {l2:.1f} mm", f"| rest knee angle | {leg.knee_angle:g} deg |",
                   f"{a:.1f} mm up the thigh and {c:.1f} mm down the shank",
                   f"{spring:,.0f} N/m".replace(",", " "), f"{damper:.1f} N s/m",
                   f"| touchdown angle | {point.touchdown_angle_deg:.3f} deg, eigenvalue {point.eigenvalue:.4f}",
                   f"{robot.to_si(point.stride.stance_time, 'time') * 1000:.1f} ms, "
                   f"{record.si['stride_length_m']:.3f} m",
                   f"{force:.0f} N ({point.stride.peak_force:.1f} body weights)",
                   f"{point.stride.min_knee_angle_deg:.1f} deg",
                   f"{record.si['mean_power_w']:.1f} W, e* = {record.cost_of_locomotion:.5f}",
                   f"(eigenvalue {point.eigenvalue:.3f})")


def test_tutorial_shell_blocks_and_the_optimum(tutorial, tmp_path):
    """Sections 5-6 and 9: every command runs; the optimiser's numbers and the optimum's
    gait are those quoted, and the front's files are written."""
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    commands = [c for block in _blocks(TUTORIAL, "bash") for c in _segslip_commands(block)]
    assert len(commands) == 7
    outputs = {}
    for command in commands:
        key = command.split()[1]
        if key == "optimize" and "--require-stable" in command:
            key = "optimize stable"
        if command.startswith("segslip optimize"):
            command += " --json"
        outputs[key] = _run_segslip(command, tmp_path)
    assert (tmp_path / "best.png").is_file() and (tmp_path / "best.gif").is_file()
    assert (tmp_path / "robot_pi.png").is_file()
    _check_front(tmp_path / "robot-front")
    _check_stable_recommendation(tutorial, json.loads(outputs["optimize stable"]))
    optimum = json.loads(outputs["optimize"])
    ratio, knee = optimum["parameters"]["segment_ratio"], optimum["parameters"]["knee_angle"]
    _assert_quoted(TUTORIAL,
                   f"(lambda = {optimum['grid_parameters']['segment_ratio']:.3f}, "
                   f"phi0 = {optimum['grid_parameters']['knee_angle']:g} deg, {optimum['grid_points']} fixed\npoints)",
                   f"({optimum['fixed_points']} more fixed points)",
                   f"**lambda = {ratio:.3f}, phi0 = {knee:.1f} deg** (PI {optimum['value']:.4f}, "
                   f"e* = {optimum['cost_of_locomotion']:.5f}, omega = {optimum['mobility']:.4f})")
    import segslip

    robot = tutorial["robot"]
    leg = segslip.LinearKneeLeg(tutorial["r"], ratio, knee, attachment=(0.3, 0.6), damping_ratio=0.1)
    gait = segslip.fixed_point(leg, speed=1.5803, height=1.05)
    l1, l2 = (robot.to_si(x, "length") * 1000 for x in leg.segment_lengths)
    a, c = (robot.to_si(x, "length") * 1000 for x in leg.attachment_lengths)
    spring = robot.to_si(leg.spring_constant, "stiffness")
    _assert_quoted(TUTORIAL, f"thigh {l1:.1f} mm, shank {l2:.1f} mm, spring ends {a:.1f} mm and {c:.1f} mm",
                   f"spring {spring:,.0f} N/m".replace(",", " "),
                   f"touchdown angle of {gait.touchdown_angle_deg:.3f} deg",
                   f"**{gait.eigenvalue:.4f}: not self-stable**")
    assert not gait.stable


def _check_front(folder) -> None:
    """Section 9: the front's files, and the numbers the page quotes from them (the count
    of self-stable designs within 150 N m, all on the front; the straight leg's e*)."""
    front = json.loads((folder / "front.json").read_text())
    assert (folder / "front.png").stat().st_size > 0 and (folder / "front.csv").read_text().startswith("source,")
    assert all(row["peak_knee_torque_si"] <= 150.0 for row in front["front"])
    _assert_quoted(TUTORIAL, f"the {front['admissible_cells']} self-stable designs within 150 N m")
    assert len(front["front"]) == front["admissible_cells"]  # "every one of them is on the front"
    _assert_quoted(TUTORIAL, f"(e* = {front['straight']['cost_of_locomotion']:.4f})")


def _check_stable_recommendation(tutorial, optimum: dict) -> None:
    """Sections 6-7: the self-stable optimum (``--require-stable --stability-margin 0.02``)
    as quoted, its SI table from the leg rebuilt here (``Robot.to_si``), and its eigenvalue
    from ``segslip.fixed_point`` at the spec's exact SI gait; and the optimiser without the
    margin runs onto the stability edge (the number the page quotes)."""
    import segslip
    from segslip.cost import cost_of
    from segslip.sweep import load_spec, optimize

    robot, r = tutorial["robot"], tutorial["r"]
    ratio, knee = optimum["parameters"]["segment_ratio"], optimum["parameters"]["knee_angle"]
    leg = segslip.LinearKneeLeg(r, ratio, knee, attachment=(0.3, 0.6), damping_ratio=0.1)
    gait = segslip.fixed_point(leg, speed=robot.from_si(3.5, "speed"), height=robot.from_si(0.525, "length"))
    # the optimiser's eigenvalue is its batch solver's; fixed_point finds the same root (1e-9 deg)
    assert gait.eigenvalue == pytest.approx(optimum["eigenvalue"], abs=1e-6)
    assert abs(gait.eigenvalue) <= 0.98 + 1e-6 and gait.stable
    l1, l2 = (robot.to_si(x, "length") * 1000 for x in leg.segment_lengths)
    a, c = (robot.to_si(x, "length") * 1000 for x in leg.attachment_lengths)
    record = cost_of(gait.stride, robot)
    grid = optimum["grid_parameters"]
    _assert_quoted(TUTORIAL,
                   f"Then {optimum['excluded_cells']}\nof the 1116 cells are excluded",
                   f"(lambda = {grid['segment_ratio']:.3f}, phi0 = {grid['knee_angle']:g} deg)",
                   f"({optimum['fixed_points']} more fixed points)",
                   f"**lambda = {ratio:.3f}, phi0 = {knee:.1f} deg**\n(e* = {optimum['cost_of_locomotion']:.5f}, "
                   f"omega = {optimum['mobility']:.4f}, eigenvalue {gait.eigenvalue:.4f})",
                   f"| thigh / shank | {l1:.1f} mm / {l2:.1f} mm (lambda = {ratio:.3f}) |",
                   f"| rest knee angle | {knee:.1f} deg |",
                   f"{a:.1f} mm up the thigh and {c:.1f} mm down the shank",
                   f"| knee spring | {robot.to_si(leg.spring_constant, 'stiffness'):,.0f} N/m".replace(",", " "),
                   f"| knee damper | {robot.to_si(leg.damper_coefficient, 'damping'):.1f} N s/m",
                   f"| touchdown angle | {gait.touchdown_angle_deg:.3f} deg, eigenvalue {gait.eigenvalue:.4f}",
                   f"| peak knee torque | {optimum['si']['peak_knee_torque_nm']:.1f} N m |",
                   f"| mean power | {record.si['mean_power_w']:.1f} W ({optimum['si']['energy_per_stride_j']:.2f} J "
                   f"per stride), e* = {record.cost_of_locomotion:.5f} |")
    # the SI companions the optimiser reports are the leg's own, converted here
    assert optimum["si"]["thigh_mm"] == pytest.approx(l1, rel=1e-9)
    assert optimum["si"]["knee_spring_n_per_m"] == pytest.approx(robot.to_si(leg.spring_constant, "stiffness"),
                                                                 rel=1e-9)
    edge = optimize(load_spec(ROOT / "examples" / "tutorial_20kg_robot.toml").replace(
        options={"require_stable": True}), workers=1)
    assert f"eigenvalue {edge.eigenvalue:.8f} here" in TUTORIAL and edge.stable

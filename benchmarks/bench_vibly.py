"""segslip's viability kernel beside vibly's (Heim & Sproewitz 2019; github.com/sheim/vibly),
on vibly's straight SLIP demo, and the reference data of validation row V1.

Run: ``.venv/bin/python benchmarks/bench_vibly.py --vibly PATH [--write-reference]``, with
PATH a checkout of vibly (not a dependency of segslip: it is imported from PATH only; it
needs numpy, scipy and numba, which segslip's environment has). vibly's
``demos/computeQ_slip.py`` parameters and grid: 80 kg, 8,200 N/m, leg 1 m, g 9.81 m/s^2,
energy of the apex 0.85 m at 5.5 m/s; 180 normalised heights s = h/E in [0.1, 0.995]
(``linspace(0.1, 1, 181)[:-1]``) x 161 angles of attack from the vertical, -10 to 70 deg.

Prints both wall times (vibly's ``compute_Q_map(parallel=True)`` with ``compute_QV``;
segslip's ``viability`` after its compilation, best of 3) and how the two results
compare: the failure sets, the viable heights and the viable pairs, cell by cell.
``--write-reference`` rewrites ``tests/validation/vibly_reference.py`` from vibly's result.
"""

from __future__ import annotations

import argparse
import base64
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "validation" / "vibly_reference.py"
MASS, STIFFNESS, LEG_LENGTH, GRAVITY = 80.0, 8200.0, 1.0, 9.81
APEX_HEIGHT, APEX_SPEED = 0.85, 5.5


def run_vibly(path: Path) -> dict:
    sys.path.insert(0, str(path))
    from models import slip
    import viability as vibly

    p = {"mass": MASS, "stiffness": STIFFNESS, "resting_length": LEG_LENGTH, "gravity": GRAVITY,
         "angle_of_attack": 1 / 5 * np.pi, "actuator_resting_length": 0}
    x0 = slip.reset_leg(np.array([0, APEX_HEIGHT, APEX_SPEED, 0, 0, 0, 0]), p)
    p["x0"] = x0
    p["total_energy"] = slip.compute_total_energy(x0, p)
    p_map = slip.p_map
    p_map.p, p_map.x, p_map.sa2xp, p_map.xp2s = p, x0, slip.sa2xp, slip.xp2s
    grids = {"states": (np.linspace(0.1, 1, 181)[:-1],),
             "actions": (np.linspace(-10 / 180 * np.pi, 70 / 180 * np.pi, 161),)}
    start = time.perf_counter()
    result = vibly.compute_Q_map(grids, p_map, parallel=True)
    q_v, s_v = vibly.compute_QV(result.q_map, grids)
    seconds = time.perf_counter() - start
    commit = subprocess.run(["git", "-C", str(path), "rev-parse", "HEAD"], capture_output=True, text=True).stdout
    return {"q_fail": result.q_fail, "q_v": q_v, "s_v": s_v, "above": result.q_map == grids["states"][0].size,
            "seconds": seconds, "commit": commit.strip() or "unknown"}


def run_segslip(repeats: int = 3) -> tuple:
    import segslip

    energy = APEX_HEIGHT / LEG_LENGTH + APEX_SPEED ** 2 / (2 * GRAVITY * LEG_LENGTH)
    leg = segslip.StraightLeg(STIFFNESS * LEG_LENGTH / (MASS * GRAVITY))
    grid = dict(energy=energy, heights=np.linspace(0.1, 1, 181)[:-1] * energy,
                touchdown_angles=np.linspace(-10.0, 70.0, 161))
    segslip.viability(leg, energy=energy, heights=3, touchdown_angles=3)  # compile or load, not timed
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        data = segslip.viability(leg, **grid)
        times.append(time.perf_counter() - start)
    return data, min(times)


def _packed(array) -> str:
    return base64.b64encode(np.packbits(np.asarray(array, dtype=bool).ravel()).tobytes()).decode()


def write_reference(result: dict) -> None:
    lines = [
        '"""vibly\'s viability kernel of its straight SLIP demo: the reference of docs/validation.md row V1.',
        "",
        f"Written by ``benchmarks/bench_vibly.py`` (``write_reference``; ``--write-reference`` runs it) from sheim/vibly at commit",
        f"{result['commit']} (``compute_Q_map(parallel=True)``, then ``compute_QV``), on the",
        "parameters and grid of its ``demos/computeQ_slip.py`` (see the script's docstring).",
        "Each array is (180 heights, 161 angles), row-major, bools packed by ``numpy.packbits``",
        "and base64-encoded; ``ABOVE`` marks the pairs whose next state vibly bins above the",
        'grid\'s top height."""',
        "",
        f"COMMIT = {result['commit']!r}",
        "SHAPE = (180, 161)",
    ]
    for name, key in (("FAILED", "q_fail"), ("VIABLE", "q_v"), ("ABOVE", "above")):
        text = _packed(result[key])
        chunks = [text[i:i + 96] for i in range(0, len(text), 96)]
        lines.append(f"{name} = (")
        lines += [f'    "{chunk}"' for chunk in chunks]
        lines.append(")")
    REFERENCE.write_text("\n".join(lines) + "\n")
    print(f"wrote {REFERENCE}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vibly", type=Path, required=True, help="a checkout of github.com/sheim/vibly")
    parser.add_argument("--write-reference", action="store_true")
    args = parser.parse_args()
    theirs = run_vibly(args.vibly)
    data, seconds = run_segslip()
    print(f"vibly {theirs['commit'][:7]}: {theirs['seconds']:.1f} s (compute_Q_map parallel, compute_QV)")
    print(f"segslip: {seconds:.3f} s (viability, best of 3): {theirs['seconds'] / seconds:,.0f} x faster")
    failed, viable = data.failed.values, data.viable.values
    print(f"failure sets: vibly {int(theirs['q_fail'].sum())}, segslip {int(failed.sum())}, differing cells "
          f"{int((theirs['q_fail'] != failed).sum())}")
    print(f"viable heights: vibly {int(theirs['s_v'].sum())}, segslip {int(data.viable_height.sum())}, differing "
          f"{int((theirs['s_v'] != data.viable_height.values).sum())}")
    differ = theirs["q_v"] != viable
    print(f"viable pairs: vibly {int(theirs['q_v'].sum())}, segslip {int(viable.sum())}, differing {int(differ.sum())}"
          f", of which landing above the grid (vibly: viable when the top height is) {int((differ & theirs['above']).sum())}")
    if args.write_reference:
        write_reference(theirs)


if __name__ == "__main__":
    main()

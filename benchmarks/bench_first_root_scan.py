"""Decision 3 of issue 30 at full size: ``fixed_point``'s first gait against an
exhaustive fine scan (0.01 deg, every failure boundary bisected, brentq) on 10,000 drawn
designs across the three legs; the suite runs 1,000 of them
(tests/gaits/test_first_root_fine_scan.py). Not a timing: it reports the disagreements
(the target is none), and the time it took.

Run: ``.venv/bin/python benchmarks/bench_first_root_scan.py [--n 10000] [--seed 3030] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "gaits"))
from fine_scan import compare, drawn_designs  # noqa: E402  (the route lives beside its test)

SAME_ROOT_DEG = 1e-6  # as the test (its comment says why)
KINDS = ("straight", "linear-knee", "rotational-knee")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=3030)  # not the test's seed: other designs
    parser.add_argument("--block", type=int, default=300)
    parser.add_argument("--json", default="", help="write the running totals here after every block")
    args = parser.parse_args()
    designs = drawn_designs(args.n, args.seed)
    compare(designs[:3], SAME_ROOT_DEG)  # compile / load the kernels outside the clock
    start = time.perf_counter()
    per_kind = {kind: {"designs": 0, "gait": 0, "none": 0, "unseen": 0, "disagree": 0, "disagreements": []}
                for kind in KINDS}
    points = 0
    for first in range(0, args.n, args.block):
        block = designs[first:first + args.block]
        result = compare(block, SAME_ROOT_DEG)
        points += result["points"]
        for j, outcome in enumerate(result["outcomes"]):
            kind = KINDS[(first + j) % 3]  # drawn_designs cycles through the kinds
            per_kind[kind]["designs"] += 1
            per_kind[kind][outcome] += 1
        for kind_of, listed in (("disagree", result["disagreements"]), ("unseen", result["unseen"])):
            for i, package, scan in listed:
                leg, speed, height = block[i]
                per_kind[KINDS[(first + i) % 3]]["disagreements"].append(
                    {"design": first + i, "kind": kind_of, "leg": leg.to_dict(), "speed": speed, "height": height,
                     "package_deg": package, "scan_deg": scan})
        done = min(first + args.block, args.n)
        print(f"{done}/{args.n} designs, {time.perf_counter() - start:.0f} s, so far: disagreements "
              f"{sum(k['disagree'] for k in per_kind.values())}, gaits in windows the scans cannot see "
              f"{sum(k['unseen'] for k in per_kind.values())}", flush=True)
        summary = {"designs": done, "of": args.n, "seed": args.seed, "fine_scan_points": points,
                   "seconds": round(time.perf_counter() - start, 1), "per_kind": per_kind}
        if args.json:  # the running totals, so an interrupted run still reports what it checked
            Path(args.json).write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))

if __name__ == "__main__":
    main()

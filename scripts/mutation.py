"""Mutation score of the test suite over the compiled core, the legs and the cost code.

Not part of CI (slow). Uses cosmic-ray (``pip install cosmic-ray`` into the venv; it is
not a test dependency). The repository is copied to a temporary directory and mutated
there, never in place. Each mutant runs a fast subset of the tests chosen by the file it
mutates, with a fresh ``NUMBA_CACHE_DIR``: numba's on-disk cache is keyed by the source
file of each compiled function and does not notice edits to the modules it imports
(``stance`` inlines ``legforce``), so a stale entry would run the unmutated code. The
fresh directory is seeded only with the cache entries of ``_core`` modules that neither
are the mutated module nor (transitively) import it. Since the core caches under a hash
of all its sources (``segslip._core.jit``), a mutant of a ``_core`` file compiles the
whole core afresh (slower, never stale); the seeds still serve mutants outside ``_core``.

Usage::

    .venv/bin/python scripts/mutation.py --sample 60 --seed 1
    .venv/bin/python scripts/mutation.py --sample 20 --files src/segslip/model/legs.py

Prints the score (killed / (killed + survived)) and every surviving mutant's diff.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGETS = ["src/segslip/_core/legforce.py", "src/segslip/_core/stance.py", "src/segslip/_core/dop853.py",
           "src/segslip/_core/fixedpoint.py", "src/segslip/_core/actuated.py", "src/segslip/_core/actuated_stance.py",
           "src/segslip/_core/loads.py", "src/segslip/model/legs.py", "src/segslip/cost"]
COPIED = ["src", "tests", "pyproject.toml", "README.md", "docs"]


def core_dependents(core: Path) -> dict[str, set[str]]:
    """_core module -> the _core modules that import it, directly or through another (read
    from their ``from .x import`` and ``from . import x`` lines, so a new module is never
    missed: a stale numba cache entry of a dependent would run the unmutated code)."""
    imports = {}
    for path in core.glob("*.py"):
        text = path.read_text()
        direct = set(re.findall(r"^from \.(\w+) import", text, re.M))
        for names in re.findall(r"^from \. import (.+)$", text, re.M):
            direct |= {name.split(" as ")[0].strip(" ()") for name in names.split(",")}
        imports[path.stem] = direct

    def reaches(module: str, target: str, seen: set) -> bool:
        for name in imports.get(module, ()):
            if name == target or (name not in seen and reaches(name, target, seen | {name})):
                return True
        return False

    return {target: {m for m in imports if m != target and reaches(m, target, {m})} for target in imports}


DEPENDENTS = core_dependents(REPO / "src" / "segslip" / "_core")

_STRIDE = ["tests/stride_map/test_stride_independent.py", "tests/stride_map/test_stride.py",
           "tests/stride_map/test_reference_failures.py::test_reference_leg_overextended_where_the_leg_first_reaches_its_cut_length",
           "tests/core/test_step_size_rule.py", "tests/stride_map/test_step_counts.py"]
_LEGS = ["tests/model/test_legs.py", "tests/model/test_units.py", "tests/model/test_segment_limits.py",
         "tests/stride_map/test_stride_independent.py"]
_GAITS = ["tests/gaits/test_gaits.py", "tests/gaits/test_hidden_pairs_and_counts.py", "tests/gaits/test_families.py",
          "tests/property/test_gaits_properties.py"]
_ACTUATED = ["tests/cost/test_passive_check.py", "tests/cost/test_failure_outcomes.py",
             "tests/cost/test_actuated_no_liftoff.py", "tests/cost/test_passive_fast.py"]
_COST = ["tests/cost/test_cost.py", "tests/cost/test_internal_forces.py", "tests/cost/test_loads.py",
         "tests/cost/test_table_defaults.py", *_ACTUATED]
#: which tests run for a mutant of a file (by file stem)
SUBSETS = {"legforce": _STRIDE + ["tests/model/test_legs.py", "tests/cost/test_loads.py"], "stance": _STRIDE,
           "dop853": _STRIDE + ["tests/core/test_dop853_tableau.py", "tests/cost/test_actuated_no_liftoff.py"],
           "fixedpoint": _GAITS, "actuated": _ACTUATED, "actuated_stance": _ACTUATED,
           "loads": ["tests/cost/test_loads.py", "tests/cost/test_internal_forces.py"], "legs": _LEGS}


def subset_for(path: str) -> list[str]:
    """The tests a mutant of ``path`` runs (cost modules: the cost tests)."""
    stem = Path(path).stem
    if "/cost/" in path:
        return _COST
    return SUBSETS.get(stem, _STRIDE)


def copy_repo(work: Path) -> None:
    for name in COPIED:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, work / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        elif source.exists():
            shutil.copy2(source, work / name)


def environment(work: Path, cache: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(work / "src"), NUMBA_CACHE_DIR=str(cache), CI="true",
               PYTHONDONTWRITEBYTECODE="1")
    return env


def warm_cache(work: Path, python: str) -> Path:
    """Compile every kernel once for the unmutated copy; returns the cache directory."""
    cache = work / "numba-pristine"
    cache.mkdir()
    code = ("import segslip; from segslip import gaits, cost;"
            "leg = segslip.StraightLeg(20.0); segslip.stride(leg, 1.05, 1.6, 25.0, jacobian=True);"
            "segslip.stride(leg, 1.05, 1.6, 25.0, trajectory=True);"
            "gaits.fixed_point(leg, speed=1.6, height=1.05); cost.actuated_stride(leg, 1.05, 1.6, 25.0, 0.1)")
    subprocess.run([python, "-c", code], env=environment(work, cache), check=True, cwd=work)
    return cache


def seeded_cache(pristine: Path, mutated_stem: str | None) -> Path:
    """A fresh cache directory holding only entries unaffected by a mutant of ``mutated_stem``."""
    fresh = Path(tempfile.mkdtemp(prefix="numba-mutant-"))
    stale = {mutated_stem} | DEPENDENTS.get(mutated_stem, set()) if mutated_stem in DEPENDENTS else set()
    for item in pristine.rglob("*"):
        if item.is_file() and item.name.split(".")[0] not in stale:
            target = fresh / item.relative_to(pristine)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(item, target)
    return fresh


def mutated_file(work: Path) -> str | None:
    """The one source file that differs from the pristine copy (cosmic-ray mutates in
    place). Every other file gets its pristine modification time back, so numba's cache
    entries for it (keyed by the file's time stamp) stay valid after a restored mutant."""
    pristine = work / "pristine"
    found = None
    for original in pristine.rglob("*.py"):
        relative = original.relative_to(pristine)
        current = work / "src" / relative
        if current.read_bytes() != original.read_bytes():
            found = str(Path("src") / relative)
        else:
            stamp = original.stat()
            os.utime(current, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
    return found


def run_tests(work: Path) -> int:
    """The test command of one mutant (called by cosmic-ray inside the copy)."""
    path = mutated_file(work)
    stem = Path(path).stem if path else None
    cache = seeded_cache(work / "numba-pristine", stem)
    try:
        tests = subset_for(path or "")
        command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
        return subprocess.run(command, env=environment(work, cache), cwd=work).returncode
    finally:
        shutil.rmtree(cache, ignore_errors=True)


def write_config(work: Path, files: list[str], timeout: float) -> Path:
    config = work / "cosmic-ray.toml"
    modules = ", ".join(json.dumps(f) for f in files)
    command = f"{sys.executable} {work / 'scripts' / 'mutation.py'} --run-tests {work}"
    config.write_text(f"""[cosmic-ray]
module-path = [{modules}]
timeout = {timeout}
excluded-modules = []
test-command = "{command}"

[cosmic-ray.distributor]
name = "local"
""")
    return config


def sample_session(session: Path, sample: int, seed: int) -> int:
    """Keep ``sample`` randomly chosen mutants; the rest are marked skipped."""
    with sqlite3.connect(session) as db:
        ids = [row[0] for row in db.execute("SELECT job_id FROM work_items")]
        keep = set(random.Random(seed).sample(ids, min(sample, len(ids))))
        for job_id in ids:
            if job_id not in keep:
                db.execute("INSERT INTO work_results (job_id, worker_outcome, output, test_outcome, diff) "
                           "VALUES (?, 'SKIPPED', NULL, NULL, NULL)", (job_id,))
    return len(ids)


def report(session: Path) -> dict:
    with sqlite3.connect(session) as db:
        rows = db.execute("SELECT r.job_id, r.worker_outcome, r.test_outcome, r.diff, m.module_path, "
                          "m.operator_name, m.start_pos_row FROM work_results r JOIN mutation_specs m "
                          "ON r.job_id = m.job_id WHERE r.worker_outcome != 'SKIPPED'").fetchall()
    killed = [r for r in rows if r[2] == "KILLED"]
    survived = [r for r in rows if r[2] == "SURVIVED"]
    other = [r for r in rows if r[2] not in ("KILLED", "SURVIVED")]
    score = len(killed) / max(len(killed) + len(survived), 1)
    print(f"mutants run: {len(rows)}; killed {len(killed)}, survived {len(survived)}, "
          f"incompetent/other {len(other)}; score {score:.1%}")
    for job_id, _, _, diff, module, operator, row in survived:
        print(f"\n--- SURVIVED {module}:{row} {operator} ({job_id})\n{diff}")
    return {"killed": len(killed), "survived": len(survived), "other": len(other), "score": score,
            "survivors": [{"module": r[4], "line": r[6], "operator": r[5], "diff": r[3]} for r in survived]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=60, help="mutants to run (random sample)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--files", nargs="*", default=TARGETS, help="files or folders to mutate")
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds per mutant")
    parser.add_argument("--workdir", type=Path, default=None, help="copy here (default: a new temp dir)")
    parser.add_argument("--run-tests", type=Path, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.run_tests is not None:
        return run_tests(args.run_tests)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="segslip-mutation-"))
    work.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    if not (work / "numba-pristine").exists():  # else: reuse a copy made by an earlier run
        copy_repo(work)
        warm_cache(work, sys.executable)
        print(f"pristine numba cache compiled in {time.perf_counter() - started:.0f} s")
    if not (work / "pristine").exists():
        shutil.copytree(work / "src" / "segslip", work / "pristine" / "segslip",
                        ignore=shutil.ignore_patterns("__pycache__"))
    (work / "scripts").mkdir(exist_ok=True)
    shutil.copy2(Path(__file__), work / "scripts" / "mutation.py")
    print(f"working copy: {work}")
    for stale in (work / "session.sqlite",):
        stale.unlink(missing_ok=True)
    sources = [str(f.relative_to(work)) for name in args.files
               for f in ([work / name] if name.endswith(".py") else sorted((work / name).rglob("*.py")))]
    for tests in {tuple(subset_for(source)) for source in sources}:
        # baseline: every subset passes on the unmutated copy, or a "kill" would mean nothing
        cache = seeded_cache(work / "numba-pristine", None)
        done = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests],
                              env=environment(work, cache), cwd=work, capture_output=True, text=True)
        shutil.rmtree(cache, ignore_errors=True)
        if done.returncode != 0:
            print(done.stdout[-3000:])
            raise SystemExit(f"baseline failed for {tests}")
    print(f"baseline passed ({time.perf_counter() - started:.0f} s)")
    config = write_config(work, args.files, args.timeout)
    session = work / "session.sqlite"
    cosmic = str(Path(sys.executable).with_name("cosmic-ray"))
    subprocess.run([cosmic, "init", str(config), str(session)], check=True, cwd=work)
    total = sample_session(session, args.sample, args.seed)
    print(f"{total} mutants in all; running a sample of {min(args.sample, total)}")
    subprocess.run([cosmic, "exec", str(config), str(session)], check=True, cwd=work,
                   env=dict(os.environ, PYTHONPATH=str(work / "src")))
    summary = report(session)
    summary.update(total_mutants=total, seconds=round(time.perf_counter() - started))
    (work / "mutation-summary.json").write_text(json.dumps(summary, indent=1))
    print(f"\nsummary: {work / 'mutation-summary.json'} ({summary['seconds']} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Save a broad set of segslip's outputs, or compare two saved sets bit for bit.

A refactoring that must change no result is checked by running this before and after it:

    .venv/bin/python scripts/compare_outputs.py --save /tmp/before.npz
    ... change the code ...
    .venv/bin/python scripts/compare_outputs.py --save /tmp/after.npz
    .venv/bin/python scripts/compare_outputs.py --compare /tmp/before.npz /tmp/after.npz

What is saved (every leg kind: straight, linear-knee, rotational-knee; designs drawn from
a fixed seed):

- ``stride()`` over drawn designs x touchdown angles at the default tolerances, with the
  losses: every field of ``StrideResult`` (numbers, None marked apart from NaN, strings,
  the dicts, ``to_dict()`` as JSON), on two grounds (the stored energy lost and returned);
  the same strides with ``jacobian=True``, with ``losses=False`` (``ApexMap``), through
  the general route (explicit ``tolerances``), with a trajectory for a few, and the raw
  44-slot output vector of the compiled kernel;
- ``segslip.strides()`` datasets (every variable) over the same points;
- ``segslip.gaits.fixed_point_batch`` over a plane of designs (every result array, the
  stride at each gait among them) and ``fixed_point_grid`` datasets;
- ``fixed_point``/``fixed_points`` records and ``cost_of`` for a few designs;
- a small sweep per leg kind (``run_sweep``, in memory): every dataset variable.

``--compare`` reports every key whose arrays differ in shape, dtype or any bit (NaN
equal to NaN of the same bits: arrays are compared as raw bytes), and the counts
compared; its exit status is 1 when anything differs.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

N_DESIGNS = 300  # per leg kind
ANGLES = (18.0, 24.0, 28.0, 33.0)  # touchdown angles [deg] per design
SEED = 2023


def _designs(kind: str, rng: np.random.Generator, n: int) -> list:
    import segslip

    legs = []
    for _ in range(n):
        stiffness = float(rng.uniform(10.0, 40.0))
        zeta = float(rng.uniform(0.0, 0.3))
        if kind == "straight":
            legs.append(segslip.StraightLeg(stiffness, damping_ratio=zeta))
            continue
        ratio = float(rng.uniform(0.7, 1.4))
        knee = float(rng.uniform(95.0, 150.0))
        if kind == "linear-knee":
            attachment = (float(rng.uniform(0.2, 0.9)), float(rng.uniform(0.2, 0.9)))
            legs.append(segslip.LinearKneeLeg(stiffness, ratio, knee, attachment=attachment, damping_ratio=zeta))
        else:
            legs.append(segslip.RotationalKneeLeg(stiffness, ratio, knee, damping_ratio=zeta))
    return legs


def _number(value) -> tuple[float, bool]:
    return (math.nan, True) if value is None else (float(value), False)


def _record_arrays(prefix: str, records: list, saved: dict) -> None:
    """Every field of a list of StrideResult / ApexMap / FixedPoint / CostRecord records."""
    names = list(records[0].to_dict().keys())
    for name in names:
        values = [getattr(r, name) if hasattr(r, name) else r.to_dict()[name] for r in records]
        sample = next((v for v in values if v is not None), None)
        if isinstance(sample, bool) or sample is None:
            saved[f"{prefix}/{name}"] = np.array([-1 if v is None else int(v) for v in values])
        elif isinstance(sample, (int, float, np.floating, np.integer)):
            pairs = [_number(v) for v in values]
            saved[f"{prefix}/{name}"] = np.array([p[0] for p in pairs])
            saved[f"{prefix}/{name}.none"] = np.array([p[1] for p in pairs])
        elif isinstance(sample, str):
            saved[f"{prefix}/{name}"] = np.array(values)
        elif isinstance(sample, dict) and all(isinstance(x, float) for x in sample.values()):
            keys = list(sample)
            saved[f"{prefix}/{name}"] = np.array([[math.nan] * len(keys) if v is None else [v[k] for k in keys]
                                                  for v in values])
            saved[f"{prefix}/{name}.none"] = np.array([v is None for v in values])
        elif isinstance(sample, list):
            saved[f"{prefix}/{name}"] = np.array([np.full(np.shape(sample), np.nan) if v is None else np.array(v)
                                                  for v in values], dtype=float)
            saved[f"{prefix}/{name}.none"] = np.array([v is None for v in values])
        else:
            saved[f"{prefix}/{name}"] = np.array([json.dumps(v, sort_keys=True, default=repr) for v in values])
    # in the records' own key order: the JSON a user sees
    saved[f"{prefix}/to_dict"] = np.array([json.dumps(r.to_dict(), default=repr) for r in records])


def _dataset_arrays(prefix: str, data, saved: dict) -> None:
    for name in list(data.data_vars) + list(data.coords):
        saved[f"{prefix}/{name}"] = np.asarray(data[name].values)
    saved[f"{prefix}/.attrs"] = np.array(json.dumps({k: repr(v) for k, v in data.attrs.items()}))
    saved[f"{prefix}/.order"] = np.array(json.dumps([list(data.data_vars), list(data.coords), list(data.dims)]))


def collect() -> dict:
    import segslip
    from segslip import gaits
    from segslip._core import stance as st
    from segslip.stride_map import DEFAULT_TOLERANCES, Tolerances, core_parameters
    from segslip.sweep import SweepSpec, run_sweep

    rng = np.random.default_rng(SEED)
    saved: dict = {}
    counts = {"strides": 0, "gaits": 0}
    grounds = {"lost": segslip.Ground(), "returned": segslip.Ground(80.0, 0.3, "returned")}
    for kind in ("straight", "linear-knee", "rotational-knee"):
        legs = _designs(kind, rng, N_DESIGNS)
        heights = rng.uniform(1.0, 1.1, len(legs))
        speeds = rng.uniform(1.0, 2.5, len(legs))
        for ground_name, ground in grounds.items():
            key = f"{kind}/{ground_name}"
            calls = [(leg, float(h), float(v), a) for leg, h, v in zip(legs, heights, speeds) for a in ANGLES]
            results = [segslip.stride(leg, h, v, a, ground) for leg, h, v, a in calls]
            _record_arrays(f"stride/{key}", results, saved)
            general = [segslip.stride(leg, h, v, a, ground, tolerances=Tolerances()) for leg, h, v, a in calls]
            _record_arrays(f"stride_general/{key}", general, saved)
            counts["strides"] += 2 * len(calls)
            if ground_name == "lost":
                jac = [segslip.stride(leg, h, v, a, ground, jacobian=True) for leg, h, v, a in calls[::3]]
                _record_arrays(f"stride_jacobian/{key}", jac, saved)
                apex = [segslip.stride(leg, h, v, a, ground, losses=False) for leg, h, v, a in calls]
                _record_arrays(f"apex_map/{key}", apex, saved)
                apex_j = [segslip.stride(leg, h, v, a, ground, losses=False, jacobian=True)
                          for leg, h, v, a in calls[::3]]
                _record_arrays(f"apex_map_jacobian/{key}", apex_j, saved)
                counts["strides"] += len(jac) + len(apex) + len(apex_j)
                for j, (leg, h, v, a) in enumerate(calls[:6]):
                    traj = segslip.stride(leg, h, v, a, ground, trajectory=True).trajectory
                    for name, values in (traj or {}).items():
                        saved[f"trajectory/{key}/{j}/{name}"] = np.asarray(values)
                    counts["strides"] += 1
                raw = np.empty((len(calls), st.N_OUT))
                for j, (leg, h, v, a) in enumerate(calls):
                    p = core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=(j % 2 == 0))
                    st.stride_kernel(p, h, v, math.radians(a), raw[j], np.empty((0, 6)), 0)
                saved[f"kernel_out/{key}"] = raw
                counts["strides"] += len(calls)
            # the batch route: one leg, many apexes
            for j, leg in enumerate(legs[:20]):
                data = segslip.strides(leg, height=1.05, speed=speeds[:25], touchdown_angle=ANGLES[j % 4],
                                       ground=ground, parallel=(j % 2 == 0))
                _dataset_arrays(f"strides/{key}/{j}", data, saved)
                counts["strides"] += 25
        # gaits: a plane of designs, each row its own packed leg
        plane = legs[:100]
        rows = np.array([core_parameters(leg, grounds["lost"], DEFAULT_TOLERANCES, sensitivity=True)
                         for leg in plane])
        gait_speeds = np.linspace(1.2, 2.4, len(plane))
        gait_heights = np.full(len(plane), 1.05)
        for parallel in (False, True):
            result = gaits.fixed_point_batch(rows, gait_speeds, gait_heights, parallel=parallel)
            for name, values in result.items():
                saved[f"fixed_point_batch/{kind}/{parallel}/{name}"] = np.asarray(values)
            counts["gaits"] += len(plane)
        result = gaits.fixed_point_batch(rows, gait_speeds, gait_heights, parallel=False, fallback=False)
        for name, values in result.items():
            saved[f"fixed_point_batch_nofallback/{kind}/{name}"] = np.asarray(values)
        counts["gaits"] += len(plane)
        for j, leg in enumerate(legs[:8]):
            for ground_name, ground in grounds.items():
                data = gaits.fixed_point_grid(leg, speed=np.linspace(1.2, 2.4, 6), height=1.05, ground=ground)
                _dataset_arrays(f"fixed_point_grid/{kind}/{ground_name}/{j}", data, saved)
                counts["gaits"] += 6
            data = gaits.fixed_point_grid(leg, touchdown_angle=[22.0, 26.0, 30.0], energy=2.4)
            _dataset_arrays(f"fixed_point_grid_energy/{kind}/{j}", data, saved)
            counts["gaits"] += 3
        singles = []
        everything = []
        for leg in legs[:10]:
            singles.append(gaits.fixed_point(leg, speed=1.6, height=1.05))
            everything.extend(gaits.fixed_points(leg, speed=1.6, height=1.05) or [])
        _record_arrays(f"fixed_point/{kind}", singles, saved)
        if everything:
            _record_arrays(f"fixed_points/{kind}", everything, saved)
        costs = [segslip.cost_of(point) for point in singles]
        _record_arrays(f"cost_of/{kind}", costs, saved)
        counts["gaits"] += len(singles) + len(everything)
        fixed = {"speed": 1.6, "height": 1.05}
        axes = {"stiffness": [15.0, 25.0]}
        if kind == "straight":
            axes["damping_ratio"] = [0.05, 0.2]
        else:
            axes["knee_angle"] = [105.0, 125.0, 145.0]
        spec = SweepSpec.create(kind, fixed=fixed, axes=axes)
        data = run_sweep(spec, None, workers=1, progress=False).dataset
        _dataset_arrays(f"sweep/{kind}", data, saved)
        counts["gaits"] += int(np.prod([len(v) for v in axes.values()]))
    saved[".counts"] = np.array(json.dumps(counts))
    return saved


def compare(a_path: str, b_path: str) -> int:
    a = np.load(a_path, allow_pickle=False)
    b = np.load(b_path, allow_pickle=False)
    differ = []
    values = 0
    for key in sorted(set(a.files) | set(b.files)):
        if key not in a.files or key not in b.files:
            differ.append(f"{key}: only in {'A' if key in a.files else 'B'}")
            continue
        x, y = a[key], b[key]
        if x.shape != y.shape or x.dtype != y.dtype:
            differ.append(f"{key}: shape/dtype {x.shape} {x.dtype} vs {y.shape} {y.dtype}")
            continue
        values += x.size
        if x.tobytes() != y.tobytes():
            if x.dtype.kind == "f":
                bad = int(np.sum(x.view(np.uint8).reshape(x.size, -1) != y.view(np.uint8).reshape(y.size, -1))) \
                    if x.size else 0
                differ.append(f"{key}: {bad} differing bytes")
            else:
                differ.append(f"{key}: differs")
    counts = json.loads(str(a[".counts"])) if ".counts" in a.files else {}
    print(f"compared {len(a.files)} arrays, {values} values ({counts.get('strides', '?')} strides, "
          f"{counts.get('gaits', '?')} gaits)")
    for line in differ:
        print("DIFFERS", line)
    print(f"{len(differ)} differences")
    return 1 if differ else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", metavar="OUT.npz")
    group.add_argument("--compare", nargs=2, metavar=("A.npz", "B.npz"))
    args = parser.parse_args(argv)
    if args.compare:
        return compare(*args.compare)
    saved = collect()
    np.savez_compressed(args.save, **saved)
    print(f"saved {len(saved)} arrays to {args.save}: {json.loads(str(saved['.counts']))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

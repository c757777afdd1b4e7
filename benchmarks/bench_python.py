"""Python-side speed of quatcurve, measured against references in the same process.

Uniform cubic B-spline, 1,000 control rotations, 1,000,000 sorted times:

1. orientation only: ``c.as_quat(t)`` vs the pure-Rust batch (``Curve::eval_many`` into a fresh
   ``Vec``) timed inside the extension (``NativeCurve.bench_rust_batch``);
2. orientation + Ω + Ω̇: ``c.kinematics(t, 2)`` vs ``Curve::kinematics_many``;
3. orientation + angular rate + acceleration vs scipy's ``RotationSpline`` on the same
   keyframes and times (``s(t)``, ``s(t, 1)``, ``s(t, 2)``).

Prints medians and ratios. Targets: Python <= 1.3x Rust; >= 10x faster than scipy.

    python benchmarks/bench_python.py [--n-times 1000000] [--n-controls 1000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc


def median_time(fn, repeats: int) -> float:
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n-times", type=int, default=1_000_000)
    ap.add_argument("--n-controls", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--scipy-repeats", type=int, default=3)
    args = ap.parse_args()

    rng = np.random.default_rng(0)
    n = args.n_controls
    # A smooth random walk of rotations (steps of about 0.3 rad).
    steps = Rotation.from_rotvec(rng.normal(scale=0.3 / np.sqrt(3), size=(n - 1, 3)))
    keys = [Rotation.identity()]
    for s in steps:
        keys.append(keys[-1] * s)
    keys = Rotation.concatenate(keys)
    key_times = np.arange(n, dtype=float)
    c = qc.BSpline(keys, order=4)  # uniform, control i at t = i, domain [0, n - 1]
    t = np.linspace(*c.domain, args.n_times)
    r = args.repeats

    print(f"uniform cubic B-spline, {n} control rotations, {args.n_times:,} sorted times; "
          f"medians of {r} runs")
    rows = []

    # Python and Rust runs alternate, so load on the machine affects both alike.
    for name, order, py_call in [("orientation", 0, lambda: c.as_quat(t)),
                                 ("orientation + Ω + Ω̇", 2, lambda: c.kinematics(t, 2))]:
        py, many, each = [], [], []
        py_call()  # warm-up
        for _ in range(r):
            py.append(median_time(py_call, 1))
            many.append(c._native.bench_rust_batch(t, order, 1, "many")[0])
            each.append(c._native.bench_rust_batch(t, order, 1, "for_each")[0])
        py, many, each = (statistics.median(x) for x in (py, many, each))
        ref = min(many, each)
        rows.append((name, py, ref))
        print(f"  {name}:")
        print(f"    Python call                         {py * 1e3:8.2f} ms")
        print(f"    Rust eval_many/kinematics_many      {many * 1e3:8.2f} ms   Python/Rust {py / many:5.3f}x")
        print(f"    Rust for_each_kinematics (same out) {each * 1e3:8.2f} ms   Python/Rust {py / each:5.3f}x")
        print(f"    => vs the faster Rust batch: {py / ref:5.3f}x  (target <= 1.3x)")
    py2 = rows[1][1]

    spline = RotationSpline(key_times, keys)
    sc = median_time(lambda: (spline(t), spline(t, 1), spline(t, 2)), args.scipy_repeats)
    print(f"  scipy RotationSpline (orientation + rate + acceleration, same keyframes and times): "
          f"{sc * 1e3:8.1f} ms")
    print(f"  quatcurve kinematics(t, 2) is {sc / py2:5.1f}x faster than scipy  (target >= 10x)")
    # Sanity: the two do the same amount of output work.
    k = c.kinematics(t[:5], 2)
    assert k.q.shape == (5, 4) and k.alpha.shape == (5, 3)


if __name__ == "__main__":
    main()

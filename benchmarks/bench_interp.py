"""Construction speed of quatcurve's keyframe splines against scipy's RotationSpline.

Same 100,000 keyframes for both (random walks, non-uniform times ``dt ∈ [0.3, 0.7]``): "moderate"
steps with components uniform in ±0.5 rad (≤ 50°, as in the Rust criterion bench) and "heavy"
normally distributed steps (mean ≈ 53°, largest ≈ 177°):
``qc.BSpline.interpolate(times, keys)`` (C2 cubic, natural ends, keyframe error <= 1e-12 rad),
``qc.HermiteSpline(times, keys)`` and ``scipy.spatial.transform.RotationSpline(times, keys)``.
Also fits 10,000 noisy samples with 1,000 control rotations (``qc.BSpline.fit``).

Prints medians and the ratio scipy / quatcurve. Target: interpolate >= 10x faster than
RotationSpline construction. The two are timed in ``--rounds`` alternating rounds (``--repeats``
runs of ours, then ``--repeats // 3`` of scipy's, each round's ratio from its two medians) and the
median of the rounds' ratios is reported with their range, so that a burst of load on the (shared,
2-core) machine moves one round's ratio rather than the result.

    python benchmarks/bench_interp.py [--n 100000] [--repeats 9] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np
from bench_python import median_time  # the script's own folder is on sys.path
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    n = args.n
    times = np.cumsum(np.r_[0.0, 0.5 + 0.4 * (rng.random(n - 1) - 0.5)])
    for label, rv in [
        ("moderate", rng.random((n - 1, 3)) - 0.5),
        ("heavy", rng.normal(scale=1.0 / np.sqrt(3), size=(n - 1, 3))),
    ]:
        steps = Rotation.from_rotvec(rv)
        q = np.empty((n, 4))
        cur = Rotation.identity()
        q[0] = cur.as_quat()
        for i, s in enumerate(steps):
            cur = cur * s
            q[i + 1] = cur.as_quat()
        keys = Rotation.from_quat(q)
        c, (iters, err) = qc.BSpline.interpolate(times, keys, return_info=True)
        hit = float((c(times) * keys.inv()).magnitude().max())
        rounds = []  # (ours, Hermite, scipy) medians per round
        for _ in range(args.rounds):
            t_qc = median_time(lambda: qc.BSpline.interpolate(times, q), args.repeats)
            t_h = median_time(lambda: qc.HermiteSpline(times, q), args.repeats)
            t_sp = median_time(lambda: RotationSpline(times, keys), max(1, args.repeats // 3))
            rounds.append((t_qc, t_h, t_sp))
        t_qc, t_h, t_sp = (statistics.median(r[i] for r in rounds) for i in range(3))
        ratios = sorted(r[2] / r[0] for r in rounds)
        ratios_h = sorted(r[2] / r[1] for r in rounds)
        big = np.degrees(steps.magnitude().max())
        print(f"[{label}, largest step {big:.0f} deg] {n} keyframes ({args.rounds} rounds, medians):")
        print(f"  BSpline.interpolate    {t_qc * 1e3:9.2f} ms  (Newton iterations {iters}, max keyframe error {hit:.1e} rad)")
        print(f"  HermiteSpline          {t_h * 1e3:9.2f} ms")
        print(f"  scipy RotationSpline   {t_sp * 1e3:9.2f} ms")
        print(f"  ratio RotationSpline / BSpline.interpolate = {statistics.median(ratios):.1f}x   "
              f"(rounds {ratios[0]:.1f}x .. {ratios[-1]:.1f}x; target >= 10x)")
        print(f"  ratio RotationSpline / HermiteSpline       = {statistics.median(ratios_h):.1f}x")

    # fit: 10,000 samples, 1,000 controls
    m, nc = 10_000, 1000
    ctrl = Rotation.from_rotvec(np.cumsum(rng.normal(size=(nc, 3)) * 0.1, axis=0))
    knots = np.r_[[0.0] * 4, np.linspace(0, 100, nc - 2)[1:-1], [100.0] * 4]
    truth = qc.BSpline(ctrl, knots=knots)
    ts = np.linspace(0, 100, m)
    ys = truth(ts) * Rotation.from_rotvec(rng.normal(size=(m, 3)) * 0.01)
    _, rep = qc.BSpline.fit(ts, ys, knots=knots)
    t_fit = median_time(lambda: qc.BSpline.fit(ts, ys, knots=knots), args.repeats)
    print(f"fit {m} samples, {nc} controls: {t_fit * 1e3:9.2f} ms  ({rep.iterations} LM iterations, "
          f"RMS residual {rep.rms_orientation:.4f} rad)   (target < 1000 ms)")


if __name__ == "__main__":
    main()

"""Speed of ``BSpline.minimum_energy`` through 1,000 keyframes with ``knots_per_interval=4``
(issue 17 item 6: target < 1 s) from Python, beside ``BSpline.interpolate`` through the same
keyframes in the same run (the reference ratio).

Inputs (the same streams as the Rust example ``minimum_energy_1000`` and the criterion bench
``benches/minimum_energy.rs``, xorshift64 from the same seed): ``walk``, a random walk of steps
``50° u^2.64`` (median 8°, at most 50°) about uniform axes, keyframes every 0.5–1.5 s; ``uneven``,
the same with spacings ``0.2 · 25^(u^1.9)`` s (0.2×–5× their mean of ≈ 1 s); ``turn``, the walk
with one 170° step at keyframe 500 and every keyframe from 700 on given with the other sign.
Energies: ``acceleration``, ``torque`` with diag(1, 2, 3) and with a non-diagonal inertia.

Prints per case the median seconds over ``--repeats`` runs, the SQP iterations, the keyframe error
and the ratio to interpolate's median (a case that raises is reported with its error).

    python benchmarks/bench_minimum_energy.py [--n 1000] [--repeats 5] [--cases walk,uneven,turn]
"""

from __future__ import annotations

import argparse

import numpy as np
from bench_python import median_time  # the script's own folder is on sys.path
from scipy.spatial.transform import Rotation

import quatcurve as qc

MASK = (1 << 64) - 1


def keyframes(case: str, n: int):
    """(times, scalar-last quaternions) of ``case``, as in the Rust example."""
    seed = 0x2545F4914F6CDD1D

    def uniform():
        nonlocal seed
        seed ^= (seed << 13) & MASK
        seed ^= seed >> 7
        seed ^= (seed << 17) & MASK
        return (seed >> 11) / float(1 << 53)

    ts, qs = [], []
    t, q = 0.0, Rotation.identity()
    for j in range(n):
        ts.append(t)
        x = q.as_quat()
        qs.append(-x if case == "turn" and j >= 700 else x)
        a, b = uniform(), uniform()
        t += 0.2 * 25.0 ** (a**1.9) if case == "uneven" else 0.5 + a
        z = 2.0 * uniform() - 1.0
        phi = 2.0 * np.pi * uniform()
        axis = np.array([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z])
        step = np.radians(170.0) if case == "turn" and j == 499 else np.radians(50.0) * b**2.64
        q = q * Rotation.from_rotvec(axis * step)
    return np.array(ts), np.array(qs)


ENERGIES = [
    ("acceleration", {}),
    ("torque diag(1,2,3)", {"energy": "torque", "inertia": [1.0, 2.0, 3.0]}),
    ("torque full", {"energy": "torque", "inertia": [[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]]}),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", default="walk,uneven,turn")
    args = ap.parse_args()
    for case in args.cases.split(","):
        times, q = keyframes(case, args.n)
        t_i = median_time(lambda: qc.BSpline.interpolate(times, q), max(args.repeats, 5))
        print(f"{case}: interpolate median {1e3 * t_i:.1f} ms")
        for name, kw in ENERGIES:
            try:
                _, rep = qc.BSpline.minimum_energy(times, q, knots_per_interval=4, return_info=True, **kw)
            except ValueError as e:
                print(f"  {name:20s} raises: {e}")
                continue
            t = median_time(lambda: qc.BSpline.minimum_energy(times, q, knots_per_interval=4, **kw), args.repeats)
            print(
                f"  {name:20s} median {1e3 * t:8.1f} ms  ({t / t_i:6.1f}x interpolate)  "
                f"{rep.iterations:3d} iterations  keyframe error {rep.keyframe_error:.1e} rad"
            )


if __name__ == "__main__":
    main()

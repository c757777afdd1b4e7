"""Construction speed of quatcurve's keyframe splines against scipy's RotationSpline.

The same keyframes for both, on three inputs (and a fourth on request, ``--inputs ...,heavy``):

* "walk": 100,000 keyframes, non-uniform times ``dt ∈ [0.3, 0.7]``, steps with components uniform
  in ±0.5 rad (≤ 50°, median ≈ 28°; as in the Rust criterion bench);
* "small steps": the same times, steps about a random axis by a truncated exponential angle
  (≤ 50°, median 8°);
* "motion capture": 20,000 poses at 300 Hz with a 12 s gap in the middle, the body rate a smooth
  few rad/s with spikes of 50 rad/s (10 ms wide, one every 2 s), 0.005 rad measurement noise;
* "heavy" (not by default): 100,000 keyframes, normally distributed steps (mean ≈ 53°, largest
  ≈ 177°).

``qc.BSpline.interpolate(times, keys)`` (C2 cubic, natural ends, keyframe error <= 1e-12 rad),
``qc.HermiteSpline(times, keys)`` and ``scipy.spatial.transform.RotationSpline(times, keys)``.
Also fits 10,000 noisy samples with 1,000 control rotations (``qc.BSpline.fit``).

For each input: the cold first call (a fresh process: nothing warm, no pages reused), its peak
memory (how far the process's resident set grows during that call, per keyframe; Linux), then warm
medians. Ours and scipy's are timed in ``--rounds`` alternating rounds (``--repeats`` runs of
ours, then ``--repeats // 3`` of scipy's, each round's ratio from its two medians) and the median
of the rounds' ratios is reported with their range, so that a burst of load on the (shared,
2-core) machine moves one round's ratio rather than the result. Targets: interpolate >= 15x
faster than RotationSpline construction on "walk", "small steps" and "motion capture".

    python benchmarks/bench_interp.py [--n 100000] [--repeats 9] [--rounds 3] [--inputs walk,small,mocap] [--clock cpu]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

import numpy as np
from bench_python import median_time, set_clock  # the script's own folder is on sys.path
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc


def walk_from_steps(rv: np.ndarray) -> np.ndarray:
    """Scalar-last quaternions of the walk ``q_0 = 1``, ``q_{i+1} = q_i Exp(rv_i)``."""
    steps = Rotation.from_rotvec(rv).as_quat()
    q = np.empty((len(rv) + 1, 4))
    x, y, z, w = 0.0, 0.0, 0.0, 1.0
    q[0] = (x, y, z, w)
    for i, (bx, by, bz, bw) in enumerate(steps.tolist()):  # Hamilton product q · b, scalar-last
        x, y, z, w = (w * bx + x * bw + y * bz - z * by, w * by - x * bz + y * bw + z * bx,
                      w * bz + x * by - y * bx + z * bw, w * bw - x * bx - y * by - z * bz)
        q[i + 1] = (x, y, z, w)
    return q


def random_axes(rng: np.random.Generator, n: int) -> np.ndarray:
    a = rng.normal(size=(n, 3))
    return a / np.linalg.norm(a, axis=1, keepdims=True)


def inputs(name: str, n: int) -> tuple[np.ndarray, np.ndarray, str]:
    """``(times, quaternions, description)`` of one input (deterministic)."""
    rng = np.random.default_rng({"walk": 0, "small": 1, "mocap": 2, "heavy": 3}[name])
    times = np.cumsum(np.r_[0.0, 0.5 + 0.4 * (rng.random(n - 1) - 0.5)])
    if name == "walk":
        rv = rng.random((n - 1, 3)) - 0.5
    elif name == "heavy":
        rv = rng.normal(scale=1.0 / np.sqrt(3), size=(n - 1, 3))
    elif name == "small":
        # angle ~ exponential of scale s truncated to [0, 50°], s chosen for a median of 8°
        top, med = np.radians(50.0), np.radians(8.0)
        s = med / np.log(2)
        for _ in range(50):  # median of the truncated law: s ln(2 / (1 + e^(−top/s))) = med
            s = med / np.log(2.0 / (1.0 + np.exp(-top / s)))
        u = rng.random(n - 1)
        angle = -s * np.log1p(-u * (1.0 - np.exp(-top / s)))
        rv = random_axes(rng, n - 1) * angle[:, None]
    elif name == "mocap":
        return mocap(rng)
    else:
        raise ValueError(name)
    q = walk_from_steps(rv)
    ang = np.degrees(np.linalg.norm(rv, axis=1))
    return times, q, f"{n:,} keyframes, steps median {np.median(ang):.0f} deg, largest {ang.max():.0f} deg"


def mocap(rng: np.random.Generator, rate: float = 300.0, poses: int = 20_000, gap: float = 12.0):
    """300 Hz poses of a body turning at a few rad/s with 50 rad/s spikes, a 12 s gap."""
    dt = 1.0 / rate
    total = poses + int(round(gap * rate))
    t = np.arange(total) * dt
    w = np.zeros((total, 3))
    for k in range(3):  # smooth: a few sinusoids per axis, about 3 rad/s
        for f, a in [(0.13, 2.0), (0.41, 1.0), (1.3, 0.5)]:
            w[:, k] += a * np.sin(2 * np.pi * f * (1 + 0.2 * k) * t + rng.random() * 6.28)
    for c in np.arange(1.0, t[-1], 2.0):  # spikes: 50 rad/s peak, 10 ms wide, random axes
        w += 50.0 * np.exp(-0.5 * ((t - c) / 0.005) ** 2)[:, None] * random_axes(rng, 1)
    q = walk_from_steps(w[:-1] * dt)  # rate held over each 1/300 s step
    noise = Rotation.from_rotvec(rng.normal(0.0, 0.005, (total, 3)))
    q = (Rotation.from_quat(q) * noise).as_quat()
    mid = total // 2
    keep = (t < t[mid] - gap / 2) | (t >= t[mid] + gap / 2)
    t, q = t[keep], q[keep]
    peak = np.linalg.norm(w, axis=1).max()
    return t, q, (f"{len(t):,} poses at {rate:.0f} Hz, a {gap:.0f} s gap, rate up to {peak:.0f} rad/s, "
                  f"0.005 rad noise")


def cold(name: str, n: int) -> dict:
    """The first call in a fresh process: seconds (``wall``, ``cpu``: its CPU time), and the growth of the resident set at its peak
    during the call (bytes; Linux: the peak is reset before the call through /proc/self/clear_refs)."""
    code = (
        "import json, re, sys, time\n"
        "sys.path.insert(0, sys.argv[1])\n"
        "import bench_interp as b, quatcurve as qc\n"
        "t, q, _ = b.inputs(sys.argv[2], int(sys.argv[3]))\n"
        "kb = lambda key: int(re.search(key + r':\\s+(\\d+)', open('/proc/self/status').read()).group(1))\n"
        "open('/proc/self/clear_refs', 'w').write('5')\n"
        "r0 = kb('VmRSS')\n"
        "t0, c0 = time.perf_counter(), time.process_time(); qc.BSpline.interpolate(t, q)\n"
        "s, c = time.perf_counter() - t0, time.process_time() - c0\n"
        "print(json.dumps({'wall': s, 'cpu': c, 'peak_growth': 1024 * (kb('VmHWM') - r0), 'n': len(t)}))\n"
    )
    folder = __file__.rsplit("/", 1)[0] if "/" in __file__ else "."
    out = subprocess.run([sys.executable, "-c", code, folder, name, str(n)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--inputs", default="walk,small,mocap")
    ap.add_argument("--no-fit", action="store_true", help="skip the fit benchmark")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="cpu: this process's CPU time, both of the solver's threads summed (against us)")
    args = ap.parse_args()
    set_clock(args.clock)
    for name in args.inputs.split(","):
        times, q, what = inputs(name, args.n)
        keys = Rotation.from_quat(q)
        first = cold(name, args.n)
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
        print(f"[{name}: {what}] ({args.rounds} rounds, medians, {args.clock} clock):")
        print(f"  BSpline.interpolate    {t_qc * 1e3:9.2f} ms  (Newton iterations {iters}, max keyframe error {hit:.1e} rad)")
        print(f"  HermiteSpline          {t_h * 1e3:9.2f} ms")
        print(f"  scipy RotationSpline   {t_sp * 1e3:9.2f} ms")
        print(f"  ratio RotationSpline / BSpline.interpolate = {statistics.median(ratios):.1f}x   "
              f"(rounds {ratios[0]:.1f}x .. {ratios[-1]:.1f}x; target >= 15x)")
        print(f"  ratio RotationSpline / HermiteSpline       = {statistics.median(ratios_h):.1f}x")
        t1 = first[args.clock]
        print(f"  cold first call (a fresh process): {t1 * 1e3:.1f} ms ({t_sp / t1:.1f}x "
              f"faster than scipy's warm median); peak memory {first['peak_growth'] / first['n']:.0f} bytes per keyframe")

    if args.no_fit:
        return
    rng = np.random.default_rng(0)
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

"""Python-side speed of quatcurve, measured against references in the same process.

Uniform cubic B-spline, 1,000 control rotations, 1,000,000 sorted times:

1. orientation only: ``c.as_quat(t)`` vs the pure-Rust batch (``Curve::eval_many`` into a fresh
   ``Vec``) timed inside the extension (``NativeCurve.bench_rust_batch``);
2. orientation + Ω + Ω̇: ``c.kinematics(t, 2)`` vs ``Curve::kinematics_many``;
3. orientation + angular rate + acceleration vs scipy's ``RotationSpline`` on the same
   keyframes and times (``s(t)``, ``s(t, 1)``, ``s(t, 2)``), as one ``kinematics`` call and as
   scipy users write it, three calls ``c(t)``, ``c(t, 1)``, ``c(t, 2)`` (timed in alternating
   rounds with scipy's; the ratio is the median of the rounds' ratios);
4. ``c(t)`` (a ``Rotation``) against ``c.as_quat(t)`` (the array): the cost of the ``Rotation``;
5. one time per call (a Python float): ``c(t)``, ``c(t, 1)``, ``c.as_quat(t)``, the native calls
   alone and scipy's own ``Rotation`` constructors for one quaternion (which ``c(t)`` does not
   call: ``_convert.as_rotation``), in wall-clock and in CPU time (``time.process_time``: not
   counting time spent waiting for a core on a loaded machine).

Prints medians and ratios. Targets: Python <= 1.3x Rust; kinematics >= 10x and the three calls
>= 15x faster than scipy; ``c(t)`` within 10 ns per point of ``c.as_quat(t)``; under 2 µs per
call for one time (of quatcurve's own work).

    python benchmarks/bench_python.py [--n-times 1000000] [--n-controls 1000] [--repeats 7] [--clock cpu]
"""

from __future__ import annotations

import argparse
import statistics
import time
import timeit

import numpy as np
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc


#: The clock of :func:`median_time`: wall-clock by default; ``--clock cpu`` takes this process's CPU
#: time (``time.process_time``, all threads), which does not count the time spent waiting for a
#: core, so that ratios on a loaded machine are not decided by which call was preempted (a call
#: shorter than a time slice mostly is not, a long one is).
CLOCK = time.perf_counter


def median_time(fn, repeats: int) -> float:
    out = []
    for _ in range(repeats):
        t0 = CLOCK()
        fn()
        out.append(CLOCK() - t0)
    return statistics.median(out)


def set_clock(name: str) -> None:
    """``"wall"`` or ``"cpu"`` for :data:`CLOCK`."""
    global CLOCK
    CLOCK = {"wall": time.perf_counter, "cpu": time.process_time}[name]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n-times", type=int, default=1_000_000)
    ap.add_argument("--n-controls", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--scipy-repeats", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="what median_time measures (cpu: this process's CPU time, for a loaded machine)")
    args = ap.parse_args()
    set_clock(args.clock)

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
          f"medians of {r} runs ({args.clock} clock)")
    rows = []

    # Python and Rust runs alternate, so load on the machine affects both alike.
    for name, order, py_call in [("orientation", 0, lambda: c.as_quat(t)),
                                 ("orientation + Ω + Ω̇", 2, lambda: c.kinematics(t, 2))]:
        py, many, each = [], [], []
        py_call()  # warm-up

        def rust(api: str, order: int = order) -> float:
            """The Rust batch's own (wall-clock) time, or its CPU time as this process saw it."""
            if args.clock == "wall":
                return c._native.bench_rust_batch(t, order, 1, api)[0]
            return median_time(lambda: c._native.bench_rust_batch(t, order, 1, api), 1)

        for _ in range(r):
            py.append(median_time(py_call, 1))
            many.append(rust("many"))
            each.append(rust("for_each"))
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

    three_calls(c, spline, t, args)
    rotation_cost(c, t, args.repeats)
    one_time(c, float(np.mean(c.domain)))


def three_calls(c, spline, t, args) -> None:
    """scipy's call pattern, ``c(t), c(t, 1), c(t, 2)``, against ``s(t), s(t, 1), s(t, 2)`` in
    alternating rounds (``--rounds``; each round's ratio from its two medians)."""
    n = t.size
    calls = [lambda: c(t), lambda: c(t, 1), lambda: c(t, 2)]
    for f in calls:
        f()  # warm-up
    ours, theirs, ratios = [], [], []
    for _ in range(args.rounds):
        each = [median_time(f, args.repeats) for f in calls]
        sc = median_time(lambda: (spline(t), spline(t, 1), spline(t, 2)), args.scipy_repeats)
        ours.append(each)
        theirs.append(sc)
        ratios.append(sc / sum(each))
    each = [statistics.median(r[i] for r in ours) for i in range(3)]
    sc = statistics.median(theirs)
    ratios.sort()
    per = [e * 1e9 / n for e in each]
    print(f"  as scipy users call it ({n:,} times, {args.rounds} alternating rounds):")
    print(f"    c(t) {per[0]:6.1f} + c(t, 1) {per[1]:6.1f} + c(t, 2) {per[2]:6.1f} = {sum(per):6.1f} ns per point")
    print(f"    s(t) + s(t, 1) + s(t, 2) (scipy RotationSpline)  {sc * 1e9 / n:8.1f} ns per point")
    print(f"    => {statistics.median(ratios):5.1f}x faster than scipy (rounds {ratios[0]:.1f}x .. {ratios[-1]:.1f}x; "
          f"target >= 15x)")


def rotation_cost(c, t, repeats: int) -> None:
    """``c(t)`` (a ``Rotation``) against ``c.as_quat(t)``: alternating runs, the median of the
    per-run differences."""
    n = t.size
    c(t), c.as_quat(t)  # warm-up
    diffs, rots, arrs = [], [], []
    for _ in range(max(repeats, 7)):
        a = median_time(lambda: c.as_quat(t), 1)
        r = median_time(lambda: c(t), 1)
        arrs.append(a)
        rots.append(r)
        diffs.append(r - a)
    print(f"  the Rotation of c(t): c(t) {statistics.median(rots) * 1e9 / n:6.1f}, c.as_quat(t) "
          f"{statistics.median(arrs) * 1e9 / n:6.1f} ns per point; difference "
          f"{statistics.median(diffs) * 1e9 / n:+5.1f} ns per point (target <= 10)")


def one_time(c, t1: float, number: int = 10_000, repeats: int = 7) -> None:
    """Per-call cost for one time (a Python float): wall-clock and CPU-time medians."""
    q1 = c.as_quat(t1)
    t0 = np.asarray(t1)
    cases = [
        ("c(t) -> Rotation", lambda: c(t1)),
        ("c(t, 1)", lambda: c(t1, 1)),
        ("c(t, 2)", lambda: c(t1, 2)),
        ("c.as_quat(t)", lambda: c.as_quat(t1)),
        ("native eval alone (0-d array)", lambda: c._native.eval(t0, False)),
        ("native eval_at alone (a float)", lambda: c._native.eval_at(t1)),
        ("scipy Rotation.from_quat(one q)", lambda: Rotation.from_quat(q1)),
        ("scipy Rotation(q, normalize=False, copy=False)", lambda: Rotation(q1, normalize=False, copy=False)),
    ]
    print(f"  one time per call (medians of {repeats} x {number:,} calls; wall / CPU time):")
    for name, f in cases:
        wall = statistics.median(timeit.repeat(f, number=number, repeat=repeats)) / number
        cpu = statistics.median(timeit.Timer(f, timer=time.process_time).repeat(number=number, repeat=repeats)) / number
        print(f"    {name:48s} {wall * 1e6:6.2f} / {cpu * 1e6:6.2f} µs")
    print("    (target: under 2 µs per call; c(t) assembles its Rotation as scipy's constructor would leave it,\n"
          "     without calling it: quatcurve._convert.as_rotation)")

if __name__ == "__main__":
    main()

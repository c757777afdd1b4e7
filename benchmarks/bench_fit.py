"""Speed of ``BSpline.fit(smoothing="auto")`` (λ by generalised cross-validation) against the
plain ``fit(smoothing=0)`` and a fixed ``smoothing=1e-6`` fit of the same data, measured in the
same run.

The data: ``--n`` (20,000) orientation samples at 300 Hz with a 12 s gap after the first half,
time stamps jittered by up to ±0.2 sample spacings (distinct, increasing), a smooth truth
(``rotvec = (sin 0.7t, 0.5 cos 0.3t, 0.2t)``) times 0.01 rad normal noise; a control rotation
every 0.02 s on clamped uniform knots (3,933 controls). Each case runs ``--repeats`` times;
medians are printed with the ratio against ``smoothing=0``, and the auto fit's report (λ,
effective degrees of freedom, GCV, iterations) with its RMS error against the truth beside the
fixed fits'. Target (issue 17): auto under 1 s.

    python benchmarks/bench_fit.py [--n 20000] [--repeats 5]
"""

from __future__ import annotations

import argparse

import numpy as np
from bench_python import median_time  # the script's own folder is on sys.path
from scipy.spatial.transform import Rotation

import quatcurve as qc


def data(n: int, seed: int = 1):
    rng = np.random.default_rng(seed)
    hz = 300.0
    t = np.arange(n) / hz + rng.uniform(-0.2, 0.2, n) / hz
    t[n // 2:] += 12.0
    truth = lambda s: Rotation.from_rotvec(np.c_[np.sin(0.7 * s), 0.5 * np.cos(0.3 * s), 0.2 * s])  # noqa: E731
    y = truth(t) * Rotation.from_rotvec(rng.normal(scale=0.01, size=(n, 3)))
    return t, y, truth


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=20_000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    t, y, truth = data(args.n)
    nc = int((t[-1] - t[0]) / 0.02)
    grid = np.linspace(t[0], t[-1], 20_001)
    cases = [
        ("smoothing=0", dict(smoothing=0.0, allow_unconverged=True)),
        ("smoothing=1e-6", dict(smoothing=1e-6)),
        ('smoothing="auto"', dict(smoothing="auto")),
    ]
    print(f"{args.n} samples (300 Hz, 12 s gap), {nc} controls, medians of {args.repeats} runs")
    base = None
    for label, kw in cases:
        c, rep = qc.BSpline.fit(t, y, num_control=nc, **kw)
        med = median_time(lambda: qc.BSpline.fit(t, y, num_control=nc, **kw), args.repeats)
        base = med if base is None else base
        err = float(np.sqrt(np.mean((c(grid).inv() * truth(grid)).magnitude() ** 2)))
        print(f"  {label:>17}: {1e3 * med:8.1f} ms  ({med / base:4.2f}x smoothing=0)  iterations {rep.iterations:2d}, "
              f"converged {rep.converged}, λ = {rep.smoothing:.3e} s³, dof {rep.effective_dof:.1f}, "
              f"GCV {rep.gcv:.4e}, RMS error to the truth {err:.2e} rad")


if __name__ == "__main__":
    main()

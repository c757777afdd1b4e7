"""Fitting a whole data set of trajectory files on Dask (the recipe of the README).

Each task reads one file with :mod:`quatcurve.io` and fits it; curves pickle, so they come back to
the client as ordinary quatcurve objects, and the fit releases the GIL while it solves, so a worker
may also run several threads.

    python examples/dask_fit.py FILE [FILE ...]          # a LocalCluster on this machine
    python examples/dask_fit.py --scheduler tcp://host:8786 FILE ...
"""

from __future__ import annotations

import argparse
import math
from typing import List, Tuple

import quatcurve as qc


def fit_file(path: str, dt: float = 0.05, smoothing: float = 1e-4) -> Tuple[str, qc.BSpline, qc.FitReport, int]:
    """One task: ``(path, curve, report, offset_ns)`` for the file at ``path``."""
    traj = qc.io.read_trajectory(path)
    n = max(1, math.ceil(traj.times[-1] / dt - 1e-9)) + 3
    curve, report = qc.BSpline.fit(traj.times, traj.rotations, num_control=n, smoothing=smoothing)
    return path, curve, report, traj.offset_ns


def fit_all(client, paths: List[str], **options) -> list:
    """Every file's fit, in the order of ``paths`` (``client``: a ``distributed.Client``)."""
    futures = client.map(fit_file, paths, **options, pure=False)
    return client.gather(futures)


def main() -> None:
    from distributed import Client, LocalCluster

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("files", nargs="+")
    p.add_argument("--scheduler", help="address of a running scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        client = Client(LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=None))
    with client:
        for path, curve, report, _ in fit_all(client, args.files):
            print(f"{path}: rms {report.rms_orientation:.3g} rad in {report.iterations} iterations, {curve!r}")


if __name__ == "__main__":
    main()

"""The Dask recipe (examples/dask_fit.py): a set of files fitted on a LocalCluster with two
workers gives the same curves as the serial run."""

import importlib.util
import os
import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

distributed = pytest.importorskip("distributed")

HERE = os.path.dirname(__file__)


def _recipe():
    spec = importlib.util.spec_from_file_location("dask_fit", os.path.join(HERE, "..", "examples", "dask_fit.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_local_cluster_fits_equal_the_serial_run(tmp_path):
    recipe = _recipe()
    paths = []
    for i in range(4):
        rng = np.random.default_rng(i)
        t = np.arange(0, 6, 1 / 100)
        rot = R.from_rotvec(np.c_[np.sin(t + i), 0.5 * t, np.cos(0.7 * t)]) * R.from_rotvec(rng.normal(0, 0.01, (len(t), 3)))
        q = rot.as_quat()
        p = tmp_path / f"seq{i}.txt"
        ns = 1_403_636_579_000_000_000 + np.rint(t * 1e9).astype(np.int64)
        p.write_text("".join(f"{v // 10**9}.{v % 10**9:09d} 0 0 0 {a[0]!r} {a[1]!r} {a[2]!r} {a[3]!r}\n"
                             for v, a in zip(ns.tolist(), q.tolist())))
        paths.append(str(p))
    serial = [recipe.fit_file(p) for p in paths]
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        remote = recipe.fit_all(client, paths)
    ts = np.linspace(0, 5.99, 333)
    for (p1, c1, r1, o1), (p2, c2, r2, o2) in zip(serial, remote):
        assert p1 == p2 and o1 == o2 and r1.iterations == r2.iterations and r1.cost == r2.cost
        # a curve crossing a process boundary is rebuilt from its control rotations (the last bit of
        # its increments may change, about 2e-16): the serial curve, pickled once, is the same bit for bit
        c1 = pickle.loads(pickle.dumps(c1))
        assert np.array_equal(c1.as_quat(ts), c2.as_quat(ts))
        assert np.array_equal(c1(ts, 2), c2(ts, 2))

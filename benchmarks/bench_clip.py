"""Speed of :class:`quatcurve.AnimationClip`: import and evaluation of a skeleton clip, against
looping over the joints in Python with the same curves, in the same process.

The clip: 100 joints in a random tree, each with a LINEAR rotation and a LINEAR translation
channel of 1,000 keys (the two on different times), written by this script as a ``.glb`` with
pygltflib. Measured (medians of ``--repeats`` runs):

1. import: ``AnimationClip.read(path)`` (target < 100 ms);
2. local poses of every joint at 1,000 times: ``clip.local_poses(t)`` vs a Python loop over the
   joints with scipy ``Slerp`` and ``np.interp`` (built beforehand, not timed), and vs a Python
   loop over the clip's own per-node calls (``local_rotation``, ``local_translation``);
3. world poses: ``clip.world_poses(t)`` vs the scipy loop composing down the tree
   (``q = q_parent q_local``, ``p = p_parent + R_parent t_local``) and vs the per-node calls plus
   the same composition.

Prints the medians (wall and process CPU time) and the ratios (target >= 5x), and checks that the references agree with the
clip (the keys are sign-aligned so scipy's Slerp, which does not flip signs, follows the same
curve as glTF's short-way slerp).

    python benchmarks/bench_clip.py [--joints 100] [--keys 1000] [--times 1000] [--repeats 15]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

import numpy as np
import pygltflib as G
from scipy.spatial.transform import Rotation, Slerp

import quatcurve as qc


def median_time(fn, repeats: int) -> float:
    """Median wall time; the process CPU time of the same runs goes to ``CPU`` (on a loaded
    machine the wall time includes waiting for a core)."""
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    CPU[fn] = statistics.median(cpu)
    return statistics.median(wall)


CPU: dict = {}


def skeleton(joints: int, keys: int, seed: int = 0):
    """Parents (a random tree, parents before children), rest translations and per joint
    (rotation times, sign-aligned unit quaternions, translation times, translations)."""
    rng = np.random.default_rng(seed)
    parents = np.array([-1] + [int(rng.integers(0, j)) for j in range(1, joints)])
    rest_t = rng.normal(scale=0.3, size=(joints, 3))
    chans = []
    for _ in range(joints):
        tr = np.sort(rng.uniform(0, 10, keys))
        tr[0], tr[-1] = 0.0, 10.0
        tt = np.linspace(0.0, 10.0, keys)
        steps = Rotation.from_rotvec(rng.normal(scale=0.05, size=(keys, 3)))
        rot = [Rotation.from_rotvec(rng.normal(size=3))]
        for s in steps[1:]:
            rot.append(rot[-1] * s)
        q = Rotation.concatenate(rot).as_quat()
        flips = np.cumprod(np.where(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0, -1.0, 1.0))
        q[1:] *= flips[:, None]
        p = np.cumsum(rng.normal(scale=0.01, size=(keys, 3)), axis=0)
        chans.append((np.unique(tr.astype(np.float32)).astype(float), q, tt, p))
    return parents, rest_t, chans


def write_glb(path: str, parents, rest_t, chans) -> None:
    g = G.GLTF2(asset=G.Asset(version="2.0"))
    blob = bytearray()

    def add(a, kind):
        a = np.ascontiguousarray(a, dtype="<f4")
        g.bufferViews.append(G.BufferView(buffer=0, byteOffset=len(blob), byteLength=a.nbytes))
        blob.extend(a.tobytes())
        acc = G.Accessor(bufferView=len(g.bufferViews) - 1, componentType=G.FLOAT, count=len(a), type=kind)
        if kind == G.SCALAR:
            acc.min, acc.max = [float(a.min())], [float(a.max())]
        g.accessors.append(acc)
        return len(g.accessors) - 1

    n = len(parents)
    g.nodes = [G.Node(name=f"joint{j}", translation=rest_t[j].tolist(),
                      children=[int(c) for c in np.flatnonzero(parents == j)] or None) for j in range(n)]
    g.scenes, g.scene = [G.Scene(nodes=[0])], 0
    anim = G.Animation(name="idle", samplers=[], channels=[])
    for j, (tr, q, tt, p) in enumerate(chans):
        for times, vals, kind, path_ in ((tr, q[:len(tr)], G.VEC4, "rotation"), (tt, p, G.VEC3, "translation")):
            anim.samplers.append(G.AnimationSampler(input=add(times[:, None], G.SCALAR), output=add(vals, kind),
                                                    interpolation="LINEAR"))
            anim.channels.append(G.AnimationChannel(sampler=len(anim.samplers) - 1,
                                                    target=G.AnimationChannelTarget(node=j, path=path_)))
    g.animations = [anim]
    g.buffers = [G.Buffer(byteLength=len(blob))]
    g.set_binary_blob(bytes(blob))
    g.save_binary(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--joints", type=int, default=100)
    ap.add_argument("--keys", type=int, default=1000)
    ap.add_argument("--times", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()
    r = args.repeats

    parents, rest_t, chans = skeleton(args.joints, args.keys)
    path = os.path.join(tempfile.mkdtemp(), "skeleton.glb")
    write_glb(path, parents, rest_t, chans)
    read = lambda: qc.AnimationClip.read(path)  # noqa: E731
    t_read = median_time(read, r)
    clip = qc.AnimationClip.read(path)
    t = np.linspace(-0.5, 10.5, args.times)
    n = len(parents)

    # The same curves in scipy / numpy, read back from the clip (float32 keys), built untimed.
    by = {(c.node, c.path): c for c in clip.channels}
    slerps = [Slerp(by[j, "rotation"].times, Rotation.from_quat(by[j, "rotation"].values)) for j in range(n)]
    trans = [(by[j, "translation"].times, by[j, "translation"].values) for j in range(n)]

    def scipy_local():
        out = []
        for j in range(n):
            tr = slerps[j].times
            rot = slerps[j](np.clip(t, tr[0], tr[-1]))
            tt, p = trans[j]
            pos = np.stack([np.interp(t, tt, p[:, i]) for i in range(3)], axis=1)
            out.append((pos, rot))
        return out

    def per_node_local():
        return [(clip.local_translation(t, j), clip.local_rotation(t, j)) for j in range(n)]

    def compose(local):
        world = [None] * n
        for j in range(n):  # parents come before children in this tree
            pos, rot = local[j]
            p = parents[j]
            world[j] = (pos, rot) if p < 0 else (world[p][0] + world[p][1].apply(pos), world[p][1] * rot)
        return world

    # Agreement first (the comparison is of the same curves).
    P, Q = clip.world_poses(t)
    ref = compose(scipy_local())
    err_p = max(np.abs(ref[j][0] - P[:, j]).max() for j in range(n))
    err_q = max((ref[j][1].inv() * Rotation.from_quat(Q[:, j])).magnitude().max() for j in range(n))
    print(f"{n} joints x {args.keys} keys (rotation and translation, LINEAR, own times), {args.times} times; "
          f"medians of {r} runs; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"references agree with the clip: world position {err_p:.1e}, world rotation {err_q:.1e} rad")
    size = os.path.getsize(path)
    print(f"import  AnimationClip.read ({size / 1e6:.1f} MB .glb, {len(clip.channels)} channels): "
          f"{t_read * 1e3:8.2f} ms wall, {CPU[read] * 1e3:8.2f} ms CPU   (target < 100 ms)")

    rows = [
        ("local", lambda: clip.local_poses(t), scipy_local, per_node_local),
        ("world", lambda: clip.world_poses(t), lambda: compose(scipy_local()), lambda: compose(per_node_local())),
    ]
    for name, ours, scipy_ref, node_ref in rows:
        a, b, c = median_time(ours, r), median_time(scipy_ref, r), median_time(node_ref, r)
        ca, cb, cc = CPU[ours], CPU[scipy_ref], CPU[node_ref]
        print(f"{name:5s}   clip (all nodes, Rust) {a * 1e3:8.2f} ms | Python loop, scipy Slerp {b * 1e3:8.2f} ms "
              f"({b / a:5.1f}x) | Python loop, per-node calls {c * 1e3:8.2f} ms ({c / a:5.1f}x)   [wall]")
        print(f"{'':5s}   {'':22s} {ca * 1e3:8.2f} ms | {'':24s} {cb * 1e3:8.2f} ms ({cb / ca:5.1f}x) | "
              f"{'':27s} {cc * 1e3:8.2f} ms ({cc / ca:5.1f}x)   [CPU]")


if __name__ == "__main__":
    main()

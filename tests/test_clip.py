"""AnimationClip: glTF 2.0 animation import, checked against the spec's sampler formulas
(Appendix C) written out here in numpy, on files this test builds with pygltflib directly."""

import base64
import pickle

import numpy as np
import pygltflib as G
import pytest
from scipy.spatial.transform import Rotation

import quatcurve as qc

# ----------------------------------------------------------------------------------------------
# Files, built here with pygltflib (not with quatcurve's writer)
# ----------------------------------------------------------------------------------------------


def build_gltf(path, nodes, samplers, channels, mutate=None, rotation_int16=False):
    """A glTF file: ``nodes`` (pygltflib Node kwargs), ``samplers`` (times, values, interpolation)
    with values (k, w) or (k, 3, w), ``channels`` (sampler, node, path); ``.glb`` by suffix (BIN
    chunk) else ``.gltf`` with a data: URI. ``mutate(g)`` damages the document before saving."""
    g = G.GLTF2(asset=G.Asset(version="2.0"))
    blob = bytearray()

    def add(arr, kind, minmax=False, int16=False):
        a = np.ascontiguousarray(arr, dtype="<f4")
        ctype = G.FLOAT
        if int16:
            a = np.round(np.asarray(arr) * 32767).astype("<i2")
            ctype = G.SHORT
        g.bufferViews.append(G.BufferView(buffer=0, byteOffset=len(blob), byteLength=a.nbytes))
        blob.extend(a.tobytes())
        blob.extend(b"\0" * (-len(blob) % 4))
        acc = G.Accessor(bufferView=len(g.bufferViews) - 1, componentType=ctype, count=len(a), type=kind,
                         normalized=True if int16 else None)
        if minmax:
            acc.min, acc.max = [float(a.min())], [float(a.max())]
        g.accessors.append(acc)
        return len(g.accessors) - 1

    g.nodes = [G.Node(**n) for n in nodes]
    kids = {c for n in nodes for c in n.get("children", [])}
    g.scenes, g.scene = [G.Scene(nodes=[i for i in range(len(nodes)) if i not in kids])], 0
    anim = G.Animation(name="take", samplers=[], channels=[])
    paths = {s: p for s, _, p in channels}
    for s, (times, values, interp) in enumerate(samplers):
        w = np.asarray(values).shape[-1]
        rot = paths.get(s) == "rotation"
        i = add(np.asarray(times)[:, None], G.SCALAR, minmax=True)
        o = add(np.asarray(values).reshape(-1, w), G.VEC4 if w == 4 else G.VEC3, int16=rot and rotation_int16)
        anim.samplers.append(G.AnimationSampler(input=i, output=o, interpolation=interp))
    for s, node, p in channels:
        anim.channels.append(G.AnimationChannel(sampler=s, target=G.AnimationChannelTarget(node=node, path=p)))
    g.animations = [anim]
    g.buffers = [G.Buffer(byteLength=len(blob))]
    if mutate is not None:
        mutate(g)
    path = str(path)
    if path.endswith(".glb"):
        g.set_binary_blob(bytes(blob))
        g.save_binary(path)
    else:
        g.buffers[0].uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()
        g.save_json(path)
    return path


def f32(a):
    """What the file holds: float32-rounded values as float64."""
    return np.asarray(a, dtype=np.float32).astype(np.float64)


# ----------------------------------------------------------------------------------------------
# The spec's sampler (glTF 2.0 Appendix C), written out independently
# ----------------------------------------------------------------------------------------------


def spec_sample(times, values, interp, rotation, t):
    """The spec's value at time ``t``: clamped to the end keys, STEP / LINEAR (slerp for
    rotations) / CUBICSPLINE (normalised for rotations)."""
    times, values = np.asarray(times, float), np.asarray(values, float)
    key = values[:, 1] if interp == "CUBICSPLINE" else values
    if rotation:
        key = key / np.linalg.norm(key, axis=1, keepdims=True)  # unit quaternions, as the spec has them

    def finish(v):
        return v / np.linalg.norm(v) if rotation else v

    if t <= times[0]:
        return finish(key[0])
    if t >= times[-1]:
        return finish(key[-1])
    k = int(np.searchsorted(times, t, side="right")) - 1
    td = times[k + 1] - times[k]
    u = (t - times[k]) / td
    if interp == "STEP":
        return finish(key[k])
    if interp == "LINEAR":
        if not rotation:
            return (1 - u) * key[k] + u * key[k + 1]
        d = float(np.dot(key[k], key[k + 1]))
        a = np.arccos(min(abs(d), 1.0))
        s = 1.0 if d >= 0 else -1.0
        if a < 1e-7:
            return (1 - u) * key[k] + s * u * key[k + 1]
        return np.sin(a * (1 - u)) / np.sin(a) * key[k] + s * np.sin(a * u) / np.sin(a) * key[k + 1]
    vk, bk = values[k, 1], values[k, 2]
    vk1, ak1 = values[k + 1, 1], values[k + 1, 0]
    v = ((2 * u**3 - 3 * u**2 + 1) * vk + td * (u**3 - 2 * u**2 + u) * bk
         + (-2 * u**3 + 3 * u**2) * vk1 + td * (u**3 - u**2) * ak1)
    return finish(v)


def spec_curve(times, values, interp, rotation, ts):
    return np.array([spec_sample(times, values, interp, rotation, t) for t in ts])


def unit_quats(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def sample_times(*time_arrays):
    """Dense times from before the first key to after the last, plus every key exactly."""
    allt = np.concatenate(time_arrays)
    lo, hi = allt.min(), allt.max()
    return np.sort(np.concatenate([np.linspace(lo - 0.3, hi + 0.3, 397), allt]))


def three_channel_file(tmp_path, interp, suffix, seed=0):
    """One node with translation, rotation and scale channels of ``interp`` on three different
    (uneven) time arrays; returns the path and the (times, values) written, float32-rounded."""
    rng = np.random.default_rng(seed)
    t_tr = np.array([0.0, 0.4, 1.1, 1.3, 2.5])
    t_ro = np.array([0.2, 0.5, 0.9, 1.7, 2.0, 2.8, 3.0])
    t_sc = np.array([0.5, 1.5, 2.2])
    cubic = interp == "CUBICSPLINE"

    def vals(k, w, rot=False):
        if not cubic:
            return unit_quats(rng, k) if rot else rng.normal(size=(k, w))
        v = rng.normal(size=(k, 3, w)) * (0.7 if rot else 1.0)
        if rot:
            v[:, 1] = unit_quats(rng, k)
        return v

    data = {"translation": (t_tr, vals(len(t_tr), 3)), "rotation": (t_ro, vals(len(t_ro), 4, True)),
            "scale": (t_sc, 1.0 + 0.3 * vals(len(t_sc), 3) if not cubic else vals(len(t_sc), 3))}
    samplers = [(t, v, interp) for t, v in data.values()]
    channels = [(i, 0, p) for i, p in enumerate(data)]
    path = build_gltf(tmp_path / f"c{suffix}", [{"name": "bone"}], samplers, channels)
    return path, {p: (f32(t), f32(v)) for p, (t, v) in data.items()}


# ----------------------------------------------------------------------------------------------
# Samplers against the spec
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
@pytest.mark.parametrize("interp", ["CUBICSPLINE", "LINEAR", "STEP"])
def test_samplers_follow_the_spec_sample_by_sample(tmp_path, interp, suffix):
    path, data = three_channel_file(tmp_path, interp, suffix)
    clip = qc.AnimationClip.read(path)
    assert clip.nodes == ["bone"] and clip.parents.tolist() == [-1] and clip.name == "take"
    ts = sample_times(*(t for t, _ in data.values()))
    got = {"translation": clip.local_translation(ts, "bone"), "rotation": clip.local_rotation(ts, 0).as_quat(),
           "scale": clip.local_scale(ts, "bone")}
    for p, (times, values) in data.items():
        want = spec_curve(times, values, interp, p == "rotation", ts)
        np.testing.assert_allclose(got[p], want, atol=1e-12, rtol=0, err_msg=p)
    # the channels as stored, each with its own times
    by_path = {c.path: c for c in clip.channels}
    for p, (times, values) in data.items():
        c = by_path[p]
        assert c.node == 0 and c.interpolation == interp
        np.testing.assert_array_equal(c.times, times)
        np.testing.assert_array_equal(c.values, values)
    lo = min(t[0] for t, _ in data.values())
    hi = max(t[-1] for t, _ in data.values())
    assert clip.domain == (lo, hi)
    # all nodes at once agree with the per-node calls
    t_all, r_all, s_all = clip.local_poses(ts)
    np.testing.assert_array_equal(t_all[:, 0], got["translation"])
    np.testing.assert_allclose(r_all[:, 0], got["rotation"], atol=1e-15)
    np.testing.assert_array_equal(s_all[:, 0], got["scale"])


def test_rotation_keys_as_normalized_int16_follow_the_spec(tmp_path):
    rng = np.random.default_rng(5)
    times = np.array([0.0, 1.0, 1.5, 3.0])
    q = unit_quats(rng, 4)
    path = build_gltf(tmp_path / "i.gltf", [{}], [(times, q, "LINEAR")], [(0, 0, "rotation")], rotation_int16=True)
    clip = qc.AnimationClip.read(path)
    stored = np.maximum(np.round(q * 32767) / 32767, -1.0)  # the spec's int-to-float for signed shorts
    np.testing.assert_allclose(clip.channels[0].values, stored, atol=1e-15)
    ts = sample_times(times)
    np.testing.assert_allclose(clip.local_rotation(ts, 0).as_quat(), spec_curve(times, stored, "LINEAR", True, ts), atol=1e-12)
    assert clip.nodes == ["node0"]


def test_linear_rotation_takes_the_short_way_as_the_spec_says(tmp_path):
    """The spec: a = arccos|v_k·v_{k+1}|, v_{k+1} multiplied by the sign of the dot product, so
    that slerp 'follows the short path'. A 170° key step turns 170° (dot > 0); a q/−q pair holds
    still (dot = −1, a = 0); identity → 190° about z (dot < 0) turns −170°."""
    z = lambda deg: Rotation.from_rotvec([0, 0, np.radians(deg)]).as_quat()
    keys = np.array([z(0), z(170), -z(170), z(0), z(190)])
    times = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    clip = qc.AnimationClip.read(build_gltf(tmp_path / "s.gltf", [{"name": "head"}], [(times, keys, "LINEAR")],
                                            [(0, 0, "rotation")]))
    ang = lambda t: clip.local_rotation(t, "head").as_rotvec()[2]
    assert ang(0.5) == pytest.approx(np.radians(85), abs=1e-6)       # half of the 170° turn
    for t in (1.25, 1.5, 1.75):
        assert ang(t) == pytest.approx(np.radians(170), abs=1e-6)    # q then −q: no motion
    np.testing.assert_allclose(clip.local_rotation([1.2, 1.8], 0, order=1), 0.0, atol=1e-6)
    assert ang(3.5) == pytest.approx(np.radians(-85), abs=1e-6)      # 190° is −170° the short way
    assert clip.local_rotation(3.5, 0, order=1)[2] == pytest.approx(np.radians(-170), abs=1e-5)
    # the same against the spec's formula written out, at many times
    ts = sample_times(times)
    q = clip.local_rotation(ts, 0).as_quat()
    np.testing.assert_allclose(q, spec_curve(times, f32(keys), "LINEAR", True, ts), atol=1e-12)
    # at a key: the key as stored (the spec's rule), here −q(170°) at t = 2
    np.testing.assert_allclose(clip.local_rotation(2.0, 0).as_quat(), f32(-z(170)) / np.linalg.norm(f32(-z(170))), atol=1e-15)


# ----------------------------------------------------------------------------------------------
# Rates against finite differences
# ----------------------------------------------------------------------------------------------


def body_rate_fd(clip, node, ts, h=1e-6):
    qa = clip.local_rotation(ts - h, node).as_quat()
    qb = clip.local_rotation(ts + h, node).as_quat()
    q = clip.local_rotation(ts, node)
    dq = Rotation.from_quat(qb) * Rotation.from_quat(qa).inv()  # world increment over 2h
    return q.inv().apply(dq.as_rotvec()) / (2 * h)


@pytest.mark.parametrize("interp", ["CUBICSPLINE", "LINEAR"])
def test_rates_match_finite_differences(tmp_path, interp):
    path, data = three_channel_file(tmp_path, interp, ".glb", seed=3)
    clip = qc.AnimationClip.read(path)
    keys = np.concatenate([t for t, _ in data.values()])
    ts = np.linspace(0.01, 2.99, 211)
    ts = ts[np.min(np.abs(ts[:, None] - keys[None, :]), axis=1) > 1e-3]  # away from the kinks at keys
    h = 1e-6
    w = clip.local_rotation(ts, "bone", order=1)
    np.testing.assert_allclose(w, body_rate_fd(clip, "bone", ts, h), atol=2e-5 * (1 + np.abs(w).max()))
    a = clip.local_rotation(ts, "bone", order=2)
    a_fd = (clip.local_rotation(ts + h, "bone", order=1) - clip.local_rotation(ts - h, "bone", order=1)) / (2 * h)
    np.testing.assert_allclose(a, a_fd, atol=1e-4 * (1 + np.abs(a).max()))
    for get in (clip.local_translation, clip.local_scale):
        v = get(ts, 0, order=1)
        np.testing.assert_allclose(v, (get(ts + h, 0) - get(ts - h, 0)) / (2 * h), atol=1e-6 * (1 + np.abs(v).max()))
        acc = get(ts, 0, order=2)
        acc_fd = (get(ts + h, 0, order=1) - get(ts - h, 0, order=1)) / (2 * h)
        np.testing.assert_allclose(acc, acc_fd, atol=1e-5 * (1 + np.abs(acc).max()))
    if interp == "LINEAR":  # constant body rate on a segment, zero acceleration
        np.testing.assert_array_equal(a, 0.0)
    # outside the keys the channel holds still
    np.testing.assert_array_equal(clip.local_rotation([-1.0, 9.0], 0, order=1), 0.0)
    np.testing.assert_array_equal(clip.local_translation([-1.0, 9.0], 0, order=1), 0.0)


# ----------------------------------------------------------------------------------------------
# Hierarchy
# ----------------------------------------------------------------------------------------------


def trs_matrix(t, q, s):
    M = np.eye(4)
    M[:3, :3] = Rotation.from_quat(q).as_matrix() * np.asarray(s)[None, :]
    M[:3, 3] = t
    return M


def hierarchy_file(tmp_path, suffix, nonuniform=False):
    """Three joints in a chain hip → knee → ankle (listed ankle, hip, knee: children before their
    parents in the file), plus a root "prop" with a matrix. The hip's scale is uniform (or not)."""
    rng = np.random.default_rng(11)
    t_a, t_b = np.array([0.0, 0.6, 1.3, 2.0]), np.array([0.1, 0.9, 1.6])
    hip_scale = [1.5, 0.5, 2.0] if nonuniform else [1.5, 1.5, 1.5]
    prop = trs_matrix([0.3, -1, 2], Rotation.from_rotvec([0.2, 0.4, -0.1]).as_quat(), [2.0, 2.0, 2.0])
    nodes = [
        {"name": "ankle", "translation": [0.0, -0.4, 0.1]},                        # 0, child of knee
        {"name": "hip", "children": [2], "translation": [0.0, 1.0, 0.0], "scale": hip_scale},  # 1, root
        {"name": "knee", "children": [0], "rotation": list(Rotation.from_rotvec([0.3, 0, 0]).as_quat()),
         "translation": [0.0, -0.5, 0.0], "scale": [1.0, 1.0, 1.0]},                # 2, child of hip
        {"name": "prop", "matrix": list(prop.T.reshape(-1))},                      # 3, root (column-major)
    ]
    samplers = [(t_a, unit_quats(rng, 4), "LINEAR"), (t_b, rng.normal(size=(3, 3, 3)) * 0.3, "CUBICSPLINE"),
                (t_a, rng.normal(size=(4, 3)), "LINEAR"), (t_b, unit_quats(rng, 3), "STEP")]
    channels = [(0, 1, "rotation"), (1, 2, "translation"), (2, 1, "translation"), (3, 0, "rotation")]
    return build_gltf(tmp_path / f"h{suffix}", nodes, samplers, channels), prop


def hand_world(clip, ts):
    """World matrices composed by hand from the per-node local values (4×4 products, root down)."""
    n = len(clip.nodes)
    out = np.zeros((len(ts), n, 4, 4))
    for i, t in enumerate(ts):
        local = [trs_matrix(clip.local_translation(t, j), clip.local_rotation(t, j).as_quat(), clip.local_scale(t, j))
                 for j in range(n)]

        def world(j):
            p = clip.parents[j]
            return local[j] if p < 0 else world(p) @ local[j]

        for j in range(n):
            out[i, j] = world(j)
    return out


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
def test_three_joint_hierarchy_world_poses_match_hand_composition(tmp_path, suffix):
    path, prop = hierarchy_file(tmp_path, suffix)
    clip = qc.AnimationClip.read(path)
    assert clip.nodes == ["ankle", "hip", "knee", "prop"]
    assert clip.parents.tolist() == [2, -1, 1, -1]
    r = clip.rest
    np.testing.assert_allclose(trs_matrix(*r[3]), prop, atol=1e-6)  # the matrix, decomposed
    np.testing.assert_array_equal(r[1].scale, [1.5, 1.5, 1.5])
    ts = np.linspace(-0.2, 2.2, 23)
    W = hand_world(clip, ts)
    pos, rot = clip.world_poses(ts)
    assert pos.shape == (23, 4, 3) and rot.shape == (23, 4, 4)
    np.testing.assert_allclose(pos, W[..., :3, 3], atol=1e-12)
    # uniform scales: the world rotation is the rotation part of the world matrix
    R = W[..., :3, :3] / np.linalg.norm(W[..., :3, :3], axis=-2, keepdims=True)
    np.testing.assert_allclose(Rotation.from_quat(rot.reshape(-1, 4)).as_matrix().reshape(R.shape), R, atol=1e-12)
    np.testing.assert_allclose(clip.world_matrices(ts), W, atol=1e-12)
    # a 2-D array of times keeps its shape
    assert clip.world_poses(ts.reshape(1, -1, 1))[0].shape == (1, 23, 1, 4, 3)


def test_non_uniform_parent_scale_positions_exact_rotations_are_the_product(tmp_path):
    path, _ = hierarchy_file(tmp_path, ".gltf", nonuniform=True)
    clip = qc.AnimationClip.read(path)
    ts = np.linspace(0.0, 2.0, 9)
    W = hand_world(clip, ts)
    pos, rot = clip.world_poses(ts)
    np.testing.assert_allclose(pos, W[..., :3, 3], atol=1e-12)
    np.testing.assert_allclose(clip.world_matrices(ts), W, atol=1e-12)
    # the ankle's rotation: hip · knee · ankle local rotations, as documented
    q = [clip.local_rotation(ts, j) for j in range(3)]
    want = (q[1] * q[2] * q[0]).as_quat()
    got = rot[:, 0]
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", got, want)), 1.0, atol=1e-12)


# ----------------------------------------------------------------------------------------------
# Bad files and bad input
# ----------------------------------------------------------------------------------------------


def _simple(tmp_path, suffix=".gltf", mutate=None, times=(0.0, 1.0, 2.0), interp="LINEAR", values=None, nodes=None):
    rng = np.random.default_rng(0)
    times = np.asarray(times)
    if values is None:
        values = rng.normal(size=(len(times), 3, 3)) if interp == "CUBICSPLINE" else rng.normal(size=(len(times), 3))
    return build_gltf(tmp_path / f"bad{suffix}", nodes or [{"name": "a"}], [(times, values, interp)],
                      [(0, 0, "translation")], mutate=mutate)


def _set(attr_path, value):
    def mutate(g):
        obj = g
        parts = attr_path.split(".")
        for p in parts[:-1]:
            obj = obj[int(p)] if p.isdigit() else getattr(obj, p)
        setattr(obj, parts[-1], value)
    return mutate


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
@pytest.mark.parametrize("mutate, message", [
    (_set("animations.0.samplers.0.input", 99), r"animations\[0\]\.samplers\[0\]\.input = 99 is not an index into accessors"),
    (_set("animations.0.samplers.0.output", 7), r"animations\[0\]\.samplers\[0\]\.output = 7 is not an index into accessors"),
    (_set("animations.0.channels.0.sampler", 3), r"animations\[0\]\.channels\[0\]\.sampler = 3 is not an index into animations\[0\]\.samplers"),
    (_set("animations.0.channels.0.target.node", 5), r"animations\[0\]\.channels\[0\]\.target\.node = 5 is not an index into nodes"),
    (_set("accessors.1.count", 2), r"animations\[0\]\.samplers\[0\]\.output has 2 elements; LINEAR needs 3"),
    (_set("accessors.1.count", 4), r"accessors\[1\] needs bytes 0\.\.48 of bufferViews\[1\], which has 36"),
    (_set("animations.0.samplers.0.interpolation", "BEZIER"), r"samplers\[0\]\.interpolation = 'BEZIER'"),
    (_set("animations.0.channels.0.target.path", "position"), r"channels\[0\]\.target\.path = 'position'"),
    (_set("accessors.0.type", "VEC2"), r"samplers\[0\]\.input: accessors\[0\] must be SCALAR"),
    (_set("nodes.0.children", [0]), r"nodes\[0\] is its own ancestor"),
])
@pytest.mark.invalid_gltf
def test_bad_files_raise_naming_the_json_path(tmp_path, suffix, mutate, message):
    with pytest.raises(ValueError, match=message):
        qc.AnimationClip.read(_simple(tmp_path, suffix, mutate))


@pytest.mark.invalid_gltf
def test_bad_keys_raise_naming_the_sampler(tmp_path):
    with pytest.raises(ValueError, match=r"animations\[0\]\.samplers\[0\]\.input: times must be strictly increasing: times\[2\] <= times\[1\]"):
        qc.AnimationClip.read(_simple(tmp_path, times=(0.0, 1.0, 1.0, 2.0)))
    with pytest.raises(ValueError, match=r"samplers\[0\]\.input: times must be strictly increasing: times\[1\] <= times\[0\]"):
        qc.AnimationClip.read(_simple(tmp_path, times=(1.0, 0.5)))
    # CUBICSPLINE output of one value per key (not three)
    with pytest.raises(ValueError, match=r"samplers\[0\]\.output has 3 elements; CUBICSPLINE needs 3 \(in-tangent, value, out-tangent\) x 3 = 9"):
        qc.AnimationClip.read(_simple(tmp_path, interp="CUBICSPLINE", values=np.ones((3, 3))))
    with pytest.raises(ValueError, match=r"samplers\[0\]\.input: times has 1 elements, at least 2 are needed"):
        qc.AnimationClip.read(_simple(tmp_path, interp="CUBICSPLINE", times=(0.0,), values=np.ones((1, 3, 3))))
    # a rotation key far from unit norm
    p = build_gltf(tmp_path / "n.gltf", [{}], [([0.0, 1.0], [[0, 0, 0, 1], [0, 0, 0, 0.5]], "LINEAR")], [(0, 0, "rotation")])
    with pytest.raises(ValueError, match=r"samplers\[0\]\.output \(key values\)\[1\] has norm 0\.5"):
        qc.AnimationClip.read(p)
    # two parents, a duplicate target, a matrix with shear
    two = [{"children": [2]}, {"children": [2]}, {}]
    with pytest.raises(ValueError, match=r"nodes\[1\]\.children\[0\] = 2: nodes\[2\] is already a child of nodes\[0\]"):
        qc.AnimationClip.read(_simple(tmp_path, nodes=two))

    def dup(g):
        g.animations[0].channels.append(G.AnimationChannel(sampler=0, target=G.AnimationChannelTarget(node=0, path="translation")))
    with pytest.raises(ValueError, match=r"channels\[1\] animates nodes\[0\]\.translation, as animations\[0\]\.channels\[0\] does"):
        qc.AnimationClip.read(_simple(tmp_path, mutate=dup))
    shear = [{"matrix": [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}]
    with pytest.raises(ValueError, match=r"nodes\[0\]\.matrix has shear"):
        qc.AnimationClip.read(_simple(tmp_path, nodes=shear))
    with pytest.raises(ValueError, match=r"animation = 2: .* has 1 animation"):
        qc.AnimationClip.read(_simple(tmp_path), animation=2)


@pytest.mark.invalid_gltf("bad*")
def test_weights_channels_are_skipped_and_an_animation_without_trs_is_refused(tmp_path):
    p = _simple(tmp_path, mutate=_set("animations.0.channels.0.target.path", "weights"))
    with pytest.raises(ValueError, match=r"animations\[0\] has no translation, rotation or scale channel"):
        qc.AnimationClip.read(p)


def _clip(**over):
    args = dict(nodes=["a", "b"], parents=[-1, 0], rest=None,
                channels=[qc.ClipChannel(1, "translation", "LINEAR", np.array([0.0, 1.0]), np.zeros((2, 3)))])
    args.update(over)
    return qc.AnimationClip.from_channels(**args)


@pytest.mark.parametrize("over, message", [
    (dict(parents=[-1, 1]), r"parents\[1\]: the parents form a cycle"),
    (dict(parents=[-1, 4]), r"parents\[1\]: is not a node index"),
    (dict(parents=[-1]), r"parents has 1 entries, nodes has 2"),
    (dict(rest=[([0, 0, 0], [0, 0, 0, 0], [1, 1, 1])] * 2), r"rest\[0\] is a zero quaternion"),
    (dict(rest=[([0, 0, np.nan], [0, 0, 0, 1], [1, 1, 1])] * 2), r"rest\[0\] is not finite"),
    (dict(channels=[qc.ClipChannel(0, "rotation", "LINEAR", np.array([0.0, 1.0]), np.zeros((2, 4)))]), r"channels\[0\]\.values\[0\] is a zero quaternion"),
    (dict(channels=[qc.ClipChannel(0, "scale", "STEP", np.array([1.0, 0.0]), np.ones((2, 3)))]), r"channels\[0\]\.times must be strictly increasing: times\[1\] <= times\[0\]"),
    (dict(channels=[qc.ClipChannel(0, "scale", "CUBICSPLINE", np.array([0.0, 1.0]), np.ones((2, 3)))]), r"channels\[0\]\.values must have shape \(k, 3, w\)"),
    (dict(channels=[qc.ClipChannel(0, "scale", "LINEAR", np.array([0.0, 1.0]), np.array([[1, 1, 1], [1, np.inf, 1.0]]))]), r"channels\[0\]\.values\[1\] is not finite"),
    (dict(channels=[qc.ClipChannel(3, "scale", "STEP", np.array([0.0]), np.ones((1, 3)))]), r"channels\[0\]\.node = 3 is not a node index"),
    (dict(channels=[qc.ClipChannel(0, "weights", "STEP", np.array([0.0]), np.ones((1, 3)))]), r"channels\[0\]\.path must be one of"),
    (dict(channels=[qc.ClipChannel(0, "scale", "STEP", np.array([0.0]), np.ones((1, 3)))] * 2), r"channels\[1\]: targets the same node and property"),
    (dict(channels=[]), r"channels has 0 elements, at least 1"),
])
def test_from_channels_validates(over, message):
    with pytest.raises(ValueError, match=message):
        _clip(**over)


def test_evaluation_errors_and_lookup():
    clip = _clip(nodes=["a", "a"])
    with pytest.raises(ValueError, match=r"node = 'a' names nodes \[0, 1\]: give the index"):
        clip.local_translation(0.5, "a")
    with pytest.raises(ValueError, match=r"node = 'z' is not a node of the clip"):
        clip.local_translation(0.5, "z")
    with pytest.raises(ValueError, match=r"node = 2 is not a node index"):
        clip.local_translation(0.5, 2)
    with pytest.raises(ValueError, match=r"t\[1, 0\] is not finite"):
        clip.world_poses([[0.0], [np.nan]])
    with pytest.raises(ValueError, match=r"order = 3 is out of range \[0, 2\]"):
        clip.local_scale(0.5, 1, order=3)
    # the clip is defined at any time; unanimated properties hold the rest values, rates zero
    np.testing.assert_array_equal(clip.local_scale([-5.0, 5.0], 1), 1.0)
    np.testing.assert_array_equal(clip.local_rotation(3.0, 0, order=2), 0.0)
    assert clip.local_rotation(0.3, 0).as_quat().tolist() == [0, 0, 0, 1]
    # cubic rotation keys and tangents that cancel: a zero quaternion is an error, not a NaN
    v = np.zeros((2, 3, 4))
    v[0, 1], v[1, 1] = [0, 0, 0, 1], [0, 0, 0, -1]
    cancel = qc.AnimationClip.from_channels(["a"], [-1], None, [qc.ClipChannel(0, "rotation", "CUBICSPLINE", np.array([0.0, 1.0]), v)])
    with pytest.raises(ValueError, match=r"t\[1\]: a CUBICSPLINE rotation channel interpolates to a zero quaternion"):
        cancel.world_poses([0.2, 0.5])


def test_inputs_are_not_modified_and_the_clip_pickles(tmp_path):
    times, values = np.array([0.0, 1.0, 2.5]), np.array([[0, 0, 0, 2.0], [0, 1, 0, 1], [1, 0, 0, 0]])
    before = values.copy()
    rest = [(np.zeros(3), np.array([0, 0, 0, 1.0]), np.ones(3)), (np.array([1.0, 0, 0]), Rotation.from_rotvec([0, 0, 0.3]), np.full(3, 2.0))]
    clip = qc.AnimationClip.from_channels(["root", "tip"], np.array([-1, 0]), rest, [qc.ClipChannel(0, "rotation", "LINEAR", times, values)])
    values[0, 0] = 5.0
    np.testing.assert_array_equal(clip.channels[0].values, before)
    with pytest.raises(ValueError):
        clip.channels[0].values[0, 0] = 1.0  # read-only
    ts = np.linspace(-1, 3, 50)
    back = pickle.loads(pickle.dumps(clip))
    for a, b in zip(clip.world_poses(ts), back.world_poses(ts)):
        np.testing.assert_array_equal(a, b)
    assert back.nodes == clip.nodes and back.parents.tolist() == [-1, 0]
    np.testing.assert_allclose(back.rest[1].rotation, Rotation.from_rotvec([0, 0, 0.3]).as_quat())
    # a file's clip rebuilt from its channels and rest evaluates the same
    path, _ = hierarchy_file(tmp_path, ".glb")
    c = qc.AnimationClip.read(path)
    again = qc.AnimationClip.from_channels(c.nodes, c.parents, c.rest, c.channels)
    np.testing.assert_array_equal(c.world_matrices(ts), again.world_matrices(ts))
    assert repr(c).startswith("AnimationClip('take', 4 nodes, 4 channels")


def test_scalar_and_empty_times():
    clip = _clip()
    assert clip.local_translation(0.5, 1).shape == (3,)
    assert clip.local_rotation(0.5, 1).single
    assert clip.local_rotation(0.5, 1, order=1).shape == (3,)
    assert [a.shape for a in clip.local_poses(0.5)] == [(2, 3), (2, 4), (2, 3)]
    assert clip.world_matrices(np.zeros((0,))).shape == (0, 2, 4, 4)

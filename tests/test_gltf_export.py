"""glTF export (issue 19, item 2): curves, motions and clips; LINEAR and CUBICSPLINE keys placed
to a tolerance; copies of existing models with a new animation; loops; errors.

Files are read back with pygltflib's parsed accessors (not our reader), and the spec's curves
(glTF 2.0, Appendix C) are written out here in numpy, independently of quatcurve._gltf_keys.
"""

import base64
import json
import struct
from pathlib import Path
from typing import List, NamedTuple

import numpy as np
import pygltflib
import pytest
from scipy.spatial.transform import Rotation, RotationSpline

import quatcurve as qc
from quatcurve import export as ex

TOL = 1e-4


# -- the spec's curves, written out from Appendix C -------------------------------------------
def spec_curve(times, output, interpolation, path, tc):
    """The value of a glTF sampler at times ``tc`` (clamped outside the keys), as the spec says."""
    times, tc = np.asarray(times, float), np.asarray(tc, float)
    n = len(times)
    k = np.clip(np.searchsorted(times, tc, side="right") - 1, 0, n - 2)
    td = times[k + 1] - times[k]
    t = np.clip((tc - times[k]) / td, 0.0, 1.0)[:, None]
    if interpolation == "CUBICSPLINE":
        a, v, b = output[:, 0], output[:, 1], output[:, 2]
        tdc = td[:, None]
        out = ((2 * t**3 - 3 * t**2 + 1) * v[k] + tdc * (t**3 - 2 * t**2 + t) * b[k]
               + (-2 * t**3 + 3 * t**2) * v[k + 1] + tdc * (t**3 - t**2) * a[k + 1])
        return out / np.linalg.norm(out, axis=1, keepdims=True) if path == "rotation" else out
    v = output
    if interpolation == "STEP":
        return v[np.where(tc >= times[k + 1], k + 1, k)]
    if path != "rotation":
        return (1 - t) * v[k] + t * v[k + 1]
    dot = np.sum(v[k] * v[k + 1], axis=1, keepdims=True)
    a = np.arccos(np.minimum(np.abs(dot), 1.0))
    s = np.sign(dot)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.sin(a * (1 - t)) / np.sin(a) * v[k] + s * np.sin(a * t) / np.sin(a) * v[k + 1]
    lerp = (1 - t) * v[k] + t * s * v[k + 1]
    return np.where(a < 1e-9, lerp / np.linalg.norm(lerp, axis=1, keepdims=True), out)


def angle(p, q):
    return (Rotation.from_quat(p).inv() * Rotation.from_quat(q)).magnitude()


# -- reading back with pygltflib ----------------------------------------------------------------
class Sampler(NamedTuple):
    node: int
    path: str
    interpolation: str
    times: np.ndarray
    output: np.ndarray


def load(path):
    return pygltflib.GLTF2().load(str(path))


def accessor(g, index, folder):
    acc = g.accessors[index]
    view = g.bufferViews[acc.bufferView]
    buf = g.buffers[view.buffer]
    if buf.uri is None:
        data = g.binary_blob()
    elif buf.uri.startswith("data:"):
        data = base64.b64decode(buf.uri.split(",", 1)[1])
    else:
        data = (Path(folder) / buf.uri).read_bytes()
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
    assert acc.componentType == pygltflib.FLOAT
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    return np.frombuffer(data, "<f4", count=acc.count * width, offset=start).reshape(acc.count, width).astype(float)


def samplers(path, animation=-1) -> List[Sampler]:
    g = load(path)
    anim = g.animations[animation]
    out = []
    for ch in anim.channels:
        s = anim.samplers[ch.sampler]
        t = accessor(g, s.input, Path(path).parent)[:, 0]
        o = accessor(g, s.output, Path(path).parent)
        if s.interpolation == "CUBICSPLINE":
            o = o.reshape(len(t), 3, -1)
        out.append(Sampler(ch.target.node, ch.target.path, s.interpolation, t, o))
    return out


def worst_angle(curve, s: Sampler, per_interval=200, shift=0.0):
    """Worst rotation angle between the file's sampler (the spec's curve) and ``curve`` on a dense
    grid of every key interval."""
    u = np.linspace(0, 1, per_interval + 1)[:-1]
    tc = np.concatenate([(s.times[:-1, None] + u * np.diff(s.times)[:, None]).ravel(), s.times[-1:]])
    ours = curve.as_quat(np.clip(tc + shift, *curve.domain))
    return float(angle(spec_curve(s.times, s.output, s.interpolation, s.path, tc), ours).max())


# -- the animator's keyframes: 8 uneven keys, a 170° turn and a q/-q flip -----------------------
KEY_TIMES = np.array([0.0, 0.4, 1.1, 1.5, 2.6, 3.0, 3.9, 4.5])


def keyframe_quats():
    r = [Rotation.identity(), Rotation.from_rotvec([0.0, 0.3, 0.1])]
    r.append(Rotation.from_rotvec(np.radians(170) * np.array([0.0, 0.0, 1.0])) * r[-1])  # 170° in 0.7 s
    r.append(Rotation.from_rotvec([0.2, 0.0, 0.1]) * r[-1])
    r.append(Rotation.from_rotvec([0.0, -0.4, 0.3]) * r[-1])
    r.append(Rotation.from_rotvec([0.1, 0.1, 0.0]) * r[-1])
    r.append(Rotation.from_rotvec([-0.5, 0.0, 0.2]) * r[-1])
    r.append(Rotation.from_rotvec([0.0, 0.2, -0.3]) * r[-1])
    q = np.array([x.as_quat() for x in r])
    for i in range(1, len(q)):  # make the given signs continuous, then flip key 4: q and -q
        if q[i] @ q[i - 1] < 0:
            q[i] = -q[i]
    q[4] = -q[4]
    return q


@pytest.fixture(scope="module")
def head_turn():
    q = keyframe_quats()
    assert q[4] @ q[3] < 0 and q[3] @ q[2] > 0  # the flip is there
    assert abs(np.degrees(angle(q[1:2], q[2:3])[0]) - 170) < 1e-9
    return qc.BSpline.interpolate(KEY_TIMES, q)


# -- CUBICSPLINE and LINEAR to a tolerance -----------------------------------------------------
@pytest.mark.parametrize("interpolation", ["CUBICSPLINE", "LINEAR"])
def test_adaptive_keys_stay_within_tolerance_of_the_curve(tmp_path, head_turn, interpolation):
    out = tmp_path / "turn.glb"
    res = ex.write_gltf_animation(out, head_turn, interpolation=interpolation, tolerance=TOL)
    (s,) = samplers(out)
    assert s.path == "rotation" and s.interpolation == interpolation and len(s.times) == res.keys
    assert s.times[0] == 0.0 and s.times[-1] == np.float32(4.5)
    measured = worst_angle(head_turn, s)
    assert measured <= TOL  # the spec's curve, sampled 200 times per key interval
    assert measured > 0.5 * TOL  # and not far below: keys are not wasted
    assert res.max_error <= TOL and abs(res.max_error - measured) < 0.1 * TOL
    values = s.output[:, 1] if s.output.ndim == 3 else s.output
    assert (np.sum(values[1:] * values[:-1], axis=1) > 0).all()  # each key in the previous one's hemisphere
    if interpolation == "CUBICSPLINE":
        # tangents: the curve's exact dq/dt, with the key's sign; first in / last out zero
        np.testing.assert_array_equal(s.output[0, 0], 0)
        np.testing.assert_array_equal(s.output[-1, 2], 0)
        q = head_turn.as_quat(s.times)
        sign = np.sign(np.sum(q * values, axis=1))[:, None]
        dq = head_turn.quat_derivative(s.times, 1) * sign
        np.testing.assert_allclose(s.output[1:, 0], dq[1:], atol=1e-6)
        np.testing.assert_allclose(s.output[:-1, 2], dq[:-1], atol=1e-6)
        h = 1e-6  # the derivative itself, by central differences
        fd = (head_turn.as_quat(s.times[1:-1] + h) - head_turn.as_quat(s.times[1:-1] - h)) / (2 * h)
        np.testing.assert_allclose(dq[1:-1] * sign[1:-1], fd, atol=1e-6)


def test_cubicspline_needs_far_fewer_keys_than_linear(tmp_path, head_turn):
    cub = ex.write_gltf_animation(tmp_path / "c.glb", head_turn, "CUBICSPLINE", tolerance=TOL)
    lin = ex.write_gltf_animation(tmp_path / "l.glb", head_turn, "LINEAR", tolerance=TOL)
    print(f"keys at {TOL:g} rad: CUBICSPLINE {cub.keys} (worst {cub.max_error:.3g}), "
          f"LINEAR {lin.keys} (worst {lin.max_error:.3g})")
    assert 3 * cub.keys < lin.keys
    # a tighter tolerance needs more keys, and each stays within its own bound
    tight = ex.write_gltf_animation(tmp_path / "t.glb", head_turn, "CUBICSPLINE", tolerance=TOL / 10)
    assert tight.keys > cub.keys and worst_angle(head_turn, samplers(tmp_path / "t.glb")[0]) <= TOL / 10


def test_dropping_keys_breaks_the_bound(tmp_path, head_turn):
    """The bound is not met by accident: the same file with every other interior key removed
    strays beyond the tolerance."""
    out = tmp_path / "c.glb"
    ex.write_gltf_animation(out, head_turn, "CUBICSPLINE")
    (s,) = samplers(out)
    keep = np.r_[0:len(s.times) - 1:2, len(s.times) - 1]
    coarse = Sampler(s.node, s.path, s.interpolation, s.times[keep], s.output[keep])
    assert worst_angle(head_turn, coarse) > TOL


def test_slerp_keys_across_a_170_degree_turn_follow_the_curve(tmp_path):
    """Keys 170° apart (85° in S³), the second given as -q: the spec's slerp (the sign of the dot
    product folded in) is our slerp; the keys are written in one hemisphere."""
    q0, q1 = np.array([0, 0, 0, 1.0]), Rotation.from_rotvec([0, 0, np.radians(170)]).as_quat()
    c = qc.PiecewiseSlerp([0.0, 1.0, 2.0], [q0, -q1, q1])
    out = tmp_path / "s.gltf"
    res = ex.write_gltf_animation(out, c, "LINEAR", times=[0.0, 1.0, 2.0])
    (s,) = samplers(out)
    assert len(s.times) == 3 and res.max_error < 1e-6
    assert (np.sum(s.output[1:] * s.output[:-1], axis=1) > 0).all()
    assert worst_angle(c, s) < 1e-6
    # kept as given, -q1 to q1 is a whole turn: two fixed keys cannot hold it (and say so), adaptive keys can
    long_way = qc.PiecewiseSlerp([0.0, 1.0, 2.0], [q0, -q1, q1], keep_signs=True)
    assert ex.write_gltf_animation(out, long_way, "LINEAR", times=[0.0, 1.0, 2.0]).max_error > 3.0
    res = ex.write_gltf_animation(out, long_way, "CUBICSPLINE")
    assert res.max_error <= TOL and worst_angle(long_way, samplers(out)[0]) <= TOL


def test_piecewise_slerp_exports_its_own_keys_with_one_sided_tangents(tmp_path):
    """Keyframes with slerp between them (corners at every key): LINEAR keys are exactly the
    keyframes; CUBICSPLINE keys there carry the left and right derivatives."""
    c = qc.PiecewiseSlerp(KEY_TIMES, keyframe_quats())
    out = tmp_path / "p.glb"
    res = ex.write_gltf_animation(out, c, "LINEAR")
    (s,) = samplers(out)
    np.testing.assert_array_equal(s.times, KEY_TIMES.astype("<f4"))
    assert res.keys == 8 and res.max_error < 1e-6 and worst_angle(c, s) < 1e-6
    res = ex.write_gltf_animation(out, c, "CUBICSPLINE")
    (s,) = samplers(out)
    assert set(KEY_TIMES.astype("<f4")) <= set(s.times.astype("<f4")) and worst_angle(c, s) <= TOL
    k = int(np.flatnonzero(s.times == np.float32(1.1))[0])
    sign = np.sign(s.output[k, 1] @ c.as_quat(1.1))
    h = 1e-7  # one-sided differences on each side of the keyframe at t = 1.1
    left = (c.as_quat(1.1) - c.as_quat(1.1 - h)) / h * sign
    right = (c.as_quat(1.1 + h) - c.as_quat(1.1)) / h * sign
    assert np.abs(left - right).max() > 0.1  # a corner
    np.testing.assert_allclose(s.output[k, 0], left, atol=1e-5)
    np.testing.assert_allclose(s.output[k, 2], right, atol=1e-5)


def test_sign_flips_of_a_scipy_style_curve_are_made_continuous(tmp_path):
    """A scipy RotationSpline whose quaternions come back with a random sign at every time (q or
    -q: the same rotations) exports sign-continuous keys, and the spec's curve follows it."""
    r = Rotation.from_rotvec(np.radians([[0, 0, 0], [0, 10, 120], [0, 0, 250], [20, 0, 300]]))
    spline = RotationSpline([0.0, 1.0, 2.0, 3.0], r)
    rng = np.random.default_rng(7)

    class Flipping:  # the scipy-style interface: c(t) -> Rotation, c(t, 1) -> body rate; times
        times = spline.times

        def __call__(self, t, order=0):
            if order:
                return spline(t, order)
            q = spline(t).as_quat()
            return Rotation.from_quat(q * rng.choice([-1.0, 1.0], size=(len(q), 1)))

        domain = (0.0, 3.0)

        def as_quat(self, t):  # for worst_angle: the spline's rotations (either sign)
            return spline(t).as_quat()

    c = Flipping()
    assert np.mean(np.sum(c(np.linspace(0, 3, 50)).as_quat()[1:] * c(np.linspace(0, 3, 50)).as_quat()[:-1], axis=1) < 0) > 0.2
    for interpolation in ("LINEAR", "CUBICSPLINE"):
        out = tmp_path / f"{interpolation}.glb"
        res = ex.write_gltf_animation(out, c, interpolation)
        (s,) = samplers(out)
        v = s.output[:, 1] if s.output.ndim == 3 else s.output
        assert (np.sum(v[1:] * v[:-1], axis=1) > 0).all()
        assert worst_angle(c, s) <= TOL and res.max_error <= TOL


def test_rigid_motion_translation_and_rotation_within_tolerance(tmp_path):
    t = np.array([0.0, 0.5, 1.5, 2.0, 3.2])
    p = np.array([[0, 0, 0], [1, 0.5, 0], [2, 2, 1], [1, 3, 0], [0, 2, 2.0]])
    r = Rotation.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 1, 2.5], [1, 1, 1]])
    m = qc.RigidMotion.interpolate(t, p, r)
    out = tmp_path / "m.glb"
    res = ex.write_gltf_animation(out, m, "CUBICSPLINE", tolerance=TOL)
    tr, ro = samplers(out)
    assert (tr.path, ro.path) == ("translation", "rotation") and np.array_equal(tr.times, ro.times)
    assert worst_angle(m, ro) <= TOL
    u = np.linspace(0, 3.2, 20001)
    scale = max(np.linalg.norm(p.max(0) - p.min(0)), np.linalg.norm(p, axis=1).max())
    dist = np.linalg.norm(spec_curve(tr.times, tr.output, tr.interpolation, "translation", u) - m.position(u), axis=1)
    assert dist.max() <= TOL * scale and res.max_position_error <= TOL * scale
    assert res.keys == 2 * len(tr.times)


def test_negative_domain_is_shifted_to_start_at_zero(tmp_path):
    c = qc.BSpline.interpolate([-2.0, -1.0, 0.5], Rotation.from_rotvec([[0, 0, 0], [0, 1, 0], [1, 1, 0]]))
    out = tmp_path / "n.glb"
    ex.write_gltf_animation(out, c, "CUBICSPLINE")
    (s,) = samplers(out)
    assert s.times[0] == 0.0 and s.times[-1] == 2.5
    assert worst_angle(c, s, shift=-2.0) <= TOL


# -- loops --------------------------------------------------------------------------------------
@pytest.mark.parametrize("interpolation", ["LINEAR", "CUBICSPLINE"])
@pytest.mark.parametrize("turn", ["idle", "full turn"])
def test_periodic_curves_are_written_as_loops(tmp_path, interpolation, turn):
    if turn == "idle":  # back and forth: the curve ends at +q(start)
        keys = Rotation.from_rotvec([[0, 0, 0], [0.3, 0, 0.5], [-0.2, 0.1, -0.4], [0, 0, 0]])
    else:  # a whole turn about z: the curve ends at -q(start), the same rotation
        keys = Rotation.from_euler("zx", [[0, 0], [90, 30], [200, -20], [360, 0]], degrees=True)
    c = qc.BSpline.interpolate([0.0, 0.7, 1.9, 3.0], keys, start="periodic", end="periodic")
    own_sign = float(c.as_quat(0.0) @ c.as_quat(3.0))
    assert (own_sign > 0) == (turn == "idle")
    out = tmp_path / "loop.glb"
    ex.write_gltf_animation(out, c, interpolation)
    (s,) = samplers(out)
    v = s.output[:, 1] if s.output.ndim == 3 else s.output
    np.testing.assert_array_equal(v[-1], np.sign(own_sign) * v[0])  # exactly, in the channel's own sign
    assert worst_angle(c, s) <= TOL


def test_open_curves_are_not_closed(tmp_path, head_turn):
    out = tmp_path / "open.glb"
    ex.write_gltf_animation(out, head_turn, "CUBICSPLINE")
    (s,) = samplers(out)
    assert angle(s.output[:1, 1], s.output[-1:, 1])[0] > 0.1


# -- into an existing model ---------------------------------------------------------------------
PNG = bytes.fromhex("89504e470d0a1a0a0000000d4948445200000001000000010806000000"
                    "1f15c4890000000d49444154789c63f8cfc0f01f0005000201a5f6a1a10000000049454e44ae426082")


def build_model(path: Path):
    """A small skinned-like model with pygltflib: hips > spine > head (joints of a skin), a mesh
    on a fourth node, a material with a texture from a PNG image, an extension and extras."""
    G = pygltflib
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4")
    uv = np.array([[0, 0], [1, 0], [0, 1]], "<f4")
    joints = np.array([[0, 1, 0, 0], [1, 2, 0, 0], [2, 0, 0, 0]], "<u2")
    weights = np.array([[0.5, 0.5, 0, 0], [0.7, 0.3, 0, 0], [1, 0, 0, 0]], "<f4")
    ibm = np.tile(np.eye(4, dtype="<f4").reshape(1, 16), (3, 1))
    idx = np.array([0, 1, 2], "<u2")
    parts = [pos, uv, joints, weights, ibm, idx]
    blob, views = bytearray(), []
    for a in parts:
        while len(blob) % 4:
            blob.append(0)
        views.append((len(blob), a.nbytes))
        blob += a.tobytes()
    binary = path.suffix == ".glb"
    if binary:
        while len(blob) % 4:
            blob.append(0)
        views.append((len(blob), len(PNG)))
        blob += PNG
        blob += b"\0\0\0"  # a byteLength that is not a multiple of 4
    g = G.GLTF2(asset=G.Asset(version="2.0", generator="test", copyright="nobody"))
    g.extensionsUsed = ["KHR_materials_emissive_strength"]
    g.buffers = [G.Buffer(byteLength=len(blob))]
    targets = [G.ARRAY_BUFFER] * 4 + [None, G.ELEMENT_ARRAY_BUFFER] + ([None] if binary else [])
    g.bufferViews = [G.BufferView(buffer=0, byteOffset=o, byteLength=n, target=t) for (o, n), t in zip(views, targets)]
    g.accessors = [
        G.Accessor(bufferView=0, componentType=G.FLOAT, count=3, type=G.VEC3, min=[0, 0, 0], max=[1, 1, 0]),
        G.Accessor(bufferView=1, componentType=G.FLOAT, count=3, type=G.VEC2),
        G.Accessor(bufferView=2, componentType=G.UNSIGNED_SHORT, count=3, type=G.VEC4),
        G.Accessor(bufferView=3, componentType=G.FLOAT, count=3, type=G.VEC4),
        G.Accessor(bufferView=4, componentType=G.FLOAT, count=3, type=G.MAT4),
        G.Accessor(bufferView=5, componentType=G.UNSIGNED_SHORT, count=3, type=G.SCALAR),
    ]
    g.images = [G.Image(bufferView=6, mimeType="image/png")] if binary else [G.Image(uri="skin.png")]
    if not binary:
        (path.parent / "skin.png").write_bytes(PNG)
    g.samplers = [G.Sampler(magFilter=G.NEAREST)]
    g.textures = [G.Texture(source=0, sampler=0)]
    g.materials = [G.Material(name="skin", pbrMetallicRoughness=G.PbrMetallicRoughness(
        baseColorTexture=G.TextureInfo(index=0)), emissiveFactor=[1, 1, 1],
        extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 2.5}})]
    g.meshes = [G.Mesh(name="body", primitives=[G.Primitive(
        attributes=G.Attributes(POSITION=0, TEXCOORD_0=1, JOINTS_0=2, WEIGHTS_0=3), indices=5, material=0)])]
    g.skins = [G.Skin(joints=[0, 1, 2], inverseBindMatrices=4, skeleton=0)]
    g.nodes = [G.Node(name="hips", children=[1], translation=[0, 1, 0]),
               G.Node(name="spine", children=[2], translation=[0, 0.5, 0], rotation=[0, 0, 0.0998334, 0.9950042]),
               G.Node(name="head", translation=[0, 0.3, 0], extras={"note": "keep me"}),
               G.Node(name="body", mesh=0, skin=0)]
    g.scenes = [G.Scene(nodes=[0, 3])]
    g.scene = 0
    g.set_binary_blob(bytes(blob))
    if binary:
        g.save_binary(str(path))
    else:
        g.convert_buffers(G.BufferFormat.DATAURI)
        g.save_json(str(path))
    return path


def json_of(path: Path):
    raw = path.read_bytes()
    if raw[:4] == b"glTF":
        n = struct.unpack_from("<I", raw, 12)[0]
        return json.loads(raw[20:20 + n])
    return json.loads(raw)


def bin_chunk(path: Path):
    raw = path.read_bytes()
    n = struct.unpack_from("<I", raw, 12)[0]
    m = struct.unpack_from("<I", raw, 20 + n)[0]
    return raw[28 + n: 28 + n + m]


def strip_additions(new, old):
    """``new`` with every array cut back to ``old``'s length and the keys ``old`` lacks removed,
    and for a .glb buffer 0's byteLength put back (the appended data is counted there)."""
    out = {}
    for k, v in new.items():
        if k not in old:
            continue
        out[k] = v[:len(old[k])] if isinstance(v, list) else v
    return out


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_target_copy_keeps_the_model_and_animates_the_bone(tmp_path, head_turn, suffix):
    model = build_model(tmp_path / f"model{suffix}")
    before = {p: p.read_bytes() for p in tmp_path.iterdir()}
    out = tmp_path / f"animated{suffix}"
    res = ex.write_gltf_animation(out, head_turn, "CUBICSPLINE", target=(model, "spine"))
    after = {p: p.read_bytes() for p in tmp_path.iterdir()}
    assert set(after) - set(before) == {out}  # nothing else written
    assert all(after[p] == b for p, b in before.items())  # the model itself untouched
    old, new = json_of(model), json_of(out)
    assert len(new["animations"]) == 1 and "animations" not in old
    assert len(new["accessors"]) == len(old["accessors"]) + 2  # times, rotation keys
    stripped = strip_additions(new, old)
    if suffix == ".glb":
        grown = stripped["buffers"][0].pop("byteLength")
        assert grown > old["buffers"][0].pop("byteLength")
        stripped["buffers"][0]["byteLength"] = old["buffers"][0]["byteLength"] = 0
        old_bin, new_bin = bin_chunk(model), bin_chunk(out)
        assert new_bin[:len(old_bin)] == old_bin and len(old_bin) % 4 == 0  # old bytes first, as they were
        assert len(new_bin) % 4 == 0 and grown <= len(new_bin)
        assert all(v["byteOffset"] % 4 == 0 for v in new["bufferViews"][len(old["bufferViews"]):])
    else:
        assert len(new["buffers"]) == len(old["buffers"]) + 1 and new["buffers"][-1]["uri"].startswith("data:")
    assert stripped == old  # every existing object exactly as it was
    # the new animation targets the spine and follows the curve
    (s,) = samplers(out)
    assert s.node == 1 and res.node == 1 and res.name == "spine"
    assert worst_angle(head_turn, s) <= TOL
    g = load(out)  # and pygltflib still sees the skin, the image and the extension
    assert g.skins[0].joints == [0, 1, 2] and g.materials[0].extensions["KHR_materials_emissive_strength"]
    assert g.nodes[2].extras == {"note": "keep me"}


def test_target_motion_into_a_glb_by_node_index(tmp_path):
    model = build_model(tmp_path / "model.glb")
    m = qc.RigidMotion.interpolate([0.0, 1.0, 2.0], [[0, 0, 0], [0, 1, 0], [1, 1, 0]],
                                   Rotation.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1]]))
    out = tmp_path / "moved.glb"
    ex.write_gltf_animation(out, m, target=(model, 2))
    tr, ro = samplers(out)
    assert tr.node == ro.node == 2 and (tr.path, ro.path) == ("translation", "rotation")
    assert worst_angle(m, ro) <= TOL


def test_target_twice_adds_a_second_animation(tmp_path, head_turn):
    model = build_model(tmp_path / "model.glb")
    once, twice = tmp_path / "once.glb", tmp_path / "twice.glb"
    ex.write_gltf_animation(once, head_turn, target=(model, "head"))
    ex.write_gltf_animation(twice, head_turn, "CUBICSPLINE", target=(once, "spine"))
    old, new = json_of(once), json_of(twice)
    assert [a["name"] for a in new["animations"]] == ["head_motion", "spine_motion"]
    assert new["animations"][0] == old["animations"][0]
    assert bin_chunk(twice)[:len(bin_chunk(once))] == bin_chunk(once)
    assert samplers(twice, 0)[0].output.tolist() == samplers(once, 0)[0].output.tolist()


def test_gltf_target_with_files_beside_it_must_be_copied_into_its_folder(tmp_path, head_turn):
    model = build_model(tmp_path / "model.gltf")  # its image is skin.png beside it
    (tmp_path / "elsewhere").mkdir()
    out = tmp_path / "elsewhere" / "a.gltf"
    with pytest.raises(ValueError, match=r"^path: target 'model.gltf' refers to files beside it \(images\[0\]\.uri"):
        ex.write_gltf_animation(out, head_turn, target=(model, "head"))
    assert not out.exists()


# -- clips ---------------------------------------------------------------------------------------
class ClipChannel(NamedTuple):  # the interface quatcurve.AnimationClip provides (stand-in)
    node: int
    path: str
    interpolation: str
    times: np.ndarray
    values: np.ndarray


class Rest(NamedTuple):  # quatcurve.clip.RestTransform (stand-in)
    translation: np.ndarray
    rotation: np.ndarray
    scale: np.ndarray


class StandInClip:
    """A stand-in for quatcurve.AnimationClip: three joints, every interpolation, separate times."""

    def __init__(self):
        self.nodes = ["hips", "spine", "head"]
        self.parents = np.array([-1, 0, 1])
        self.rest = [Rest(np.array(t, float), np.array([0, 0, 0, 1.0]), np.ones(3))
                     for t in ([0, 1, 0], [0, 0.5, 0], [0, 0.3, 0])]
        q = Rotation.from_rotvec([[0, 0, 0], [0, 0.4, 0], [0.3, 0.4, 0], [0, 0, 0.2]]).as_quat()
        tangents = np.random.default_rng(1).normal(size=(4, 4)) * 0.1
        cubic = np.stack([tangents, q, -tangents], axis=1)
        self.channels = [
            ClipChannel(0, "translation", "LINEAR", np.array([0.0, 0.5, 1.0]), np.array([[0, 1, 0], [0, 1.2, 0], [0, 1, 0.0]])),
            ClipChannel(1, "rotation", "CUBICSPLINE", np.array([0.0, 0.3, 0.9, 1.4]), cubic),
            ClipChannel(2, "rotation", "STEP", np.array([0.1, 0.6]), q[:2]),
            ClipChannel(2, "scale", "LINEAR", np.array([0.0, 0.5, 1.0]), np.array([[1, 1, 1], [1.1, 1, 1], [1, 1, 1.0]])),
        ]
        self.domain = (0.0, 1.4)


def assert_channels_as_given(clip, found, mapping):
    by = {(s.node, s.path): s for s in found}
    for ch in clip.channels:
        s = by[(mapping[ch.node], ch.path)]
        assert s.interpolation == ch.interpolation
        np.testing.assert_array_equal(s.times, ch.times.astype("<f4"))
        np.testing.assert_array_equal(s.output, ch.values.astype("<f4"))


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_clip_standalone_is_written_as_it_is(tmp_path, suffix):
    clip = StandInClip()
    out = tmp_path / f"clip{suffix}"
    res = ex.write_gltf_animation(out, clip)
    assert res.keys == 3 + 4 + 2 + 3 and res.interpolation == "mixed"
    assert_channels_as_given(clip, samplers(out), {0: 0, 1: 1, 2: 2})
    g = load(out)
    assert [n.name for n in g.nodes] == clip.nodes and g.nodes[0].children == [1] and g.nodes[1].children == [2]
    assert g.scenes[0].nodes == [0] and g.nodes[1].translation == [0, 0.5, 0]
    # translation and scale channels share the times [0, 0.5, 1]: one input accessor
    anim = g.animations[0]
    assert anim.samplers[0].input == anim.samplers[3].input != anim.samplers[1].input


def test_clip_round_trip_through_animation_clip(tmp_path):
    """Export and import (quatcurve.AnimationClip, issue 19 part 1): the same channels, and the
    same world poses of every joint."""
    if not hasattr(qc, "AnimationClip"):
        pytest.skip("quatcurve.AnimationClip (issue 19 part 1) is not on this branch yet")
    s = StandInClip()  # in float32, as a file holds it: then the poses agree even at STEP times
    f32 = [ClipChannel(c.node, c.path, c.interpolation, *(np.asarray(x, "<f4").astype(float) for x in (c.times, c.values)))
           for c in s.channels]
    clip = qc.AnimationClip.from_channels(s.nodes, s.parents, s.rest, f32)
    out = tmp_path / "round.glb"
    ex.write_gltf_animation(out, clip)
    back = qc.AnimationClip.read(out)
    assert list(back.nodes) == s.nodes and list(back.parents) == list(s.parents)
    for a, b in zip(sorted(clip.channels, key=lambda c: (c.node, c.path)), sorted(back.channels, key=lambda c: (c.node, c.path))):
        assert (a.node, a.path, a.interpolation) == (b.node, b.path, b.interpolation)
        np.testing.assert_array_equal(np.asarray(b.times), np.asarray(a.times, dtype="<f4"))
        np.testing.assert_array_equal(np.asarray(b.values), np.asarray(a.values, dtype="<f4"))
    t = np.concatenate([np.linspace(0, 1.4, 57), *(c.times for c in f32)])
    for x, y in zip(clip.world_poses(t), back.world_poses(t)):
        np.testing.assert_allclose(np.asarray(y), np.asarray(x), atol=1e-12)


def test_clip_onto_a_model_by_name_and_by_mapping(tmp_path):
    model = build_model(tmp_path / "model.glb")
    clip = StandInClip()
    by_name = tmp_path / "by_name.glb"
    ex.write_gltf_animation(by_name, clip, target=model)
    assert_channels_as_given(clip, samplers(by_name), {0: 0, 1: 1, 2: 2})
    mapped = tmp_path / "mapped.glb"
    ex.write_gltf_animation(mapped, clip, target=(model, {"spine": "head", 2: 1}))
    found = samplers(mapped)
    assert sorted((s.node, s.path) for s in found) == [(1, "rotation"), (1, "scale"), (2, "rotation")]
    old, new = json_of(model), json_of(mapped)
    stripped = strip_additions(new, old)
    stripped["buffers"][0]["byteLength"] = old["buffers"][0]["byteLength"]
    assert stripped == old


def test_clip_node_missing_from_the_model(tmp_path):
    model = build_model(tmp_path / "model.glb")
    clip = StandInClip()
    clip.nodes = ["hips", "spine", "tail"]
    with pytest.raises(ValueError, match=r"^target: node 'tail' is not in model\.glb \(its nodes: 'hips', 'spine'"):
        ex.write_gltf_animation(tmp_path / "x.glb", clip, target=model)
    with pytest.raises(ValueError, match=r"^target: 'neck' is not a node of the clip"):
        ex.write_gltf_animation(tmp_path / "x.glb", clip, target=(model, {"neck": "head"}))
    assert not (tmp_path / "x.glb").exists()


# -- errors name the argument ----------------------------------------------------------------------
@pytest.mark.invalid_gltf("damaged*")
def test_errors_name_the_argument(tmp_path, head_turn, monkeypatch):
    model = build_model(tmp_path / "model.glb")
    out = tmp_path / "e.glb"
    cases = [
        (dict(target=(model, "neck")), r"^target: node 'neck' is not in model\.glb \(its nodes: 'hips', 'spine', 'head', 'body'\)"),
        (dict(target=(model, 7)), r"^target: node index 7 is out of range \(model\.glb has 4 nodes\)"),
        (dict(target=model), r"^target: a curve or motion animates one node"),
        (dict(target=(tmp_path / "missing.glb", "head")), r"^target: '.*missing\.glb' is not an existing file"),
        (dict(target=(model, "head"), path=tmp_path / "e.gltf"), r"^path: 'e\.gltf' must end in \.glb like target"),
        (dict(interpolation="CUBIC"), r"^interpolation must be one of \('LINEAR', 'CUBICSPLINE'\), got 'CUBIC'"),
        (dict(interpolation="STEP"), r"^interpolation must be one of"),
        (dict(tolerance=0.0), r"^tolerance = 0\.0 is out of range"),
        (dict(tolerance=-1e-3), r"^tolerance = -0\.001 is out of range"),
        (dict(tolerance=float("nan")), r"^tolerance is not finite"),
        (dict(tolerance=1e-9), r"^tolerance = 1e-09 is below what float32 rotation keys resolve"),
        (dict(position_tolerance=0.0), None),  # not used without translation: fine
    ]
    for kwargs, match in cases:
        path = kwargs.pop("path", out)
        if match is None:
            ex.write_gltf_animation(path, head_turn, **kwargs)
            path.unlink()
            continue
        with pytest.raises(ValueError, match=match):
            ex.write_gltf_animation(path, head_turn, **kwargs)
        assert not path.exists()
    damaged = tmp_path / "damaged.glb"
    damaged.write_bytes(model.read_bytes()[:30])
    with pytest.raises(ValueError, match=r"^target: .*damaged\.glb: GLB header declares"):
        ex.write_gltf_animation(out, head_turn, target=(damaged, "head"))
    with pytest.raises(TypeError, match=r"^source must be an orientation curve"):
        ex.write_gltf_animation(out, np.zeros((3, 4)))
    late = qc.BSpline.interpolate([1e6, 1e6 + 4, 1e6 + 10], Rotation.from_rotvec([[0, 0, 0], [0, 0, 3], [3, 0, 3]]))
    with pytest.raises(ValueError, match=r"^tolerance: the keys at file times 100000\d\.\d+ and 100000\d\.\d+ s are neighbours in float32"):
        ex.write_gltf_animation(out, late, "LINEAR")  # float32 times are 1/16 s apart at 1e6 s
    assert not out.exists()
    from quatcurve import _gltf_animation

    monkeypatch.setattr(_gltf_animation, "MAX_ANIMATION_SAMPLES", 20)
    with pytest.raises(ValueError, match=r"^tolerance: 0\.0001 rad needs more than MAX_ANIMATION_SAMPLES = 20 keys"):
        ex.write_gltf_animation(out, head_turn, "LINEAR")
    assert not out.exists()

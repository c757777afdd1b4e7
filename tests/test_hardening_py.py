"""Issue 16, Python side: each case found by the hardening pass (and the fuzz suites) reproduced
and kept fixed: pickles copy what they keep, 0-d times give scalar shapes, flags and choices are
checked, fit checks its numbers, exports and sweeps check sizes before allocating, damaged files
give a ValueError naming the file and the field."""

import base64
import json
import pickle
import struct
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import baselines as qb
from quatcurve import dynamics
from quatcurve import export as ex

from conftest import random_walk

Q = random_walk(5, seed=3).as_quat()
T = np.array([0.0, 1.0, 2.5, 3.0, 4.0])
P = np.cumsum(np.ones((5, 3)), axis=0)
MOTION = qc.RigidMotion.bspline(P, Q)


# -- pickles copy what they keep ----------------------------------------------------------------
BUILDS = {
    "bspline": lambda q, t, p: qc.BSpline(q),
    "bspline_knots": lambda q, t, p: qc.BSpline(q, order=3, knots=np.r_[0.0, 0, 0, t[1:4], 4, 4, 4][:8] * 1.0),
    "bezier": lambda q, t, p: qc.Bezier(q),
    "hermite": lambda q, t, p: qc.Hermite(q[0], q[1], p[0], p[1]),
    "slerp": lambda q, t, p: qc.PiecewiseSlerp(t, q),
    "hermite_spline": lambda q, t, p: qc.HermiteSpline(t, q, p * 0.1),
    "interpolate": lambda q, t, p: qc.BSpline.interpolate(t, q),
    "fit": lambda q, t, p: qc.BSpline.fit(t, q, num_control=4, weights=np.ones(5))[0],
    "slerp_bezier": lambda q, t, p: qb.SlerpBezier(q),
    "shoemake": lambda q, t, p: qb.ShoemakeSpline(t, q),
    "squad": lambda q, t, p: qb.Squad(t, q),
    "schlag": lambda q, t, p: qb.SchlagBSpline(q),
    "motion": lambda q, t, p: qc.RigidMotion.bspline(p, q),
    "motion_spline": lambda q, t, p: qc.RigidMotion.hermite_spline(t, p, q),
    "position": lambda q, t, p: qc.PositionCurve.cubic_hermite(t, p),
}


@pytest.mark.parametrize("kind", sorted(BUILDS))
def test_pickle_keeps_a_copy_of_the_users_arrays(kind):
    q, t, p = Q.copy(), T.copy(), P.copy()
    obj = BUILDS[kind](q, t, p)
    probe = np.linspace(*obj.domain, 7)
    sample = (lambda c: c(probe)) if kind == "position" else (lambda c: c.as_quat(probe))
    ref = sample(obj)
    q[:] = [1.0, 0.0, 0.0, 0.0]  # the user reuses the arrays
    t[:] = t * 3.0
    p[:] = -p
    back = pickle.loads(pickle.dumps(obj))
    assert np.allclose(sample(back), ref, rtol=0, atol=1e-12)  # replayed: equal to rounding


# -- 0-d times give scalar shapes ------------------------------------------------------------------
ZERO_D = [1.5, 1, np.float64(1.5), np.float32(1.5), np.float16(1.5), np.int64(1), np.array(1.5),
          np.array(1.5, dtype=np.float32)]


@pytest.mark.parametrize("t", ZERO_D, ids=lambda t: f"{type(t).__name__}-{getattr(t, 'dtype', '')}")
def test_zero_d_time_gives_scalar_shapes(t):
    c = qc.BSpline(Q)
    assert c(t).single
    assert c.as_quat(t).shape == (4,) and c.quat_derivative(t).shape == (4,)
    for order in (1, 2, 3):
        assert c(t, order).shape == (3,)
    k = c.kinematics(t, 3)
    assert k.q.shape == (4,) and k.omega.shape == k.alpha.shape == k.jerk.shape == (3,)
    assert dynamics.torque(c, t).shape == (3,)
    p, r = MOTION(t)
    assert p.shape == (3,) and r.single and MOTION.as_quat(t).shape == (4,)
    assert MOTION.angular_velocity(t).shape == (3,) and MOTION.kinematics(t, 3).linear_jerk.shape == (3,)
    assert MOTION.transform_points(t, [[0, 0, 0], [1, 0, 0]]).shape == (2, 3)
    assert MOTION.transform_points(t, [[1, 0, 0]]).shape == (1, 3)


@pytest.mark.parametrize("shape", [(1,), (2, 3), (2, 1, 2)])
def test_array_time_of_shape_s_gives_s_plus(shape):
    c = qc.BSpline(Q)
    t = np.full(shape, 1.25, dtype=np.float32)
    assert c.as_quat(t).shape == shape + (4,) and c(t, 2).shape == shape + (3,)
    assert c.kinematics(t, 1).omega.shape == shape + (3,) and c.quat_derivative(t).shape == shape + (4,)
    assert MOTION.position(t).shape == shape + (3,) and MOTION.kinematics(t, 1).q.shape == shape + (4,)


# -- flags take booleans, choices are checked -----------------------------------------------------
FLAG_CALLS = [
    ("scalar_first", lambda v: qc.BSpline(Q, scalar_first=v)),
    ("scalar_first", lambda v: qc.BSpline(Q).as_quat(1.0, scalar_first=v)),
    ("scalar_first", lambda v: MOTION.kinematics(1.0, 0, scalar_first=v)),
    ("keep_signs", lambda v: qc.Bezier(Q, keep_signs=v)),
    ("keep_signs", lambda v: qb.Squad(T, Q, keep_signs=v)),
    ("return_info", lambda v: qc.BSpline.interpolate(T, Q, return_info=v)),
    ("interpolate", lambda v: qb.SchlagBSpline(Q, interpolate=v)),
    ("closed", lambda v: qc.sweep(MOTION, [[0, 0], [1, 0], [0, 1]], 5, closed=v)),
    ("caps", lambda v: qc.sweep(MOTION, [[0, 0], [1, 0], [0, 1]], 5, caps=v)),
    ("full", lambda v: dynamics.acceleration_energy(qc.BSpline(Q), full=v)),
]


@pytest.mark.parametrize("flag,fn", FLAG_CALLS, ids=[f"{n}-{i}" for i, (n, _) in enumerate(FLAG_CALLS)])
def test_flags_take_booleans(flag, fn):
    for bad in ("no", 0, 1, None):
        with pytest.raises(TypeError, match=rf"^{flag} must be True or False"):
            fn(bad)
    fn(np.bool_(False))  # numpy booleans are booleans
    fn(True)


@pytest.mark.parametrize("fn,match", [
    (lambda: qc.BSpline(Q).angular_velocity(1.0, frame="wrold"), r"^frame must be one of"),
    (lambda: qc.BSpline(Q, form=3), r"^form must be a str"),
    (lambda: qc.BSpline(Q, extrapolate=None), r"^extrapolate must be a str"),
    (lambda: qb.Squad(T, Q, extrapolate="sideways"), r"^extrapolate must be one of"),
    (lambda: qc.BSpline.interpolate(T, Q, start=("clamped",)), r"^start must be 'natural'"),
    (lambda: qc.BSpline.interpolate(T, Q, end=("fixed", [0, 0, 0])), r"^end must be 'natural'"),
    (lambda: qc.PositionCurve.interpolate(T, P, ends=5), r"^ends must be a str"),
    (lambda: ex.write_motion_csv("unused.csv", MOTION, [0.0, 1.0], rate_frame="wrold"), r"^rate_frame must be one of"),
    (lambda: qc.BSpline(Q, t0="0"), r"^t0 must be a real number"),
    (lambda: qc.BSpline(Q)(True), r"^t must be a numeric array, got dtype bool"),  # found by test_fuzz_api
    (lambda: qc.BSpline(Q > 0), r"^rotations must be a numeric array, got dtype bool"),
    (lambda: qb.ShoemakeSpline(T, Q, shortening="a"), r"^shortening must be a real number"),
    (lambda: qc.BSpline(Q).jacobian(np.array([1.0]), sparse=1), r"^sparse must be True or False"),
    (lambda: qc.RigidMotion.bezier(P, Q, times=(0,)), r"^times must be \(t_start, t_end\)"),
])
def test_choices_and_numbers_are_checked(fn, match):
    with pytest.raises((ValueError, TypeError), match=match):
        fn()


# -- fit / interpolate check their numbers --------------------------------------------------------
TF = np.linspace(0, 3, 40)
RF = Rotation.from_rotvec(np.c_[np.sin(TF), TF, 0 * TF])


@pytest.mark.parametrize("kw,match", [
    ({"tolerance": float("nan")}, r"^tolerance is not finite"),
    ({"tolerance": -1.0}, r"^tolerance = -1.0 is out of range"),
    ({"weights": np.zeros(40)}, r"^weights are all zero"),
    ({"weights": -np.ones(40)}, r"^weights\[0\] = -1.0 is negative"),
    ({"weights": np.r_[np.ones(39), np.inf]}, r"^weights\[39\] is not finite"),
    ({"weights": np.ones(20)}, r"^weights must have shape \(40,\)"),
    ({"weights": np.ones((20, 2))}, r"^weights must have shape \(40,\)"),
    ({"max_iterations": 0}, r"^max_iterations = 0 is out of range"),
    ({"max_iterations": 2**70}, r"^max_iterations = \d+ is out of range \(too large\)"),
    ({"smoothing": "nonsense"}, r"^smoothing must be a number >= 0 or .auto."),  # "auto" is GCV (tests/test_fit_auto.py)
    ({"smoothing": float("nan")}, r"^smoothing is not finite"),
    ({"gyro_weight": -1.0}, r"^gyro_weight = -1.0 is out of range"),
])
def test_fit_checks_its_numbers(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        qc.BSpline.fit(TF, RF, num_control=8, **kw)


def test_interpolate_non_convergence_names_the_iteration_budget():
    with pytest.raises(qc.ConvergenceError, match=r"did not converge.*max_iterations = 1"):
        qc.BSpline.interpolate([0, 0.001, 0.002], Q[:3], 3, max_iterations=1)


# -- sizes checked before allocating ---------------------------------------------------------------
def test_huge_evaluation_is_a_memory_error_before_allocating():
    t = np.broadcast_to(0.5, (10**11,))  # no memory behind it; a copy would need 800 GB
    with pytest.raises(MemoryError, match=r"^t: "):
        MOTION.position(t)
    with pytest.raises(MemoryError, match=r"^t: "):
        qc.BSpline(Q)(t)


def test_sweep_checks_its_size_and_shape():
    prof = [[0, 0], [1, 0], [0, 1]]
    with pytest.raises(MemoryError, match=r"sweep with samples = 1000000000000"):
        qc.sweep(MOTION, prof, samples=10**12)
    with pytest.raises(ValueError, match=r"^plane: u and v are zero or parallel"):
        qc.sweep(MOTION, prof, 5, plane=([1, 0, 0], [2, 0, 0]))
    with pytest.raises(ValueError, match=r"^plane\[0\]\[0\] is not finite"):
        qc.sweep(MOTION, prof, 5, plane=([np.nan, 0, 0], [0, 1, 0]))
    with pytest.raises(ValueError, match=r"^profile: all points lie on one line"):
        qc.sweep(MOTION, [[0, 0], [1, 1], [2, 2]], 5)
    with pytest.raises(ValueError, match=r"^profile\[2\] repeats profile\[1\]"):
        qc.sweep(MOTION, [[0, 0], [1, 0], [1, 0], [0, 1]], 5)
    with pytest.raises(ValueError, match=r"^samples must be strictly increasing: samples\[2\]"):
        qc.sweep(MOTION, prof, [0.0, 2.0, 1.0])
    v, f = qc.sweep(MOTION, [[0, 0], [1, 1], [2, 2]], 5, closed=False)  # a ribbon of a line is fine
    assert len(f) == 16 and np.isfinite(v).all()


def test_write_gltf_animation_checks_sampling_and_times(tmp_path):
    path = tmp_path / "a.glb"
    with pytest.raises(ValueError, match=r"^max_step_deg = 0.0 is out of range"):
        ex.write_gltf_animation(path, MOTION, max_step_deg=0)
    with pytest.raises(ValueError, match=r"^max_step_deg = 1e-05 needs .* samples .* MAX_ANIMATION_SAMPLES"):
        ex.write_gltf_animation(path, MOTION, max_step_deg=1e-5)
    with pytest.raises(ValueError, match=r"^fps = 1000000000.0 needs 4e\+09 samples"):
        ex.write_gltf_animation(path, MOTION, fps=1e9)
    with pytest.raises(ValueError, match=r"^fps is not finite"):
        ex.write_gltf_animation(path, MOTION, fps=float("inf"))
    with pytest.raises(ValueError, match=r"^times must be strictly increasing: times\[2\] <= times\[1\]"):
        ex.write_gltf_animation(path, MOTION, times=[0, 2, 1, 3])
    with pytest.raises(ValueError, match=r"^times must be strictly increasing: times\[2\]"):
        ex.write_gltf_animation(path, MOTION, times=[0, 1, 1, 3])
    with pytest.raises(ValueError, match=r"^times\[2\] is not finite"):
        ex.write_gltf_animation(path, MOTION, times=[0, 1, np.nan, 3])
    with pytest.raises(ValueError, match=r"^times\[3\] = 9 is outside the domain"):
        ex.write_gltf_animation(path, MOTION, times=[0, 1, 2, 9])
    with pytest.raises(ValueError, match=r"^times\[2\] and times\[1\] are equal in float32"):
        ex.write_gltf_animation(path, MOTION, times=[0, 1, 1 + 1e-12, 3])
    assert not path.exists()
    k = ex.write_gltf_animation(path, MOTION, times=[0, 1, 2, 3])
    assert len(ex.read_gltf_animation(path).times) == len(k.times) == 4


# -- damaged glTF files ----------------------------------------------------------------------------
def _gltf(tmp_path, edit, name="a.gltf"):
    """A valid animation written as .gltf, its JSON edited by ``edit(doc)``, written back."""
    path = tmp_path / name
    ex.write_gltf_animation(path, MOTION, times=np.linspace(0, 4, 6))
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))
    return path


def _anim_accessor(doc, kind):
    """Index of the accessor holding the animation's ``kind`` ('input', 'translation', 'rotation')."""
    s = doc["animations"][0]["samplers"]
    return s[0]["input"] if kind == "input" else s[0 if kind == "translation" else 1]["output"]


def _set_floats(doc, acc_index, values):
    """Overwrite the float32 data of accessor ``acc_index`` in the embedded buffer."""
    uri = doc["buffers"][0]["uri"]
    head, data = uri.split(",", 1)
    raw = bytearray(base64.b64decode(data))
    acc = doc["accessors"][acc_index]
    off = doc["bufferViews"][acc["bufferView"]].get("byteOffset", 0) + acc.get("byteOffset", 0)
    raw[off: off + 4 * len(values)] = struct.pack(f"<{len(values)}f", *values)
    doc["buffers"][0]["uri"] = head + "," + base64.b64encode(bytes(raw)).decode()


DAMAGE = [
    ("negative count", lambda d: d["accessors"][_anim_accessor(d, "input")].update(count=-1),
     r"accessors\[\d\]\.count = -1 is out of range"),
    ("count beyond view", lambda d: d["accessors"][_anim_accessor(d, "input")].update(count=10**9),
     r"accessors\[\d\] needs bytes 0\.\.\d+ of bufferViews\[\d\]"),
    ("view beyond buffer", lambda d: d["bufferViews"][2].update(byteOffset=10**6),
     r"bufferViews\[2\] \(bytes \d+\.\.\d+\) is outside buffers\[0\]"),
    ("byteLength beyond bytes", lambda d: d["buffers"][0].update(byteLength=10**7),
     r"buffers\[0\]\.byteLength = 10000000, but only \d+ bytes are present|outside buffers\[0\]"),
    ("componentType 5130", lambda d: d["accessors"][_anim_accessor(d, "input")].update(componentType=5130),
     r"accessors\[\d\] must be SCALAR of float components, got SCALAR of componentType 5130"),
    ("componentType []", lambda d: d["accessors"][_anim_accessor(d, "input")].update(componentType=[]),
     r"accessors\[\d\] must be SCALAR of float components, got SCALAR of componentType \[\]"),  # found by test_fuzz_files
    ("type list", lambda d: d["accessors"][_anim_accessor(d, "input")].update(type=["SCALAR"]),
     r"accessors\[\d\] must be SCALAR of float components, got \['SCALAR'\]"),
    ("type MAT9", lambda d: d["accessors"][_anim_accessor(d, "rotation")].update(type="MAT9"),
     r"accessors\[\d\] must be VEC4 of float or normalized integer components, got MAT9"),
    ("bufferView index", lambda d: d["accessors"][_anim_accessor(d, "input")].update(bufferView=99),
     r"accessors\[\d\]\.bufferView = 99 is not an index into bufferViews"),
    ("sampler index", lambda d: d["animations"][0]["channels"][0].update(sampler=7),
     r"animations\[0\]\.channels\[0\]\.sampler = 7"),
    ("uri ..", lambda d: d["buffers"][0].update(uri="../x.bin"), r"buffers\[0\]\.uri '\.\./x\.bin' must be a relative path"),
    ("uri %2e%2e", lambda d: d["buffers"][0].update(uri="%2e%2e/x.bin"), r"must be a relative path inside"),
    ("uri absolute", lambda d: d["buffers"][0].update(uri="/etc/passwd"), r"must be a relative path inside"),
    ("uri http", lambda d: d["buffers"][0].update(uri="http://example.com/x.bin"), r"only data: URIs and relative"),
    ("uri file:", lambda d: d["buffers"][0].update(uri="file:///etc/passwd"), r"only data: URIs and relative"),
    ("uri missing", lambda d: d["buffers"][0].update(uri="missing.bin"), r"'missing\.bin' cannot be read"),
    ("nan rotation", lambda d: _set_floats(d, _anim_accessor(d, "rotation"), [np.nan, 0, 0, 1]),
     r"accessors\[\d\]\[0\] is not finite"),
    ("zero rotation", lambda d: _set_floats(d, _anim_accessor(d, "rotation"), [0, 0, 0, 0]),
     r"samplers\[1\]\.output \(key values\)\[0\] has norm 0, not a unit quaternion"),
    ("half rotation", lambda d: _set_floats(d, _anim_accessor(d, "rotation"), [0, 0, 0, 0.5]),
     r"samplers\[1\]\.output \(key values\)\[0\] has norm 0\.5"),
    ("unsorted times", lambda d: _set_floats(d, _anim_accessor(d, "input"), [0, 2, 1]),
     r"input: times must be strictly increasing, time 1 \(2\.0\) <= time 0|time 2 \(1\.0\) <= time 1"),
    ("nan time", lambda d: _set_floats(d, _anim_accessor(d, "input"), [0, np.nan]), r"accessors\[\d\]\[1\] is not finite"),
    ("output count", lambda d: d["accessors"][_anim_accessor(d, "rotation")].update(count=3),
     r"samplers\[1\]\.output has 3 elements; LINEAR needs \d+ = \d+ for the \d+ keys"),
]


@pytest.mark.invalid_gltf  # damaged on purpose
@pytest.mark.parametrize("what,edit,match", DAMAGE, ids=[d[0] for d in DAMAGE])
def test_damaged_gltf_is_a_value_error_naming_file_and_field(tmp_path, what, edit, match):
    path = _gltf(tmp_path, edit)
    with pytest.raises(ValueError) as e:
        ex.read_gltf_animation(path)
    assert str(e.value).startswith(str(path) + ": ")
    assert __import__("re").search(match, str(e.value)), str(e.value)


def test_nearly_unit_rotation_keys_are_normalised(tmp_path):
    path = _gltf(tmp_path, lambda d: _set_floats(d, _anim_accessor(d, "rotation"), [0, 0, 0, 1.005]))
    k = ex.read_gltf_animation(path)
    assert np.allclose(np.linalg.norm(k.quats, axis=1), 1.0) and np.allclose(k.quats[0], [0, 0, 0, 1])


def test_relative_buffer_uri_inside_the_folder_is_read(tmp_path):
    def external(d):
        raw = base64.b64decode(d["buffers"][0]["uri"].split(",", 1)[1])
        (tmp_path / "sub").mkdir()
        (tmp_path / "sub" / "data%.bin").write_bytes(raw)
        d["buffers"][0]["uri"] = "sub/data%25.bin"

    k = ex.read_gltf_animation(_gltf(tmp_path, external))
    assert len(k.times) == 6 and np.allclose(k.times, np.linspace(0, 4, 6), atol=1e-6)


@pytest.mark.invalid_gltf("short.glb", "length.glb", "chunk.glb", "version.glb", "json.glb")  # a.glb is checked
def test_damaged_glb_headers(tmp_path):
    good = tmp_path / "a.glb"
    ex.write_gltf_animation(good, MOTION, times=[0, 1, 2])
    data = good.read_bytes()
    for name, raw, match in [
        ("short", data[:15], r"shorter than its 20-byte header"),
        ("length", data[:8] + struct.pack("<I", len(data) + 100) + data[12:], r"GLB header declares"),
        ("chunk", data[:12] + struct.pack("<I", 10**6) + data[16:], r"GLB chunk at byte 12 declares 1000000 bytes"),
        ("version", data[:4] + struct.pack("<I", 1) + data[8:], r"GLB version 1"),
        ("json", data[:20] + b"x" + data[21:], r"not valid JSON"),
    ]:
        p = tmp_path / f"{name}.glb"
        p.write_bytes(raw)
        with pytest.raises(ValueError, match=rf"^{__import__('re').escape(str(p))}: .*{match}"):
            ex.read_gltf_animation(p)


# -- meshes ---------------------------------------------------------------------------------------
@pytest.mark.invalid_gltf("m.gltf")  # faces pointing past the vertices, on purpose
def test_mesh_faces_pointing_at_missing_vertices_are_refused(tmp_path):
    v, f = ex.box_mesh()
    obj = tmp_path / "m.obj"
    ex.write_obj(obj, v, f)
    obj.write_text(obj.read_text().replace("f 1 5 6", "f 1 5 60"))
    with pytest.raises(ValueError, match=r"m\.obj: face 2 refers to vertex 59, but the file has 8 vertices"):
        ex.read_mesh(obj)
    ply = tmp_path / "m.ply"
    ex.write_ply(ply, v, f, binary=False)
    ply.write_text(ply.read_text().replace("3 0 4 5", "3 0 4 50"))
    with pytest.raises(ValueError, match=r"m\.ply: face 2 refers to vertex 50"):
        ex.read_mesh(ply)
    ex.write_ply(ply, v, f)
    ply.write_bytes(ply.read_bytes().replace(b"element vertex 8", b"element vertex 1000000"))
    with pytest.raises(ValueError, match=r"m\.ply: element vertex: 1000000 records of 24 bytes need 24000000 bytes"):
        ex.read_mesh(ply)
    glb = tmp_path / "m.gltf"
    ex.write_glb(glb, v, f)
    doc = json.loads(glb.read_text())
    doc["accessors"][0]["count"] = 4  # four vertices left, faces still point at eight
    glb.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r"m\.gltf: face \d+ refers to a vertex that does not exist \(4 vertices\)"):
        ex.read_mesh(glb)


@pytest.mark.invalid_gltf("a.gltf")  # damaged on purpose
@pytest.mark.parametrize("field,value,match", [
    ("componentType", 5130, r"accessors\[0\]\.componentType = 5130 is not a glTF component type"),
    ("componentType", [], r"accessors\[0\]\.componentType = \[\] is not a glTF component type"),
    ("type", ["VEC3"], r"accessors\[0\]\.type = \['VEC3'\]"),
    ("type", "MAT9", r"accessors\[0\]\.type = 'MAT9'"),
])
def test_accessor_that_is_not_gltf_is_named(tmp_path, field, value, match):
    """The reader's own accessor checks (a type or component type glTF does not have), on a mesh."""
    v, f = ex.box_mesh()
    path = tmp_path / "a.gltf"
    ex.write_glb(path, v, f)
    doc = json.loads(path.read_text())
    doc["accessors"][0][field] = value
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=rf"^{__import__('re').escape(str(path))}: .*{match}"):
        ex.read_mesh(path)


def test_position_curve_and_dynamics_name_their_arguments():
    with pytest.raises(ValueError, match=r"^points has 1 elements, at least 2"):
        qc.PositionCurve.bspline([[0, 0, 0]])
    with pytest.raises(ValueError, match=r"^points has 2 elements, at least 4 are needed for order 4"):
        qc.PositionCurve.bspline(P[:2], 4, knots=np.arange(6.0))
    with pytest.raises(ValueError, match=r"^points\[1\] is not finite"):
        qc.PositionCurve.bezier([[0, 0, 0], [np.nan, 0, 0]])
    c = qc.BSpline(Q)
    with pytest.raises(ValueError, match=r"^inertia: the torque energy is beyond float range"):
        dynamics.torque_energy(c, inertia=[1e308, 1e308, 1e308])
    with pytest.raises(ValueError, match=r"^rel_tol = -1.0 is out of range"):
        dynamics.acceleration_energy(c, rel_tol=-1.0)


def test_motion_csv_with_unsorted_times_names_the_line(tmp_path):
    """Found by test_fuzz_files: a damaged time read back in the middle of the file."""
    path = tmp_path / "k.csv"
    path.write_text("t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n2,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n")
    with pytest.raises(ValueError, match=r"k\.csv:4:1: times must be strictly increasing: t = 1\.0 after 2\.0"):
        ex.read_motion_csv(path)


def test_plot_checks_axis_and_samples(tmp_path):
    from quatcurve.plot import plot_curve

    c = qc.BSpline(Q)
    with pytest.raises(ValueError, match=r"^axis must be one of \('x', 'y', 'z'\), got 'w'"):
        plot_curve(c, str(tmp_path / "a.png"), axis="w")
    with pytest.raises(ValueError, match=r"^samples = 1000000000 is out of range"):
        plot_curve(c, str(tmp_path / "a.png"), samples=10**9)


def test_obj_face_index_beyond_int64_is_a_value_error(tmp_path):
    """Found by test_fuzz_files: ``f 1 2 100000000000000000000`` raised OverflowError."""
    path = tmp_path / "m.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 100000000000000000000\n")
    with pytest.raises(ValueError, match=r"m\.obj:4: a face needs .* out of range"):
        ex.read_mesh(path)


def test_schlag_non_convergence_names_its_iteration_budget():
    """Found by test_fuzz_api (long run): the message named no argument."""
    keys = Rotation.from_rotvec([[0, 0, 0], [3.0, 0, 0], [0, 3.0, 0], [0, 0, 3.0], [3.0, 0, 0]])
    with pytest.raises(qc.ConvergenceError, match=r"did not converge.*\(max_iter = 2, tol = 1e-12\)"):
        qb.SchlagBSpline(keys, interpolate=True, max_iter=2)


def test_motion_and_position_errors_found_by_the_long_fuzz_run_name_the_argument():
    with pytest.raises(ValueError, match=r"^points has 2 elements, expected 1 \(one per time\)"):
        qc.PositionCurve.interpolate([0.0], np.zeros((2, 3)))  # the core said positions
    with pytest.raises(ValueError, match=r"^rotations\[0\] is a zero quaternion"):  # the core said q_a[0]
        qc.RigidMotion.hermite(np.zeros((2, 3)), [[0, 0, 0, 0], [0, 0, 0, 1]], np.zeros((2, 3)), np.zeros((2, 3)))


def test_motion_interpolation_failure_names_its_arguments():
    """Found by the long API fuzz run: very uneven keyframe times; the solver's message named no
    argument (the solver failing here at all is the core's to improve)."""
    q = np.array([[-0.12757498, -0.03419739, 0.32564043, 0.93622298], [0.0014127, -0.3487515, 0.31848849, 0.88143944],
                  [-0.12063979, -0.32650947, 0.00985568, 0.93741158], [-0.07247717, -0.27727741, 0.31481113, 0.90485261]])
    t = [-1, 0.001, 0.002, 0.003]
    try:
        m = qc.RigidMotion.interpolate(t, np.zeros((4, 3)), q, 3)
    except qc.ConvergenceError as e:
        assert str(e).startswith("times, rotations: no interpolating motion found")
    else:  # once the core converges here: it must pass through the keyframes
        assert Rotation.from_quat(m.as_quat(t)).approx_equal(Rotation.from_quat(q), atol=1e-9).all()


def test_every_solver_that_stops_short_raises_convergence_error():
    """Interpolation (and the Schlag baseline and rigid motions through it) raise the library's
    non-convergence error, as fit and minimum_energy do (a ValueError subclass, so ``except
    ValueError`` still catches it)."""
    t = np.arange(8.0)
    keys = Rotation.from_rotvec(np.cumsum(np.random.default_rng(4).normal(size=(8, 3)) * 1.2, axis=0))
    with pytest.raises(qc.ConvergenceError, match="did not converge"):
        qc.BSpline.interpolate(t, keys, max_iterations=1)
    with pytest.raises(qc.ConvergenceError, match="no interpolating motion found"):
        qc.RigidMotion.interpolate(t, np.zeros((8, 3)), keys, max_iterations=1)
    assert issubclass(qc.ConvergenceError, ValueError)


@pytest.mark.parametrize("kw, error, match", [
    ({"max_iterations": 0}, ValueError, r"^max_iterations = 0 is out of range"),
    ({"tolerance": "a"}, (ValueError, TypeError), r"^tolerance"),
    ({"tolerance": 0.0}, ValueError, r"^tolerance"),
    ({"return_info": "no"}, TypeError, r"^return_info must be True or False"),
])
def test_minimum_energy_checks_its_solver_arguments_as_interpolate_does(kw, error, match):
    keys = Rotation.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 0, 2.5]])
    with pytest.raises(error, match=match):
        qc.BSpline.minimum_energy([0, 1, 2.5, 3], keys, **kw)
    with pytest.raises(error, match=match):
        qc.BSpline.interpolate([0, 1, 2.5, 3], keys, **kw)


# -- the second review's cases (writers check what they write, errors name the argument) --------
_T3, _P3, _Q3 = np.array([0.0, 1.0, 2.0]), np.zeros((3, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))


def _with(a, index, value):
    a = np.array(a, dtype=float)
    a[index] = value
    return a


@pytest.mark.parametrize("args, match", [
    ((_with(_T3, 1, np.nan), _P3, _Q3), r"^times\[1\] is not finite"),
    ((_with(_T3, 2, np.inf), _P3, _Q3), r"^times\[2\] is not finite"),
    ((_with(_T3, 2, 1.0), _P3, _Q3), r"^times must be strictly increasing: times\[2\] <= times\[1\]"),
    ((_T3, _with(_P3, (1, 2), np.nan), _Q3), r"^positions\[1\] is not finite"),
    ((_T3, _with(_P3, (2, 0), -np.inf), _Q3), r"^positions\[2\] is not finite"),
    ((_T3, _P3, _with(_Q3, 1, 0.0)), r"^quats\[1\] is a zero quaternion"),
    ((_T3, _P3, _with(_Q3, (2, 3), np.nan)), r"^quats\[2\] is not finite"),
    ((np.zeros(0), np.zeros((0, 3)), np.zeros((0, 4))), r"^times is empty"),
])
def test_write_poses_csv_refuses_what_the_reader_would_refuse(tmp_path, args, match):
    path = tmp_path / "k.csv"
    with pytest.raises(ValueError, match=match):
        ex.write_poses_csv(path, *args)
    assert not path.exists()


def test_write_poses_csv_round_trips_valid_poses(tmp_path):
    q = Rotation.from_rotvec([[0, 0, 0], [0, 0.3, 0], [0.1, 0.2, 0.3]])
    path = ex.write_poses_csv(tmp_path / "k.csv", _T3, P[:3], q)
    t, p, qr = ex.read_motion_csv(path)
    assert t.tolist() == _T3.tolist() and p.tolist() == P[:3].tolist()
    assert np.abs(qr - q.as_quat()).max() < 1e-15


def test_write_motion_csv_names_times_for_a_time_outside_the_domain(tmp_path):
    path = tmp_path / "m.csv"
    with pytest.raises(ValueError, match=r"^times\[1\] = 9"):
        ex.write_motion_csv(path, MOTION, [0.0, 9.0])
    assert not path.exists()


def test_motion_sample_and_sweep_name_samples_for_a_time_outside_the_domain():
    """The times are the caller's ``samples`` argument, not the core's ``t`` or ``times``."""
    with pytest.raises(ValueError, match=r"^samples\[1\] = 9 is outside the domain"):
        MOTION.sample([0.0, 9.0])
    with pytest.raises(ValueError, match=r"^samples\[1\] = 9 is outside the domain"):
        qc.sweep(MOTION, [[0, 0], [1, 0], [0, 1]], samples=[0.0, 9.0])


@pytest.mark.parametrize("inertia, match", [
    ([1.0, np.nan, 3.0], r"^inertia\[1\] is not finite"),           # the moments' index, not the matrix's
    ([np.inf, 1.0, 3.0], r"^inertia\[0\] is not finite"),
    (_with(np.eye(3), (1, 2), np.nan), r"^inertia\[1, 2\] is not finite"),
    (_with(np.eye(3), (2, 0), 0.5), r"^inertia\[2, 0\] must be symmetric"),
])
def test_dynamics_names_the_inertia_index_the_caller_passed(inertia, match):
    c = qc.BSpline(Q)
    for call in (lambda: dynamics.torque_energy(c, inertia), lambda: dynamics.peak_torque(c, inertia),
                 lambda: dynamics.torque(c, [0.5], inertia), lambda: dynamics.summarize(c, inertia)):
        with pytest.raises(ValueError, match=match):
            call()


@pytest.mark.parametrize("samples", [0, 1, 10**6 + 1])
def test_peak_samples_out_of_range_say_what_is_wrong_with_the_integer(samples):
    c = qc.BSpline(Q)
    for peak in (dynamics.peak_acceleration, lambda c, s: dynamics.peak_torque(c, None, s)):
        with pytest.raises(ValueError, match=rf"^samples = {samples} is out of range \(must be 2 to 1,000,000"):
            peak(c, samples)


_EMPTY_T = [
    ("position_curve", lambda t: qc.PositionCurve.bspline(P)(t)),
    ("position_curve_rate", lambda t: qc.PositionCurve.bspline(P)(t, 1)),
    ("kinematics", lambda t: MOTION.kinematics(t)),
    ("as_quat", lambda t: MOTION.as_quat(t)),
    ("pose", lambda t: MOTION.pose(t)),
    ("position", lambda t: MOTION.position(t)),
    ("velocity", lambda t: MOTION.velocity(t)),
    ("acceleration", lambda t: MOTION.acceleration(t)),
    ("angular_velocity", lambda t: MOTION.angular_velocity(t)),
    ("angular_acceleration", lambda t: MOTION.angular_acceleration(t)),
    ("transform_points", lambda t: MOTION.transform_points(t, [[1.0, 0.0, 0.0]])),
]


@pytest.mark.parametrize("name, call", _EMPTY_T, ids=[n for n, _ in _EMPTY_T])
@pytest.mark.parametrize("empty", [[], np.zeros((0,)), np.zeros((2, 0))], ids=["list", "1d", "2d"])
def test_motions_refuse_an_empty_t_as_every_curve_does(name, call, empty):
    with pytest.raises(ValueError, match=r"^t is empty"):
        call(empty)
    with pytest.raises(ValueError, match=r"^t is empty"):
        qc.BSpline(Q).as_quat(empty)  # the contract (tests/test_errors.py)


@pytest.mark.parametrize("kw, match", [
    ({"ends": "natural", "velocities": ([1, 0, 0], [0, 0, 1])}, r"^velocities: only used with ends='clamped', got ends='natural'"),
    ({"ends": "not-a-knot", "velocities": ([1, 0, 0], [0, 0, 1])}, r"^velocities: only used with ends='clamped'"),
    ({"ends": "clamped"}, r"^velocities: ends='clamped' needs the end velocities"),
    ({"ends": "clamped", "velocities": ([1, 0, 0], [0, np.nan, 0])}, r"^velocities\[1\] is not finite"),
    ({"ends": "clamped", "velocities": [[1, 0, 0]]}, r"^velocities must have shape \(2, 3\)"),
])
def test_position_interpolate_never_ignores_velocities(kw, match):
    with pytest.raises(ValueError, match=match):
        qc.PositionCurve.interpolate(T, P, **kw)


def test_finite_difference_rates_refuses_repeated_times():
    from quatcurve.plot import finite_difference_rates

    rot = Rotation.from_rotvec(np.c_[np.zeros(4), np.zeros(4), np.arange(4.0)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning and NaN: an error naming the time
        with pytest.raises(ValueError, match=r"^times must be strictly increasing: times\[2\] <= times\[1\]"):
            finite_difference_rates([0.0, 1.0, 1.0, 2.0], rot)
        with pytest.raises(ValueError, match=r"^times\[3\] is not finite"):
            finite_difference_rates([0.0, 1.0, 2.0, np.nan], rot)
        with pytest.raises(ValueError, match=r"^rotations must be a Rotation of 3"):
            finite_difference_rates([0.0, 1.0, 2.0], rot)


def test_plots_leave_the_backend_and_pyplot_alone(tmp_path):
    """plot_curve and plot_trajectory draw on their own Figure: the process's backend (here pdf,
    selected by the user) and pyplot's figure list are as they were (a library never changes
    process-wide settings). Without a path they return that Figure and write nothing."""
    import subprocess
    import sys

    code = f"""
import matplotlib
matplotlib.use("pdf")
import matplotlib.pyplot as plt
import numpy as np, quatcurve as qc
from scipy.spatial.transform import Rotation as R
from quatcurve.plot import plot_curve, plot_trajectory
from matplotlib.image import imread
mine = plt.figure()
t = np.linspace(0, 2, 20)
data = qc.io.Trajectory(t, R.from_rotvec(np.c_[np.sin(t), t, 0 * t]), positions=np.c_[t, t, t])
curve = qc.BSpline.interpolate(data.times, data.rotations)
a = plot_curve(curve, {str(tmp_path / 'c.png')!r}, controls=data.rotations.as_quat())
b = plot_trajectory(curve, data, {str(tmp_path / 't.png')!r},
                    position=qc.PositionCurve.interpolate(t, data.positions))
assert imread(a).shape == (990, 770, 4) and imread(b).shape == (1000, 1100, 4)
from matplotlib.figure import Figure
fa, fb = plot_curve(curve), plot_trajectory(curve, data)   # no path: the figures, unsaved
assert isinstance(fa, Figure) and isinstance(fb, Figure) and fa is not mine
assert len(fa.axes) == 3 and len(fb.axes) == 4, (len(fa.axes), len(fb.axes))
assert tuple(fa.get_size_inches()) == (7, 9) and tuple(fb.get_size_inches()) == (11, 10)
print(matplotlib.get_backend(), plt.get_fignums(), plt.gcf() is mine)
"""
    work = tmp_path / "cwd"
    work.mkdir()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=work)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["pdf", "[1]", "True"]
    assert list(work.iterdir()) == []           # nothing saved without a path


def test_no_library_module_selects_a_backend_or_uses_pyplot():
    """plot and report (``quatcurve paper`` builds it, and ``report.build`` is public) draw on
    their own Figure; nothing in the package calls ``matplotlib.use`` or imports pyplot (the CLI
    included: it needs neither)."""
    import re
    from pathlib import Path

    root = Path(qc.__file__).parent
    found = []
    for path in sorted(root.rglob("*.py")):
        for i, line in enumerate(path.read_text().splitlines(), start=1):
            code = line.split("#")[0]
            if ">>>" in code:  # a user's example may pick a backend for their own session
                continue
            if re.search(r"matplotlib\.use\(|import matplotlib\.pyplot|from matplotlib import pyplot|\bplt\.", code):
                found.append(f"{path.relative_to(root)}:{i}: {line.strip()}")
    assert not found, "\n".join(found)


def test_messages_show_numbers_as_plain_floats(tmp_path):
    """numpy 2's repr of a scalar is ``np.float64(0.0)``: messages print numbers as floats."""
    from quatcurve.io import Trajectory

    with pytest.raises(ValueError) as e:
        Trajectory(np.array([0.0, 0.0]), Rotation.identity(2))
    assert str(e.value) == "times[1] = 0.0 is not after times[0] = 0.0"
    m = qc.RigidMotion.bspline(np.zeros((4, 3)), Rotation.from_rotvec([[0, 0, 0.8]] * 4))
    with pytest.raises(ValueError) as e:
        qc.sweep(m, [[0, 0], [1.7e308, 0], [1.7e308, 1.7e308]], samples=np.int64(3))
    assert "(t = 0.0)" in str(e.value) and "np." not in str(e.value)
    far = qc.RigidMotion.bspline(P[:4], Q[:4], t0=0, dt=1e39)
    with pytest.raises(ValueError) as e:
        ex.write_gltf_animation(tmp_path / "a.glb", far, times=np.array([0.0, 1e39]))
    assert str(e.value).startswith("times[1] = 1e+39 is beyond float32 range")


def test_write_motion_csv_refuses_repeated_times_the_reader_would_refuse(tmp_path):
    path = tmp_path / "m.csv"
    with pytest.raises(ValueError, match=r"^times must be strictly increasing: times\[2\] <= times\[1\]"):
        ex.write_motion_csv(path, MOTION, [0.0, 1.0, 1.0, 2.0])
    assert not path.exists()
    ex.write_motion_csv(path, MOTION, [0.0, 1.0, 2.0])
    assert ex.read_motion_csv(path)[0].tolist() == [0.0, 1.0, 2.0]


@pytest.mark.parametrize("samples, error, match", [
    (1, ValueError, r"^samples = 1 is out of range \[2, 1000000\]"),
    (10**7, ValueError, r"^samples = 10000000 is out of range"),
    (2.5, TypeError, r"^samples must be an int"),
])
def test_plot_trajectory_checks_samples_as_plot_curve_does(tmp_path, samples, error, match):
    """Out of range is an error, not silently clamped (nor a float silently truncated)."""
    from quatcurve.plot import plot_trajectory

    data = qc.io.Trajectory(T, Rotation.from_quat(Q))
    with pytest.raises(error, match=match):
        plot_trajectory(qc.BSpline.interpolate(T, Q), data, str(tmp_path / "p.png"), samples=samples)
    assert not (tmp_path / "p.png").exists()


def test_plot_inputs_are_checked_naming_the_argument(tmp_path):
    from quatcurve.plot import plot_curve, plot_trajectory, sphere_points

    with pytest.raises(ValueError, match=r"^quats\[1\] is a zero quaternion"):
        sphere_points([[0, 0, 0, 1], [0, 0, 0, 0]])
    with pytest.raises(ValueError, match=r"^quats\[1\] is not finite"):
        sphere_points([[0, 0, 0, 1], [0, 0, np.nan, 1]])
    c = qc.BSpline.interpolate(T, Q)
    with pytest.raises(ValueError, match=r"^controls\[2\] is a zero quaternion"):
        plot_curve(c, str(tmp_path / "c.png"), controls=_with(Q, 2, 0.0))
    data = qc.io.Trajectory(T, Rotation.from_quat(Q))
    with pytest.raises(ValueError, match=r"^residuals\[3\] is not finite"):
        plot_trajectory(c, data, str(tmp_path / "t.png"), residuals=_with(np.zeros((5, 3)), (3, 1), np.nan))
    with pytest.raises(ValueError, match=r"^residuals must have one row per data time \(5\), got 4"):
        plot_trajectory(c, data, str(tmp_path / "t.png"), residuals=np.zeros((4, 3)))
    assert not list(tmp_path.iterdir())


def test_mesh_writers_check_what_their_format_stores(tmp_path):
    v, f = ex.box_mesh()
    far = _with(v, (3, 1), 1e39)  # finite in float64, infinite in glTF's float32
    for name in ("m.glb", "m.gltf"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no overflow RuntimeWarning either
            with pytest.raises(ValueError, match=r"^vertices\[3\] is beyond float32 range"):
                ex.write_glb(tmp_path / name, far, f)
    with pytest.raises(ValueError, match=r"^mesh\[0\]\[3\] is beyond float32 range"):
        ex.write_gltf_animation(tmp_path / "a.glb", MOTION, mesh=(far, f))
    assert not list(tmp_path.iterdir())
    ex.write_ply(tmp_path / "m.ply", far, f)  # PLY and OBJ store float64: fine
    assert ex.read_mesh(tmp_path / "m.ply")[0][3, 1] == 1e39
    with pytest.raises(TypeError, match=r"^binary must be True or False, got str 'no'"):
        ex.write_ply(tmp_path / "b.ply", v, f, binary="no")  # was: a binary file

"""Rigid motions, R³ position curves, sweeps, exports and the motion figures."""

from collections import Counter

import numpy as np
import pytest
from scipy.interpolate import BSpline as SciBSpline
from scipy.interpolate import CubicHermiteSpline, make_interp_spline
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import export as ex
from quatcurve.report import motion as rm

RNG = np.random.default_rng(6)


def _keyframes(n=7):
    t = np.cumsum(np.r_[0.0, RNG.uniform(0.3, 1.2, n - 1)])
    p = RNG.normal(size=(n, 3)) * 2.0
    r = Rotation.from_rotvec(RNG.normal(size=(n, 3)))
    return t, p, r


# ---------------------------------------------------------------------------------------------
# position curves against scipy
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("order", [2, 3, 4, 5, 6])
def test_bspline_on_knots_matches_scipy(order):
    n = 9
    knots = np.sort(np.r_[np.zeros(order - 1), RNG.uniform(0, 5, n + 2 - order), np.full(order - 1, 5.0)])
    knots[1:] = np.maximum.accumulate(knots[1:])
    pts = RNG.normal(size=(n, 3))
    ours = qc.PositionCurve.bspline(pts, order=order, knots=knots)
    ref = SciBSpline(knots, pts, order - 1)
    a, b = ours.domain
    t = np.linspace(a, b, 201)
    for d in range(min(3, order - 1) + 1):
        np.testing.assert_allclose(ours(t, d), ref(t, d), atol=1e-9 * (1 + np.abs(ref(t, d)).max()))


def test_cubic_hermite_matches_scipy():
    t, p, _ = _keyframes(6)
    v = RNG.normal(size=p.shape)
    ours = qc.PositionCurve.cubic_hermite(t, p, v)
    ref = CubicHermiteSpline(t, p, v)
    est = qc.PositionCurve.cubic_hermite(t, t[:, None] ** 2 * [1.0, -2.0, 0.5])  # estimates exact for quadratics
    np.testing.assert_allclose(est(t[1:-1], 1), 2 * t[1:-1, None] * [1.0, -2.0, 0.5], atol=1e-10)
    tt = np.linspace(t[0], t[-1], 333)
    for d in range(4):
        np.testing.assert_allclose(ours(tt, d), ref(tt, d), atol=1e-9 * (1 + np.abs(ref(tt, d)).max()))
    one = qc.PositionCurve.hermite(p[0], p[1], v[0], v[1], times=(t[0], t[1]))
    np.testing.assert_allclose(one(t[1], 1), v[1], atol=1e-12)


@pytest.mark.parametrize("order", [2, 3, 4, 6])
def test_not_a_knot_interpolation_matches_make_interp_spline(order):
    t, p, _ = _keyframes(9)
    ours = qc.PositionCurve.interpolate(t, p, order=order)
    ref = make_interp_spline(t, p, k=order - 1)
    tt = np.linspace(t[0], t[-1], 301)
    np.testing.assert_allclose(ours(tt), ref(tt), atol=1e-10)
    np.testing.assert_allclose(ours(tt, 1), ref(tt, 1), atol=1e-8)


def test_natural_and_clamped_cubic_match_scipy():
    t, p, _ = _keyframes(8)
    tt = np.linspace(t[0], t[-1], 301)
    nat = qc.PositionCurve.interpolate(t, p, ends="natural")
    ref = make_interp_spline(t, p, k=3, bc_type="natural")
    for d in range(3):
        np.testing.assert_allclose(nat(tt, d), ref(tt, d), atol=1e-9 * (1 + np.abs(ref(tt, d)).max()))
    va, vb = RNG.normal(size=3), RNG.normal(size=3)
    cl = qc.PositionCurve.interpolate(t, p, ends="clamped", velocities=(va, vb))
    ref = make_interp_spline(t, p, k=3, bc_type=([(1, va)], [(1, vb)]))
    np.testing.assert_allclose(cl(tt), ref(tt), atol=1e-10)


def test_uniform_position_bspline_reflected_phantoms():
    """Uniform cubic default = scipy BSpline on knots i-2 (i = 0..n+4) with p_-1 = 2p_0 - p_1."""
    pts = RNG.normal(size=(6, 3))
    ours = qc.PositionCurve.bspline(pts)
    ext = np.vstack([2 * pts[0] - pts[1], pts, 2 * pts[-1] - pts[-2]])
    ref = SciBSpline(np.arange(len(ext) + 4) - 3.0, ext, 3)
    tt = np.linspace(0, 5, 101)
    np.testing.assert_allclose(ours(tt), ref(tt), atol=1e-12)
    np.testing.assert_allclose(ours(np.array([0.0, 5.0])), pts[[0, -1]], atol=1e-12)


def test_position_errors_name_the_argument():
    with pytest.raises(ValueError, match=r"^points\[2\]"):
        qc.PositionCurve.bspline([[0, 0, 0], [1, 1, 1], [np.nan, 0, 0], [1, 2, 3]])
    with pytest.raises(ValueError, match="times"):
        qc.PositionCurve.cubic_hermite([0, 1, 1], np.zeros((3, 3)), np.zeros((3, 3)))
    with pytest.raises(TypeError, match="order must be an int"):
        qc.PositionCurve.bspline(np.zeros((4, 3)), order=3.5)
    c = qc.PositionCurve.bezier([[0, 0, 0], [1, 0, 0]], times=(0, 1))
    with pytest.raises(ValueError, match="outside the domain"):
        c(2.0)


# ---------------------------------------------------------------------------------------------
# rigid motions
# ---------------------------------------------------------------------------------------------
def test_interpolated_motion_hits_keyframes_and_transforms_points():
    t, p, r = _keyframes(6)
    m = qc.RigidMotion.interpolate(t, p, r)
    pos, rot = m.pose(t)
    np.testing.assert_allclose(pos, p, atol=1e-10)
    assert ((rot.inv() * r).magnitude() < 1e-10).all()
    x = RNG.normal(size=(4, 3))
    tc = 0.5 * (t[1] + t[2])
    w = m.transform_points(tc, x)
    pc, rc = m.pose(tc)
    np.testing.assert_allclose(w, pc + rc.apply(x), atol=1e-12)
    assert m.transform_points(t[:3], x).shape == (3, 4, 3)
    # world velocity of a body point by central differences
    h = 1e-6
    fd = (m.transform_points(tc + h, x) - m.transform_points(tc - h, x)) / (2 * h)
    v, om = m.velocity(tc), m.angular_velocity(tc, frame="world")
    np.testing.assert_allclose(v + np.cross(om, rc.apply(x)), fd, atol=1e-6)
    fp, fr = m.transform_frame(tc, x[0], Rotation.from_rotvec([0.1, 0.2, 0.3]))
    np.testing.assert_allclose(fp, w[0], atol=1e-12)
    assert (rc * Rotation.from_rotvec([0.1, 0.2, 0.3])).approx_equal(fr, atol=1e-12)


def test_interpolated_motion_is_the_two_interpolating_bsplines():
    t, p, r = _keyframes(6)
    m = qc.RigidMotion.interpolate(t, p, r)
    c = qc.BSpline.interpolate(t, r, order=4)
    pc = qc.PositionCurve.interpolate(t, p, ends="natural")
    tt = np.linspace(t[0], t[-1], 80)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", m.as_quat(tt), c.as_quat(tt))), 1.0, atol=1e-12)
    np.testing.assert_allclose(m.position(tt), pc(tt), atol=1e-12)
    np.testing.assert_allclose(m.position(tt), make_interp_spline(t, p, 3, bc_type="natural")(tt), atol=1e-10)
    # clamped ends
    v = np.array([[1.0, 0, 0], [0, 1.0, 0]])
    w = np.array([[0, 0, 2.0], [0.5, 0, 0]])
    mc = qc.RigidMotion.interpolate(t, p, r, velocities=v, angular_velocities=w, order=5)
    np.testing.assert_allclose(mc.velocity(t[[0, -1]]), v, atol=1e-9)
    np.testing.assert_allclose(mc.angular_velocity(t[[0, -1]]), w, atol=1e-8)
    # the C1 Hermite alternative also passes through the keyframes
    h = qc.RigidMotion.hermite_spline(t, p, r)
    np.testing.assert_allclose(h.position(t), p, atol=1e-12)
    assert ((h.pose(t)[1].inv() * r).magnitude() < 1e-10).all()


def test_bspline_motion_halves_match_their_curves():
    t, p, r = _keyframes(6)
    m = qc.RigidMotion.bspline(p, r, order=4)
    c = qc.BSpline(r, order=4)
    tt = np.linspace(*m.domain, 50)
    np.testing.assert_allclose(m.position(tt), qc.PositionCurve.bspline(p)(tt), atol=1e-13)
    q1, q2 = m.as_quat(tt), c.as_quat(tt)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", q1, q2)), 1.0, atol=1e-12)
    np.testing.assert_allclose(m.angular_velocity(tt), c.angular_velocity(tt), atol=1e-10)


def test_boomerang_end_velocities_and_many_turns():
    m = rm.boomerang_motion()
    a, b = m.domain
    k = m.kinematics([a, b], order=1)
    np.testing.assert_allclose(k.velocity, [[5.0, 5.0, 1.2], [-5.0, 5.0, -1.2]], atol=1e-10)
    np.testing.assert_allclose(k.omega, [[0, 0, 30.0], [0, 0, 30.0]], atol=1e-9)
    np.testing.assert_allclose(k.position, [[0, 0, 0], [0.3, -0.3, 0]], atol=1e-12)
    tt = np.linspace(a, b, 4001)
    speed = np.linalg.norm(m.angular_velocity(tt), axis=1)
    turns = np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(tt)) / (2 * np.pi)
    assert turns > 9  # "many revolutions"
    # the end orientation is the requested one (as a rotation)
    want = Rotation.from_euler("xy", [-20, 15], degrees=True)
    assert (m.pose(b)[1].inv() * want).magnitude() < 1e-10


def test_motion_and_position_pickle():
    import pickle

    t, p, r = _keyframes(5)
    for obj in (qc.RigidMotion.interpolate(t, p, r), rm.boomerang_motion(), qc.PositionCurve.interpolate(t, p)):
        back = pickle.loads(pickle.dumps(obj))
        tt = np.linspace(*obj.domain, 7)
        if isinstance(obj, qc.RigidMotion):
            np.testing.assert_array_equal(back.as_quat(tt), obj.as_quat(tt))
            np.testing.assert_array_equal(back.position(tt), obj.position(tt))
        else:
            np.testing.assert_array_equal(back(tt), obj(tt))


def test_motion_errors():
    t, p, r = _keyframes(4)
    with pytest.raises(ValueError, match="rotations"):
        qc.RigidMotion.interpolate(t, p, r.as_quat()[:3])
    with pytest.raises(ValueError, match="times"):
        qc.RigidMotion.interpolate(t[::-1], p, r)
    m = qc.RigidMotion.interpolate(t, p, r)
    with pytest.raises(ValueError, match="outside the domain"):
        m.pose(t[-1] + 1)


# ---------------------------------------------------------------------------------------------
# sweep topology
# ---------------------------------------------------------------------------------------------
def _edges(faces):
    directed = Counter()
    for f in faces:
        for k in range(3):
            directed[(int(f[k]), int(f[(k + 1) % 3]))] += 1
    undirected = Counter()
    for a, b in directed:
        undirected[(min(a, b), max(a, b))] += 1
    return directed, undirected


@pytest.mark.parametrize("caps", [False, True])
def test_sweep_topology(caps):
    m, _, _ = rm.six_pose_motion()
    prof = rm.cross_section(16)
    v, f = qc.sweep(m, prof, 25, caps=caps)
    assert v.shape == (25 * 16, 3) and f.dtype.kind == "i"
    directed, undirected = _edges(f)
    assert max(directed.values()) == 1, "an edge is used twice in the same direction"
    assert max(undirected.values()) == 2
    boundary = sum(1 for c in undirected.values() if c == 1)
    chi = len(v) - len(undirected) + len(f)
    if caps:
        assert boundary == 0 and chi == 2  # closed, consistently oriented sphere-like surface
    else:
        assert boundary == 2 * 16 and chi == 0  # tube: two end loops
    if caps:
        # outward orientation: positive enclosed volume (divergence theorem)
        vol = np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6
        assert vol > 0


def test_sweep_layout_matches_transformed_profile():
    m, _, _ = rm.six_pose_motion()
    prof = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    t = np.linspace(*m.domain, 5)
    v, f = qc.sweep(m, prof, t)
    body = np.c_[prof, np.zeros(3)]
    np.testing.assert_allclose(v.reshape(5, 3, 3), m.transform_points(t, body), atol=1e-12)
    with pytest.raises(ValueError, match="profile"):
        qc.sweep(m, prof[:2], 5)


# ---------------------------------------------------------------------------------------------
# export
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".obj", ".ply", ".glb", ".gltf"])
def test_mesh_round_trip(tmp_path, suffix):
    m, _, _ = rm.six_pose_motion()
    v, f = qc.sweep(m, rm.cross_section(12), 10, caps=True)
    path = ex.write_mesh(tmp_path / f"mesh{suffix}", v, f)
    v2, f2 = ex.read_mesh(path)
    tol = 1e-6 if suffix in (".glb", ".gltf") else 0.0  # glTF stores float32
    np.testing.assert_allclose(v2, v, atol=tol * (1 + np.abs(v).max()))
    np.testing.assert_array_equal(f2, f)


def test_ascii_ply_round_trip(tmp_path):
    v, f = ex.box_mesh()
    v2, f2 = ex.read_mesh(ex.write_ply(tmp_path / "b.ply", v, f, binary=False))
    np.testing.assert_array_equal(v2, v)
    np.testing.assert_array_equal(f2, f)


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_gltf_animation_round_trip_preserves_poses(tmp_path, suffix):
    t, p, r = _keyframes(6)
    m = qc.RigidMotion.interpolate(t, p, r)
    path = tmp_path / f"anim{suffix}"
    written = ex.write_gltf_animation(path, m, fps=24)
    back = ex.read_gltf_animation(path)
    assert back.name == "body" and len(back.times) == len(written.times) >= 24 * (t[-1] - t[0])
    pos, rot = m.pose(np.clip(back.times, *m.domain))
    np.testing.assert_allclose(back.positions, written.positions, atol=1e-6)
    assert (Rotation.from_quat(back.quats).inv() * Rotation.from_quat(written.quats)).magnitude().max() < 1e-6
    # and the poses are the motion's (times are float32 in glTF: compare at the stored times)
    np.testing.assert_allclose(back.positions, pos, atol=1e-5)
    # the file is valid glTF with a mesh on the animated node
    import pygltflib

    g = pygltflib.GLTF2().load(str(path))
    assert g.nodes[0].mesh == 0 and g.animations[0].channels[0].target.path == "translation"
    assert [s.interpolation for s in g.animations[0].samplers] == ["LINEAR", "LINEAR"]  # strings, per spec
    import warnings

    from pygltflib import validator

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "provisional function"
        validator.validate(g)


def test_gltf_animation_samples_fast_spins_densely(tmp_path):
    m = rm.boomerang_motion()
    k = ex.write_gltf_animation(tmp_path / "b.glb", m, fps=10)
    r = Rotation.from_quat(k.quats)
    assert np.degrees((r[:-1].inv() * r[1:]).magnitude().max()) <= 20 + 1e-9
    # consecutive quaternions in one hemisphere (viewers slerp between them)
    assert (np.einsum("ij,ij->i", k.quats[1:], k.quats[:-1]) > 0).all()


def test_motion_csv_round_trip(tmp_path):
    t, p, r = _keyframes(5)
    ex.write_poses_csv(tmp_path / "k.csv", t, p, r)
    t2, p2, q2 = ex.read_motion_csv(tmp_path / "k.csv")
    np.testing.assert_array_equal(t2, t)
    np.testing.assert_array_equal(p2, p)
    assert (Rotation.from_quat(q2).inv() * r).magnitude().max() < 1e-15
    m = qc.RigidMotion.interpolate(t, p, r)
    ex.write_motion_csv(tmp_path / "s.csv", m, np.linspace(t[0], t[-1], 11))
    data = np.loadtxt(tmp_path / "s.csv", delimiter=",", skiprows=1)
    assert data.shape == (11, 14)
    np.testing.assert_allclose(data[:, 1:4], m.position(data[:, 0]), atol=1e-12)
    np.testing.assert_allclose(data[:, 11:14], m.angular_velocity(data[:, 0]), atol=1e-12)


# ---------------------------------------------------------------------------------------------
# command line and figures
# ---------------------------------------------------------------------------------------------
def test_cli_animate(tmp_path, capsys):
    from quatcurve.cli import main

    t, p, r = _keyframes(5)
    ex.write_poses_csv(tmp_path / "k.csv", t, p, r)
    assert main(["animate", str(tmp_path / "k.csv"), "--out", str(tmp_path / "m.glb"), "--csv",
                 str(tmp_path / "m.csv")]) == 0
    back = ex.read_gltf_animation(tmp_path / "m.glb")
    np.testing.assert_allclose(back.positions[[0, -1]], p[[0, -1]], atol=1e-5)
    assert main(["animate", str(tmp_path / "m.glb"), "--out", str(tmp_path / "m.gif"), "--frames", "6"]) == 0
    from PIL import Image

    assert Image.open(tmp_path / "m.gif").n_frames == 6
    assert main(["animate", str(tmp_path / "k.csv"), "--out", str(tmp_path / "m.fbx")]) == 2
    (tmp_path / "bad.csv").write_text("t,qx,qy,qz,qw\n0,0,0,0,1\n1,0,0,0,1\n")
    assert main(["animate", str(tmp_path / "bad.csv"), "--out", str(tmp_path / "x.glb")]) == 2
    assert "x,y,z" in capsys.readouterr().err


def test_motion_figures_exist(tmp_path):
    paths = rm.write_all(tmp_path)
    names = {p.name for p in paths}
    assert {"fig7_boomerang.png", "fig7_boomerang.gif", "fig8_bspline_motion.png", "fig9_sweep.png",
            "fig10_interpolation.png"} <= names
    for p in paths:
        assert p.exists() and p.stat().st_size > 1000
    from PIL import Image

    assert Image.open(tmp_path / "fig7_boomerang.gif").n_frames > 10


def test_motion_sections_are_registered_in_the_paper():
    from quatcurve.report import registered

    titles = [e.title for e in registered()]
    for fig in ("Figure 7", "Figure 8", "Figure 9", "Figure 10"):
        assert any(t.startswith(fig) for t in titles), fig


def test_motion_kinematics_has_the_curve_fields_plus_the_position_half():
    t, p, r = _keyframes(6)
    m = qc.RigidMotion.bspline(p, r, order=4)
    c, pc = qc.BSpline(r, order=4), qc.PositionCurve.bspline(p, order=4)
    tt = np.linspace(*m.domain, 13)
    for frame in ("body", "world"):
        k, kc = m.kinematics(tt, 3, frame), c.kinematics(tt, 3, frame)
        assert type(k).__name__ == "MotionKinematics" and k._fields[:4] == kc._fields
        for name in kc._fields:
            np.testing.assert_allclose(getattr(k, name), getattr(kc, name), atol=1e-12)
        for name, order in (("position", 0), ("velocity", 1), ("acceleration", 2), ("linear_jerk", 3)):
            np.testing.assert_allclose(getattr(k, name), pc(tt, order), atol=1e-10)
    k1 = m.kinematics(tt[0], 1, scalar_first=True)
    assert k1.q.shape == (4,) and k1.alpha is None and k1.acceleration is None and k1.linear_jerk is None
    np.testing.assert_allclose(k1.q, c.as_quat(tt[0], scalar_first=True), atol=1e-12)


def test_interpolate_solver_settings_and_report():
    """RigidMotion.interpolate takes BSpline.interpolate's max_iterations, tolerance, return_info."""
    t = np.array([0.0, 0.4, 1.9, 2.0, 3.5])
    p = np.c_[t, np.sin(t), t ** 2]
    r = Rotation.from_rotvec(np.c_[0.9 * t, np.cos(t), 0.3 * t])
    m, (iters, err) = qc.RigidMotion.interpolate(t, p, r, return_info=True)
    _, (iq, eq) = qc.BSpline.interpolate(t, r, return_info=True)
    assert (iters, err) == (iq, eq) and err <= 1e-12
    assert np.abs((m.pose(t)[1] * r.inv()).magnitude()).max() <= 1e-12
    with pytest.raises(ValueError, match="max_iterations = 1"):
        qc.RigidMotion.interpolate(t, p, r, max_iterations=1, tolerance=1e-15)
    with pytest.raises(ValueError, match="tolerance"):
        qc.RigidMotion.interpolate(t, p, r, tolerance=-1.0)
    import pickle

    m2 = pickle.loads(pickle.dumps(m))
    np.testing.assert_array_equal(m2.acceleration(t), m.acceleration(t))
    assert qc.MotionFitReport is qc.motion.MotionFitReport

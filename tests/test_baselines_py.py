"""quatcurve.baselines from Python: same API as our curves, checked against scipy's Slerp and
finite differences."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R
from scipy.spatial.transform import RotationSpline, Slerp

import quatcurve as qc
from quatcurve import baselines as qb


def walk(seed, n, step):
    rng = np.random.default_rng(seed)
    q = [R.random(random_state=rng)]
    for _ in range(n - 1):
        a = rng.normal(size=3)
        q.append(q[-1] * R.from_rotvec(step * a / np.linalg.norm(a)))
    return R.concatenate(q)


def naive_de_casteljau(ctrl, u):
    """de Casteljau with scipy's Slerp (an independent slerp)."""
    pts = list(ctrl)
    while len(pts) > 1:
        pts = [Slerp([0, 1], R.concatenate([a, b]))(u) for a, b in zip(pts[:-1], pts[1:])]
    return pts[0]


def fd_body_rate(c, t, h=1e-5):
    q0, q1 = c(t - h), c(t + h)
    return (q0.inv() * q1).as_rotvec() / (2 * h)


def test_slerp_bezier_matches_scipy_slerp_de_casteljau():
    ctrl = walk(1, 4, 1.2)
    c = qb.SlerpBezier(ctrl, times=(0.0, 2.0))
    for t in (0.1, 0.9, 1.7):
        ref = naive_de_casteljau(ctrl, t / 2.0)
        assert (c(t) * ref.inv()).magnitude() < 1e-12
        np.testing.assert_allclose(c(t, 1), fd_body_rate(c, t), atol=1e-7)


@pytest.mark.parametrize("make", [
    lambda t, k: qb.ShoemakeSpline(t, k),
    lambda t, k: qb.ShoemakeSpline(t, k, shortening=1.0),
    lambda t, k: qb.Squad(t, k),
    lambda t, k: qb.SchlagBSpline(k, interpolate=True),
])
def test_splines_hit_keyframes_and_rates_are_consistent(make):
    keys = walk(2, 6, 0.8)
    times = np.arange(6.0)
    c = make(times, keys)
    assert c.domain == (0.0, 5.0)
    assert np.all((c(times) * keys.inv()).magnitude() < 1e-9)
    t = np.array([0.3, 1.5, 3.7])
    k = c.kinematics(t, order=3)
    assert k.q.shape == (3, 4) and k.omega.shape == (3, 3) and k.jerk.shape == (3, 3)
    for i, ti in enumerate(t):
        np.testing.assert_allclose(k.omega[i], fd_body_rate(c, ti), atol=1e-7)
        h = 1e-5
        fd = (c(ti + h, 1) - c(ti - h, 1)) / (2 * h)
        np.testing.assert_allclose(k.alpha[i], fd, atol=1e-6 * (1 + np.linalg.norm(fd)))
    # world frame: R(q)Ω
    np.testing.assert_allclose(c.angular_velocity(t, frame="world"), c(t).apply(k.omega), atol=1e-12)
    d = pickle.loads(pickle.dumps(c))
    np.testing.assert_array_equal(d.as_quat(t), c.as_quat(t))


def test_baselines_on_one_geodesic_are_constant_rate():
    keys = R.from_rotvec([[0, 0, 0.4 * i] for i in range(5)])
    times = np.arange(5.0)
    t = np.linspace(0.1, 3.9, 7)
    for c in (qb.ShoemakeSpline(times, keys), qb.Squad(times, keys), qb.SchlagBSpline(keys)):
        np.testing.assert_allclose(c(t, 1), np.tile([0, 0, 0.4], (7, 1)), atol=1e-12)
        np.testing.assert_allclose(c(t, 2), 0.0, atol=1e-11)


def test_bad_input_raises_value_error_naming_argument():
    keys = walk(3, 4, 0.5)
    with pytest.raises(ValueError, match=r"times\[2\]"):
        qb.Squad([0, 1, 1, 2], keys)
    with pytest.raises(ValueError, match="shortening"):
        qb.ShoemakeSpline([0, 1, 2, 3], keys, shortening=0.0)
    bad = keys.as_quat()
    bad[1] = 0
    with pytest.raises(ValueError, match=r"rotations\[1\]"):
        qb.ShoemakeSpline([0, 1, 2, 3], bad)
    with pytest.raises(ValueError, match="dt"):
        qb.SchlagBSpline(keys, dt=0.0)
    with pytest.raises(ValueError, match="outside the domain"):
        qb.Squad([0, 1, 2, 3], keys)(3.5)
    with pytest.raises(ValueError, match="rotations has 4 elements"):
        qb.Squad([0, 1, 2], keys)


def test_scipy_rotation_spline_rates_are_body_frame():
    # the report relies on it when it computes scipy's torque
    keys = walk(4, 5, 1.0)
    s = RotationSpline(np.arange(5.0), keys)
    for t in (0.4, 2.2):
        h = 1e-6
        body = (s(t).inv() * s(t + h)).as_rotvec() / h
        np.testing.assert_allclose(s(t, 1), body, atol=1e-4)

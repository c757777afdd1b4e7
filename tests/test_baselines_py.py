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


# -- Schlag's B-spline at keyframe times ----------------------------------------------------------


def test_schlag_interpolates_keyframes_at_non_uniform_times():
    keys = walk(21, 7, 0.9)
    times = np.array([0.0, 0.3, 1.5, 1.7, 3.0, 3.2, 5.0])
    c = qb.SchlagBSpline(keys, times=times, interpolate=True)
    assert c.domain == (0.0, 5.0)
    err = (c(times).inv() * keys).magnitude()
    assert err.max() <= 1e-9
    # not merely the uniform spline re-timed: a uniform one misses the keyframes at these times
    u = qb.SchlagBSpline(keys, t0=0.0, dt=5.0 / 6, interpolate=True)
    assert (u(times).inv() * keys).magnitude().max() > 0.05
    # C¹ with exact rates, as the uniform spline
    for t in times[1:-1]:
        np.testing.assert_allclose(c(t - 1e-9, 1), c(t + 1e-9, 1), atol=1e-6)
    for t in (0.2, 1.6, 4.1):
        np.testing.assert_allclose(c(t, 1), fd_body_rate(c, t), atol=1e-6)
    from quatcurve import dynamics

    np.testing.assert_array_equal(dynamics.breakpoints(c), times)
    # pickling replays the times
    back = pickle.loads(pickle.dumps(c))
    np.testing.assert_array_equal(back.as_quat([0.1, 2.5]), c.as_quat([0.1, 2.5]))


def test_schlag_with_uniform_times_is_todays_curve_exactly():
    keys = walk(22, 6, 0.7)
    times = 1.0 + 0.5 * np.arange(6)
    for interpolate in (True, False):
        a = qb.SchlagBSpline(keys, times=times, interpolate=interpolate)
        b = qb.SchlagBSpline(keys, t0=1.0, dt=0.5, interpolate=interpolate)
        t = np.linspace(1.0, 3.5, 41)
        assert a.domain == b.domain
        np.testing.assert_array_equal(a.as_quat(t), b.as_quat(t))
        np.testing.assert_array_equal(a(t, 2), b(t, 2))
    # controls (not interpolating) at non-uniform times still start and end at the end rotations
    c = qb.SchlagBSpline(keys, times=[0.0, 0.2, 0.9, 1.0, 2.5, 3.0])
    assert (c([0.0, 3.0]).inv() * keys[[0, -1]]).magnitude().max() < 1e-12


def test_schlag_times_errors_name_the_index():
    keys = walk(23, 4, 0.5)
    with pytest.raises(ValueError, match=r"^times must be strictly increasing.*times\[2\]"):
        qb.SchlagBSpline(keys, times=[0.0, 1.0, 1.0, 2.0], interpolate=True)
    with pytest.raises(ValueError, match=r"times\[3\]"):
        qb.SchlagBSpline(keys, times=[0.0, 1.0, 2.0, 1.5], interpolate=True)
    with pytest.raises(ValueError, match=r"times\[1\] is not finite"):
        qb.SchlagBSpline(keys, times=[0.0, np.nan, 2.0, 3.0])
    with pytest.raises(ValueError, match="times has 3 elements"):
        qb.SchlagBSpline(keys, times=[0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match=r"times\[3\].*beyond float range"):
        qb.SchlagBSpline(keys, times=[0.0, 1.0, 2.0, 1.7e308])
    with pytest.raises(ValueError, match="either times or t0/dt"):
        qb.SchlagBSpline(keys, times=[0.0, 1.0, 2.0, 3.0], dt=0.5)
    with pytest.raises(ValueError, match=r"times must be 1-D"):
        qb.SchlagBSpline(keys, times=[[0.0, 1.0, 2.0, 3.0]])


def test_schlag_times_without_a_solution_raise_the_named_error():
    # 2.9 rad between keyframes 0.3 s apart, then 0.74 rad over 1.2 s: with control steps the
    # short way round no control polygon hits them (scipy's least_squares stalls at 0.8 rad too)
    keys = R.from_rotvec(np.cumsum(np.random.default_rng(2).normal(size=(7, 3)) * 0.9, axis=0))
    with pytest.raises(qc.ConvergenceError, match=r"did not converge.*max_iter = 500, tol = 1e-12"):
        qb.SchlagBSpline(keys, times=[0.0, 0.3, 1.5, 1.7, 3.0, 3.2, 5.0], interpolate=True)

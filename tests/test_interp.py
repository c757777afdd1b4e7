"""Keyframe curves from Python: BSpline.interpolate, HermiteSpline, BSpline.fit, Curve.jacobian."""

import pickle

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation as R

import quatcurve as qc


def walk(n, step, seed=0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(np.r_[0.0, 0.5 + 0.4 * rng.random(n - 1)])
    steps = R.from_rotvec(rng.normal(size=(n, 3)) * step / np.sqrt(3))
    q = [R.identity()]
    for s in steps[1:]:
        q.append(q[-1] * s)
    return t, R.concatenate(q)


def angle(a, b):
    return (a.inv() * b).magnitude()


@pytest.mark.parametrize("order", [3, 4, 5, 6])
def test_interpolate_hits_keyframes_with_natural_ends(order):
    t, keys = walk(12, 1.0)
    c = qc.BSpline.interpolate(t, keys, order=order)
    assert isinstance(c, qc.BSpline)
    assert angle(c(t), keys).max() <= 1e-12
    assert np.abs(c.angular_acceleration(t[[0, -1]])).max() <= 1e-9


def test_clamped_and_periodic_ends():
    t, keys = walk(9, 0.8, seed=1)
    wa, wb = np.array([0.5, -1.0, 2.0]), np.array([0.0, 0.3, -0.2])
    c = qc.BSpline.interpolate(t, keys, start=wa, end=("clamped", wb))
    np.testing.assert_allclose(c.angular_velocity(t[0]), wa, atol=1e-9)
    np.testing.assert_allclose(c.angular_velocity(t[-1]), wb, atol=1e-9)
    tp = np.r_[t, t[-1] + 0.7]
    kp = R.concatenate([keys, keys[:1]])
    p = qc.BSpline.interpolate(tp, kp, start="periodic", end="periodic")
    k0, k1 = p.kinematics([tp[0], tp[-1]], 2)[:3], None
    q, w, a = k0
    assert angle(R.from_quat(q[:1]), R.from_quat(q[1:])).max() < 1e-12
    np.testing.assert_allclose(w[0], w[1], atol=1e-9)
    np.testing.assert_allclose(a[0], a[1], atol=1e-8)
    assert np.linalg.norm(a[0]) > 1e-3


@pytest.mark.parametrize("bc", ["natural", "clamped"])
def test_single_axis_matches_scipy_cubic_spline(bc):
    t = np.array([0.0, 0.4, 1.5, 2.0, 3.3, 4.0, 4.2])
    ang = np.array([0.0, 1.0, 3.9, 4.5, 2.0, 1.0, 3.5])  # steps up to 166 degrees
    axis = np.array([0.36, 0.48, 0.8])
    keys = R.from_rotvec(ang[:, None] * axis)
    if bc == "natural":
        c = qc.BSpline.interpolate(t, keys, start="natural", end="natural")
        ref = CubicSpline(t, ang, bc_type="natural")
    else:
        c = qc.BSpline.interpolate(t, keys, start=2.0 * axis, end=-1.0 * axis)
        ref = CubicSpline(t, ang, bc_type=((1, 2.0), (1, -1.0)))
    ts = np.linspace(0, 4.2, 301)
    assert angle(c(ts), R.from_rotvec(ref(ts)[:, None] * axis)).max() < 1e-10
    np.testing.assert_allclose(c(ts, 1), ref(ts, 1)[:, None] * axis, atol=1e-9)
    np.testing.assert_allclose(c(ts, 2), ref(ts, 2)[:, None] * axis, atol=1e-8)


def test_interpolate_large_steps_and_pickle():
    t, keys = walk(25, np.radians(170), seed=3)
    c, (iters, err) = qc.BSpline.interpolate(t, keys, return_info=True)
    assert err <= 1e-12 and iters >= 1
    assert angle(c(t), keys).max() <= 1e-12
    c2 = pickle.loads(pickle.dumps(c))
    ts = np.linspace(t[0], t[-1], 50)
    np.testing.assert_allclose(c2.as_quat(ts), c.as_quat(ts), atol=1e-12)


def _interpolate_in_child(args):
    t, q = args
    return angle(qc.BSpline.interpolate(t, q)(t), R.from_quat(q)).max()


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="needs fork")
def test_interpolate_two_threaded_in_forked_children():
    """A forked child has rayon's pool without its threads (rayon is not fork-safe): its two-thread
    passes must not wait for them (they did, forever, before the fork guard)."""
    import multiprocessing

    t, keys = walk(30_000, 0.5)  # large enough for two threads
    q = keys.as_quat()
    qc.BSpline.interpolate(t, q)  # the parent's rayon pool is running now
    with multiprocessing.get_context("fork").Pool(2) as pool:
        errors = pool.map_async(_interpolate_in_child, [(t, q)] * 2).get(timeout=120)
    assert max(errors) <= 1e-12


def test_interpolate_errors():
    t, keys = walk(6, 0.5)
    with pytest.raises(ValueError, match="times"):
        qc.BSpline.interpolate(t[:1], keys[:1])
    bad = t.copy()
    bad[3] = bad[2]
    with pytest.raises(ValueError, match=r"times\[3\]"):
        qc.BSpline.interpolate(bad, keys)
    q = keys.as_quat()
    q[2, 0] = np.nan
    with pytest.raises(ValueError, match=r"rotations\[2\]"):
        qc.BSpline.interpolate(t, q)
    with pytest.raises(ValueError, match="order"):
        qc.BSpline.interpolate(t, keys, order=7)
    with pytest.raises(ValueError, match="start"):
        qc.BSpline.interpolate(t, keys, start="free")
    with pytest.raises(ValueError, match="periodic"):
        qc.BSpline.interpolate(t, keys, start="periodic", end="periodic")
    t2, k2 = walk(20, np.radians(170), seed=4)
    with pytest.raises(ValueError, match="did not converge"):
        qc.BSpline.interpolate(t2, k2, max_iterations=1)


def test_hermite_spline():
    t, keys = walk(7, 0.9, seed=5)
    w = np.random.default_rng(2).normal(size=(7, 3))
    c = qc.HermiteSpline(t, keys, w)
    assert angle(c(t), keys).max() < 1e-12
    np.testing.assert_allclose(c.angular_velocity(t), w, atol=1e-9)
    d = qc.HermiteSpline(t, keys)
    chord = [(keys[i - 1].inv() * keys[i]).as_rotvec() / (t[i] - t[i - 1]) for i in range(1, 7)]
    hl, hr = t[2] - t[1], t[3] - t[2]
    np.testing.assert_allclose(d.angular_velocity(t[2]), (chord[1] * hr + chord[2] * hl) / (hl + hr), atol=1e-9)
    assert pickle.loads(pickle.dumps(d)).domain == d.domain
    with pytest.raises(ValueError, match="angular_velocities"):
        qc.HermiteSpline(t, keys, w[:3])


def test_fit_recovers_a_known_spline():
    rng = np.random.default_rng(7)
    ctrl = R.from_rotvec(np.cumsum(rng.normal(size=(12, 3)) * 0.3, axis=0))
    knots = np.r_[[0.0] * 4, np.linspace(0, 10, 10)[1:-1], [10.0] * 4]
    truth = qc.BSpline(ctrl, knots=knots)
    ts = np.linspace(0, 10, 2000)
    sigma = 0.01
    ys = truth(ts) * R.from_rotvec(rng.normal(size=(2000, 3)) * sigma)
    c, rep = qc.BSpline.fit(ts, ys, knots=knots)
    assert rep.converged
    assert abs(rep.rms_orientation / (sigma * np.sqrt(3)) - 1) < 0.1
    err = angle(c(ts), truth(ts))
    assert err.max() < sigma and np.sqrt(np.mean(err**2)) < 0.3 * sigma  # within the noise level
    gyro = truth(ts, 1) + rng.normal(size=(2000, 3)) * 0.05
    c2, rep2 = qc.BSpline.fit(ts, ys, num_control=12, angular_velocities=gyro, gyro_weight=0.2)
    assert rep2.rms_angular_velocity > 0 and angle(c2(ts), truth(ts)).max() < sigma
    with pytest.raises(ValueError, match="num_control"):
        qc.BSpline.fit(ts, ys, num_control=2)
    with pytest.raises(ValueError, match="exactly one"):
        qc.BSpline.fit(ts, ys)


@pytest.mark.parametrize("form", ["local", "global"])
def test_jacobian_matches_finite_differences(form):
    rng = np.random.default_rng(11)
    ctrl = R.from_rotvec(np.cumsum(rng.normal(size=(7, 3)) * 0.5, axis=0))
    knots = [0, 0, 0, 0, 0.8, 1.3, 2.0, 3, 3, 3, 3]
    c = qc.BSpline(ctrl, knots=knots, form=form)
    t, h = 1.6, 1e-6
    idx, blocks = c.jacobian(t, 2)
    assert blocks.shape == (len(idx), 3, 3, 3)
    q0 = c(t)
    for a, i in enumerate(idx):
        for col in range(3):
            e = np.zeros(3)
            e[col] = h
            out = []
            for s in (1, -1):
                cc = ctrl.as_quat().copy()
                cc[i] = (ctrl[i] * R.from_rotvec(s * e)).as_quat()
                if np.dot(cc[i], ctrl.as_quat()[i]) < 0:
                    cc[i] = -cc[i]
                p = qc.BSpline(cc, knots=knots, form=form, keep_signs=True)
                out.append(((q0.inv() * p(t)).as_rotvec(), p(t, 1), p(t, 2)))
            for d in range(3):
                fd = (out[0][d] - out[1][d]) / (2 * h)
                np.testing.assert_allclose(blocks[a, d][:, col], fd, atol=2e-5 * (1 + np.abs(fd).max()))
    with pytest.raises(ValueError, match="outside"):
        c.jacobian(5.0)

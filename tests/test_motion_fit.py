"""Poses (issue 18 item 2): RigidMotion from any two curves, interpolation with the end conditions
of BSpline.interpolate (periodic included), and RigidMotion.fit."""

import pickle

import numpy as np
import pytest
from scipy.interpolate import BSpline as SciBSpline
from scipy.interpolate import CubicSpline, make_interp_spline, make_lsq_spline
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import baselines

RNG = np.random.default_rng(18)


def _keyframes(n=7, closed=False, turn=0.8):
    t = np.cumsum(np.r_[0.0, RNG.uniform(0.4, 1.2, n - 1)])
    p = RNG.normal(size=(n, 3)) * 2.0
    r = RNG.normal(size=(n, 3)) * turn
    if closed:
        p[-1], r[-1] = p[0], r[0]
    return t, p, Rotation.from_rotvec(r)


def _angle(a, b):
    return (a * b.inv()).magnitude()


# ---------------------------------------------------------------------------------------------
# RigidMotion(position_curve, orientation_curve)
# ---------------------------------------------------------------------------------------------
def _orientation_curves(t, r):
    a, b = t[0], t[-1]
    knots = np.r_[[a] * 4, np.linspace(a, b, 5)[1:-1], [b] * 4]
    ts = np.linspace(a, b, 60)
    samples = qc.BSpline.interpolate(t, r)(ts)
    return {
        "Bezier": qc.Bezier(r[:4], times=(a, b)),
        "Hermite": qc.Hermite(r[0], r[1], [0, 0, 1], [1, 0, 0], times=(a, b)),
        "BSpline": qc.BSpline(r[:7], order=4, knots=knots),
        "PiecewiseSlerp": qc.PiecewiseSlerp(t, r),
        "HermiteSpline": qc.HermiteSpline(t, r),
        "interpolate": qc.BSpline.interpolate(t, r),
        "fit": qc.BSpline.fit(ts, samples, num_control=6)[0],
        "minimum_energy": qc.BSpline.minimum_energy(t, r),
        "squad": baselines.Squad(t, r),
    }


def test_motion_from_any_two_curves_evaluates_both_and_pickles():
    t, p, r = _keyframes(7)
    pos = qc.PositionCurve.interpolate(t, p, ends="natural")
    tt = np.linspace(t[0], t[-1], 41)
    for name, q in _orientation_curves(t, r).items():
        m = qc.RigidMotion(pos, q)
        assert m.domain == pos.domain, name
        k = m.kinematics(tt, 2)
        np.testing.assert_allclose(k.position, pos(tt), atol=1e-14, err_msg=name)
        np.testing.assert_allclose(k.velocity, pos(tt, 1), atol=1e-12, err_msg=name)
        np.testing.assert_allclose(k.q, q.as_quat(tt), atol=1e-14, err_msg=name)
        np.testing.assert_allclose(k.omega, q.angular_velocity(tt), atol=1e-12, err_msg=name)
        np.testing.assert_allclose(k.alpha, q.angular_acceleration(tt), atol=1e-10, err_msg=name)
        assert m.position_curve is pos and m.orientation_curve is q
        back = pickle.loads(pickle.dumps(m))  # (solved curves pickle as their controls: round-off)
        np.testing.assert_allclose(back.as_quat(tt), m.as_quat(tt), atol=1e-13)
        np.testing.assert_allclose(back.position(tt), m.position(tt), atol=1e-13)


def test_motion_from_curves_refuses_other_domains_and_types():
    t, p, r = _keyframes(5)
    pos = qc.PositionCurve.interpolate(t, p)
    with pytest.raises(ValueError, match=r"orientation_curve: its domain \(0\.0, 1\.0\) differs from position_curve's \(0\.0, "):
        qc.RigidMotion(pos, qc.Bezier(r[:3]))
    with pytest.raises(TypeError, match="position_curve must be a quatcurve.PositionCurve"):
        qc.RigidMotion(p, qc.PiecewiseSlerp(t, r))
    with pytest.raises(TypeError, match="orientation_curve must be a quatcurve curve"):
        qc.RigidMotion(pos, r)
    from scipy.spatial.transform import RotationSpline

    from quatcurve import dynamics

    with pytest.raises(TypeError, match="orientation_curve must be a quatcurve curve"):  # a Python callable
        qc.RigidMotion(pos, dynamics.from_callable(RotationSpline(t, r)))
    # the classmethods still build (and pickle) as before
    m = qc.RigidMotion.bspline(p, r)
    assert m.position_curve is None
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(m)).position([0.5, 1.5]), m.position([0.5, 1.5]))


# ---------------------------------------------------------------------------------------------
# RigidMotion.interpolate with end conditions
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("order", [3, 4, 5, 6])
@pytest.mark.parametrize("ends", ["natural", "clamped", "mixed"])
def test_interpolated_motion_passes_through_every_keyframe(order, ends):
    t, p, r = _keyframes(8)
    w0, w1, v0, v1 = RNG.normal(size=(4, 3))
    start, end = {"natural": ("natural", "natural"), "clamped": (("clamped", w0, v0), ("clamped", w1, v1)),
                  "mixed": (w0, ("clamped", None, v1))}[ends]
    m = qc.RigidMotion.interpolate(t, p, r, order=order, start=start, end=end)
    pos, rot = m.pose(t)
    np.testing.assert_allclose(pos, p, atol=1e-10)
    assert _angle(rot, r).max() < 1e-10
    ka, kb = m.kinematics(t[0], 2), m.kinematics(t[-1], 2)
    if ends == "clamped":
        np.testing.assert_allclose([ka.omega, kb.omega, ka.velocity, kb.velocity], [w0, w1, v0, v1], atol=1e-9)
    if ends == "mixed":
        np.testing.assert_allclose([ka.omega, kb.velocity], [w0, v1], atol=1e-9)
        np.testing.assert_allclose([ka.acceleration, kb.alpha], np.zeros((2, 3)), atol=1e-8)
    if ends == "natural":
        np.testing.assert_allclose([ka.alpha, kb.alpha, ka.acceleration, kb.acceleration], np.zeros((4, 3)), atol=1e-8)


def test_start_end_rates_agree_with_the_velocity_keywords():
    t, p, r = _keyframes(6)
    w, v = RNG.normal(size=(2, 2, 3))
    a = qc.RigidMotion.interpolate(t, p, r, start=("clamped", w[0], v[0]), end=("clamped", w[1], v[1]))
    b = qc.RigidMotion.interpolate(t, p, r, velocities=v, angular_velocities=w)
    c = qc.RigidMotion.interpolate(t, p, r, start=w[0], end=("clamped", w[1]), velocities=v)
    tt = np.linspace(t[0], t[-1], 50)
    for other in (b, c):
        np.testing.assert_allclose(other.position(tt), a.position(tt), atol=1e-12)
        np.testing.assert_allclose(other.as_quat(tt), a.as_quat(tt), atol=1e-12)
    with pytest.raises(ValueError, match="velocities: the start rate of this half is also given in start="):
        qc.RigidMotion.interpolate(t, p, r, start=("clamped", None, v[0]), velocities=v)
    with pytest.raises(ValueError, match="angular_velocities: the end rate"):
        qc.RigidMotion.interpolate(t, p, r, end=w[1], angular_velocities=w)


@pytest.mark.parametrize("order", [4, 6])
def test_periodic_motion_closes_at_the_seam(order):
    t, p, r = _keyframes(9, closed=True, turn=0.4)
    m = qc.RigidMotion.interpolate(t, p, r, order=order, start="periodic", end="periodic")
    pos, rot = m.pose(t)
    np.testing.assert_allclose(pos, p, atol=1e-10)
    assert _angle(rot, r).max() < 1e-10
    a, b = m.kinematics(t[0], 2), m.kinematics(t[-1], 2)
    for f in ("position", "velocity", "acceleration", "omega", "alpha"):
        x, y = getattr(a, f), getattr(b, f)
        assert np.abs(x - y).max() <= 1e-9 * (1 + np.abs(x).max()), (f, x, y)
    assert _angle(Rotation.from_quat(a.q), Rotation.from_quat(b.q)) < 1e-12
    # extrapolate="wrap" then repeats it smoothly
    w = qc.RigidMotion.interpolate(t, p, r, order=order, start="periodic", end="periodic", extrapolate="wrap")
    T = t[-1] - t[0]
    np.testing.assert_allclose(w.position(t[2] + T), p[2], atol=1e-9)


def test_periodic_positions_match_scipy_and_natural_ones_cubic_spline():
    t, p, r = _keyframes(10, closed=True, turn=0.4)
    tt = np.linspace(t[0], t[-1], 401)
    per = qc.RigidMotion.interpolate(t, p, r, start="periodic", end="periodic")
    ref = make_interp_spline(t, p, k=3, bc_type="periodic")
    for d, f in enumerate((per.position, per.velocity, per.acceleration)):
        np.testing.assert_allclose(f(tt), ref(tt, d), atol=1e-9 * (1 + np.abs(ref(tt, d)).max()))
    six = qc.PositionCurve.interpolate(t, p, order=6, ends="periodic")
    ref6 = make_interp_spline(t, p, k=5, bc_type="periodic")
    np.testing.assert_allclose(six(tt), ref6(tt), atol=1e-9 * (1 + np.abs(p).max()))
    t, p, r = _keyframes(10)
    nat = qc.RigidMotion.interpolate(t, p, r)
    cs = CubicSpline(t, p, bc_type="natural")
    for d, f in enumerate((nat.position, nat.velocity, nat.acceleration)):
        np.testing.assert_allclose(f(tt * (t[-1] / tt[-1])), cs(tt * (t[-1] / tt[-1]), d),
                                   atol=1e-9 * (1 + np.abs(cs(tt, d)).max()))


def test_interpolate_end_errors_name_the_argument():
    t, p, r = _keyframes(6, closed=True, turn=0.4)
    with pytest.raises(ValueError, match="periodic must be given for both start and end"):
        qc.RigidMotion.interpolate(t, p, r, start="periodic")
    with pytest.raises(ValueError, match="velocities: not used with periodic ends"):
        qc.RigidMotion.interpolate(t, p, r, start="periodic", end="periodic", velocities=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="order"):
        qc.RigidMotion.interpolate(t, p, r, order=5, start="periodic", end="periodic")
    bad = p.copy()
    bad[-1] += 0.1
    with pytest.raises(ValueError, match=r"positions\[5\]: periodic: the last position must be the same as the first"):
        qc.RigidMotion.interpolate(t, bad, r, start="periodic", end="periodic")
    with pytest.raises(ValueError, match=r"rotations\[5\]"):
        qc.RigidMotion.interpolate(t, p, Rotation.from_rotvec(np.r_[r.as_rotvec()[:5], [[0, 0, 3]]]),
                                   start="periodic", end="periodic")
    with pytest.raises(ValueError, match="start must be"):
        qc.RigidMotion.interpolate(t, p, r, start=("fixed", [0, 0, 0], [0, 0, 0]))
    with pytest.raises(ValueError, match=r"start velocity\[?.*not finite|start velocity"):
        qc.RigidMotion.interpolate(t, p, r, start=("clamped", None, [np.nan, 0, 0]))
    with pytest.raises(ValueError, match=r"velocities must have shape \(2, 3\)"):
        qc.RigidMotion.interpolate(t, p, r, velocities=np.zeros((3, 3)))


# ---------------------------------------------------------------------------------------------
# RigidMotion.fit
# ---------------------------------------------------------------------------------------------
def _samples(n=300, sigma_p=0.02, sigma_r=0.01):
    t = np.sort(RNG.uniform(0, 4, n))
    t[0], t[-1] = 0.0, 4.0
    p = np.c_[np.sin(t), np.cos(1.3 * t), 0.2 * t ** 2] + RNG.normal(size=(n, 3)) * sigma_p
    r = Rotation.from_rotvec(np.c_[0.5 * np.sin(t), 0.3 * t, 0 * t]) * Rotation.from_rotvec(RNG.normal(size=(n, 3)) * sigma_r)
    return t, p, r


@pytest.mark.parametrize("order", [3, 4, 5])
def test_fitted_positions_equal_make_lsq_spline_on_the_same_knots(order):
    t, p, r = _samples()
    w = RNG.uniform(0.2, 2.0, t.size)
    m, rep = qc.RigidMotion.fit(t, p, r, num_control=14, order=order, weights=w)
    knots = m.orientation_curve._kwargs["knots"]
    assert rep.converged and rep.position_smoothing == 0.0
    ref = make_lsq_spline(t, p, knots, k=order - 1, w=np.sqrt(w))
    tt = np.linspace(0, 4, 301)
    np.testing.assert_allclose(m.position(tt), ref(tt), atol=1e-9)
    np.testing.assert_allclose(m.velocity(tt), ref(tt, 1), atol=1e-8)
    res = np.sum(w * np.sum((ref(t) - p) ** 2, axis=1)) / w.sum()
    assert rep.rms_position == pytest.approx(np.sqrt(res), rel=1e-9)
    # the orientation half is BSpline.fit itself
    c, crep = qc.BSpline.fit(t, r, num_control=14, order=order, weights=w)
    np.testing.assert_allclose(m.as_quat(tt), c.as_quat(tt), atol=1e-12)
    assert rep.rms_orientation == crep.rms_orientation and rep.orientation.cost == crep.cost


def test_smoothing_lowers_the_bending_energy_of_both_halves():
    t, p, r = _samples(sigma_p=0.1)
    tt = np.linspace(0, 4, 4001)

    def bending(m):
        return np.trapezoid(np.sum(m.acceleration(tt) ** 2, axis=1), tt), np.trapezoid(np.sum(m.angular_acceleration(tt) ** 2, axis=1), tt)

    last = (np.inf, np.inf)
    last_rms = 0.0
    for lam in (0.0, 1e-3, 1e-1):
        m, rep = qc.RigidMotion.fit(t, p, r, dt=0.1, smoothing=lam)
        e = bending(m)
        assert e[0] < last[0] and e[1] < last[1], (lam, e, last)
        assert rep.rms_position >= last_rms and rep.position_smoothing == lam
        last, last_rms = e, rep.rms_position
    # a separate position λ changes only the positions
    a, _ = qc.RigidMotion.fit(t, p, r, dt=0.1, smoothing=1e-3)
    b, rep = qc.RigidMotion.fit(t, p, r, dt=0.1, smoothing=1e-3, position_smoothing=1.0)
    assert rep.position_smoothing == 1.0 and bending(b)[0] < bending(a)[0]
    np.testing.assert_array_equal(a.as_quat(tt), b.as_quat(tt))


def test_fit_knots_from_dt_num_control_or_knots():
    t, p, r = _samples(200)
    m, _ = qc.RigidMotion.fit(t, p, r, dt=0.3)
    kn = m.orientation_curve._kwargs["knots"]
    assert np.diff(np.unique(kn)).max() <= 0.3 + 1e-12 and len(np.unique(kn)) == 15  # ceil(4 / 0.3) = 14 spans
    k2, _ = qc.RigidMotion.fit(t, p, r, knots=kn)
    np.testing.assert_allclose(k2.position([1.0, 2.0]), m.position([1.0, 2.0]), atol=1e-12)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(m)).position(t), m.position(t))


def test_fit_passes_orientation_options_through():
    t, p, r = _samples(200)
    gyro = np.c_[0.5 * np.cos(t), 0.3 + 0 * t, 0 * t]
    m, rep = qc.RigidMotion.fit(t, p, r, num_control=10, angular_velocities=gyro, gyro_weight=0.5, loss="huber",
                                loss_scale=0.05)
    c, crep = qc.BSpline.fit(t, r, num_control=10, angular_velocities=gyro, gyro_weight=0.5, loss="huber", loss_scale=0.05)
    assert rep.rms_angular_velocity == crep.rms_angular_velocity > 0
    np.testing.assert_allclose(m.as_quat(t), c.as_quat(t), atol=1e-12)
    with pytest.raises(qc.ConvergenceError):
        qc.RigidMotion.fit(t, p, r, num_control=10, max_iterations=1)
    m, rep = qc.RigidMotion.fit(t, p, r, num_control=10, max_iterations=1, allow_unconverged=True)
    assert not rep.converged
    with pytest.raises(TypeError, match="no_such_option"):
        qc.RigidMotion.fit(t, p, r, num_control=10, no_such_option=1)


def test_auto_smoothing_uses_the_orientation_fits_choice():
    t, p, r = _samples(200)
    try:
        m, rep = qc.RigidMotion.fit(t, p, r, num_control=20, smoothing="auto")
    except TypeError as e:  # BSpline.fit without an automatic choice yet
        assert "smoothing" in str(e)
        return
    lam = getattr(rep.orientation, "smoothing", None)
    if lam is None:
        pytest.fail("smoothing='auto' returned no report.smoothing but no error")
    assert rep.position_smoothing == lam


def test_auto_smoothing_uses_the_orientation_fits_gcv_choice():
    t, p, r = _samples(100)
    m, rep = qc.RigidMotion.fit(t, p, r, num_control=10, smoothing="auto")
    assert rep.position_smoothing == rep.orientation.smoothing > 0
    m, rep = qc.RigidMotion.fit(t, p, r, num_control=10, smoothing="auto", position_smoothing=0.5)
    assert rep.position_smoothing == 0.5


def test_fit_errors_name_the_argument_and_index():
    t, p, r = _samples(100)
    bad = p.copy()
    bad[17, 1] = np.nan
    with pytest.raises(ValueError, match=r"positions\[17\] is not finite"):
        qc.RigidMotion.fit(t, bad, r, num_control=8)
    with pytest.raises(ValueError, match=r"positions has 99 rows, expected 100"):
        qc.RigidMotion.fit(t, p[:99], r, num_control=8)
    w = np.ones(100)
    w[42] = -1
    with pytest.raises(ValueError, match=r"weights\[42\] = -1.0 is negative"):
        qc.RigidMotion.fit(t, p, r, num_control=8, weights=w)
    with pytest.raises(ValueError, match="give exactly one of num_control, dt and knots"):
        qc.RigidMotion.fit(t, p, r, num_control=8, dt=0.1)
    with pytest.raises(ValueError, match="give exactly one of num_control, dt and knots"):
        qc.RigidMotion.fit(t, p, r)
    with pytest.raises(ValueError, match="dt"):
        qc.RigidMotion.fit(t, p, r, dt=-0.1)
    with pytest.raises(ValueError, match="dt = 0.0001 gives 40000 knot spans"):
        qc.RigidMotion.fit(t, p, r, dt=1e-4)
    with pytest.raises(ValueError, match="position_smoothing"):
        qc.RigidMotion.fit(t, p, r, num_control=8, position_smoothing=-1.0)
    bt = t.copy()
    bt[30] = bt[29] - 1
    with pytest.raises(ValueError, match=r"times\[30\]"):
        qc.RigidMotion.fit(bt, p, r, num_control=8)

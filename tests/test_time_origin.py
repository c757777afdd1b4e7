"""Curves built from absolute times (Unix seconds) are the curves of the relative times.

At 1.4e9 s doubles are 0.24 µs apart, so knots placed between sample times round to that grid;
the solvers work on ``t − t0`` and keep ``t0`` inside the curve (issue 18)."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

import quatcurve as qc

T0 = 1403636579.7635555  # a EuRoC first stamp, seconds


def _data(n=1500, hz=200.0, seed=3):
    rng = np.random.default_rng(seed)
    rel = np.arange(n) / hz + rng.uniform(-0.2, 0.2, n) / hz
    rel -= rel[0]
    rot = R.from_rotvec(np.c_[np.sin(0.7 * rel), 0.5 * np.cos(0.3 * rel), 0.2 * rel]) * R.from_rotvec(rng.normal(0, 0.01, (n, 3)))
    ab = T0 + rel
    return ab, ab - ab[0], rot  # (ab − ab[0]: the exact differences of the doubles)


def _same(ca, cr, ab, rel):
    assert ca.domain == (ab[0], ab[-1])
    ta, tr = ab[1:-1:5], rel[1:-1:5]
    np.testing.assert_array_equal(ca.as_quat(ta), cr.as_quat(tr))
    for k in (1, 2):
        np.testing.assert_array_equal(ca(ta, k), cr(tr, k))


def test_fit_at_unix_times_equals_the_fit_on_relative_times():
    ab, rel, rot = _data()
    ca, ra = qc.BSpline.fit(ab, rot, num_control=300, smoothing=1e-6)
    cr, rr = qc.BSpline.fit(rel, rot, num_control=300, smoothing=1e-6)
    assert ra.cost == rr.cost
    _same(ca, cr, ab, rel)
    # and it survives pickling (the origin is part of the curve; the rebuilt curve recomputes its
    # increments from the controls, which is round-off away from the solver's own)
    cp, t = pickle.loads(pickle.dumps(ca)), ab[1:-1:5]
    assert cp.domain == ca.domain
    for k in (1, 2):
        np.testing.assert_allclose(cp(t, k), cr(t - ab[0], k), rtol=0, atol=1e-9 * np.abs(cr(rel, k)).max())


def test_without_the_origin_the_rounded_knots_move_the_rates():
    """The control case: the same fit on knots rounded to the doubles at 1.4e9 s differs in Ω̇ by
    far more than round-off, which is what the origin removes."""
    ab, rel, rot = _data()
    cr, _ = qc.BSpline.fit(rel, rot, num_control=300)
    rounded = T0 + cr._kwargs["knots"]
    cx, _ = qc.BSpline.fit(ab, rot, knots=rounded)
    d = np.abs(cx(ab[1:-1], 2) - cr(rel[1:-1], 2)).max()
    assert d > 1e-6 * np.abs(cr(rel[1:-1], 2)).max()


@pytest.mark.parametrize("order", [3, 4, 5])
def test_interpolation_at_unix_times(order):
    ab, rel, rot = _data(300, 100.0)
    _same(qc.BSpline.interpolate(ab, rot, order=order), qc.BSpline.interpolate(rel, rot, order=order), ab, rel)


def test_rigid_motion_fit_at_unix_times():
    ab, rel, rot = _data(800, 100.0)
    p = np.c_[np.sin(rel), rel ** 2, np.ones_like(rel)]
    ma, _ = qc.RigidMotion.fit(ab, p, rot, num_control=100, smoothing=1e-6)
    mr, _ = qc.RigidMotion.fit(rel, p, rot, num_control=100, smoothing=1e-6)
    ta, tr = ab[1:-1:7], rel[1:-1:7]
    np.testing.assert_array_equal(ma.acceleration(ta), mr.acceleration(tr))
    m2 = pickle.loads(pickle.dumps(ma))
    np.testing.assert_allclose(m2.acceleration(ta), mr.acceleration(tr), rtol=0, atol=1e-9 * np.abs(mr.acceleration(tr)).max())
    np.testing.assert_allclose(m2.angular_acceleration(ta), mr.angular_acceleration(tr), rtol=0,
                               atol=1e-9 * np.abs(mr.angular_acceleration(tr)).max())


def test_knots_measured_from_t0():
    rot = R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 1, 1], [1, 1, 1]])
    kn = [0, 0, 0, 0, 1, 1, 1, 1]
    a, b = qc.BSpline(rot, knots=kn, t0=T0), qc.BSpline(rot, knots=kn)
    assert a.domain == (T0, T0 + 1.0)
    np.testing.assert_array_equal(a(T0 + 0.25, 2), b(T0 + 0.25 - T0, 2))


def test_times_near_zero_keep_no_origin():
    _, rel, rot = _data(200, 100.0)
    c, _ = qc.BSpline.fit(rel, rot, num_control=30)
    assert "t0" not in c._kwargs


def test_an_out_of_domain_error_names_the_absolute_time():
    ab, _, rot = _data(100, 100.0)
    knots = T0 + np.array([0, 0, 0, 0, 0.5, 0.9, 0.9, 0.9, 0.9])
    with pytest.raises(ValueError, match=r"times\[\d+\]") as e:
        qc.BSpline.fit(ab, rot, knots=knots)
    assert "1403636580" in str(e.value)


def test_minimum_energy_at_unix_times():
    ab, rel, rot = _data(40, 4.0)
    ca = qc.BSpline.minimum_energy(ab, rot, knots_per_interval=3)
    cr = qc.BSpline.minimum_energy(rel, rot, knots_per_interval=3)
    _same(ca, cr, ab, rel)

"""``extrapolate=``: every documented choice, on every constructor, and what each gives outside
the domain ("raise", "clamp", "extend": the end spans continued, "wrap": periodic)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import baselines as qb

from conftest import random_walk

KEYS = random_walk(6, seed=21)
TIMES = np.array([0.0, 0.5, 1.2, 2.0, 2.6, 3.0])


def constructors(extrapolate):
    q = KEYS.as_quat()
    return {
        "bezier": lambda: qc.Bezier(KEYS[:4], times=(0.0, 3.0), extrapolate=extrapolate),
        "hermite": lambda: qc.Hermite(q[0], q[1], [0, 0, 1], [1, 0, 0], times=(0.0, 3.0), extrapolate=extrapolate),
        "bspline": lambda: qc.BSpline(KEYS, dt=0.6, extrapolate=extrapolate),
        "interpolate": lambda: qc.BSpline.interpolate(TIMES, KEYS, extrapolate=extrapolate),
        "fit": lambda: qc.BSpline.fit(TIMES, KEYS, num_control=4, extrapolate=extrapolate)[0],
        "slerp": lambda: qc.PiecewiseSlerp(TIMES, KEYS, extrapolate=extrapolate),
        "hermite_spline": lambda: qc.HermiteSpline(TIMES, KEYS, extrapolate=extrapolate),
        "squad": lambda: qb.Squad(TIMES, KEYS, extrapolate=extrapolate),
        "shoemake": lambda: qb.ShoemakeSpline(TIMES, KEYS, extrapolate=extrapolate),
        "slerp_bezier": lambda: qb.SlerpBezier(KEYS[:4], times=(0.0, 3.0), extrapolate=extrapolate),
        "schlag": lambda: qb.SchlagBSpline(KEYS, extrapolate=extrapolate),
        "motion": lambda: qc.RigidMotion.interpolate(TIMES, np.cumsum(q[:, :3], axis=0), KEYS, extrapolate=extrapolate),
    }


def _core_has(name):
    try:
        qc.PiecewiseSlerp([0.0, 1.0], KEYS[:2], extrapolate=name)
        return True
    except ValueError as e:
        if "not available in this build" in str(e):
            return False
        raise


EXTEND = pytest.mark.skipif(not _core_has("extend"), reason="the core on this branch has no Extrapolate::Extend yet")
WRAP = pytest.mark.skipif(not _core_has("wrap"), reason="the core on this branch has no Extrapolate::Wrap yet")


@pytest.mark.parametrize("name", ["raise", "clamp", "extend", "wrap"])
def test_every_documented_choice_is_taken_by_every_constructor(name):
    for kind, make in constructors(name).items():
        try:
            c = make()
        except ValueError as e:  # only while the core lacks the variant
            assert name in ("extend", "wrap") and f"extrapolate = '{name}' is not available" in str(e), (kind, e)
            continue
        a, b = c.domain
        if name == "raise":
            with pytest.raises(ValueError, match=r"^t\[1\] = .* is outside the domain"):
                c.as_quat([a, b + 1.0])
        else:
            assert np.isfinite(c.as_quat([a - 0.7, b + 0.7])).all(), kind


def test_unknown_choice_lists_the_documented_ones():
    with pytest.raises(ValueError, match=r"^extrapolate must be one of \('raise', 'clamp', 'extend', 'wrap'\), got 'sideways'"):
        qc.BSpline(KEYS, extrapolate="sideways")


def test_clamp_holds_the_end_orientation_with_zero_rates():
    c = qc.BSpline.interpolate(TIMES, KEYS, extrapolate="clamp")
    np.testing.assert_array_equal(c.as_quat([-1.0, 4.0]), c.as_quat([0.0, 3.0]))
    assert not np.any(c([-1.0, 4.0], 1)) and not np.any(c([-1.0, 4.0], 2))


def _body_rate_fd(c, t, h=1e-6):
    return (c(t - h).inv() * c(t + h)).as_rotvec() / (2 * h)


@EXTEND
def test_extend_continues_the_end_slerps_of_piecewise_slerp():
    c = qc.PiecewiseSlerp(TIMES, KEYS, extrapolate="extend")
    for t, (i, j) in ((3.8, (4, 5)), (-0.9, (0, 1))):
        h = TIMES[j] - TIMES[i]
        w = (KEYS[i].inv() * KEYS[j]).as_rotvec() / h           # the end span's constant body rate
        expected = KEYS[i] * Rotation.from_rotvec(w * (t - TIMES[i]))
        assert (c(t) * expected.inv()).magnitude() < 1e-12
        np.testing.assert_allclose(c(t, 1), w, atol=1e-12)
        np.testing.assert_allclose(c(t, 2), 0.0, atol=1e-12)


@EXTEND
def test_extend_is_smooth_across_the_ends_and_its_rates_are_derivatives():
    c = qc.BSpline.interpolate(TIMES, KEYS, extrapolate="extend")
    for end, side in ((3.0, 1.0), (0.0, -1.0)):
        eps = 1e-7
        inside, outside = end - side * eps, end + side * eps
        assert (c(outside) * c(inside).inv()).magnitude() < 1e-5
        np.testing.assert_allclose(c(outside, 1), c(inside, 1), atol=1e-5)
        np.testing.assert_allclose(c(outside, 2), c(inside, 2), atol=1e-5)
        t = end + side * 0.4
        np.testing.assert_allclose(c(t, 1), _body_rate_fd(c, t), atol=1e-6)


@WRAP
def test_wrap_repeats_the_curve_with_its_period():
    keys = Rotation.concatenate([KEYS[:5], KEYS[:1]])
    c = qc.BSpline.interpolate(TIMES, keys, start="periodic", end="periodic", extrapolate="wrap")
    period = TIMES[-1] - TIMES[0]
    t = np.array([0.2, 1.1, 2.7])
    for shift in (period, -period, 2 * period):
        assert np.all((c(t + shift) * c(t).inv()).magnitude() < 1e-12)
        np.testing.assert_allclose(c(t + shift, 1), c(t, 1), atol=1e-10)
        np.testing.assert_allclose(c(t + shift, 2), c(t, 2), atol=1e-9)

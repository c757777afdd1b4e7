"""Slews (issue 17, item 2): two attitudes, or attitudes with waypoints, with given end body rates.
Every method meets the end rates and the attitudes; the minimum-torque B-spline needs strictly
less ∫|τ|² dt than each of the others on the same ends, for an anisotropic inertia."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve import baselines as qb
from quatcurve import dynamics
from quatcurve.report._slew import SLEW_METHODS, Slew, measure_slew, random_slew, slew_curves
from quatcurve.report.minimum_torque import LONG_SLEW

#: principal moments 1, 2, 3 kg·m², and a spacecraft-like tensor with products of inertia
INERTIAS = {
    "diag123": np.diag([1.0, 2.0, 3.0]),
    "products": np.array([[4.5, -0.3, 0.1], [-0.3, 6.2, 0.25], [0.1, 0.25, 3.8]]),
}
CASES = [(name, wp, seed) for name in INERTIAS for wp in (0, 2) for seed in (11, 12, 13)]


@pytest.fixture(scope="module")
def measured():
    out = {}
    for name, wp, seed in CASES:
        s = random_slew(np.random.default_rng(seed), INERTIAS[name], waypoints=wp, angle=2.0, rate=0.4)
        out[name, wp, seed] = (s, {m: measure_slew(c, s) for m, c in slew_curves(s).items()})
    return out


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-wp{c[1]}-seed{c[2]}")
def test_every_method_meets_the_end_rates_and_the_attitudes(measured, case):
    _, res = measured[case]
    assert set(res) == set(SLEW_METHODS)
    for m, r in res.items():
        assert r.end_rate_miss <= 1e-9, m
        assert r.attitude_miss <= 1e-9, m


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-wp{c[1]}-seed{c[2]}")
def test_minimum_torque_has_the_least_torque_energy(measured, case):
    _, res = measured[case]
    best = res["min-torque"].torque_energy
    for m, r in res.items():
        if m != "min-torque":
            assert best < r.torque_energy, (m, best, r.torque_energy)
    # and the acceleration optimum needs the least ∫|Ω̇|² among the curves in its own space
    assert res["min-acceleration"].acceleration_energy < res["min-torque"].acceleration_energy


def test_end_rate_controls_are_the_derived_ones():
    """The slew's slerp Bézier (inner controls from rotation vectors ±hΩ/3, built here) is
    Shoemake's spline with end rates on two keyframes (the core's exp(±hΩ/6)), and its end rates
    are the requested ones."""
    s = random_slew(np.random.default_rng(5), INERTIAS["products"], rate=0.7)
    bez = slew_curves(s)["Shoemake"]
    assert isinstance(bez, qb.SlerpBezier)
    spline = qb.ShoemakeSpline(s.times, s.rotations, start_rate=s.start_rate, end_rate=s.end_rate)
    t = np.linspace(s.times[0], s.times[-1], 9)
    assert np.abs(bez(t, 1) - spline(t, 1)).max() < 1e-12
    assert np.abs(bez(s.times, 1) - [s.start_rate, s.end_rate]).max() < 1e-12
    # a wrong factor (hΩ/6 as a rotation vector) misses the rate by half of it
    wrong = qb.SlerpBezier(R.concatenate([s.rotations[0], s.rotations[0] * R.from_rotvec(s.times[-1] * s.start_rate / 6),
                                          s.rotations[1] * R.from_rotvec(-s.times[-1] * s.end_rate / 6), s.rotations[1]]),
                           (s.times[0], s.times[-1]))
    assert np.linalg.norm(wrong(s.times[0], 1) - s.start_rate) > 0.3 * np.linalg.norm(s.start_rate)


def test_squad_and_shoemake_end_rates_with_uneven_waypoints():
    keys = R.from_rotvec([[0, 0, 0], [0.8, 0.1, 0], [1.0, 1.2, 0.3], [0.4, 1.5, 1.6]])
    times = [0.0, 0.5, 2.0, 2.3]
    w0, w1 = np.array([0.5, -1.0, 0.2]), np.array([0.0, 0.7, -1.3])
    for c in (qb.Squad(times, keys, start_rate=w0, end_rate=w1), qb.ShoemakeSpline(times, keys, start_rate=w0, end_rate=w1)):
        assert np.abs(c([0.0, 2.3], 1) - [w0, w1]).max() < 1e-12
        assert np.max((c(times) * keys.inv()).magnitude()) < 1e-12
        back = pickle.loads(pickle.dumps(c))
        assert np.abs(back([0.0, 2.3], 1) - [w0, w1]).max() < 1e-12
    only_end = qb.Squad(times, keys, end_rate=w1)
    plain = qb.Squad(times, keys)
    assert np.abs(only_end(0.0, 1) - plain(0.0, 1)).max() == 0.0
    assert np.abs(only_end(2.3, 1) - w1).max() < 1e-12


def test_the_caller_s_rates_are_copied():
    keys = R.from_rotvec([[0, 0, 0], [0.8, 0.1, 0]])
    w = np.array([0.5, -1.0, 0.2])
    c = qb.Squad([0, 1], keys, start_rate=w)
    w[:] = 9.0
    assert np.abs(pickle.loads(pickle.dumps(c))(0.0, 1) - [0.5, -1.0, 0.2]).max() < 1e-12


@pytest.mark.parametrize("cls", [qb.Squad, qb.ShoemakeSpline])
def test_bad_end_rates(cls):
    keys = R.from_rotvec([[0, 0, 0], [0.8, 0.1, 0], [1.0, 1.2, 0.3]])
    with pytest.raises(ValueError, match=r"start_rate\[1\] is not finite"):
        cls([0, 1, 2], keys, start_rate=[0, np.nan, 0])
    with pytest.raises(ValueError, match=r"end_rate must have shape \(3,\)"):
        cls([0, 1, 2], keys, end_rate=[0, 1])
    with pytest.raises(ValueError, match="end_rate.*too fast"):
        cls([0, 1, 2], keys, end_rate=[0, 0, 30.0])
    with pytest.raises(TypeError):
        cls([0, 1, 2], keys, start_rate="fast")


def test_slew_measures_report_a_miss_when_there_is_one():
    """measure_slew's end-rate and attitude misses are not zero by construction."""
    s = random_slew(np.random.default_rng(7), INERTIAS["diag123"], rate=0.5)
    plain = qb.Squad(s.times, s.rotations)     # reflected ends: not the requested rates
    m = measure_slew(plain, s)
    assert m.end_rate_miss > 0.1
    off = Slew(s.times, s.rotations * R.from_rotvec([0.01, 0, 0]), s.start_rate, s.end_rate, s.inertia)
    assert measure_slew(qc.Hermite(s.rotations[0], s.rotations[1], s.start_rate, s.end_rate, times=tuple(s.times)), off).attitude_miss == pytest.approx(0.01)


# LONG_SLEW (report/minimum_torque.py): a long slew with fast end rates, found by a sweep of 40 random
# slews (3 lost to a classical curve); interpolate's curve, the solver's start, turns the long way
# (∫|Ω| dt ≈ 7.6 rad against Shoemake's 5.3) and the SQP stops in that basin.


def test_minimum_torque_is_the_least_in_its_own_space_on_a_long_slew():
    # (issue 17) from interpolate's curve alone the SQP stopped at ∫|τ|² 0.30 (kpi 8); the second
    # start, the cumulative Hermite spline with the same ends, reaches 0.052 (the competitor below: 0.11)
    s = LONG_SLEW
    ends = {"start": ("clamped", s.start_rate), "end": ("clamped", s.end_rate)}
    best, rep = qc.BSpline.minimum_energy(s.times, s.rotations, "torque", s.inertia, knots_per_interval=8,
                                          return_info=True, **ends)
    assert rep.starts == 2 and rep.chosen_start == 1
    # a competitor in the same spline space (8 equal spans) through the same attitudes with the same end rates:
    # the torque optimum that also passes Shoemake's mid-slew attitude
    mid = np.array([s.times[0], s.times.mean(), s.times[-1]])
    other = qc.BSpline.minimum_energy(mid, slew_curves(s)["Shoemake"](mid), "torque", s.inertia, knots_per_interval=4, **ends)
    assert np.array_equal(dynamics.breakpoints(best), dynamics.breakpoints(other))
    assert measure_slew(other, s).end_rate_miss < 1e-9 and measure_slew(other, s).attitude_miss < 1e-9
    assert dynamics.torque_energy(best, s.inertia) <= dynamics.torque_energy(other, s.inertia) * (1 + 1e-9)


def test_minimum_torque_never_ends_above_its_start():
    # (issue 17) the start, interpolate's curve sampled into the finer space, missed the end rates:
    # its energy (0.38397) was not one of a curve of the problem, and the result (0.38455) was above
    # it; the start is now made to meet the constraints first (0.610 here) and the SQP returns its
    # feasible iterate of least energy (0.1039, from the Hermite start)
    times = np.array([0.0, 17.81573609180145])
    keys = R.from_rotvec([[-1.0487772034367955, 0.92601136722069, 1.7963538909052748],
                          [2.372356084108451, -0.754836961753727, -0.886144694407355]])
    w0 = np.array([0.2728901861583717, -0.3309527630918143, 0.1516211576848378])
    w1 = np.array([-0.37400650331170554, -0.24665292109496545, 0.07917848541882823])
    _, rep = qc.BSpline.minimum_energy(times, keys, "torque", np.diag([1.0, 2.0, 3.0]), start=("clamped", w0),
                                       end=("clamped", w1), knots_per_interval=2, return_info=True)
    assert rep.energy <= rep.start_energy
    assert rep.keyframe_error <= 1e-12 and rep.rate_error <= 1e-12

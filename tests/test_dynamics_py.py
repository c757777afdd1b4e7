"""quatcurve.dynamics from Python: closed forms and an independent numpy quadrature."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve import baselines as qb
from quatcurve import dynamics


def test_polynomial_rotation_closed_form():
    # angle θ(u) = Σ a_i B_i(u) about z over [0, T]: θ_uu linear, E = ∫θ_uu² du / T³
    a = np.array([0.0, 0.5, -0.3, 1.7])
    T = 2.0
    c = qc.Bezier(R.from_rotvec(np.outer(a, [0, 0, 1])), times=(0.0, T), keep_signs=True)
    A, B = 6 * (a[0] - 2 * a[1] + a[2]), 6 * (a[1] - 2 * a[2] + a[3])
    exact = (A * A + A * B + B * B) / 3 / T**3
    assert dynamics.acceleration_energy(c) == pytest.approx(exact, rel=1e-10)
    # about a principal axis z with moment 3: τ = 3 θ''
    assert dynamics.torque_energy(c, inertia=[1.0, 2.0, 3.0]) == pytest.approx(9 * exact, rel=1e-10)
    peak, t = dynamics.peak_acceleration(c)
    assert peak == pytest.approx(max(abs(A), abs(B)) / T**2, rel=1e-9)


def test_constant_rate_is_zero():
    c = qc.PiecewiseSlerp([0, 3], R.from_rotvec([[0, 0, 0], [1, 2, 0.5]]))
    assert dynamics.acceleration_energy(c) < 1e-25
    assert dynamics.peak_acceleration(c)[0] < 1e-12


def test_energy_matches_numpy_gauss_legendre_per_span():
    keys = R.from_rotvec(np.random.default_rng(5).normal(size=(7, 3)))
    for c in (qc.BSpline(keys, dt=0.5), qb.Squad(np.arange(7.0), keys)):
        bp = dynamics.breakpoints(c)
        x, w = np.polynomial.legendre.leggauss(40)
        ref = 0.0
        for a, b in zip(bp[:-1], bp[1:]):
            for lo, hi in zip(np.linspace(a, b, 9)[:-1], np.linspace(a, b, 9)[1:]):
                t = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x
                ref += 0.5 * (hi - lo) * np.sum(w * np.sum(c(t, 2) ** 2, axis=1))
        assert dynamics.acceleration_energy(c) == pytest.approx(ref, rel=1e-9)


def test_torque_formula_and_frames():
    c = qc.BSpline(R.from_rotvec([[0, 0, 0], [0.5, 0, 0], [0.5, 0.8, 0], [0, 1, 0.5]]))
    I = np.array([[2.0, 0.1, 0.0], [0.1, 1.0, 0.2], [0.0, 0.2, 3.0]])
    t = np.linspace(0, 3, 11)
    w, a = c(t, 1), c(t, 2)
    ref = a @ I.T + np.cross(w, w @ I.T)
    np.testing.assert_allclose(dynamics.torque(c, t, I), ref, atol=1e-12)
    np.testing.assert_allclose(dynamics.torque(c, t, I, frame="world"), c(t).apply(ref), atol=1e-12)
    with pytest.raises(ValueError, match="symmetric"):
        dynamics.torque(c, t, [[1, 1, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="inertia must have shape"):
        dynamics.torque_energy(c, np.eye(2))


def test_joint_jumps_verdicts():
    keys = R.from_rotvec(np.random.default_rng(6).normal(size=(6, 3)))
    times = np.arange(6.0)
    ours = dynamics.joint_jumps(qc.BSpline(keys))
    sq = dynamics.joint_jumps(qb.Squad(times, keys))
    assert ours.shape == (4, 5) and sq.shape == (4, 5)
    assert np.all(ours[:, 1] < 1e-9 * (1 + ours[:, 3])) and np.all(ours[:, 2] < 1e-7 * (1 + ours[:, 4]))
    assert np.all(sq[:, 1] < 1e-8 * (1 + sq[:, 3])) and np.max(sq[:, 2] / (1 + sq[:, 4])) > 1e-3


# -- callables with scipy's (t, order) interface --------------------------------------------------


def test_a_callable_of_our_own_curve_measures_the_same():
    keys = R.from_rotvec(np.random.default_rng(8).normal(size=(6, 3)))
    c = qc.BSpline.interpolate(np.arange(6.0), keys)
    f = dynamics.from_callable(lambda t, order=0: c(t, order), dynamics.breakpoints(c))
    I = np.diag([1.0, 2.0, 3.0])
    assert dynamics.acceleration_energy(f) == pytest.approx(dynamics.acceleration_energy(c), rel=1e-13)
    assert dynamics.torque_energy(f, I) == pytest.approx(dynamics.torque_energy(c, I), rel=1e-13)
    for peak in (dynamics.peak_acceleration, lambda x: dynamics.peak_torque(x, I)):
        (vf, tf), (vc, tc) = peak(f), peak(c)
        assert vf == pytest.approx(vc, rel=1e-13) and tf == pytest.approx(tc, abs=1e-12)
    t = np.linspace(0.0, 5.0, 7)
    for frame in ("body", "world"):
        np.testing.assert_allclose(dynamics.torque(f, t, I, frame), dynamics.torque(c, t, I, frame), atol=1e-12)


def test_scipy_rotation_spline_is_measured_in_its_body_frame():
    from scipy.spatial.transform import RotationSpline

    times = np.array([0.0, 1.0, 1.5, 3.0, 4.0])
    s = RotationSpline(times, R.from_rotvec(np.random.default_rng(9).normal(size=(5, 3))))
    # scipy's rates are the body ones: Ω = 2 q⁻¹ q' and Ω̇ = dΩ/dt (finite differences)
    h = 1e-6
    for t in (0.4, 2.2, 3.7):
        np.testing.assert_allclose(s(t, 1), (s(t - h).inv() * s(t + h)).as_rotvec() / (2 * h), atol=1e-6)
        np.testing.assert_allclose(s(t, 2), (s(t + h, 1) - s(t - h, 1)) / (2 * h), atol=1e-5)
    # energies against an independent numpy Gauss–Legendre per segment, torque by its formula
    I = np.array([[2.0, 0.1, 0.0], [0.1, 1.0, 0.2], [0.0, 0.2, 3.0]])
    x, w = np.polynomial.legendre.leggauss(30)
    ea = et = 0.0
    for a, b in zip(times[:-1], times[1:]):
        for lo, hi in zip(np.linspace(a, b, 5)[:-1], np.linspace(a, b, 5)[1:]):
            ts = 0.5 * (lo + hi) + 0.5 * (hi - lo) * x
            om, al = s(ts, 1), s(ts, 2)
            tau = al @ I.T + np.cross(om, om @ I.T)
            ea += 0.5 * (hi - lo) * np.sum(w * np.sum(al**2, axis=1))
            et += 0.5 * (hi - lo) * np.sum(w * np.sum(tau**2, axis=1))
    assert dynamics.acceleration_energy(s) == pytest.approx(ea, rel=1e-9)
    assert dynamics.torque_energy(s, I) == pytest.approx(et, rel=1e-9)
    t = np.linspace(0.0, 4.0, 9)
    om, al = s(t, 1), s(t, 2)
    ref = al @ I.T + np.cross(om, om @ I.T)
    np.testing.assert_allclose(dynamics.torque(s, t, I), ref, atol=1e-12)
    np.testing.assert_allclose(dynamics.torque(s, t, I, frame="world"), s(t).apply(ref), atol=1e-12)
    dense = np.linspace(0.0, 4.0, 4001)
    peak, tp = dynamics.peak_acceleration(s)
    assert peak >= np.linalg.norm(s(dense, 2), axis=1).max() - 1e-9
    assert peak == pytest.approx(np.linalg.norm(s(tp, 2)), rel=1e-12)


def test_callable_errors_reach_python():
    def broken(t, order=0):
        if order == 2:
            raise RuntimeError("no acceleration here")
        return R.identity() if order == 0 else np.zeros(3)

    with pytest.raises(RuntimeError, match="no acceleration here"):
        dynamics.acceleration_energy(dynamics.from_callable(broken, [0.0, 1.0]))
    with pytest.raises(TypeError, match="break points"):
        dynamics.acceleration_energy(lambda t, order=0: R.identity())
    with pytest.raises(ValueError, match=r"breakpoints must be strictly increasing"):
        dynamics.from_callable(broken, [0.0, 2.0, 1.0])
    with pytest.raises(TypeError, match="callable"):
        dynamics.acceleration_energy(3.0)
    from scipy.spatial.transform import RotationSpline

    s = RotationSpline([0.0, 1.0, 2.0], R.from_rotvec([[0, 0, 0], [0, 1, 0], [1, 1, 0]]))
    with pytest.raises(ValueError, match="max_order"):  # without Ω̇ the jumps cannot be measured
        dynamics.joint_jumps(dynamics.from_callable(s, max_order=1))
    with pytest.raises(ValueError, match=r"t\[1\] = 3 is outside the domain"):
        dynamics.torque(s, [0.5, 3.0])


def test_a_wrapped_callable_is_called_once_per_time():
    c = qc.BSpline(R.from_rotvec(np.random.default_rng(10).normal(size=(5, 3))))
    calls = []

    def f(t, order=0):
        calls.append((float(t), order))
        return c(t, order)

    g = dynamics.from_callable(f, dynamics.breakpoints(c))
    first = dynamics.peak_acceleration(g)
    n = len(calls)
    orientations = [t for t, order in calls if order == 0]
    assert n > 0 and len(orientations) == len(set(orientations))
    assert dynamics.peak_acceleration(g) == first and len(calls) == n   # every time already seen
    s, ref = dynamics.summarize(g), dynamics.summarize(c)
    assert all(a == pytest.approx(b, rel=1e-13) for a, b in zip(s[:4], ref[:4]))
    # the callable has no Ω̈: its jumps come from one-sided differences, the same to O(δ²)
    assert s.max_omega_jump < 1e-8 and s.max_alpha_jump < 1e-5 and s.joint_impulse < 1e-7
    assert (s.start_rate_miss, s.end_rate_miss) == (None, None)


def test_a_callable_that_takes_arrays_is_called_once_per_batch():
    from scipy.spatial.transform import RotationSpline

    times = np.array([0.0, 0.7, 1.5, 2.0, 3.2, 4.0])
    s = RotationSpline(times, R.from_rotvec(np.random.default_rng(11).normal(size=(6, 3))))
    arrays, scalars = [], []

    def vectorised(t, order=0):
        arrays.append(np.shape(t))
        return s(t, order)

    def one_at_a_time(t, order=0):
        scalars.append(float(t))  # float() of an array of times raises: only single times work
        return s(t, order)

    I = np.diag([1.0, 2.0, 3.0])
    fast = dynamics.summarize(dynamics.from_callable(vectorised, times), I)
    slow = dynamics.summarize(dynamics.from_callable(one_at_a_time, times), I)
    assert tuple(fast) == tuple(slow)  # the same times, the same arithmetic, batched or not
    assert any(len(shape) == 1 and shape[0] > 1 for shape in arrays)
    assert len(arrays) * 5 < len(scalars)


# -- honest summaries: jumps at joints and end-rate misses ----------------------------------------


def test_piecewise_slerp_does_not_read_as_the_smoothest_curve():
    keys = R.from_rotvec(np.random.default_rng(12).normal(size=(6, 3)))
    times = np.array([0.0, 0.5, 1.5, 2.0, 3.5, 4.0])
    I = np.diag([1.0, 2.0, 3.0])
    slerp = dynamics.summarize(qc.PiecewiseSlerp(times, keys), I)
    ours = dynamics.summarize(qc.BSpline.interpolate(times, keys), I)
    assert slerp.acceleration_energy < 1e-20 < ours.acceleration_energy  # the energy alone would say slerp wins
    # the exact jumps: Ω on piece k is 2 log(q_k⁻¹ q_{k+1}) / h_k, it changes at joint k
    rates = [(keys[k].inv() * keys[k + 1]).as_rotvec() / (times[k + 1] - times[k]) for k in range(5)]
    jumps = [rates[k] - rates[k - 1] for k in range(1, 5)]
    assert slerp.max_omega_jump == pytest.approx(max(np.linalg.norm(j) for j in jumps), rel=1e-9)
    assert slerp.joint_impulse == pytest.approx(sum(np.linalg.norm(I @ j) for j in jumps), rel=1e-9)
    assert slerp.max_omega_jump > 1.0
    assert ours.max_omega_jump < 1e-8 and ours.joint_impulse < 1e-7 and ours.max_alpha_jump < 1e-5
    # squad on uniform times is C¹: no impulse, but Ω̇ steps at the keyframes
    uniform = np.arange(6.0)
    sq = dynamics.summarize(qb.Squad(uniform, keys), I)
    assert sq.max_omega_jump < 1e-7 and sq.joint_impulse < 1e-6 and sq.max_alpha_jump > 1e-2
    assert sq.max_alpha_jump == pytest.approx(dynamics.joint_jumps(qb.Squad(uniform, keys))[:, 2].max(), rel=1e-12)
    # on non-uniform times its tangents (built for uniform spacing) make Ω jump: impulses, shown
    sq = dynamics.summarize(qb.Squad(times, keys), I)
    j = dynamics.joint_jumps(qb.Squad(times, keys))
    assert sq.max_omega_jump == pytest.approx(j[:, 1].max(), rel=1e-12) and sq.max_omega_jump > 0.1


def test_end_rate_misses():
    keys = R.from_rotvec(np.random.default_rng(13).normal(size=(5, 3)))
    times = np.arange(5.0)
    wa, wb = np.array([0.3, -0.2, 0.5]), np.array([0.0, 0.1, 0.0])
    clamped = qc.BSpline.interpolate(times, keys, start=("clamped", wa), end=("clamped", wb))
    s = dynamics.summarize(clamped, start_rate=wa, end_rate=wb)
    assert s.start_rate_miss < 1e-9 and s.end_rate_miss < 1e-9
    natural = qc.BSpline.interpolate(times, keys)
    s = dynamics.summarize(natural, start_rate=wa, end_rate=list(wb))
    assert s.start_rate_miss == pytest.approx(np.linalg.norm(natural(0.0, 1) - wa), rel=1e-12)
    assert s.end_rate_miss == pytest.approx(np.linalg.norm(natural(4.0, 1) - wb), rel=1e-12)
    assert s.start_rate_miss > 0.1
    only_end = dynamics.summarize(natural, end_rate=wb)
    assert only_end.start_rate_miss is None and only_end.end_rate_miss == s.end_rate_miss
    with pytest.raises(ValueError, match=r"start_rate must have shape \(3,\)"):
        dynamics.summarize(natural, start_rate=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"end_rate\[2\] is not finite"):
        dynamics.summarize(natural, end_rate=[0.0, 0.0, np.nan])
    with pytest.raises(TypeError, match="end_rate must be a numeric array"):
        dynamics.summarize(natural, end_rate="fast")


def test_every_dynamics_function_takes_a_rotation_spline_directly():
    from scipy.spatial.transform import RotationSpline

    times = np.array([0.0, 0.8, 1.5, 2.6, 4.0])
    keys = R.from_rotvec(np.random.default_rng(14).normal(size=(5, 3)))
    s = RotationSpline(times, keys)
    I = np.diag([1.0, 2.0, 3.0])
    # the same numbers as through an explicit adaptor
    f = dynamics.from_callable(lambda t, order=0: s(t, order), times)
    assert dynamics.acceleration_energy(s) == dynamics.acceleration_energy(f)
    assert dynamics.torque_energy(s, I) == dynamics.torque_energy(f, I)
    assert dynamics.peak_acceleration(s) == dynamics.peak_acceleration(f)
    assert dynamics.peak_torque(s, I) == dynamics.peak_torque(f, I)
    np.testing.assert_array_equal(dynamics.torque(s, [0.3, 2.0], I), dynamics.torque(f, [0.3, 2.0], I))
    np.testing.assert_array_equal(dynamics.breakpoints(s), times)
    # joints: scipy's spline is C² (no jumps); the one-sided values agree with finite differences
    jumps = dynamics.joint_jumps(s)
    assert jumps.shape == (3, 5) and np.array_equal(jumps[:, 0], times[1:-1])
    assert np.all(jumps[:, 1] < 1e-8) and np.all(jumps[:, 2] < 1e-5 * (1 + jumps[:, 4]))
    at = dynamics.joint_jumps(s, at=[0.5, 1.5])
    assert at.shape == (2, 5) and at[1, 2] < 1e-5 * (1 + at[1, 4])
    summary = dynamics.summarize(s, I, end_rate=[0.0, 0.0, 0.0])
    assert summary.acceleration_energy == dynamics.acceleration_energy(s)
    assert summary.max_omega_jump == jumps[:, 1].max() and summary.max_alpha_jump == jumps[:, 2].max()
    assert summary.end_rate_miss == pytest.approx(np.linalg.norm(s(4.0, 1)), rel=1e-12)
    # a curve with real jumps, through the same adaptor without Ω̈: measured as our own curve
    sq = qb.Squad(times, keys)
    g = dynamics.from_callable(lambda t, order=0: sq(t, order), times)
    np.testing.assert_allclose(dynamics.joint_jumps(g)[:, 2], dynamics.joint_jumps(sq)[:, 2], rtol=1e-5)
    with pytest.raises(ValueError, match="BSpline on explicit knots"):
        dynamics.energy_gradient(s)

"""BSpline.minimum_energy and BSpline.fit(smoothing=...) from Python: the 1-D result against
scipy's CubicSpline (natural ends), energy never above interpolation's, isotropic torque = the
acceleration optimum, anisotropic torque lower, a gap bridged without overshoot, and the errors."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation as R

import quatcurve as qc


def walk(n, step, seed=0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(np.r_[0.0, 0.5 + rng.random(n - 1)])
    steps = R.from_rotvec(rng.uniform(-1, 1, size=(n, 3)) * step / np.sqrt(3))
    q = [R.identity()]
    for s in steps[1:]:
        q.append(q[-1] * s)
    return t, R.concatenate(q)


def angle(a, b):
    return (a.inv() * b).magnitude()


@pytest.mark.parametrize("knots_per_interval", [1, 4])
def test_about_one_axis_it_is_scipys_natural_cubic_spline(knots_per_interval):
    rng = np.random.default_rng(3)
    t = np.cumsum(np.r_[0.0, 0.4 + 1.2 * rng.random(8)])
    th = np.cumsum(np.r_[0.3, rng.uniform(-1.2, 1.2, 8)])
    axis = np.array([0.36, -0.48, 0.8])
    keys = R.from_rotvec(th[:, None] * axis)
    c, rep = qc.BSpline.minimum_energy(t, keys, knots_per_interval=knots_per_interval, return_info=True)
    assert rep.keyframe_error <= 1e-10
    s = CubicSpline(t, th, bc_type="natural")
    tt = np.linspace(t[0], t[-1], 500)
    assert angle(c(tt), R.from_rotvec(s(tt)[:, None] * axis)).max() < 1e-9
    assert np.abs(c(tt, 1) - s(tt, 1)[:, None] * axis).max() < 1e-8
    assert np.abs(c(tt, 2) - s(tt, 2)[:, None] * axis).max() < 1e-6


def test_energy_is_never_above_interpolation():
    for seed in range(6):
        t, keys = walk(5 + seed, [0.4, 1.0, 1.6][seed % 3], seed)
        e_interp = qc.dynamics.acceleration_energy(qc.BSpline.interpolate(t, keys))
        c = qc.BSpline.minimum_energy(t, keys)
        assert angle(c(t), keys).max() <= 1e-10
        assert qc.dynamics.acceleration_energy(c) <= e_interp * (1 + 1e-9), seed


def test_torque_optimum():
    t, keys = walk(7, 1.0, 9)
    acc = qc.BSpline.minimum_energy(t, keys)
    iso = qc.BSpline.minimum_energy(t, keys, energy="torque", inertia=[2.0, 2.0, 2.0])
    tt = np.linspace(t[0], t[-1], 300)
    assert angle(acc(tt), iso(tt)).max() < 1e-10
    inertia = np.diag([3.0, 1.0, 0.3])
    tq = qc.BSpline.minimum_energy(t, keys, energy="torque", inertia=inertia)
    assert angle(tq(t), keys).max() <= 1e-10
    e_tq, e_acc = qc.dynamics.torque_energy(tq, inertia), qc.dynamics.torque_energy(acc, inertia)
    assert e_tq < (1 - 1e-3) * e_acc


def test_clamped_ends_and_the_curve_is_a_bspline():
    t, keys = walk(6, 0.8, 4)
    wa, wb = [0.5, -0.2, 1.0], [0.0, 0.3, -0.4]
    c = qc.BSpline.minimum_energy(t, keys, start=wa, end=("clamped", wb), knots_per_interval=2)
    assert isinstance(c, qc.BSpline) and c.order == 4
    assert np.abs(c.angular_velocity(t[0]) - wa).max() < 1e-9
    assert np.abs(c.angular_velocity(t[-1]) - wb).max() < 1e-9


def test_minimum_energy_errors():
    t, keys = walk(4, 0.5)
    with pytest.raises(ValueError, match="energy"):
        qc.BSpline.minimum_energy(t, keys, energy="jerk")
    with pytest.raises(ValueError, match="inertia"):
        qc.BSpline.minimum_energy(t, keys, energy="torque")
    with pytest.raises(ValueError, match="inertia"):
        qc.BSpline.minimum_energy(t, keys, inertia=[1, 2, 3])
    with pytest.raises(ValueError, match="inertia"):
        qc.BSpline.minimum_energy(t, keys, energy="torque", inertia=[1, -2, 3])
    with pytest.raises(ValueError, match="inertia"):
        qc.BSpline.minimum_energy(t, keys, energy="torque", inertia=np.ones((2, 2)))
    with pytest.raises(ValueError, match="times"):
        qc.BSpline.minimum_energy(t[:1], keys[:1])
    with pytest.raises(ValueError, match="knots_per_interval"):
        qc.BSpline.minimum_energy(t, keys, knots_per_interval=0)
    with pytest.raises(ValueError, match="order"):
        qc.BSpline.minimum_energy(t, keys, order=2)


def test_fit_smoothing_bridges_a_gap_without_overshoot():
    rng = np.random.default_rng(1)
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    t = np.round(np.arange(0, 4.0001, 0.01), 10)
    t = t[(t <= 1.5) | (t >= 2.5)]
    truth = R.from_rotvec(axis * 1.2 * t[:, None])
    y = truth * R.from_rotvec(rng.normal(scale=0.01, size=(len(t), 3)))
    c, rep = qc.BSpline.fit(t, y, num_control=103, smoothing=1e-3)
    assert rep.converged
    gap = np.linspace(1.5, 2.5, 101)
    rates = np.linalg.norm(c.angular_velocity(gap), axis=1)
    assert rates[1:-1].max() <= max(rates[0], rates[-1]) * 1.01
    with pytest.raises(ValueError, match="smoothing"):
        qc.BSpline.fit(t, y, num_control=20, smoothing=-1.0)


def projected_gradient(c, times, energy, inertia):
    """(|P g|, |g|): the energy gradient w.r.t. the controls (dynamics.energy_gradient, the sum
    the solver minimises) and its part off the keyframe constraints' row space (least squares
    g ≈ Cᵀν, C the orientation Jacobian blocks ∂θ/∂δ at every keyframe time): zero at a
    constrained stationary point."""
    g = qc.dynamics.energy_gradient(c, energy=energy, inertia=inertia).ravel()
    rows = []
    for t in times:
        idx, blocks = c.jacobian(float(t), 0)
        row = np.zeros((3, g.size))
        for i, b in zip(idx, blocks):
            if 3 * i < g.size:
                row[:, 3 * i : 3 * i + 3] += b[0]
        rows.append(row)
    ct = np.vstack(rows).T
    nu = np.linalg.lstsq(ct, g, rcond=None)[0]
    return np.linalg.norm(g - ct @ nu), np.linalg.norm(g)


@pytest.mark.parametrize("knots_per_interval", [1, 3])
def test_the_torque_optimum_is_a_constrained_stationary_point(knots_per_interval):
    # (so that a stopping rule cannot stop early unnoticed: the energy gradient lies in the
    # span of the keyframe constraints' gradients)
    t, keys = walk(7, 1.0, 9)
    inertia = np.array([[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]])
    c = qc.BSpline.minimum_energy(t, keys, energy="torque", inertia=inertia, knots_per_interval=knots_per_interval)
    p, g = projected_gradient(c, t, "torque", inertia)
    assert p <= 1e-5 * g, (p, g)  # (measured 4e-9 for K = 1, 6e-7 for K = 3)
    if knots_per_interval == 1:
        # the same space as interpolation's: its curve through the same keyframes is not stationary
        i = qc.BSpline.interpolate(t, keys)
        pi, gi = projected_gradient(i, t, "torque", inertia)
        assert pi > 1e-2 * gi, (pi, gi)


def test_minimum_energy_that_does_not_converge_raises():
    t, keys = walk(7, 1.0, 9)
    with pytest.raises(qc.ConvergenceError, match="did not converge") as info:
        qc.BSpline.minimum_energy(t, keys, energy="torque", inertia=[1.0, 2.0, 3.0], max_iterations=1)
    # the report of the attempt that ended with the least energy: two starts (torque, open
    # curve), each a restoration and an SQP run of at most one step
    rep = info.value.report
    assert isinstance(rep, qc.MinimumEnergyReport), rep
    assert rep.starts == 2 and rep.chosen_start in (0, 1) and 0 <= rep.merged_starts < rep.starts, rep
    assert 2 <= rep.iterations <= 4, rep
    assert f"after {rep.iterations} iterations" in str(info.value)
    assert np.isfinite(rep.energy) and rep.energy > 0 and np.isfinite(rep.start_energy), rep
    assert rep.keyframe_error < 1e-2, rep
    # the converged curve through the same keyframes has less energy than the one-step attempt
    _, done = qc.BSpline.minimum_energy(t, keys, energy="torque", inertia=[1.0, 2.0, 3.0], return_info=True)
    assert done.energy < rep.energy, (done, rep)

"""BSpline.fit's robust loss (against scipy.optimize.least_squares on the same residuals), gyro
samples at their own times with a bias, torque smoothing, and non-convergence raising."""

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation as R

import quatcurve as qc


def _truth_samples(n, sigma, seed, t_end=4.0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, t_end, n)
    rv = np.c_[np.sin(1.3 * t), 0.5 * t, 0.3 * np.cos(t)]
    truth = R.from_rotvec(rv)
    y = truth * R.from_rotvec(rng.normal(0, sigma, (n, 3)))
    return t, truth, y


def test_non_convergence_raises_with_the_report_unless_allowed():
    t, _, y = _truth_samples(600, 0.02, 1)
    with pytest.raises(qc.ConvergenceError, match="did not converge after 1 iterations") as ei:
        qc.BSpline.fit(t, y, num_control=30, max_iterations=1)
    assert isinstance(ei.value, ValueError)
    rep = ei.value.report
    assert isinstance(rep, qc.FitReport) and not rep.converged and rep.iterations == 1 and rep.cost > 0
    c, rep2 = qc.BSpline.fit(t, y, num_control=30, max_iterations=1, allow_unconverged=True)
    assert not rep2.converged and rep2.cost == rep.cost
    _, rep3 = qc.BSpline.fit(t, y, num_control=30)
    assert rep3.converged and rep3.cost < rep.cost


def _scipy_fit(t, y, knots, x0, loss, f_scale):
    """The same problem for scipy: the control rotations' rotation vectors as parameters, one
    residual per sample, its norm |Log(q(t_s)⁻¹ y_s)| (so scipy's ρ(f²) is the per-sample ρ)."""

    def fun(x):
        c = qc.BSpline(R.from_rotvec(x.reshape(-1, 3)), 4, knots, keep_signs=True)
        return (c(t).inv() * y).magnitude()

    return least_squares(fun, x0, loss=loss, f_scale=f_scale, x_scale="jac", xtol=1e-13, ftol=1e-13, gtol=1e-13)


@pytest.mark.parametrize("loss", ["huber", "cauchy"])
def test_robust_loss_matches_scipy_least_squares(loss):
    t, _, y = _truth_samples(120, 0.01, 2)
    rng = np.random.default_rng(3)
    bad = rng.choice(120, 12, replace=False)
    yq = y.as_quat()
    yq[bad] = (y[bad] * R.from_rotvec(rng.normal(0, 0.6, (12, 3)))).as_quat()
    y = R.from_quat(yq)
    n = 8
    knots = np.r_[[0.0] * 4, np.linspace(0, 4, n - 2)[1:-1], [4.0] * 4]
    c_lin, _ = qc.BSpline.fit(t, y, knots=knots)
    c, rep = qc.BSpline.fit(t, y, knots=knots, loss=loss, loss_scale=0.05)
    assert rep.converged
    x0 = R.from_quat(c_lin._args[0]).as_rotvec().ravel()
    sol = _scipy_fit(t, y, knots, x0, loss, 0.05)
    assert sol.success
    c_sp = qc.BSpline(R.from_rotvec(sol.x.reshape(-1, 3)), 4, knots, keep_signs=True)
    # scipy's cost is ½ Σ C²ρ(f²/C²); ours Σ C²ρ
    assert rep.cost == pytest.approx(2 * sol.cost, rel=1e-7)
    tt = np.linspace(0, 4, 301)
    assert (c(tt).inv() * c_sp(tt)).magnitude().max() < 1e-5
    # and the robust optimum differs from the linear one (the outliers matter)
    assert (c(tt).inv() * c_lin(tt)).magnitude().max() > 1e-3


def test_huber_and_cauchy_keep_rates_near_the_truth_through_a_noise_burst():
    """40 consecutive wild samples (~1.7 rad off) at 200 Hz, a control every 0.1 s: the linear fit
    spins at 8.7 rad/s off the truth (which turns at ≤ 1.2 rad/s there); Huber (bounded
    influence) only halves that (3.7), Cauchy (redescending) keeps it to 0.28 rad/s."""
    t, truth, y = _truth_samples(2000, 0.01, 4, t_end=10.0)
    rng = np.random.default_rng(5)
    yq = y.as_quat()
    burst = slice(1000, 1040)
    yq[burst] = (y[burst] * R.from_rotvec(rng.normal(0, 1.0, (40, 3)))).as_quat()
    y = R.from_quat(yq)
    t0 = qc.HermiteSpline(t, truth)  # a reference for the true rates near the burst
    tt = np.linspace(4.9, 5.3, 201)

    def rate_err(loss):
        c, rep = qc.BSpline.fit(t, y, num_control=100, loss=loss, loss_scale=0.03)
        assert rep.converged
        return np.linalg.norm(c(tt, 1) - t0(tt, 1), axis=1).max()

    lin = rate_err("linear")
    assert lin > 1.0
    assert rate_err("huber") < 0.5 * lin
    assert rate_err("cauchy") < 0.05 * lin


def test_gyro_at_its_own_rate_with_a_known_bias():
    t, truth, y = _truth_samples(401, 0.01, 6, t_end=8.0)
    ref = qc.BSpline.fit(t, truth, num_control=80)[0]  # the truth's rates, smooth
    gt = 0.002 + np.arange(1500) / 190.0
    gt = gt[gt <= 8.0]
    b = np.array([0.04, -0.02, 0.03])
    rng = np.random.default_rng(7)
    w = ref(gt, 1) + b + rng.normal(0, 0.02, (len(gt), 3))
    c, rep = qc.BSpline.fit(t, y, num_control=40, angular_velocities=w, gyro_times=gt, gyro_weight=0.5, estimate_gyro_bias=True)
    assert rep.converged and rep.gyro_bias.shape == (3,)
    assert np.abs(rep.gyro_bias - b).max() < 2e-3
    _, rep0 = qc.BSpline.fit(t, y, num_control=40, angular_velocities=w, gyro_times=gt, gyro_weight=0.5)
    assert np.all(rep0.gyro_bias == 0) and rep0.rms_angular_velocity > rep.rms_angular_velocity


def test_torque_smoothing_and_option_errors():
    t, _, y = _truth_samples(300, 0.02, 8)
    _, ra = qc.BSpline.fit(t, y, num_control=40, smoothing=1e-2)
    _, rt = qc.BSpline.fit(t, y, num_control=40, smoothing=1e-2, energy="torque", inertia=[1.0, 2.0, 3.0])
    assert ra.converged and rt.converged and rt.cost != ra.cost
    with pytest.raises(ValueError, match="loss must be one of"):
        qc.BSpline.fit(t, y, num_control=10, loss="tukey")
    with pytest.raises(ValueError, match="loss_scale"):
        qc.BSpline.fit(t, y, num_control=10, loss="huber", loss_scale=0.0)
    with pytest.raises(ValueError, match="inertia"):
        qc.BSpline.fit(t, y, num_control=10, energy="torque")
    with pytest.raises(ValueError, match="inertia"):
        qc.BSpline.fit(t, y, num_control=10, smoothing=1.0, energy="torque", inertia=[1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match="gyro_times"):
        qc.BSpline.fit(t, y, num_control=10, gyro_times=t)
    with pytest.raises(ValueError, match=r"gyro_times\[3\]"):
        qc.BSpline.fit(t, y, num_control=10, angular_velocities=np.zeros((5, 3)), gyro_times=[0, 1, 2, 9.0, 9.5])
    with pytest.raises(ValueError, match="estimate_gyro_bias"):
        qc.BSpline.fit(t, y, num_control=10, estimate_gyro_bias=True)


@pytest.mark.parametrize("energy,inertia", [("acceleration", None), ("torque", [[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]])])
def test_energy_gradient_matches_finite_differences_of_the_energy(energy, inertia):
    """Central differences of the library's adaptive energy integral (not the Gauss–Legendre sum
    the gradient is of: they agree to ~1e-5 relative) under q_i ← q_i Exp(h e_j)."""
    from quatcurve import dynamics

    rng = np.random.default_rng(9)
    ctrl = R.from_rotvec(np.cumsum(rng.normal(0, 0.4, (8, 3)), axis=0))
    knots = np.r_[[0.0] * 4, [0.4, 0.9, 1.2, 1.7], [2.0] * 4]
    c = qc.BSpline(ctrl, 4, knots, keep_signs=True)
    g = dynamics.energy_gradient(c, energy, inertia)
    assert g.shape == (8, 3)

    def e(cc):
        return dynamics.acceleration_energy(cc) if inertia is None else dynamics.torque_energy(cc, inertia)

    h = 1e-5
    fd = np.zeros((8, 3))
    for i in range(8):
        for j in range(3):
            d = np.zeros(3)
            d[j] = h
            q = ctrl.as_quat()
            qp, qm = q.copy(), q.copy()
            qp[i] = (ctrl[i] * R.from_rotvec(d)).as_quat()
            qm[i] = (ctrl[i] * R.from_rotvec(-d)).as_quat()
            fd[i, j] = (e(qc.BSpline(R.from_quat(qp), 4, knots, keep_signs=True)) - e(qc.BSpline(R.from_quat(qm), 4, knots, keep_signs=True))) / (2 * h)
    print("relative gradient error", np.abs(g - fd).max() / np.abs(fd).max())
    assert np.abs(g - fd).max() < 2e-4 * np.abs(fd).max()  # measured 1.8e-5, 1.0e-5
    assert np.abs(fd).max() > 1e-2
    with pytest.raises(ValueError, match="explicit knots"):
        dynamics.energy_gradient(qc.BSpline(ctrl))

"""BSpline.fit(smoothing="auto"): λ by generalised cross-validation.

The effective degrees of freedom against a dense numpy computation with finite-difference
Jacobians, the single-axis case against the dense GCV of the scalar smoothing spline (the space
and objective of scipy's ``make_smoothing_spline``, which is checked to coincide), and the errors.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BSpline as SciBSpline
from scipy.interpolate import make_smoothing_spline
from scipy.spatial.transform import Rotation as R

import quatcurve as qc


def _samples(n, sigma, seed, axis_only=False):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0.0, 4.0, n))
    t[0], t[-1] = 0.0, 4.0
    if axis_only:
        rv = np.c_[0 * t, 0 * t, 0.8 * np.sin(1.3 * t) + 0.2 * t]
        rv[:, 2] += rng.normal(scale=sigma, size=n)
        return t, R.from_rotvec(rv)
    rv = np.c_[np.sin(1.1 * t), 0.6 * np.cos(0.7 * t), 0.3 * t]
    return t, R.from_rotvec(rv) * R.from_rotvec(rng.normal(scale=sigma, size=(n, 3)))


def _gauss_legendre_nodes(breaks, k):
    x, w = np.polynomial.legendre.leggauss(k)
    out_t, out_w = [], []
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b > a:
            out_t.append(0.5 * (a + b) + 0.5 * (b - a) * x)
            out_w.append(0.5 * (b - a) * w)
    return np.concatenate(out_t), np.concatenate(out_w)


def test_effective_dof_matches_a_dense_finite_difference_computation():
    t, y = _samples(40, 0.03, 1)
    knots = np.r_[[0.0] * 4, np.linspace(0, 4, 6)[1:-1], [4.0] * 4]
    lam = 3e-3
    c, rep = qc.BSpline.fit(t, y, knots=knots, smoothing=lam)
    ctrl = R.from_quat(np.asarray(c._args[0]))  # the fitted control rotations (scalar-last)
    n = len(ctrl)
    tq, wq = _gauss_legendre_nodes(np.unique(knots), 4)

    def residuals(rots):
        cc = qc.BSpline(rots, knots=knots, keep_signs=True)
        data = (cc(t).inv() * y).as_rotvec().ravel()  # Log(q(t_s)⁻¹ y_s), weights 1
        energy = (cc.angular_acceleration(tq) * np.sqrt(wq)[:, None]).ravel()
        return data, energy

    # central differences under q_i ← q_i Exp(h e_j)
    h = 1e-6
    q0 = ctrl.as_quat()
    jd = np.zeros((3 * len(t), 3 * n))
    je = np.zeros((3 * len(tq), 3 * n))
    for i in range(n):
        for j in range(3):
            e = np.zeros(3)
            e[j] = h
            qp, qm = q0.copy(), q0.copy()
            qp[i] = (R.from_quat(q0[i]) * R.from_rotvec(e)).as_quat()
            qm[i] = (R.from_quat(q0[i]) * R.from_rotvec(-e)).as_quat()
            (dp, ep), (dm, em) = residuals(R.from_quat(qp)), residuals(R.from_quat(qm))
            jd[:, 3 * i + j] = (dp - dm) / (2 * h)
            je[:, 3 * i + j] = (ep - em) / (2 * h)
    a = jd.T @ jd
    p = je.T @ je
    dense_dof = np.trace(np.linalg.solve(a + lam * p, a))
    assert rep.smoothing == lam
    assert abs(rep.effective_dof - dense_dof) < 1e-5 * dense_dof, (rep.effective_dof, dense_dof)
    # and the score from it: m·RSS/(m − tr H)², m = 3 per sample
    data, _ = residuals(ctrl)
    m = data.size
    assert abs(rep.gcv - m * (data @ data) / (m - dense_dof) ** 2) < 1e-6 * rep.gcv


def _scalar_gcv(t, yz, knots, lam):
    """Dense GCV of the scalar problem min Σ (y − f)² + λ∫f''² over the cubic splines on knots."""
    k = 3
    nb = len(knots) - k - 1
    x = SciBSpline.design_matrix(t, knots, k).toarray()
    tq, wq = _gauss_legendre_nodes(np.unique(knots), 4)
    d2 = np.stack([SciBSpline(knots, np.eye(nb)[i], k).derivative(2)(tq) for i in range(nb)], axis=1)
    omega = d2.T @ (wq[:, None] * d2)
    hat = x @ np.linalg.solve(x.T @ x + lam * omega, x.T)
    r = yz - hat @ yz
    m = len(t)
    return m * (r @ r) / (m - np.trace(hat)) ** 2


def test_single_axis_auto_matches_the_dense_scalar_gcv_and_scipy():
    t, y = _samples(60, 0.05, 7, axis_only=True)
    knots = np.r_[[t[0]] * 4, t[1:-1], [t[-1]] * 4]  # knots at every sample: scipy's space
    c, rep = qc.BSpline.fit(t, y, knots=knots, smoothing="auto")
    yz = y.as_rotvec()[:, 2]
    xs = np.linspace(np.log10(rep.smoothing) - 1.0, np.log10(rep.smoothing) + 1.0, 201)
    scores = [_scalar_gcv(t, yz, knots, 10.0**x) for x in xs]
    best = xs[int(np.argmin(scores))]
    assert xs[0] < best < xs[-1]
    # the off-axis directions of the 3-D linearisation shift the score a little: 0.05 decade
    assert abs(np.log10(rep.smoothing) - best) < 0.05, (np.log10(rep.smoothing), best)
    # the same objective as scipy's make_smoothing_spline at a fixed λ (the spaces coincide) ...
    s = make_smoothing_spline(t, yz, lam=rep.smoothing)
    tt = np.linspace(0, 4, 301)
    ours = c(tt).as_rotvec()
    assert np.abs(ours[:, 2] - s(tt)).max() < 1e-6 and np.abs(ours[:, :2]).max() < 1e-9
    # ... and scipy's own GCV choice gives nearly the same curve (well inside the noise)
    s_auto = make_smoothing_spline(t, yz)
    assert np.abs(ours[:, 2] - s_auto(tt)).max() < 0.1 * 0.05


def test_smoothing_argument_errors():
    t, y = _samples(30, 0.02, 3)
    with pytest.raises(ValueError, match="smoothing"):
        qc.BSpline.fit(t, y, num_control=6, smoothing="nonsense")
    for bad in (None, [1.0], True, 1j):
        with pytest.raises(TypeError, match="smoothing"):
            qc.BSpline.fit(t, y, num_control=6, smoothing=bad)
    with pytest.raises(ValueError, match="times"):
        qc.BSpline.fit(t[:4], y[:4], num_control=4, smoothing="auto")
    with pytest.raises(ValueError, match="smoothing"):
        qc.BSpline.fit(t, y, num_control=6, smoothing=-1.0)
    with pytest.raises(ValueError, match="smoothing"):
        qc.BSpline.fit(t, y, num_control=6, smoothing="auto", order=2)


def test_torque_smoothing_in_the_global_form_is_refused():
    t, y = _samples(30, 0.02, 4)
    with pytest.raises(ValueError, match="inertia.*local form"):
        qc.BSpline.fit(t, y, num_control=6, smoothing=1e-3, energy="torque", inertia=[1.0, 2.0, 3.0], form="global")
    # the local form takes it
    c, rep = qc.BSpline.fit(t, y, num_control=6, smoothing=1e-3, energy="torque", inertia=[1.0, 2.0, 3.0])
    assert rep.converged


def test_auto_report_fields_and_a_fixed_lambda():
    t, y = _samples(200, 0.03, 5)
    c, rep = qc.BSpline.fit(t, y, num_control=40, smoothing="auto")
    assert rep.converged and rep.smoothing > 0 and 6 < rep.effective_dof < 120 and np.isfinite(rep.gcv)
    # a fixed λ at the chosen one reproduces the fit and its report
    c2, rep2 = qc.BSpline.fit(t, y, num_control=40, smoothing=rep.smoothing)
    assert abs(rep2.effective_dof - rep.effective_dof) < 1e-6 * rep.effective_dof
    tt = np.linspace(0, 4, 101)
    assert (c(tt).inv() * c2(tt)).magnitude().max() < 1e-6

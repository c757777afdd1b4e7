"""Curve.jacobian over arrays of times: the batch equals the loop of single-time calls, the sparse
matrix is the dense blocks laid out by (time, derivative, component) rows, and it predicts finite
differences of the curve under q_i ← q_i·exp(δ_i/2)."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
import quatcurve.baselines as qb

RNG = np.random.default_rng(17)
CTRL = R.from_rotvec(np.cumsum(RNG.normal(size=(7, 3)) * 0.6, axis=0))
KNOTS = [0, 0, 0, 0, 0.8, 1.3, 2.0, 3, 3, 3, 3]


def curves():
    return {
        "bspline_knots": qc.BSpline(CTRL, knots=KNOTS),
        "bspline_knots_global": qc.BSpline(CTRL, knots=KNOTS, form="global"),
        "bspline_uniform": qc.BSpline(CTRL),
        "bspline_order3": qc.BSpline(CTRL, order=3),
        "bezier_degree6": qc.Bezier(CTRL),  # keeps a window of factors at its ends
        "piecewise_slerp": qc.PiecewiseSlerp(np.arange(7.0), CTRL),
        "hermite": qc.Hermite(CTRL[0], CTRL[1], [1, 0, 0], [0, 1, 0]),
        "clamped": qc.BSpline(CTRL, knots=KNOTS, extrapolate="clamp"),
        "extended": qc.BSpline(CTRL, knots=KNOTS, extrapolate="extend"),
    }


def times_for(c, n=17):
    a, b = c.domain
    t = np.r_[np.linspace(a, b, n), a, b, 0.5 * (a + b)]
    if c._kwargs.get("extrapolate") in ("clamp", "extend"):
        t = np.r_[t, a - 0.3, b + 0.4]
    return t


@pytest.mark.parametrize("name", list(curves()))
def test_array_is_the_loop_of_scalar_calls(name):
    c = curves()[name]
    order = 2 if c._kwargs.get("form") == "global" else 3
    t = times_for(c)
    idx, blocks = c.jacobian(t, order)
    k = idx.shape[-1]
    assert idx.shape == t.shape + (k,) and blocks.shape == t.shape + (k, order + 1, 3, 3)
    widened = 0
    for p, tp in enumerate(t):
        i1, b1 = c.jacobian(float(tp), order)
        assert np.all(np.diff(idx[p]) == 1)  # consecutive controls
        where = {int(i): a for a, i in enumerate(idx[p])}
        assert set(i1.tolist()) <= set(where)
        np.testing.assert_array_equal(blocks[p, [where[int(i)] for i in i1]], b1)
        rest = [a for i, a in where.items() if i not in set(i1.tolist())]
        widened += len(rest)
        assert not blocks[p, rest].any(), "added controls have zero blocks"
    if name == "bezier_degree6":
        assert widened > 0, "the case the widening is for"
    # any shape S: S + (k, ...), same numbers
    i2, b2 = c.jacobian(t[:20].reshape(4, 5), order)
    assert i2.shape == (4, 5, k) and b2.shape == (4, 5, k, order + 1, 3, 3)
    np.testing.assert_array_equal(b2.reshape(20, k, order + 1, 3, 3), blocks[:20])
    np.testing.assert_array_equal(i2.reshape(20, k), idx[:20])


def test_scalar_keeps_the_single_time_result():
    c = qc.BSpline(CTRL, knots=KNOTS)
    for t in (1.5, np.float64(1.5), np.array(1.5), 1.6):
        idx, blocks = c.jacobian(t, 2)
        assert idx.tolist() == [2, 3, 4, 5] and blocks.shape == (4, 3, 3, 3)
    assert c.jacobian(1, 2)[0].tolist() == [1, 2, 3, 4]
    np.testing.assert_array_equal(c.jacobian(np.array([1.5]), 2)[1][0], c.jacobian(1.5, 2)[1])


def test_sparse_matches_the_dense_blocks():
    c = qc.BSpline(CTRL)  # uniform: the indices count the two phantom ends
    t = np.linspace(0, 6, 9).reshape(3, 3)
    idx, blocks = c.jacobian(t, 2)
    J = c.jacobian(t, 2, sparse=True)
    assert isinstance(J, sp.csr_array)
    n_controls = len(CTRL) + 2
    assert J.shape == (9 * 3 * 3, 3 * n_controls)
    dense = J.toarray().reshape(9, 3, 3, n_controls, 3)  # (p, d, i, c, j)
    expect = np.zeros_like(dense)
    for p in range(9):
        for a, ci in enumerate(idx.reshape(9, -1)[p]):
            expect[p, :, :, ci, :] = blocks.reshape(9, -1, 3, 3, 3)[p, a]
    np.testing.assert_array_equal(dense, expect)
    # a scalar time: one time's rows
    Js = c.jacobian(1.3, 1, sparse=True)
    assert Js.shape == (6, 3 * n_controls)
    np.testing.assert_array_equal(Js.toarray(), c.jacobian(np.array([1.3]), 1, sparse=True).toarray())


def _perturbed(make, ctrl, delta):
    """The curve with q_i ← q_i·exp(δ_i/2) (δ_i physical), signs kept near the originals."""
    q = (ctrl * R.from_rotvec(delta)).as_quat()
    q0 = ctrl.as_quat()
    q[np.sum(q * q0, axis=1) < 0] *= -1
    return make(q)


@pytest.mark.parametrize("form, order", [("local", 3), ("global", 2)])
@pytest.mark.parametrize("kind", ["bspline", "bezier"])
def test_sparse_times_a_perturbation_is_the_finite_difference(kind, form, order):
    rng = np.random.default_rng(5)
    ctrl = R.from_rotvec(np.cumsum(rng.normal(size=(7, 3)) * 0.5, axis=0))
    if kind == "bspline":
        def make(q):
            return qc.BSpline(q, knots=KNOTS, form=form, keep_signs=True)
    else:
        def make(q):
            return qc.Bezier(q, times=(0.0, 2.0), form=form, keep_signs=True)
    c = make(ctrl.as_quat())
    a, b = c.domain
    t = np.r_[a, np.sort(rng.uniform(a, b, 12)), b]
    J = c.jacobian(t, order, sparse=True)
    delta = rng.normal(size=(7, 3))
    pred = (J @ delta.reshape(-1)).reshape(len(t), order + 1, 3)
    h = 1e-6
    plus, minus = _perturbed(make, ctrl, h * delta), _perturbed(make, ctrl, -h * delta)
    q0 = c(t)
    fd = np.empty_like(pred)
    fd[:, 0] = ((q0.inv() * plus(t)).as_rotvec() - (q0.inv() * minus(t)).as_rotvec()) / (2 * h)
    for d in range(1, order + 1):
        fd[:, d] = (plus(t, d) - minus(t, d)) / (2 * h)
    for d in range(order + 1):
        scale = 1 + np.abs(fd[:, d]).max()
        np.testing.assert_allclose(pred[:, d], fd[:, d], atol=1e-5 * scale, err_msg=f"derivative {d}")
    assert np.abs(pred[:, 1]).max() > 0.1, "the check sees a real rate change"


def test_errors_name_the_time_and_the_argument():
    c = qc.BSpline(CTRL, knots=KNOTS)
    with pytest.raises(ValueError, match=r"^t\[1, 2\] is not finite"):
        c.jacobian(np.array([[0.5, 1.0, 1.5], [0.1, 0.2, np.nan]]))
    with pytest.raises(ValueError, match=r"^t\[3\] = 7 is outside the domain"):
        c.jacobian([0.5, 1.0, 2.0, 7.0, 8.0], 1)
    with pytest.raises(ValueError, match=r"^t\[0\] = -1 is outside the domain"):
        c.jacobian([-1.0], 1, sparse=True)
    with pytest.raises(ValueError, match="order"):
        c.jacobian([0.5], 4)
    with pytest.raises(ValueError, match="order"):
        qc.BSpline(CTRL, knots=KNOTS, form="global").jacobian([0.5], 3)
    with pytest.raises(TypeError, match="^sparse must be True or False"):
        c.jacobian([0.5], 2, sparse="yes")
    with pytest.raises(TypeError, match="^order must be an int"):
        c.jacobian([0.5], 2.0)
    with pytest.raises(ValueError, match="^t is empty"):
        c.jacobian([])
    with pytest.raises(TypeError, match="^t must be a numeric array"):
        c.jacobian(np.array([True]))
    with pytest.raises(ValueError, match="no control-rotation Jacobian"):
        qb.Squad(np.arange(7.0), CTRL).jacobian([0.5, 1.0])
    with pytest.raises(MemoryError, match="jacobian"):
        c.jacobian(np.broadcast_to(1.0, (10**12,)))
    # nothing the caller passed is changed
    t = np.array([0.5, 1.5])
    c.jacobian(t, 2, sparse=True)
    assert t.tolist() == [0.5, 1.5]


def test_a_single_time_is_checked_as_before():
    c = qc.BSpline(CTRL, knots=KNOTS)
    with pytest.raises(ValueError, match=r"^t is not finite"):
        c.jacobian(float("nan"))
    with pytest.raises(TypeError, match=r"^t must be a real number"):
        c.jacobian("0.5")
    with pytest.raises(TypeError, match=r"^t must be a real number"):
        c.jacobian(np.array(1 + 2j))
    with pytest.raises(ValueError, match=r"outside the domain"):
        c.jacobian(np.float32(4.0))

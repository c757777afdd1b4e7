"""Every bad input raises ValueError (TypeError for wrong types) naming the argument and the
first offending index; nothing reaches the interpreter as a crash or a Rust panic."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatcurve as qc

from conftest import random_walk

Q = random_walk(6, seed=11).as_quat()


def with_row(i, value):
    q = Q.copy()
    q[i] = value
    return q


def bspline(**kw):
    return lambda: qc.BSpline(**kw)


NAN, INF = float("nan"), float("inf")

CONSTRUCTOR_VALUE_ERRORS = [
    # (id, callable, message regex)
    ("nan-rotation", lambda: qc.BSpline(with_row(2, [0, NAN, 0, 1])), r"^rotations\[2\] is not finite"),
    ("inf-rotation", lambda: qc.Bezier(with_row(1, [0, 0, INF, 1])), r"^rotations\[1\] is not finite"),
    ("zero-rotation", lambda: qc.PiecewiseSlerp(np.arange(6.0), with_row(3, 0.0)), r"^rotations\[3\] is a zero quaternion"),
    ("empty-rotations", lambda: qc.BSpline(np.empty((0, 4))), r"^rotations has 0 elements, at least 2"),
    ("n3-rotations", lambda: qc.BSpline(np.zeros((5, 3))), r"^rotations must have shape \(n, 4\).*got \(5, 3\).*from_rotvec"),
    ("1d-rotations", lambda: qc.Bezier([0, 0, 0, 1]), r"^rotations must have shape \(n, 4\)"),
    ("too-few-bspline", lambda: qc.BSpline(Q[:1]), r"^rotations has 1 elements, at least 2"),
    ("too-few-bezier", lambda: qc.Bezier(Q[:1]), r"^rotations has 1 elements, at least 2"),
    ("too-few-for-order", lambda: qc.BSpline(Q[:3], order=4, knots=np.arange(7.0)), r"^rotations has 3 elements, at least 4"),
    ("unsorted-times", lambda: qc.PiecewiseSlerp([0, 1, 0.5, 2, 3, 4], Q), r"^times must be strictly increasing: times\[2\] <= times\[1\]"),
    ("repeated-times", lambda: qc.PiecewiseSlerp([0, 1, 2, 2, 3, 4], Q), r"^times must be strictly increasing: times\[3\] <= times\[2\]"),
    ("nan-times", lambda: qc.PiecewiseSlerp([0, 1, 2, NAN, 3, 4], Q), r"^times\[3\] is not finite"),
    ("empty-times", lambda: qc.PiecewiseSlerp([], Q), r"^times has 0 elements, at least 2"),
    ("count-mismatch", lambda: qc.PiecewiseSlerp([0, 1, 2], Q), r"^rotations has 6 elements, expected 3"),
    ("bezier-times-equal", lambda: qc.Bezier(Q, times=(1.0, 1.0)), r"^times must be strictly increasing: times\[1\]"),
    ("bezier-times-nan", lambda: qc.Bezier(Q, times=(0.0, NAN)), r"^times\[1\] is not finite"),
    ("bezier-times-3", lambda: qc.Bezier(Q, times=(0.0, 1.0, 2.0)), r"^times must be \(t_start, t_end\)"),
    ("knots-too-few", lambda: qc.BSpline(Q, order=4, knots=np.arange(9.0)), r"^knots has 9 elements, expected 10"),
    ("knots-too-many", lambda: qc.BSpline(Q, order=3, knots=np.arange(10.0)), r"^knots has 10 elements, expected 9"),
    ("knots-decreasing", lambda: qc.BSpline(Q, order=4, knots=[0, 1, 2, 1.5, 4, 5, 6, 7, 8, 9]), r"^knots must be non-decreasing: knots\[3\] < knots\[2\]"),
    ("knots-nan", lambda: qc.BSpline(Q, order=4, knots=[0, 1, 2, 3, NAN, 5, 6, 7, 8, 9]), r"^knots\[4\] is not finite"),
    ("knots-repeated-inside", lambda: qc.BSpline(Q, order=3, knots=[0, 0, 0, 1, 1, 1, 2, 2, 2]), r"^knots\[5\]: knot repeated too often"),
    ("knots-empty-domain", lambda: qc.BSpline(Q[:4], order=4, knots=[0, 0, 0, 1, 1, 1, 1, 1]), r"^knots\[\d\]"),
    ("order-1", lambda: qc.BSpline(Q, order=1), r"^order = 1 is out of range \[2, 16\]"),
    ("order-17", lambda: qc.BSpline(Q, order=17), r"^order = 17 is out of range"),
    ("dt-zero", lambda: qc.BSpline(Q, dt=0.0), r"^dt: must be finite and positive"),
    ("t0-nan", lambda: qc.BSpline(Q, t0=NAN), r"^t0 is not finite"),
    ("form-bad", lambda: qc.BSpline(Q, form="world"), r"^form must be one of \('local', 'global'\)"),
    ("extrapolate-bad", lambda: qc.BSpline(Q, extrapolate="sideways"), r"^extrapolate must be one of"),
    ("hermite-zero", lambda: qc.Hermite([0, 0, 0, 0], Q[1], [0, 0, 0], [0, 0, 0]), r"^rot_a is a zero quaternion"),
    ("hermite-nan-b", lambda: qc.Hermite(Q[0], [0, NAN, 0, 1], [0, 0, 0], [0, 0, 0]), r"^rot_b is not finite"),
    ("hermite-omega-nan", lambda: qc.Hermite(Q[0], Q[1], [0, NAN, 0], [0, 0, 0]), r"^omega_a\[1\] is not finite"),
    ("hermite-omega-shape", lambda: qc.Hermite(Q[0], Q[1], [0, 0, 0], [0, 0]), r"^omega_b must have shape \(3,\)"),
    ("hermite-rot-shape", lambda: qc.Hermite(Q[:2], Q[1], [0, 0, 0], [0, 0, 0]), r"^rot_a must have shape \(4,\)"),
    ("hermite-multi-rotation", lambda: qc.Hermite(Rotation.from_quat(Q[:2]), Q[1], [0, 0, 0], [0, 0, 0]), r"^rot_a must be a single rotation"),
    ("ragged", lambda: qc.BSpline([[0, 0, 0, 1], [0, 0, 1]]), r"^rotations could not be read as an array"),
]


@pytest.mark.parametrize("make,pattern", [c[1:] for c in CONSTRUCTOR_VALUE_ERRORS],
                         ids=[c[0] for c in CONSTRUCTOR_VALUE_ERRORS])
def test_constructor_value_errors(make, pattern):
    with pytest.raises(ValueError, match=pattern):
        make()


CONSTRUCTOR_TYPE_ERRORS = [
    ("string-rotations", lambda: qc.BSpline("abc")),
    ("object-rotations", lambda: qc.BSpline([[None, 0, 0, 1], [0, 0, 0, 1]])),
    ("order-float", lambda: qc.BSpline(Q, order=4.0)),
    ("order-bool", lambda: qc.BSpline(Q, order=True)),
    ("form-int", lambda: qc.BSpline(Q, form=1)),
    ("revolutions-float", lambda: qc.Hermite(Q[0], Q[1], [0, 0, 0], [0, 0, 0], revolutions=1.5)),
    ("times-string", lambda: qc.PiecewiseSlerp(["a", "b"], Q[:2])),
    ("knots-string", lambda: qc.BSpline(Q, knots="0123456789")),
]


@pytest.mark.parametrize("make", [c[1] for c in CONSTRUCTOR_TYPE_ERRORS], ids=[c[0] for c in CONSTRUCTOR_TYPE_ERRORS])
def test_constructor_type_errors(make):
    with pytest.raises(TypeError):
        make()


C = qc.BSpline(Q)  # domain [0, 5]

EVAL_VALUE_ERRORS = [
    ("t-nan", lambda: C.as_quat([0.0, 1.0, 2.0, NAN]), r"^t\[3\] is not finite"),
    ("t-inf", lambda: C(np.array([0.0, -INF]), 1), r"^t\[1\] is not finite"),
    ("t-scalar-nan", lambda: C(NAN), r"^t\[0\] is not finite"),
    ("t-out-of-domain", lambda: C.angular_velocity([1.0, 5.5, 7.0]), r"^t\[1\] = 5.5 is outside the domain \[0, 5\]"),
    ("t-out-2d", lambda: C.as_quat([[0.0, 1.0], [2.0, -1.0]]), r"^t\[1, 1\] = -1 is outside the domain"),
    ("t-empty", lambda: C.as_quat([]), r"^t is empty"),
    ("order-4", lambda: C([0.0], 4), r"^order = 4 is out of range \[0, 3\]"),
    ("order-negative", lambda: C.quat_derivative([0.0], -1), r"^order = -1 is out of range"),
    ("rate-frame-bad", lambda: C.angular_velocity([0.0], frame="global"), r"^frame must be one of \('body', 'world'\)"),
    ("kinematics-order", lambda: C.kinematics([0.0], 5), r"^order = 5 is out of range"),
]


@pytest.mark.parametrize("call,pattern", [c[1:] for c in EVAL_VALUE_ERRORS], ids=[c[0] for c in EVAL_VALUE_ERRORS])
def test_eval_value_errors(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()


EVAL_TYPE_ERRORS = [
    ("t-string", lambda: C.as_quat("0.5")),
    ("t-strings", lambda: C.as_quat(["0.5", "1"])),
    ("t-rotation", lambda: C.as_quat(Rotation.identity())),
    ("t-none", lambda: C(None)),
    ("order-float", lambda: C([0.0], 1.0)),
    ("order-string", lambda: C([0.0], "1")),
    ("frame-none", lambda: C.angular_velocity([0.0], frame=None)),
]


@pytest.mark.parametrize("call", [c[1] for c in EVAL_TYPE_ERRORS], ids=[c[0] for c in EVAL_TYPE_ERRORS])
def test_eval_type_errors(call):
    with pytest.raises(TypeError):
        call()


FRAME_IS_NOT_FORM = [
    ("bezier", lambda: qc.Bezier(Q, frame="global")),
    ("hermite", lambda: qc.Hermite(Q[0], Q[1], frame="global")),
    ("bspline", lambda: qc.BSpline(Q, frame="global")),
    ("slerp", lambda: qc.PiecewiseSlerp(np.arange(6.0), Q, frame="local")),
    ("interpolate", lambda: qc.BSpline.interpolate(np.arange(6.0), Q, frame="global")),
    ("fit", lambda: qc.BSpline.fit(np.arange(6.0), Q, num_control=4, frame="global")),
    ("hermite-spline", lambda: qc.HermiteSpline(np.arange(6.0), Q, frame="global")),
    ("motion", lambda: qc.RigidMotion.bezier(np.zeros((6, 3)), Q, frame="global")),
]


@pytest.mark.parametrize("make", [c[1] for c in FRAME_IS_NOT_FORM], ids=[c[0] for c in FRAME_IS_NOT_FORM])
def test_frame_passed_to_a_constructor_names_form(make):
    with pytest.raises(TypeError, match=r"got frame='(global|local)'.*construction form is form='local' or form='global'"):
        make()


def test_quaternions_of_extreme_size_are_accepted_and_bad_rows_still_named():
    # Squared norms that overflow (1e200) or underflow (1e-200) take the row-by-row check; the
    # rotations are valid and the curve is the one of the normalised quaternions.
    q = Q.copy()
    q[1] *= 1e200
    q[4] *= 1e-200
    c, c0 = qc.BSpline(q), qc.BSpline(Q)
    t = np.linspace(0, 5, 41)
    assert np.abs(np.abs(np.sum(c(t).as_quat() * c0(t).as_quat(), axis=1)) - 1).max() < 1e-12
    for bad, i, pattern in [([0, NAN, 0, 1], 3, "is not finite"), ([0, 0, 0, 0], 5, "is a zero quaternion")]:
        qb = q.copy()
        qb[i] = bad
        with pytest.raises(ValueError, match=rf"^rotations\[{i}\] {pattern}"):
            qc.BSpline(qb)


def test_native_layer_rejects_bad_input_without_panicking():
    """The native functions called directly (skipping the Python checks) still raise
    ValueError / TypeError, never a Rust panic."""
    from quatcurve import _native

    q = np.ascontiguousarray(Q)
    bad = [
        (lambda: _native.bspline_uniform(np.zeros((3, 4)), 4, 0.0, 1.0), ValueError, r"rotations\[0\] is a zero"),
        (lambda: _native.bspline_uniform(q[:, :3].copy(), 4, 0.0, 1.0), ValueError, r"shape \(n, 4\)"),
        (lambda: _native.bspline_uniform(q, 4, 0.0, NAN), ValueError, "dt"),
        (lambda: _native.bspline_knots(q, 40, np.arange(46.0)), ValueError, "order"),
        (lambda: _native.bezier(q, 1.0, 0.0), ValueError, "times"),
        (lambda: _native.hermite(q[0], q[1], np.zeros(2), np.zeros(3), 0.0, 1.0), ValueError, "omega_a"),
        (lambda: _native.piecewise_slerp(np.array([0.0, 0.0]), q[:2]), ValueError, r"times\[1\]"),
        (lambda: _native.bezier(q, 0.0, 1.0, "sideways"), ValueError, "form"),
        (lambda: _native.bezier(q.astype(np.float32), 0.0, 1.0), TypeError, None),
        (lambda: _native.bezier("x", 0.0, 1.0), TypeError, None),
    ]
    for make, exc, pattern in bad:
        with pytest.raises(exc, match=pattern):
            make()
    c = _native.bspline_uniform(q, 4, 0.0, 1.0)
    for call, exc in [
        (lambda: c.eval(np.array([0.0, 99.0])), ValueError),
        (lambda: c.derivative(np.array([0.0]), 0), ValueError),
        (lambda: c.derivative(np.array([0.0]), 7), ValueError),
        (lambda: c.derivative_at(0.0, 0), ValueError),  # a rate starts at order 1
        (lambda: c.derivative_at(0.0, 7), ValueError),
        (lambda: c.kinematics(np.array([0.0]), 4), ValueError),
        (lambda: c.quat_derivative(np.array([0.0]), 9), ValueError),
        (lambda: c.eval(np.array([1, 2])), TypeError),  # int array: the Python layer converts
    ]:
        with pytest.raises(exc):
            call()
    # Empty and 0-d arrays are fine at this level.
    assert c.eval(np.empty((0,))).shape == (0, 4)
    assert c.eval(np.array(1.0)).shape == (4,)


def test_garbage_in_a_subprocess_never_crashes_the_interpreter():
    """Feeds many random malformed inputs in a child interpreter: it must exit normally."""
    code = r"""
import numpy as np, quatcurve as qc
rng = np.random.default_rng(0)
vals = [np.nan, np.inf, -np.inf, 0.0, 1e308, -1e308, 1e-320, 1.0, -1.0]
n_ok = n_err = 0
for i in range(400):
    n = int(rng.integers(0, 6))
    q = rng.choice(vals, size=(n, 4)) if i % 2 else rng.normal(size=(n, 4))
    t = rng.choice(vals + [0.5, 2.0], size=int(rng.integers(0, 5)))
    order = int(rng.integers(2, 6))
    for make in (lambda: qc.BSpline(q, order=order), lambda: qc.Bezier(q),
                 lambda: qc.BSpline(q, order=order, knots=np.sort(rng.choice(vals[:-1] + [0.0, 1.0], size=n + order))),
                 lambda: qc.PiecewiseSlerp(np.sort(rng.normal(size=n)), q),
                 lambda: qc.Hermite(q[0] if n else q, q[-1] if n else q, rng.choice(vals, 3), [0, 0, 0])):
        try:
            c = make()
            c.kinematics(t, 3)
            n_ok += 1
        except (ValueError, TypeError):
            n_err += 1
print(n_ok, n_err)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    n_ok, n_err = map(int, r.stdout.split())
    assert n_ok + n_err == 2000 and n_err > 0

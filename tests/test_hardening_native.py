"""Issue 16 at the bindings (`quatcurve._native`): oversize outputs are MemoryError, integer
arguments out of range are ValueError naming the argument, no PanicException ever reaches
Python, long batches stop on Ctrl-C, and the high-degree Bernstein basis is exact."""

import signal
import time
from fractions import Fraction

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

from quatcurve import _native as n

Q = R.random(50, random_state=1).as_quat()
T = np.linspace(0.0, 1.0, 50)
# 10^10 times without the memory: a read-only broadcast view (its copy and the outputs are what
# the bindings must refuse before allocating).
HUGE = np.broadcast_to(np.float64(0.5), (10**10,))


def curve():
    return n.bspline_uniform(Q[:6])


def motion():
    return n.motion_bspline_uniform(np.zeros((6, 3)), Q[:6])


@pytest.mark.parametrize(
    "call",
    [
        lambda: curve().eval(HUGE),
        lambda: curve().derivative(HUGE, 1),
        lambda: curve().kinematics(HUGE, 3),
        lambda: curve().quat_derivative(HUGE, 2),
        lambda: motion().kinematics(HUGE, 2),
        lambda: n.position_bspline_uniform(np.zeros((6, 3))).eval(HUGE, 1),
        lambda: n.bernstein_basis_values(3, 0.0, 1.0, HUGE),
        lambda: n.torque(curve(), HUGE),
    ],
)
def test_oversize_outputs_are_memory_errors(call):
    with pytest.raises(MemoryError):
        call()


@pytest.mark.parametrize(
    "kwargs, arg",
    [
        (dict(num_control=2**62), "times"),
        (dict(num_control=10**12), "times"),
        (dict(num_control=10**7, smoothing=1.0), "num_control"),
        (dict(num_control=10**7, angular_velocities=np.zeros((50, 3))), "num_control"),
    ],
)
def test_fit_control_counts_are_checked_before_allocating(kwargs, arg):
    with pytest.raises(ValueError, match=arg):
        n.bspline_fit(T, Q, 4, **kwargs)


@pytest.mark.parametrize(
    "call, arg",
    [
        (lambda: n.bspline_uniform(Q[:5], -1), "order"),
        (lambda: n.bspline_knots(Q[:5], -4, np.arange(9.0)), "order"),
        (lambda: n.bspline_fit(T, Q, 4, num_control=-3), "num_control"),
        (lambda: n.bspline_fit(T, Q, 4, num_control=10, max_iterations=-1), "max_iterations"),
        (lambda: n.bspline_interpolate(T[:5], Q[:5], 4, "natural", [0, 0, 0], "natural", [0, 0, 0], max_iterations=-2), "max_iterations"),
        (lambda: curve().derivative(np.array([0.5]), -1), "order"),
        (lambda: curve().kinematics(np.array([0.5]), 2**70), "order"),
        (lambda: curve().quat_derivative(np.array([0.5]), -1), "order"),
        (lambda: curve().jacobian(0.5, -1), "order"),
        (lambda: n.hermite(Q[0], Q[1], np.zeros(3), np.zeros(3), 0.0, 1.0, 2**40), "revolutions"),
        (lambda: n.bernstein_basis_values(-2, 0.0, 1.0, np.array([0.5])), "degree"),
        (lambda: n.bspline_basis_values(4, np.arange(9.0), -5, np.array([0.5])), "num_controls"),
        (lambda: n.peak_acceleration(curve(), -1), "samples"),
        (lambda: n.peak_torque(curve(), None, -1), "samples"),
        (lambda: motion().kinematics(np.array([0.5]), -1), "order"),
        (lambda: n.position_bspline_uniform(np.zeros((6, 3)), -4), "order"),
        (lambda: n.callable_curve(lambda t, o=0: None, np.array([0.0, 1.0]), -1), "max_order"),
        (lambda: curve().derivative_at(0.5, -1), "order"),
        (lambda: curve().derivative_at(0.5, 0), "order"),
        (lambda: curve().bench_rust_batch(np.array([0.5]), 0, -1), "repeats"),
        (lambda: curve().bench_rust_batch(np.array([0.5]), 0, 10**18), "repeats"),
    ],
)
def test_integers_out_of_range_name_the_argument(call, arg):
    with pytest.raises(ValueError, match=arg):
        call()


def test_non_integer_counts_are_type_errors_naming_the_argument():
    with pytest.raises(TypeError, match="order"):
        n.bspline_uniform(Q[:5], 2.5)
    # numpy integers are integers
    assert n.bspline_uniform(Q[:5], np.int64(4)).domain() == (0.0, 4.0)


NASTY = [np.nan, np.inf, -np.inf, 0.0, -0.0, 5e-324, 1e-310, 1e-300, 1e300, 1e308, -1e308]


def _calls():
    """Constructors and evaluators driven with non-finite, subnormal and huge numbers."""
    for x in NASTY:
        yield lambda x=x: n.bezier(Q[:4], 0.0, x).eval(np.array([0.0]))
        yield lambda x=x: n.bezier(Q[:5] * x, 0.0, 1.0).kinematics(np.array([0.5]), 3)
        yield lambda x=x: n.hermite(Q[0], Q[1], np.array([x, 0, 0]), np.zeros(3), 0.0, 1.0).eval(np.array([0.5]))
        yield lambda x=x: n.piecewise_slerp(np.array([0.0, x]), Q[:2]).eval(np.array([x / 2]))
        yield lambda x=x: n.bspline_uniform(Q[:5], 4, x, 1.0).eval(np.array([x]))
        yield lambda x=x: n.bspline_uniform(Q[:5], 4, 0.0, x).kinematics(np.array([0.0]), 3)
        yield lambda x=x: n.bspline_knots(Q[:4], 2, np.array([-x, -x, -x / 10, x / 10, x, x])).kinematics(np.array([0.0]), 1)
        yield lambda x=x: curve().eval(np.array([x]))
        yield lambda x=x: n.hermite_spline(T[:5], Q[:5], np.full((5, 3), x)).eval(T[:5])
        yield lambda x=x: n.bspline_interpolate(T[:5], Q[:5], 4, "clamped", [x, 0, 0], "natural", [0, 0, 0])
        yield lambda x=x: n.bspline_fit(T, Q, 4, num_control=10, smoothing=x)
        yield lambda x=x: n.bspline_fit(T, Q, 4, num_control=10, angular_velocities=np.full((50, 3), x))
        yield lambda x=x: n.bspline_fit(T, Q, 4, num_control=10, gyro_weight=x, angular_velocities=np.zeros((50, 3)))
        yield lambda x=x: n.position_bezier(np.full((4, 3), x), 0.0, 1.0).eval(np.array([0.5]), 3)
        yield lambda x=x: n.motion_bspline_uniform(np.full((6, 3), x), Q[:6]).kinematics(np.array([0.5]), 3)
        yield lambda x=x: n.squad(np.array([0.0, 1.0, x]), Q[:3]).eval(np.array([0.5]))
        yield lambda x=x: n.acceleration_energy(curve(), x)
    for k in [-(2**63), -1, 2**31, 2**63, 2**64, 10**30]:
        yield lambda k=k: n.bspline_uniform(Q[:5], k)
        yield lambda k=k: curve().kinematics(np.array([0.5]), k)
        yield lambda k=k: n.bspline_fit(T, Q, 4, num_control=k, smoothing=1.0)
        yield lambda k=k: n.hermite(Q[0], Q[1], np.zeros(3), np.zeros(3), 0.0, 1.0, k)


@pytest.mark.parametrize("call", list(_calls()))
def test_no_panic_exception_and_no_silent_nan(call):
    try:
        out = call()
    except (ValueError, TypeError, MemoryError):
        return
    except BaseException as e:  # a PanicException derives from BaseException
        pytest.fail(f"{type(e).__name__}: {e}")
    # Whatever is returned holds finite unit quaternions where it holds quaternions.
    arrays = out if isinstance(out, tuple) else (out,)
    for a in arrays:
        if isinstance(a, np.ndarray) and a.shape[-1:] == (4,):
            assert np.isfinite(a).all(), a
            assert np.allclose(np.linalg.norm(a, axis=-1), 1.0), a


@pytest.fixture
def alarm_interrupts():
    """`arm(seconds)`: SIGALRM after `seconds`, handled as Ctrl-C is (KeyboardInterrupt). A real
    signal, like Ctrl-C: its C handler only sets a flag, which the batch's checks must see
    (a Python thread could not call `_thread.interrupt_main` while the batch holds the GIL)."""

    def on_alarm(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, on_alarm)
    yield lambda seconds: signal.setitimer(signal.ITIMER_REAL, seconds)
    signal.setitimer(signal.ITIMER_REAL, 0)
    signal.signal(signal.SIGALRM, old)


@pytest.mark.parametrize("detached", [False, True])
def test_ctrl_c_interrupts_a_long_batch(detached, alarm_interrupts):
    """An interrupt stops a long evaluation inside the call: it raises KeyboardInterrupt and
    returns nothing. (Without the checks the call would run to its end, return, and the
    interrupt would fire only afterwards, in the sleep.) Below DETACH_MIN times the batch holds
    the interpreter; above it runs detached. Each call is seconds of work: a high-degree
    Bézier, order-3 kinematics."""
    if detached:
        b, m = n.bezier(R.random(3001, random_state=3).as_quat(), 0.0, 1.0), 40 * n.DETACH_MIN
    else:
        b, m = n.bezier(R.random(20001, random_state=3).as_quat(), 0.0, 1.0), n.DETACH_MIN - 1
    t = np.linspace(0.0, 1.0, m)
    result = None
    alarm_interrupts(0.3)
    try:
        result = b.kinematics(t, 3)
        time.sleep(30)  # a pending interrupt fires here if the call ran to its end
    except KeyboardInterrupt:
        pass
    assert result is None, "the call completed instead of being interrupted"


def _exact_cumulative(deg, i, num, den):
    """β̃_{i,n}(u) at u = num/den exactly (integers): Σ_{j≥i} C(n,j) num^j (den−num)^(n−j) / den^n."""
    total, c = 0, 1
    for j in range(0, deg + 1):
        if j > 0:
            c = c * (deg - j + 1) // j
        if j >= i:
            total += c * num**j * (den - num) ** (deg - j)
    return Fraction(total, den**deg)


@pytest.mark.parametrize("deg", [30, 2000, 4000])
def test_bernstein_basis_matches_exact_sums_at_high_degree(deg):
    """The cumulative Bernstein rows against exact rational sums at u = 3/8 (exact in binary):
    absolute error below 1e-14 everywhere, relative error below 1e-11 for values above 1e-280
    (deep in the tails, where the old de Casteljau evaluation underflowed or took O(n²))."""
    rows = n.bernstein_basis_values(deg, 0.0, 1.0, np.array([0.375]))[0]
    mode = int(0.375 * deg)
    sigma = max(1, int(np.sqrt(deg * 0.375 * 0.625)))
    picks = sorted({1, mode - 30 * sigma, mode - 3 * sigma, mode, mode + 1, mode + 3 * sigma, mode + 30 * sigma, deg} & set(range(1, deg + 1)))
    for i in picks:
        exact = _exact_cumulative(deg, i, 3, 8)
        got = rows[i]
        assert abs(Fraction(got) - exact) < Fraction(1, 10**14), (i, got, float(exact))
        if exact > Fraction(1, 10**280):
            assert abs(Fraction(got) - exact) / exact < Fraction(1, 10**11), (i, got, float(exact))


def test_one_time_calls_are_the_batch_ones():
    """``eval_at`` / ``derivative_at`` (a float time) give the batch's numbers for that time, bit
    for bit, in its shapes (``stacked``: ``(1, 4)``), and its errors naming ``t[0]``, as does a
    callable curve's own error."""
    c = curve()
    for t in (0.0, 0.37, 2.5, 5.0):
        t0 = np.asarray(t)
        for sf in (False, True):
            assert np.array_equal(c.eval_at(t, sf), c.eval(t0, sf)) and c.eval_at(t, sf).shape == (4,)
        assert c.eval_at(t, False, True).shape == (1, 4) and np.array_equal(c.eval_at(t, False, True)[0], c.eval(t0))
        for order in (1, 2, 3):
            for world in (False, True):
                got = c.derivative_at(t, order, world)
                assert got.shape == (3,) and np.array_equal(got, c.derivative(t0, order, world))
    for bad, msg in [(np.nan, r"t\[0\] is not finite"), (7.5, r"t\[0\] = 7.5 is outside")]:
        with pytest.raises(ValueError, match=msg):
            c.eval_at(bad)
        with pytest.raises(ValueError, match=msg):
            c.derivative_at(bad, 1)
    with pytest.raises(ValueError, match="order"):
        c.derivative_at(0.5, 4)

    def broken(t, order=0):
        raise ZeroDivisionError("from the callable")

    with pytest.raises(ZeroDivisionError, match="from the callable"):
        n.callable_curve(broken, np.array([0.0, 1.0]), 2).eval_at(0.5)

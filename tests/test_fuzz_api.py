"""Fuzzing the public Python API (hypothesis): every constructor and evaluator, given arrays of any
shape and dtype, magnitudes from subnormal to 1e308, NaN and infinity, odd orders, knots and flags,
either returns finite unit quaternions / finite rates of the documented shape, or raises
ValueError / TypeError / MemoryError whose message names an argument of that call; and it never
changes the arrays it was given.

Bounded by the hypothesis profile of conftest.py (``QUATCURVE_FUZZ=long`` for a long run).
"""

import inspect
import re

import numpy as np
import pytest
from hypothesis import Phase, assume, given, note, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import baselines as qb
from quatcurve import dynamics

# -- strategies ---------------------------------------------------------------------------------

#: Magnitudes the Python layer must pass on or refuse by name (NaN, infinity, zero, big, small).
EDGES = [0.0, -0.0, 1e-8, 1.0, 3.0, 1e6, float("nan"), float("inf"), float("-inf")]
#: Magnitudes at the edge of float range: spans, rates and knots the core must represent or
#: refuse (subnormal spans, 1e300 rates); drawn only by the ``extreme`` tests below.
EXTREMES = [5e-324, 1e-310, 1e-300, 1e-160, 1e160, 1e300, 1e308, -1e308]
DTYPES = [np.float64, np.float32, np.float16, np.int64, np.int8, np.uint8, np.bool_]


def reals(extreme=False):
    """Floats biased towards the edge cases above (``extreme``: up to float range)."""
    moderate = st.floats(-1e6, 1e6).map(lambda v: v if v == 0 or abs(v) >= 1e-6 else 1e-6)
    plain = st.floats(allow_nan=True, allow_infinity=True, width=64) if extreme else moderate
    return st.one_of(plain, st.sampled_from(EDGES + (EXTREMES if extreme else [])))


def walk(n, step, seed):
    """``n`` unit quaternions (scalar-last), each about ``step`` rad from the previous one."""
    rng = np.random.default_rng(seed)
    rv = np.cumsum(rng.normal(scale=step, size=(n, 3)), axis=0)
    return Rotation.from_rotvec(rv).as_quat()


@st.composite
def damaged(draw, base, extreme=False):
    """``base`` (an array), sometimes with entries replaced by edge values, rows zeroed, cast to
    another dtype, reshaped or transposed: what a careless caller passes."""
    a = np.array(base, dtype=float)
    kind = draw(st.sampled_from(["keep", "keep", "values", "zero-row", "dtype", "shape", "list", "scale"]))
    if kind == "values" and a.size:
        for _ in range(draw(st.integers(1, 3))):
            a.flat[draw(st.integers(0, a.size - 1))] = draw(reals(extreme))
    elif kind == "zero-row" and a.ndim == 2 and len(a):
        a[draw(st.integers(0, len(a) - 1))] = 0.0
    elif kind == "dtype":
        with np.errstate(all="ignore"):
            a = a.astype(draw(st.sampled_from(DTYPES)))
    elif kind == "shape":
        a = draw(st.sampled_from([a.reshape(-1), a[..., :-1] if a.ndim else a, a[None], a.T, a[:0], a[:1]]))
    elif kind == "list":
        return a.tolist()
    elif kind == "scale":
        with np.errstate(all="ignore"):
            a = a * draw(st.sampled_from([1e-300, 1e-160, 1e160, 1e300] if extreme else [1e-6, 1e3, -2.0]))
    return a


@st.composite
def quats(draw, min_n=2, max_n=8, extreme=False):
    n = draw(st.integers(min_n, max_n))
    step = draw(st.sampled_from([0.0, 1e-9, 0.3, 1.5, 3.1]))
    return draw(damaged(walk(n, step, draw(st.integers(0, 2**16))), extreme))


@st.composite
def times_for(draw, n, extreme=False):
    """``n`` times: increasing with spans from 1e-3 to 1e3 (``extreme``: subnormal to 1e300),
    sometimes damaged."""
    t0 = draw(st.sampled_from([0.0, -1.0, 1e3] + ([1e-300, 1e8, -1e308, 1e300] if extreme else [])))
    span = draw(st.sampled_from([1e-3, 0.5, 1.0, 7.0, 1e3] + ([1e-310, 1e-300, 1e-12, 1e12, 1e300] if extreme else [])))
    t = t0 + span * np.cumsum(np.r_[0.0, draw(hnp.arrays(np.float64, max(n - 1, 0), elements=st.floats(0.1, 1.0)))])
    return draw(damaged(t, extreme))


def vec3s(n, extreme=False):
    scale = st.sampled_from([0.0, 1.0, 30.0] + ([1e-300, 1e160, 1e300] if extreme else [1e3]))
    return st.builds(lambda s, seed: s * np.random.default_rng(seed).normal(size=(n, 3)), scale,
                     st.integers(0, 2**16)).flatmap(lambda a: damaged(a, extreme))


flags = st.one_of(st.booleans(), st.sampled_from([np.bool_(True), np.bool_(False), "no", 0, 1, None, 2.5]))
forms = st.sampled_from(["local", "global", "world", 3, None])
extrapolates = st.sampled_from(["raise", "clamp", "extend", "wrap", "sideways", None])
orders = st.one_of(st.integers(-2, 18), st.sampled_from([4.0, 2**70, True, np.int64(3)]))


# -- checks -------------------------------------------------------------------------------------
def snapshot(args):
    return [np.array(a, copy=True) if isinstance(a, np.ndarray) else None for a in args]


def unchanged(args, before):
    for a, b in zip(args, before):
        if b is not None:
            assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=True), \
                "an argument array was changed by the call"


def names_of(fn):
    return [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]


def call(fn, *args, **kwargs):
    """``fn(*args, **kwargs)``, or ``None`` when it raised an accepted error naming one of its
    arguments (``ValueError``, ``TypeError``, ``MemoryError``); the arrays given are checked to be
    unchanged either way."""
    arrays = list(args) + list(kwargs.values())
    before = snapshot(arrays)
    names = names_of(fn)
    try:
        out = fn(*args, **kwargs)
    except (ValueError, TypeError, MemoryError) as e:
        msg = str(e)
        note(f"{type(e).__name__}: {msg}")
        assert any(re.search(rf"(?<![A-Za-z_]){re.escape(n)}(?![A-Za-z_])", msg) for n in names), \
            f"{type(e).__name__} names no argument of {fn.__qualname__}{tuple(names)}: {msg}"
        out = None
    unchanged(arrays, before)
    return out


def check_curve(c, extra_times=()):
    """A built curve evaluates to finite unit quaternions and finite rates of the documented shapes
    inside its domain (a ValueError naming ``t`` is accepted, e.g. rates beyond float range)."""
    a, b = c.domain
    assert np.isfinite(a) and np.isfinite(b) and a < b, f"domain {c.domain}"
    ts = np.linspace(a, b, 7)
    assert np.all((ts >= a) & (ts <= b))
    for t in [ts, ts[2], ts.reshape(7, 1), *extra_times]:
        shape = np.shape(t)
        q = call(c.as_quat, t)
        if q is not None:
            assert q.shape == shape + (4,)
            assert np.isfinite(q).all(), f"non-finite quaternion at t = {t}"
            assert np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-9), f"non-unit quaternion at t = {t}"
            r = c(t)
            assert r.single == (shape == ()) and len(r.as_quat().reshape(-1, 4)) == max(1, int(np.prod(shape)))
        for order in (1, 2, 3):
            w = call(c, t, order)
            if w is not None:
                assert w.shape == shape + (3,) and np.isfinite(w).all(), f"order {order} rate at t = {t}: {w}"
        k = call(c.kinematics, t, 3, "world")
        if k is not None:
            assert k.q.shape == shape + (4,) and k.jerk.shape == shape + (3,)
            assert all(np.isfinite(x).all() for x in k)
        d = call(c.quat_derivative, t, 2)
        if d is not None:
            assert d.shape == shape + (4,) and np.isfinite(d).all()
        if not type(c).__module__.endswith("baselines"):  # cumulative curves have Jacobians
            j = call(c.jacobian, t, 2)
            if j is not None and shape != ():
                idx, blocks = j
                assert idx.shape[:-1] == shape and blocks.shape == idx.shape + (3, 3, 3)
                sp = call(c.jacobian, t, 1, sparse=True)
                if sp is not None:
                    assert sp.shape[0] == int(np.prod(shape)) * 6 and sp.shape[1] % 3 == 0


def construct(fn, *args, **kwargs):
    c = call(fn, *args, **kwargs)
    if c is not None:
        check_curve(c)
    return c


# -- constructors: one builder per public constructor, drawing its arguments -----------------------
def build_bezier(data, x):
    construct(qc.Bezier, data.draw(quats(1, 12, x)), times=data.draw(st.tuples(reals(x), reals(x))),
              form=data.draw(forms), extrapolate=data.draw(extrapolates), scalar_first=data.draw(flags),
              keep_signs=data.draw(flags))


def build_hermite(data, x):
    q, w = data.draw(quats(2, 2, x)), data.draw(vec3s(2, x))
    qa, qb_ = (q[0], q[1]) if isinstance(q, np.ndarray) and q.ndim == 2 and len(q) >= 2 else (q, q)
    wa, wb = (w[0], w[1]) if isinstance(w, np.ndarray) and w.ndim == 2 and len(w) >= 2 else (w, w)
    rev = data.draw(st.one_of(st.integers(-3, 3), st.sampled_from([2**31, -2**40, 10**30, 1.0, "2"])))
    construct(qc.Hermite, qa, qb_, wa, wb, times=data.draw(st.tuples(reals(x), reals(x))), revolutions=rev,
              form=data.draw(forms))


def build_bspline_uniform(data, x):
    construct(qc.BSpline, data.draw(quats(1, 10, x)), order=data.draw(orders), t0=data.draw(reals(x)),
              dt=data.draw(reals(x)), form=data.draw(forms), extrapolate=data.draw(extrapolates))


def build_bspline_knots(data, x):
    q, order = data.draw(quats(2, 10, x)), data.draw(st.integers(1, 7))
    n = len(q) if hasattr(q, "__len__") else 0
    knots = data.draw(times_for(max(n + order, 1), x))
    if data.draw(st.booleans()) and isinstance(knots, np.ndarray) and knots.ndim == 1 and len(knots) > 2 * order:
        knots = knots.copy()
        knots[:order] = knots[order]  # clamped ends
        knots[-order:] = knots[-order - 1]
    construct(qc.BSpline, q, order=order, knots=knots)


def build_bspline_interpolate(data, x):
    q = data.draw(quats(2, 9, x))
    n = len(q) if hasattr(q, "__len__") else 2
    start = data.draw(st.sampled_from(["natural", "periodic", ("clamped", [0, 0, 1.0]), [3.0, 0, 0], "bogus",
                                       ("clamped",), ["clamped", [0, 1, 0]]]))
    end = data.draw(st.sampled_from(["natural", [0.0, 2.0, 0.0], [np.nan, 0, 0]]))
    out = call(qc.BSpline.interpolate, data.draw(times_for(n, x)), q, data.draw(st.integers(2, 7)), start, end,
               max_iterations=data.draw(st.sampled_from([50, 1, 0, -1, 2**70])),
               tolerance=data.draw(st.sampled_from([1e-12, 1e-6, 0.0, -1.0, float("nan")])),
               return_info=data.draw(flags))
    if out is not None:
        check_curve(out[0] if isinstance(out, tuple) else out)


def build_bspline_fit(data, x):
    n = data.draw(st.integers(2, 40))
    t = data.draw(times_for(n, x))
    q = data.draw(damaged(walk(n, 0.2, n), x))
    weights = data.draw(st.sampled_from(["none", "ones", "zeros", "negative", "nan", "short", "2d", "huge"]))
    w = {"none": None, "ones": np.ones(n), "zeros": np.zeros(n), "negative": -np.ones(n),
         "nan": np.r_[np.ones(n - 1), np.nan], "short": np.ones(n - 1), "2d": np.ones((n, 2)),
         "huge": np.full(n, 1e308 if x else 1e6)}[weights]
    g = data.draw(vec3s(n, x)) if data.draw(st.booleans()) else None
    nc = data.draw(st.one_of(st.integers(-1, 45), st.sampled_from([None, 4.0] + ([2**62, 10**7] if x else []))))
    out = call(qc.BSpline.fit, t, q, num_control=nc, weights=w,
               smoothing=data.draw(st.sampled_from([0.0, 1e-3, 10.0, -1.0, float("nan"), float("inf"), "auto"])),
               angular_velocities=g, order=data.draw(st.integers(1, 6)),
               tolerance=data.draw(st.sampled_from([1e-12, 0.0, -1.0, float("nan")])),
               max_iterations=data.draw(st.sampled_from([50, 3, 0, -2])))
    if out is not None:
        c, report = out
        check_curve(c)
        assert np.isfinite(report.cost) and np.isfinite(report.rms_orientation)


def build_piecewise_slerp(data, x):
    q = data.draw(quats(1, 10, x))
    n = len(q) if hasattr(q, "__len__") else 2
    construct(qc.PiecewiseSlerp, data.draw(times_for(n, x)), q, form=data.draw(forms),
              extrapolate=data.draw(extrapolates))


def build_hermite_spline(data, x):
    q = data.draw(quats(2, 8, x))
    n = len(q) if hasattr(q, "__len__") else 2
    w = data.draw(vec3s(n, x)) if data.draw(st.booleans()) else None
    construct(qc.HermiteSpline, data.draw(times_for(n, x)), q, w)


def build_baseline(data, x):
    q = data.draw(quats(2, 8, x))
    n = len(q) if hasattr(q, "__len__") else 2
    kind = data.draw(st.sampled_from(["bezier", "shoemake", "squad", "schlag", "schlag_times"]))
    extrapolate = data.draw(extrapolates)
    if kind == "bezier":
        construct(qb.SlerpBezier, q, times=data.draw(st.tuples(reals(x), reals(x))), extrapolate=extrapolate)
    elif kind == "shoemake":
        shortening = data.draw(st.sampled_from([1 / 3, 1.0, 0.0, -1.0, float("nan"), "x"]))
        construct(qb.ShoemakeSpline, data.draw(times_for(n, x)), q, shortening, extrapolate=extrapolate)
    elif kind == "squad":
        construct(qb.Squad, data.draw(times_for(n, x)), q, extrapolate=extrapolate)
    elif kind == "schlag":
        construct(qb.SchlagBSpline, q, t0=data.draw(reals(x)), dt=data.draw(reals(x)),
                  interpolate=data.draw(flags), extrapolate=extrapolate)
    else:
        construct(qb.SchlagBSpline, q, times=data.draw(times_for(n, x)), interpolate=data.draw(flags),
                  extrapolate=extrapolate)


def build_position_curve(data, x):
    n = data.draw(st.integers(1, 8))
    kind = data.draw(st.sampled_from(["bspline", "knots", "bezier", "cubic_hermite", "interpolate", "hermite"]))
    order, ends = data.draw(orders), data.draw(st.sampled_from(["not-a-knot", "natural", "clamped", "bogus", 5]))
    p = data.draw(vec3s(n, x))
    if kind == "bspline":
        c = call(qc.PositionCurve.bspline, p, order, t0=data.draw(reals(x)), dt=data.draw(reals(x)))
    elif kind == "knots":
        c = call(qc.PositionCurve.bspline, p, order, knots=data.draw(times_for(n + 4, x)))
    elif kind == "bezier":
        c = call(qc.PositionCurve.bezier, p, times=data.draw(st.tuples(reals(x), reals(x))))
    elif kind == "cubic_hermite":
        c = call(qc.PositionCurve.cubic_hermite, data.draw(times_for(n, x)), p, data.draw(st.none() | vec3s(n, x)))
    elif kind == "hermite":
        v = data.draw(vec3s(4, x))
        c = call(qc.PositionCurve.hermite, v[0] if np.ndim(v) == 2 and len(v) else v, [0, 1, 2],
                 [0, 0, 1], [3.0, 0, 0], times=data.draw(st.tuples(reals(x), reals(x))))
    else:
        c = call(qc.PositionCurve.interpolate, data.draw(times_for(n, x)), p, order, ends,
                 velocities=([0, 0, 1], [1, 0, 0]) if ends == "clamped" else None)
    if c is not None:
        a, b = c.domain
        ts = np.linspace(a, b, 5)
        for t in (ts, ts[2]):
            for o in range(4):
                y = call(c, t, o)
                if y is not None:
                    assert y.shape == np.shape(t) + (3,) and np.isfinite(y).all(), f"order {o}: {y}"


def check_motion(m):
    a, b = m.domain
    assert np.isfinite(a) and np.isfinite(b) and a < b
    ts = np.linspace(a, b, 5)
    for t in (ts, ts[1], ts.reshape(5, 1)):
        shape = np.shape(t)
        k = call(m.kinematics, t, 3)
        if k is not None:
            assert k.q.shape == shape + (4,) and k.position.shape == shape + (3,) and k.linear_jerk.shape == shape + (3,)
            assert np.allclose(np.linalg.norm(k.q, axis=-1), 1.0, atol=1e-9)
            assert all(np.isfinite(y).all() for y in k)
        p = call(m.position, t)
        if p is not None:
            assert p.shape == shape + (3,) and np.isfinite(p).all()
        pose = call(m.pose, t)
        if pose is not None:
            assert pose[1].single == (shape == ())


def build_rigid_motion(data, x):
    n = data.draw(st.integers(1, 8))
    kind = data.draw(st.sampled_from(["bspline", "bezier", "hermite", "hermite_spline", "interpolate"]))
    form = data.draw(forms)
    p = data.draw(vec3s(n, x))
    q = data.draw(damaged(walk(n, 0.4, n), x))
    if kind == "bspline":
        m = call(qc.RigidMotion.bspline, p, q, data.draw(orders), t0=data.draw(reals(x)), dt=data.draw(reals(x)),
                 form=form, scalar_first=data.draw(flags))
    elif kind == "bezier":
        m = call(qc.RigidMotion.bezier, p, q, times=data.draw(st.tuples(reals(x), reals(x))), form=form,
                 scalar_first=data.draw(flags))
    elif kind == "hermite":
        m = call(qc.RigidMotion.hermite, p, q, data.draw(vec3s(2, x)), data.draw(vec3s(2, x)),
                 times=data.draw(st.tuples(reals(x), reals(x))), revolutions=data.draw(st.integers(-2, 2)), form=form)
    elif kind == "hermite_spline":
        m = call(qc.RigidMotion.hermite_spline, data.draw(times_for(n, x)), p, q, form=form)
    else:
        m = call(qc.RigidMotion.interpolate, data.draw(times_for(n, x)), p, q, data.draw(st.integers(2, 7)), form=form)
    if m is not None:
        check_motion(m)


BUILDERS = {f.__name__[len("build_"):]: f for f in [
    build_bezier, build_hermite, build_bspline_uniform, build_bspline_knots, build_bspline_interpolate,
    build_bspline_fit, build_piecewise_slerp, build_hermite_spline, build_baseline, build_position_curve,
    build_rigid_motion]}


@pytest.mark.parametrize("kind", sorted(BUILDERS))
@given(data=st.data())
def test_fuzz_constructor(kind, data):
    """Every public constructor with moderate magnitudes (NaN, infinity, zero, 1e6) and damaged
    arrays, dtypes, shapes, flags and choices."""
    BUILDERS[kind](data, False)


@pytest.mark.parametrize("kind", sorted(BUILDERS))
@settings(max_examples=max(5, settings.default.max_examples // 4), phases=[Phase.explicit, Phase.generate])
@given(data=st.data())
def test_fuzz_constructor_extreme(kind, data):
    """The same with magnitudes up to float range: subnormal spans, 1e300 rates and knots."""
    BUILDERS[kind](data, True)


# -- evaluation, dynamics, sweep ------------------------------------------------------------------
FIXED = [
    qc.BSpline(walk(6, 0.5, 1), t0=1.0, dt=0.5),
    qc.Bezier(walk(4, 0.5, 2), times=(0.0, 2.0), extrapolate="clamp"),
    qc.PiecewiseSlerp([0, 1, 3], walk(3, 0.5, 3), extrapolate="wrap"),
    qb.Squad([0, 1, 2, 3], walk(4, 0.5, 4), extrapolate="extend"),
]
MOTION = qc.RigidMotion.bspline(np.cumsum(np.ones((5, 3)), axis=0), walk(5, 0.5, 5))


@st.composite
def eval_times(draw):
    """Evaluation times of every container: Python scalars, numpy scalars of any dtype, 0-d and N-d
    arrays, lists, empty arrays, strings, with values inside and outside [0, 4] and extremes."""
    inside = st.floats(0.0, 4.0)
    value = st.one_of(inside, reals())
    kind = draw(st.sampled_from(["float", "int", "npscalar", "0d", "1d", "2d", "list", "empty", "str", "bool"]))
    if kind == "float":
        return draw(value)
    if kind == "int":
        return draw(st.integers(-2, 6) | st.sampled_from([2**70]))
    if kind == "npscalar":
        with np.errstate(all="ignore"):
            return draw(st.sampled_from([np.float64, np.float32, np.float16, np.int32, np.uint8]))(draw(inside))
    if kind == "0d":
        return np.array(draw(value), dtype=draw(st.sampled_from([np.float64, np.float32])))
    if kind in ("1d", "2d"):
        shape = (draw(st.integers(1, 6)),) if kind == "1d" else (draw(st.integers(1, 3)), draw(st.integers(1, 3)))
        return draw(hnp.arrays(draw(st.sampled_from([np.float64, np.float32])), shape,
                               elements=st.floats(0.0, 4.0, width=32) | st.sampled_from([np.nan, 1e30, -1.0])))
    if kind == "list":
        return draw(st.lists(inside, min_size=1, max_size=4))
    if kind == "empty":
        return np.zeros(draw(st.sampled_from([(0,), (2, 0)])))
    return "1.5" if kind == "str" else True


@given(t=eval_times(), which=st.integers(0, len(FIXED) - 1), frame=st.sampled_from(["body", "world", "wrold", 1]),
       scalar_first=flags)
def test_fuzz_evaluation_shapes(t, which, frame, scalar_first):
    """DESIGN §6: a 0-d time gives scalar shapes ((4,), a single Rotation, (3,)), an array of shape S
    gives S + (...), for every evaluator of curves and motions."""
    c = FIXED[which]
    shape = np.shape(t)
    q = call(c.as_quat, t, scalar_first)
    if q is not None:
        assert q.shape == shape + (4,) and np.isfinite(q).all()
        assert np.allclose(np.linalg.norm(q, axis=-1), 1.0)
    for fn in (c.angular_velocity, c.angular_acceleration, c.angular_jerk):
        w = call(fn, t, frame)
        if w is not None:
            assert w.shape == shape + (3,) and np.isfinite(w).all()
    r = call(c, t)
    if r is not None:
        assert r.single == (shape == ())
    k = call(c.kinematics, t, 3, frame, scalar_first)
    if k is not None:
        assert k.q.shape == shape + (4,) and k.omega.shape == shape + (3,) and k.jerk.shape == shape + (3,)
    d = call(c.quat_derivative, t, 1, scalar_first)
    if d is not None:
        assert d.shape == shape + (4,)
    k = call(MOTION.kinematics, t, 2, frame, scalar_first)
    if k is not None:
        assert k.q.shape == shape + (4,) and k.position.shape == shape + (3,) and k.acceleration.shape == shape + (3,)
    for fn in (MOTION.position, MOTION.velocity):
        x = call(fn, t)
        if x is not None:
            assert x.shape == shape + (3,)
    tau = call(dynamics.torque, c, t, [1.0, 2.0, 3.0], frame)
    if tau is not None:
        assert tau.shape == shape + (3,) and np.isfinite(tau).all()


@given(which=st.integers(0, len(FIXED) - 1), inertia=st.one_of(st.none(), st.sampled_from(
    [[1, 2, 3], np.eye(3), [1, np.nan, 1], np.ones(4), [[1, 0], [0, 1]], [1e308, 1e308, 1e308], "x"])),
       rel_tol=st.sampled_from([1e-11, 1e-3, 0.0, -1.0, float("nan"), "a"]), samples=st.one_of(
    st.integers(-1, 200), st.sampled_from([10**12, 2.5])), full=flags, at=st.one_of(st.none(), st.sampled_from(
        [[0.5, 1.0], [1.0, 0.5], [np.nan], [[1.0]], [-10.0], []])))
def test_fuzz_dynamics(which, inertia, rel_tol, samples, full, at):
    c = FIXED[which]
    for r in (call(dynamics.acceleration_energy, c, rel_tol, full),
              call(dynamics.torque_energy, c, inertia, rel_tol, full)):
        if r is not None:
            assert np.isfinite(r if np.ndim(r) == 0 and not isinstance(r, tuple) else r[0])
    for r in (call(dynamics.peak_acceleration, c, samples), call(dynamics.peak_torque, c, inertia, samples)):
        if r is not None:
            assert np.isfinite(r[0]) and c.domain[0] <= r[1] <= c.domain[1]
    j = call(dynamics.joint_jumps, c, at)
    if j is not None:
        assert j.ndim == 2 and j.shape[1] == 5 and np.isfinite(j).all()


@given(data=st.data(), m=st.integers(1, 9), samples=st.one_of(st.integers(-1, 40), st.sampled_from(
    [10**6 * 10**6, 2.0, [0.0, 1.0, 0.5], [0.0, 2.0, 4.0]])), closed=flags, caps=flags,
       plane=st.sampled_from([None, ([1, 0, 0], [0, 1, 0]), ([1, 0, 0], [2, 0, 0]), ([0, 0, 0], [0, 1, 0]),
                              ([1e300, 0, 0], [0, 1e300, 0]), ([np.nan, 0, 0], [0, 1, 0]), "xy"]))
def test_fuzz_sweep(data, m, samples, closed, caps, plane):
    th = np.linspace(0, 2 * np.pi, m, endpoint=False)
    shape = data.draw(st.sampled_from(["circle", "line", "point", "huge"]))
    profile = {"circle": np.c_[np.cos(th), np.sin(th)], "line": np.c_[th, 2 * th], "point": np.zeros((m, 2)),
               "huge": 1e308 * np.c_[np.cos(th), np.sin(th)]}[shape]
    profile = data.draw(damaged(profile))
    out = call(qc.sweep, MOTION, profile, samples, closed, caps, plane)
    if out is not None:
        v, f = out
        assert v.ndim == 2 and v.shape[1] == 3 and np.isfinite(v).all()
        assert f.ndim == 2 and f.shape[1] == 3 and (f.size == 0 or (f.min() >= 0 and f.max() < len(v)))
        if len(f):  # no triangle with two corners at one place (a repeated profile point, a flat plane)
            a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
            same = (a == b).all(axis=1) | (b == c).all(axis=1) | (a == c).all(axis=1)
            assert not same.any(), f"a degenerate triangle: faces[{int(np.argmax(same))}]"


@given(q=quats(2, 6), data=st.data())
def test_fuzz_pickle_copies(q, data):
    """What a curve keeps for pickling is its own copy: changing the arrays given after building
    does not change the unpickled curve."""
    import pickle

    assume(isinstance(q, np.ndarray) and q.ndim == 2 and q.shape[1] == 4 and q.dtype == np.float64)
    n = len(q)
    t = np.arange(float(n))
    kind = data.draw(st.sampled_from(["bspline", "bezier", "slerp", "hermite_spline", "squad", "schlag",
                                      "shoemake", "motion", "position"]))
    p = np.cumsum(np.ones((n, 3)), axis=0)
    build = {"bspline": lambda: qc.BSpline(q), "bezier": lambda: qc.Bezier(q), "slerp": lambda: qc.PiecewiseSlerp(t, q),
             "hermite_spline": lambda: qc.HermiteSpline(t, q, np.zeros((n, 3))), "squad": lambda: qb.Squad(t, q),
             "schlag": lambda: qb.SchlagBSpline(q), "shoemake": lambda: qb.ShoemakeSpline(t, q),
             "motion": lambda: qc.RigidMotion.bspline(p, q), "position": lambda: qc.PositionCurve.cubic_hermite(t, p)}
    try:
        obj = build[kind]()
    except ValueError:
        assume(False)  # damaged rotations: refused (test_fuzz_constructor covers the message)
    probe = np.linspace(*obj.domain, 5)
    ref = obj(probe) if kind == "position" else obj.as_quat(probe)
    for a in (q, t, p):
        a[...] = data.draw(st.sampled_from([0.5, -1.0, 3.0]))
    back = pickle.loads(pickle.dumps(obj))
    got = back(probe) if kind == "position" else back.as_quat(probe)
    assert np.array_equal(ref, got), f"the unpickled {kind} differs after the user changed the arrays"

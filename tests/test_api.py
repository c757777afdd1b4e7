"""The Python contract (DESIGN.md §6): shapes, types, frames, and the math checked against
independent computations (scipy Rotation algebra, finite differences, closed forms)."""

import pickle
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline as ScalarBSpline
from scipy.spatial.transform import Rotation, Slerp

import quatcurve as qc
from quatcurve import _native

from conftest import all_curves, interior_times, random_walk


def same_rotation(q1, q2, atol):
    """Quaternion arrays equal up to sign, row by row."""
    d = np.abs(np.sum(np.asarray(q1) * np.asarray(q2), axis=-1))
    return np.all(np.abs(d - 1.0) < atol)


def z_quats(angles):
    a = np.asarray(angles, float)
    return np.stack([0 * a, 0 * a, np.sin(a / 2), np.cos(a / 2)], axis=-1)


# -- shapes and types ---------------------------------------------------------------------------


def test_shapes(curve):
    a, b = curve.domain
    t2 = np.linspace(a, b, 12).reshape(3, 4)
    assert curve.as_quat(t2).shape == (3, 4, 4)
    assert curve.as_quat(0.5 * (a + b)).shape == (4,)
    for k in (1, 2, 3):
        assert curve(t2, k).shape == (3, 4, 3)
        assert curve(0.5 * (a + b), k).shape == (3,)
    assert curve.quat_derivative(t2, 2).shape == (3, 4, 4)
    r = curve(0.5 * (a + b))
    assert isinstance(r, Rotation) and r.single
    rs = curve(t2)
    assert isinstance(rs, Rotation) and len(rs) == 12
    assert same_rotation(rs.as_quat(), curve.as_quat(t2).reshape(-1, 4), 1e-14)
    k = curve.kinematics(t2, order=3)
    assert k.q.shape == (3, 4, 4) and k.jerk.shape == (3, 4, 3)
    assert curve.kinematics(t2, order=0).omega is None


def test_call_rotation_is_the_quaternions_themselves_and_its_own(curve):
    """``c(t)`` is built without scipy's normalising copy: it must be the very rotation
    ``Rotation.from_quat`` makes of ``c.as_quat(t)`` (sign included, unit to an ulp), for a scalar,
    a 1-D and an N-d ``t``, and no later call may change a returned ``Rotation``."""
    a, b = curve.domain
    for t in (0.3 * a + 0.7 * b, np.linspace(a, b, 7), np.linspace(a, b, 6).reshape(2, 3)):
        r = curve(t)
        q = curve.as_quat(t).reshape(-1, 4)
        ref = Rotation.from_quat(q)
        got = r.as_quat().reshape(-1, 4)
        assert np.array_equal(got, q)  # the core's quaternions, as they are
        assert np.allclose(got, ref.as_quat().reshape(-1, 4), rtol=0, atol=4e-16)
        assert np.abs(np.linalg.norm(got, axis=1) - 1.0).max() < 4e-16
        assert r.single == np.isscalar(t)
    r1 = curve(np.linspace(a, b, 5))
    before = r1.as_quat().copy()
    curve(np.linspace(b, a, 5)), curve(0.5 * (a + b))  # fresh outputs: r1 holds its own array
    assert np.array_equal(r1.as_quat(), before)
    assert np.allclose((r1 * r1.inv()).magnitude(), 0.0, atol=1e-15)


def test_call_rotation_is_what_scipys_constructor_makes(curve, monkeypatch):
    """``c(t)`` assembles its ``Rotation`` without scipy's constructor (``_convert.as_rotation``):
    it must be the instance ``Rotation(q, normalize=False, copy=False)`` makes of the same
    quaternions, attribute for attribute, and behave as it does (products, inverses, matrices,
    Euler angles, indexing, iteration, pickling); with the assembly unavailable (``None``, as on a
    scipy whose internals differ) ``c(t)`` is the constructor's own result."""
    from quatcurve import _convert

    a, b = curve.domain
    for t in (0.3 * a + 0.7 * b, np.linspace(a, b, 7)):
        r = curve(t)
        ref = Rotation(curve.as_quat(t).reshape(-1, 4) if np.ndim(t) else curve.as_quat(t), normalize=False, copy=False)
        assert type(r) is Rotation and set(vars(r)) == set(vars(ref))
        for k, v in vars(ref).items():
            if isinstance(v, np.ndarray):
                assert np.array_equal(vars(r)[k], v) and vars(r)[k].shape == v.shape, k
            else:
                assert vars(r)[k] is v or vars(r)[k] == v, k
        assert r.single == ref.single
        for f in (lambda x: x.as_quat(), lambda x: x.as_matrix(), lambda x: x.as_euler("zyx"),
                  lambda x: (x * ref).as_quat(), lambda x: (ref * x).as_quat(), lambda x: x.inv().as_quat(),
                  lambda x: x.apply([1.0, 2.0, 3.0]), lambda x: pickle.loads(pickle.dumps(x)).as_quat(),
                  lambda x: x.mean().as_quat()):
            assert np.array_equal(f(r), f(ref))
        if not ref.single:
            assert len(r) == len(ref) and np.array_equal(r[2:4].as_quat(), ref[2:4].as_quat())
            assert all(np.array_equal(x.as_quat(), y.as_quat()) for x, y in zip(r, ref))
    monkeypatch.setattr(_convert, "_ASSEMBLE", None)
    for t in (0.5 * (a + b), np.linspace(a, b, 4)):
        r = curve(t)
        assert np.array_equal(r.as_quat(), curve.as_quat(t).reshape(r.as_quat().shape)) and r.single == np.isscalar(t)


def test_rotation_assembly_refused_where_scipy_differs(monkeypatch):
    """The assembly is checked against scipy's constructor when the package loads: a constructor
    that sets one more attribute depending on the quaternions (copied from a template, it would be
    wrong for other ones), or stores other quaternions, makes it refuse (``None``)."""
    from quatcurve import _convert

    assert _convert._rotation_assembler() is not None  # (this scipy: assembled)
    init = Rotation.__init__

    def with_extra(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self._count = self._quat.shape[0]

    monkeypatch.setattr(Rotation, "__init__", with_extra)
    assert _convert._rotation_assembler() is None
    monkeypatch.setattr(Rotation, "__init__", init)

    def flipped(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self._quat = -self._quat

    monkeypatch.setattr(Rotation, "__init__", flipped)
    assert _convert._rotation_assembler() is None

    def tagged(self, *args, **kwargs):  # one more attribute, the same for every rotation
        init(self, *args, **kwargs)
        self._tag = "same"

    monkeypatch.setattr(Rotation, "__init__", tagged)
    make = _convert._rotation_assembler()  # (the general assembly, attribute by attribute)
    assert make is not None
    r = make(np.array([[0.0, 0.6, 0.0, 0.8]]), True)
    assert r._tag == "same" and r.single and np.array_equal(r.as_quat(), [0.0, 0.6, 0.0, 0.8])


def test_time_inputs_of_any_kind(curve):
    a, b = curve.domain
    t = np.linspace(a, b, 21)
    ref = curve.as_quat(t)
    assert np.array_equal(curve.as_quat(list(t)), ref)
    assert np.array_equal(curve.as_quat(t[::-1])[::-1], ref)  # unsorted
    strided = np.repeat(t, 2)[::2]
    assert not strided.flags.c_contiguous or strided.base is not None
    assert np.array_equal(curve.as_quat(strided), ref)
    assert np.allclose(curve.as_quat(t.astype(np.float32)), curve.as_quat(t.astype(np.float32).astype(float)))
    if a == 0.0:
        assert np.array_equal(curve.as_quat(np.array([0, 1])), curve.as_quat([0.0, 1.0]))


def test_unit_norm_and_scalar_first(curve):
    t = np.linspace(*curve.domain, 101)
    q = curve.as_quat(t)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-14)
    assert np.array_equal(curve.as_quat(t, scalar_first=True), q[:, [3, 0, 1, 2]])
    assert np.array_equal(curve.quat_derivative(t, 1, scalar_first=True), curve.quat_derivative(t, 1)[:, [3, 0, 1, 2]])
    # The curve's own sign is continuous (no scipy canonicalisation flips).
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0)


def test_rotation_and_scalar_first_inputs_agree():
    keys = random_walk(6, seed=3)
    q = keys.as_quat()
    c1 = qc.BSpline(keys)
    c2 = qc.BSpline(q)
    c3 = qc.BSpline(q[:, [3, 0, 1, 2]], scalar_first=True)
    c4 = qc.BSpline(q * 3.0)  # non-unit: normalised
    t = np.linspace(*c1.domain, 50)
    for c in (c2, c3, c4):
        assert np.allclose(c.as_quat(t), c1.as_quat(t), atol=1e-15)
    h1 = qc.Hermite(keys[0], keys[1], [1, 0, 0], [0, 1, 0])
    h2 = qc.Hermite(q[0, [3, 0, 1, 2]], q[1, [3, 0, 1, 2]], [1, 0, 0], [0, 1, 0], scalar_first=True)
    assert np.allclose(h1.as_quat(t / t[-1]), h2.as_quat(t / t[-1]), atol=1e-15)


# -- math against independent references ---------------------------------------------------------


def body_rate_fd(c, t, h=1e-5):
    """Body angular velocity from scipy Rotation algebra: log(R(t−h)⁻¹ R(t+h)) / 2h."""
    r0, r1 = c(t - h), c(t + h)
    return (r0.inv() * r1).as_rotvec() / (2 * h)


@pytest.mark.parametrize("form", ["local", "global"])
def test_derivatives_against_finite_differences(form):
    for name, c in all_curves(form):
        t = interior_times(c)
        h = 1e-5
        w = c.angular_velocity(t)
        scale = 1 + np.abs(w).max()
        assert np.allclose(w, body_rate_fd(c, t, h), atol=1e-6 * scale), name
        ww = c.angular_velocity(t, frame="world")
        assert np.allclose(ww, c(t).apply(w), atol=1e-12 * scale), name
        fd_alpha = (c(t + h, 1) - c(t - h, 1)) / (2 * h)
        al = c(t, 2)
        assert np.allclose(al, fd_alpha, atol=1e-5 * (1 + np.abs(al).max())), name
        aw = c.angular_acceleration(t, frame="world")
        fd_aw = (c.angular_velocity(t + h, "world") - c.angular_velocity(t - h, "world")) / (2 * h)
        assert np.allclose(aw, fd_aw, atol=1e-5 * (1 + np.abs(aw).max())), name
        j = c.angular_jerk(t)
        fd_j = (c(t + h, 2) - c(t - h, 2)) / (2 * h)
        if name not in ("slerp",):  # slerp's jerk is 0 like its acceleration
            assert np.allclose(j, fd_j, atol=1e-4 * (1 + np.abs(j).max())), name
        jw = c.angular_jerk(t, frame="world")
        fd_jw = (c.angular_acceleration(t + h, "world") - c.angular_acceleration(t - h, "world")) / (2 * h)
        assert np.allclose(jw, fd_jw, atol=1e-4 * (1 + np.abs(jw).max())), name
        for k in (1, 2, 3):
            fd = (c.quat_derivative(t + h, k - 1) - c.quat_derivative(t - h, k - 1)) / (2 * h)
            qd = c.quat_derivative(t, k)
            assert np.allclose(qd, fd, atol=1e-5 * (1 + np.abs(qd).max())), (name, k)


def test_kinematics_matches_separate_calls(curve):
    t = np.linspace(*curve.domain, 33)
    for frame in ("body", "world"):
        k = curve.kinematics(t, 3, frame=frame)
        assert np.array_equal(k.q, curve.as_quat(t))
        assert np.array_equal(k.omega, curve.angular_velocity(t, frame))
        assert np.array_equal(k.alpha, curve.angular_acceleration(t, frame))
        assert np.array_equal(k.jerk, curve.angular_jerk(t, frame))


def test_piecewise_slerp_equals_scipy_slerp():
    keys = random_walk(6, step=0.9, seed=4)
    times = np.array([0.0, 0.5, 0.7, 1.6, 2.0, 3.1])
    c = qc.PiecewiseSlerp(times, keys)
    t = np.linspace(0, 3.1, 200)
    assert same_rotation(c.as_quat(t), Slerp(times, keys)(t).as_quat(), 1e-13)


def test_bezier_single_axis_is_scalar_bernstein():
    angles = np.array([0.1, 0.9, -0.4, 1.7, 1.0])
    c = qc.Bezier(z_quats(angles), times=(1.0, 3.0))
    t = np.linspace(1.0, 3.0, 41)
    n, u = len(angles) - 1, (t - 1.0) / 2.0
    from math import comb

    poly = np.polynomial.Polynomial(0)
    x = np.polynomial.Polynomial([0, 1])
    for i, a in enumerate(angles):
        poly = poly + a * comb(n, i) * x**i * (1 - x) ** (n - i)
    assert same_rotation(c.as_quat(t), z_quats(poly(u)), 1e-14)
    for k in (1, 2, 3):
        expected = poly.deriv(k)(u) / 2.0**k
        assert np.allclose(c(t, k)[:, 2], expected, atol=1e-11)
        assert np.allclose(c(t, k)[:, :2], 0.0, atol=1e-12)


@pytest.mark.parametrize("order", [2, 3, 4, 5])
def test_bspline_knots_single_axis_is_scalar_bspline(order):
    n1 = 7
    angles = np.array([0.2, -0.5, 0.4, 1.3, 0.8, 0.1, 0.9])
    knots = np.sort(np.random.default_rng(order).uniform(0, 4, n1 + order))
    c = qc.BSpline(z_quats(angles), order=order, knots=knots)
    ref = ScalarBSpline(knots, angles, order - 1)
    a, b = c.domain
    assert (a, b) == (knots[order - 1], knots[n1])
    t = np.linspace(a, b, 57)
    assert same_rotation(c.as_quat(t), z_quats(ref(t)), 1e-13)
    for k in range(1, min(order, 4)):
        tt = interior_times(c, 11)
        near_knot = np.min(np.abs(tt[:, None] - knots[None, :]), axis=1) < 1e-9
        assert np.allclose(c(tt, k)[~near_knot, 2], ref.derivative(k)(tt[~near_knot]), atol=1e-9 * 10**k)


def test_uniform_cubic_single_axis_with_phantom_ends():
    angles = np.array([0.0, 0.6, 0.2, 1.4, 1.0, 0.3])
    n = len(angles) - 1
    c = qc.BSpline(z_quats(angles), order=4, t0=2.0, dt=0.5)
    assert c.domain == (2.0, 2.0 + n * 0.5)
    ext = np.concatenate([[2 * angles[0] - angles[1]], angles, [2 * angles[-1] - angles[-2]]])
    ref = ScalarBSpline(np.arange(n + 7) - 3.0, ext, 3)  # control j centred at u = j
    t = np.linspace(*c.domain, 61)
    u = (t - 2.0) / 0.5
    assert same_rotation(c.as_quat(t), z_quats(ref(u)), 1e-13)
    assert np.allclose(c(t, 1)[:, 2], ref.derivative(1)(u) / 0.5, atol=1e-11)
    assert np.allclose(c(t, 2)[:, 2], ref.derivative(2)(u) / 0.25, atol=1e-10)
    assert same_rotation(c.as_quat([2.0, 4.5]), z_quats(angles[[0, -1]]), 1e-15)


def test_hermite_ends():
    ra, rb = Rotation.from_rotvec([0.3, -0.2, 0.5]), Rotation.from_rotvec([1.0, 0.4, -0.3])
    wa, wb = np.array([0.0, 0.0, 20.0]), np.array([5.0, -3.0, 0.0])
    for form in ("local", "global"):
        for rev in (0, 1, 3):
            c = qc.Hermite(ra, rb, wa, wb, times=(1.0, 2.5), revolutions=rev, form=form)
            assert np.allclose(c.angular_velocity([1.0, 2.5]), [wa, wb], atol=1e-9)
            assert (c(2.5) * rb.inv()).magnitude() < 1e-12
            assert (c(1.0) * ra.inv()).magnitude() < 1e-12


def test_global_form_is_inverse_of_local_of_inverses():
    keys = random_walk(6, seed=5)
    for make in (lambda r, f: qc.BSpline(r, form=f), lambda r, f: qc.Bezier(r[:4], form=f),
                 lambda r, f: qc.PiecewiseSlerp(np.arange(6.0), r, form=f)):
        g, l = make(keys, "global"), make(keys.inv(), "local")
        t = np.linspace(*g.domain, 40)
        assert same_rotation(g.as_quat(t), l(t).inv().as_quat(), 1e-13)


def test_extrapolate_clamp_and_raise():
    keys = random_walk(5, seed=6)
    c = qc.BSpline(keys, extrapolate="clamp")
    q = c.as_quat([-1.0, 0.0, 4.0, 9.0])
    assert np.array_equal(q[0], q[1]) and np.array_equal(q[2], q[3])
    assert np.array_equal(c([-1.0, 9.0], 1), np.zeros((2, 3)))
    r = qc.BSpline(keys)
    with pytest.raises(ValueError, match=r"t\[2\] = 9 is outside the domain \[0, 4\]"):
        r.as_quat([0.0, 1.0, 9.0, -1.0])


# -- batch machinery ---------------------------------------------------------------------------


def test_large_batches_release_the_gil_and_agree():
    c = qc.BSpline(random_walk(50, seed=7))
    t = np.linspace(*c.domain, 4 * _native.DETACH_MIN + 3)
    full = c.kinematics(t, 2)
    small = [c.kinematics(t[i:i + 1000], 2) for i in range(0, t.size, 1000)]
    assert np.array_equal(full.q, np.concatenate([s.q for s in small]))
    assert np.array_equal(full.alpha, np.concatenate([s.alpha for s in small]))
    with ThreadPoolExecutor(4) as ex:
        results = list(ex.map(lambda _: c.kinematics(t, 2).omega, range(8)))
    for r in results:
        assert np.array_equal(r, full.omega)


def test_bench_helper_times_the_rust_batch():
    c = qc.BSpline(random_walk(10, seed=8))
    t = np.linspace(*c.domain, 1000)
    for api in ("many", "for_each"):
        secs = c._native.bench_rust_batch(t, 2, 3, api)
        assert len(secs) == 3 and all(s > 0 for s in secs)
    with pytest.raises(ValueError, match="api"):
        c._native.bench_rust_batch(t, 0, 1, "bogus")


# -- pickling --------------------------------------------------------------------------------


@pytest.mark.parametrize("form", ["local", "global"])
def test_pickle_roundtrip(form):
    for name, c in all_curves(form):
        c2 = pickle.loads(pickle.dumps(c))
        assert type(c2) is type(c) and c2.domain == c.domain
        t = np.linspace(*c.domain, 17)
        assert np.array_equal(c2.kinematics(t, 3).jerk, c.kinematics(t, 3).jerk), name
    c = qc.BSpline(random_walk(4, seed=9), extrapolate="clamp")
    assert np.array_equal(pickle.loads(pickle.dumps(c)).as_quat(99.0), c.as_quat(99.0))


def test_hermite_is_a_bezier_and_piecewise_slerp_an_order_2_bspline():
    keys = random_walk(5, seed=12)
    times = np.array([0.0, 0.4, 1.0, 1.7, 2.0])
    s = qc.PiecewiseSlerp(times, keys)
    assert isinstance(s, qc.BSpline) and s.order == 2 and type(s) is qc.PiecewiseSlerp
    knots = np.r_[times[0], times, times[-1]]
    b = qc.BSpline(keys, order=2, knots=knots)
    t = np.linspace(0.0, 2.0, 23)
    np.testing.assert_allclose(s.as_quat(t), b.as_quat(t), atol=1e-14)
    q = keys.as_quat()
    h = qc.Hermite(q[0], q[1], [0.3, 0, 1], [0, -1, 0], times=(0.5, 2.0), revolutions=1)
    assert isinstance(h, qc.Bezier) and type(h) is qc.Hermite
    for c in (s, h):
        c2 = pickle.loads(pickle.dumps(c))
        assert type(c2) is type(c) and getattr(c2, "order", None) == getattr(c, "order", None)
        tt = np.linspace(*c.domain, 9)
        assert np.array_equal(c2.kinematics(tt, 3).jerk, c.kinematics(tt, 3).jerk)


@pytest.mark.parametrize("form", ["local", "global"])
def test_controls_and_knots_rebuild_the_curve(form):
    """``BSpline(c.controls, c.order, c.knots, form=...)`` is the curve, for the solvers' curves
    (times from 5 s: knots come back as times) and a piecewise slerp; uniform knots have none."""
    keys = random_walk(7, seed=21)
    times = 5.0 + np.array([0.0, 0.4, 1.0, 1.7, 2.0, 3.1, 3.5])
    fit_t = np.linspace(5.0, 8.5, 60)
    curves = [
        qc.BSpline.interpolate(times, keys, form=form),
        qc.BSpline.fit(fit_t, qc.BSpline.interpolate(times, keys)(fit_t), num_control=9, form=form),
        qc.BSpline.minimum_energy(times, keys, form=form),
        qc.PiecewiseSlerp(times, keys, form=form),
    ]
    for c in curves:
        c = c[0] if isinstance(c, tuple) else c
        assert len(c.knots) == len(c.controls) + c.order
        assert c.knots[0] == c.domain[0] and c.knots[-1] == c.domain[1] and (np.diff(c.knots) >= 0).all()
        b = qc.BSpline(c.controls, c.order, c.knots, form=form, keep_signs=True)
        t = np.linspace(*c.domain, 41)
        assert np.abs((b(t) * c(t).inv()).magnitude()).max() < 1e-12, type(c)
        assert np.abs(b(t, 2) - c(t, 2)).max() < 1e-9 * (1 + np.abs(c(t, 2)).max())
    # signs as the curve uses them: a 170° step and a negated control, aligned unless kept
    q = keys.as_quat()
    q[3] = (Rotation.from_rotvec([0, 0, 2.97]) * keys[2]).as_quat()
    q[5:] *= -1
    knots = np.r_[[0.0] * 4, [1.0, 2.0, 3.0], [4.0] * 4]
    for keep in (False, True):
        c = qc.BSpline(q, 4, knots, keep_signs=keep)
        b = qc.BSpline(c.controls, 4, c.knots, keep_signs=True)
        t = np.linspace(0.0, 4.0, 41)
        assert np.abs((b(t) * c(t).inv()).magnitude()).max() < 1e-12, keep
        dots = np.einsum("ij,ij->i", c.controls.as_quat()[1:], c.controls.as_quat()[:-1])
        assert (dots >= 0).all() != keep  # (kept: the flip at 5 stays)
    u = qc.BSpline(keys, t0=2.0)
    assert u.knots is None and np.allclose((u.controls * keys.inv()).magnitude(), 0, atol=1e-15)
    # the gradient's rows are the controls': one per control
    from quatcurve.dynamics import energy_gradient

    assert energy_gradient(curves[0]).shape == (len(curves[0].controls), 3)


def test_pickle_to_worker_process():
    import multiprocessing as mp

    c = qc.BSpline(random_walk(8, seed=10))
    t = np.linspace(*c.domain, 25)
    with mp.get_context("spawn").Pool(1) as pool:
        got = pool.apply(_eval_in_worker, (c, t))
    assert np.array_equal(got, c.angular_velocity(t))


def _eval_in_worker(c, t):
    return c.angular_velocity(t)


def test_repr():
    assert repr(qc.Bezier([[0, 0, 0, 1], [0, 0, 1, 1]])) == "<quatcurve.Bezier on [0, 1]>"
    assert "bspline_uniform" in repr(qc.BSpline([[0, 0, 0, 1], [0, 0, 1, 1]])._native)


# -- properties --------------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(*[st.floats(-3, 3)] * 3), min_size=2, max_size=9),
    st.integers(2, 6),
    st.floats(0, 1),
)
def test_property_unit_and_velocity(rotvecs, order, s):
    keys = Rotation.from_rotvec(np.array(rotvecs))
    c = qc.BSpline(keys, order=order)
    a, b = c.domain
    t = a + (b - a) * s
    q = c.as_quat(t)
    assert abs(np.linalg.norm(q) - 1) < 1e-13
    tt = np.clip(t, a + 2e-4, b - 2e-4)
    if order >= 3 and b - a > 1e-3:  # C¹ and up: Ω is continuous across knots
        w = c(tt, 1)
        fd = body_rate_fd(c, tt, 1e-6)
        assert np.allclose(w, fd, atol=1e-4 * (1 + np.abs(w).max()))

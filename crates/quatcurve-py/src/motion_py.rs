//! Bindings of the core's R³ position curves, rigid motions and sweeps (conversion and error
//! mapping only; every number comes from the `quatcurve` crate). Times cross as 1-D float64
//! arrays; the Python layer (`quatcurve.motion`) handles shapes and `Rotation` objects.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use quatcurve::position::{PositionBSpline, PositionBezier, PositionHermiteSpline, PositionPath};
use quatcurve::sweep::{sweep as core_sweep, SweepOptions};
use quatcurve::{EndCondition, InterpolateOptions, KeyframeEnd, TimeOrigin, MotionEnd, RigidMotion, UniformPositionBSpline, Vec3};

use std::sync::Arc;

use crate::{end_condition, err, guard, maybe_detach, options, quat1, quats, times, vec3, vec3s, NativeCurve};

/// A zeroed buffer for an output of shape `dims`, allocated fallibly (`MemoryError`).
fn zeros(dims: &[usize]) -> PyResult<Vec<f64>> {
    let len = crate::checked_len(dims, "output")?;
    quatcurve::error::try_vec("output", len, 0.0).map_err(err)
}

fn rows3(v: impl ExactSizeIterator<Item = Vec3>) -> Array2<f64> {
    let n = v.len();
    let flat: Vec<f64> = v.flat_map(|p| [p.x, p.y, p.z]).collect();
    Array2::from_shape_vec((n, 3), flat).expect("n x 3")
}

/// Any core position curve.
#[pyclass(frozen, module = "quatcurve._native")]
pub struct NativePosition {
    inner: Arc<dyn PositionPath + Send + Sync>,
}

#[pymethods]
impl NativePosition {
    /// `(t_start, t_end)`.
    fn domain(&self) -> (f64, f64) {
        self.inner.domain()
    }

    /// Position and derivatives up to `order` at every time: shape `(order + 1, m, 3)`.
    fn eval<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>, #[pyo3(from_py_with = crate::order_arg)] order: usize) -> PyResult<Bound<'py, PyArray3<f64>>> {
        guard(|| {
            let m = t.as_array().len();
            let dims = (order.min(3) + 1, m, 3);
            let ts = times(&t)?;
            let flat = zeros(&[dims.0, m, 3])?;
            let mut out = numpy::ndarray::Array3::from_shape_vec(dims, flat).map_err(|e| PyValueError::new_err(e.to_string()))?;
            let inner = &self.inner;
            crate::chunked(
                m,
                inner.work_per_point(),
                |r| {
                    let off = r.start;
                    inner
                        .for_each_position(&ts[r], order, &mut |i, k| {
                            for (d, v) in [k.position, k.velocity, k.acceleration, k.jerk].iter().enumerate().take(order + 1) {
                                out.slice_mut(numpy::ndarray::s![d, off + i, ..]).assign(&numpy::ndarray::aview1(&[v.x, v.y, v.z]));
                            }
                        })
                        .map_err(|e| crate::shift_time_index(e, off))
                },
                err,
            )?;
            Ok(out.into_pyarray(py))
        })
    }
}

/// B-spline position curve on knots measured from `t0` (scipy's `BSpline(knots, points, order − 1)`
/// shifted by `t0`).
#[pyfunction]
#[pyo3(signature = (points, order, knots, t0 = 0.0))]
pub fn position_bspline_knots(points: PyReadonlyArray2<'_, f64>, #[pyo3(from_py_with = crate::order_arg)] order: usize, knots: PyReadonlyArray1<'_, f64>, t0: f64) -> PyResult<NativePosition> {
    guard(|| {
        let c = PositionBSpline::new(order, &times(&knots)?, &vec3s(&points, "positions")?).map_err(err)?;
        let c = if t0 == 0.0 { c } else { c.with_time_origin(t0).map_err(err)? };
        Ok(NativePosition { inner: Arc::new(c) })
    })
}

/// Uniform B-spline position curve with reflected phantom ends over `[t0, t0 + n·dt]`.
#[pyfunction]
#[pyo3(signature = (points, order = 4, t0 = 0.0, dt = 1.0))]
pub fn position_bspline_uniform(points: PyReadonlyArray2<'_, f64>, #[pyo3(from_py_with = crate::order_arg)] order: usize, t0: f64, dt: f64) -> PyResult<NativePosition> {
    guard(|| {
        let c = UniformPositionBSpline::with_times(order, &vec3s(&points, "positions")?, t0, dt).map_err(err)?;
        Ok(NativePosition { inner: Arc::new(c) })
    })
}

/// Bézier position curve over `[t0, t1]`.
#[pyfunction]
pub fn position_bezier(points: PyReadonlyArray2<'_, f64>, t0: f64, t1: f64) -> PyResult<NativePosition> {
    guard(|| {
        let c = PositionBezier::bezier(&vec3s(&points, "positions")?, (t0, t1)).map_err(err)?;
        Ok(NativePosition { inner: Arc::new(c) })
    })
}

/// Piecewise cubic Hermite position curve (scipy's `CubicHermiteSpline`); `velocities=None`:
/// three-point estimates.
#[pyfunction]
#[pyo3(signature = (t, points, velocities = None))]
pub fn position_cubic_hermite(
    t: PyReadonlyArray1<'_, f64>,
    points: PyReadonlyArray2<'_, f64>,
    velocities: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<NativePosition> {
    guard(|| {
        let v = velocities.map(|v| vec3s(&v, "velocities")).transpose()?;
        let c = PositionHermiteSpline::new(&times(&t)?, &vec3s(&points, "positions")?, v.as_deref()).map_err(err)?;
        Ok(NativePosition { inner: Arc::new(c) })
    })
}

/// Interpolating B-spline position curve. `ends`: `"not-a-knot"` (scipy's `make_interp_spline`
/// default), `"natural"` (zero acceleration), `"clamped"` (velocities `v_start`, `v_end`) or
/// `"periodic"` (closed: last point the same as the first).
#[pyfunction]
#[pyo3(signature = (t, points, order = 4, ends = "not-a-knot", v_start = None, v_end = None))]
pub fn position_interpolate(
    t: PyReadonlyArray1<'_, f64>,
    points: PyReadonlyArray2<'_, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    ends: &str,
    v_start: Option<PyReadonlyArray1<'_, f64>>,
    v_end: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<NativePosition> {
    guard(|| {
        let (ts, pts) = (times(&t)?, vec3s(&points, "positions")?);
        let c = match ends {
            "not-a-knot" => PositionBSpline::interpolate(order, &ts, &pts),
            "natural" => PositionBSpline::interpolate_ends(&ts, &pts, order, EndCondition::Natural, EndCondition::Natural),
            "periodic" => PositionBSpline::interpolate_periodic(&ts, &pts, order),
            "clamped" => {
                let (Some(a), Some(b)) = (v_start, v_end) else {
                    return Err(PyValueError::new_err("ends='clamped' needs v_start and v_end"));
                };
                let (a, b) = (EndCondition::Clamped(vec3(&a, "v_start")?), EndCondition::Clamped(vec3(&b, "v_end")?));
                PositionBSpline::interpolate_ends(&ts, &pts, order, a, b)
            }
            _ => {
                return Err(PyValueError::new_err(format!(
                    "ends must be 'not-a-knot', 'natural', 'clamped' or 'periodic', got {ends:?}"
                )))
            }
        }
        .map_err(err)?;
        Ok(NativePosition { inner: Arc::new(c) })
    })
}

/// A rigid motion (position + orientation over one domain).
#[pyclass(frozen, module = "quatcurve._native")]
pub struct NativeMotion {
    inner: RigidMotion,
}

fn put3(out: &mut Array2<f64>, i: usize, v: Vec3) {
    out[[i, 0]] = v.x;
    out[[i, 1]] = v.y;
    out[[i, 2]] = v.z;
}

#[pymethods]
impl NativeMotion {
    /// `(t_start, t_end)`.
    fn domain(&self) -> (f64, f64) {
        self.inner.domain()
    }

    /// Kinematics at every time of the 1-D `t`: a list `[positions (m,3), quats (m,4)
    /// scalar-last, velocity, angular velocity, acceleration, angular acceleration, jerk,
    /// angular jerk]` truncated to order `order`; angular rates are physical, body frame unless
    /// `world`.
    #[pyo3(signature = (t, order = 0, world = false))]
    fn kinematics<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>, #[pyo3(from_py_with = crate::order_arg)] order: usize, world: bool) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        guard(|| {
            let m = t.as_array().len();
            let n = order.min(3);
            // Sizes first (all outputs together), then fallible allocations.
            crate::checked_len(&[m, 7 + 6 * n], "output")?;
            let ts = times(&t)?;
            let arr = |w: usize| -> PyResult<Array2<f64>> {
                Array2::from_shape_vec((m, w), zeros(&[m, w])?).map_err(|e| PyValueError::new_err(e.to_string()))
            };
            let mut pos = arr(3)?;
            let mut q = arr(4)?;
            let mut rates: Vec<Array2<f64>> = (0..2 * n).map(|_| arr(3)).collect::<PyResult<_>>()?;
            let inner = &self.inner;
            crate::chunked(
                m,
                inner.work_per_point(),
                |r| {
                    let off = r.start;
                    inner
                        .for_each_kinematics(&ts[r], order, &mut |i, k| {
                            let i = off + i;
                            put3(&mut pos, i, k.linear.position);
                            let a = if world { k.angular.to_world() } else { k.angular };
                            q.row_mut(i).assign(&numpy::ndarray::aview1(&a.q.to_xyzw()));
                            let lin = [k.linear.velocity, k.linear.acceleration, k.linear.jerk];
                            let ang = [a.omega, a.alpha, a.jerk];
                            for d in 0..n {
                                put3(&mut rates[2 * d], i, lin[d]);
                                put3(&mut rates[2 * d + 1], i, ang[d]);
                            }
                        })
                        .map_err(|e| crate::shift_time_index(e, off))
                },
                err,
            )?;
            let mut out = vec![pos.into_pyarray(py), q.into_pyarray(py)];
            out.extend(rates.into_iter().map(|a| a.into_pyarray(py)));
            Ok(out)
        })
    }

    /// World positions `p(t) + R(t) x` of body points `points` (n, 3) at one time `t`.
    fn transform_points<'py>(&self, py: Python<'py>, t: f64, points: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let pts = vec3s(&points, "points")?;
            let mut out = vec![Vec3::ZERO; pts.len()];
            self.inner.transform_points(t, &pts, &mut out).map_err(err)?;
            Ok(rows3(out.into_iter()).into_pyarray(py))
        })
    }

    fn __repr__(&self) -> String {
        let (a, b) = self.inner.domain();
        format!("NativeMotion(domain=({a}, {b}))")
    }
}

fn motion(m: RigidMotion) -> NativeMotion {
    NativeMotion { inner: m }
}

/// B-spline motion on knots with control poses.
#[pyfunction]
#[pyo3(signature = (positions, rotations, order, knots, form = "local", extrapolate = "raise", keep_signs = false))]
pub fn motion_bspline_knots(
    positions: PyReadonlyArray2<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    knots: PyReadonlyArray1<'_, f64>,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeMotion> {
    guard(|| {
        let o = options(form, extrapolate, keep_signs)?;
        RigidMotion::bspline(order, &times(&knots)?, &vec3s(&positions, "positions")?, &quats(&rotations, "rotations")?, o)
            .map(motion)
            .map_err(err)
    })
}

/// Uniform B-spline motion with phantom ends, control pose `i` at `t0 + i·dt`.
#[pyfunction]
#[pyo3(signature = (positions, rotations, order = 4, t0 = 0.0, dt = 1.0, form = "local", extrapolate = "raise", keep_signs = false))]
#[allow(clippy::too_many_arguments)]
pub fn motion_bspline_uniform(
    positions: PyReadonlyArray2<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    t0: f64,
    dt: f64,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeMotion> {
    guard(|| {
        let o = options(form, extrapolate, keep_signs)?;
        RigidMotion::uniform_bspline(order, &vec3s(&positions, "positions")?, &quats(&rotations, "rotations")?, t0, dt, o)
            .map(motion)
            .map_err(err)
    })
}

/// Bézier motion over `[t0, t1]`.
#[pyfunction]
#[pyo3(signature = (positions, rotations, t0, t1, form = "local", extrapolate = "raise", keep_signs = false))]
#[allow(clippy::too_many_arguments)]
pub fn motion_bezier(
    positions: PyReadonlyArray2<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    t0: f64,
    t1: f64,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeMotion> {
    guard(|| {
        let o = options(form, extrapolate, keep_signs)?;
        RigidMotion::bezier(&vec3s(&positions, "positions")?, &quats(&rotations, "rotations")?, (t0, t1), o)
            .map(motion)
            .map_err(err)
    })
}

/// Hermite motion between two end states.
#[pyfunction]
#[pyo3(signature = (p_a, p_b, v_a, v_b, q_a, q_b, omega_a, omega_b, t0, t1, revolutions = 0, form = "local", extrapolate = "raise", keep_signs = false))]
#[allow(clippy::too_many_arguments)]
pub fn motion_hermite(
    p_a: PyReadonlyArray1<'_, f64>,
    p_b: PyReadonlyArray1<'_, f64>,
    v_a: PyReadonlyArray1<'_, f64>,
    v_b: PyReadonlyArray1<'_, f64>,
    q_a: PyReadonlyArray1<'_, f64>,
    q_b: PyReadonlyArray1<'_, f64>,
    omega_a: PyReadonlyArray1<'_, f64>,
    omega_b: PyReadonlyArray1<'_, f64>,
    t0: f64,
    t1: f64,
    #[pyo3(from_py_with = crate::revolutions_arg)] revolutions: i32,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeMotion> {
    guard(|| {
        let o = options(form, extrapolate, keep_signs)?;
        let a = MotionEnd {
            position: vec3(&p_a, "p_a")?,
            rotation: quat1(&q_a, "q_a")?,
            velocity: vec3(&v_a, "v_a")?,
            omega: vec3(&omega_a, "omega_a")?,
        };
        let b = MotionEnd {
            position: vec3(&p_b, "p_b")?,
            rotation: quat1(&q_b, "q_b")?,
            velocity: vec3(&v_b, "v_b")?,
            omega: vec3(&omega_b, "omega_b")?,
        };
        RigidMotion::hermite(&a, &b, (t0, t1), revolutions, o).map(motion).map_err(err)
    })
}

/// Piecewise Hermite motion through keyframe poses; rates `None`: three-point estimates.
#[pyfunction]
#[pyo3(signature = (t, positions, rotations, velocities = None, omegas = None, form = "local", extrapolate = "raise", keep_signs = false))]
#[allow(clippy::too_many_arguments)]
pub fn motion_hermite_spline(
    t: PyReadonlyArray1<'_, f64>,
    positions: PyReadonlyArray2<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    velocities: Option<PyReadonlyArray2<'_, f64>>,
    omegas: Option<PyReadonlyArray2<'_, f64>>,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeMotion> {
    guard(|| {
        let o = options(form, extrapolate, keep_signs)?;
        let v = velocities.map(|v| vec3s(&v, "velocities")).transpose()?;
        let w = omegas.map(|w| vec3s(&w, "angular_velocities")).transpose()?;
        RigidMotion::hermite_spline(
            &times(&t)?,
            &vec3s(&positions, "positions")?,
            v.as_deref(),
            &quats(&rotations, "rotations")?,
            w.as_deref(),
            o,
        )
        .map(motion)
        .map_err(err)
    })
}

/// The B-spline motion through keyframe poses with an end condition per end and half:
/// `*_p` for the positions (`"natural"`, `"clamped"` with velocity `*_v`, `"periodic"`), `*_r`
/// for the orientations (the same with body angular velocity `*_w`, rad/s).
#[pyfunction]
#[pyo3(signature = (t, positions, rotations, order, start_p, start_v, start_r, start_w, end_p, end_v, end_r, end_w, max_iterations = 50, tolerance = 1e-12, form = "local", extrapolate = "raise", keep_signs = false))]
#[allow(clippy::too_many_arguments)]
pub fn motion_interpolate(
    py: Python<'_>,
    t: PyReadonlyArray1<'_, f64>,
    positions: PyReadonlyArray2<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    start_p: &str,
    start_v: [f64; 3],
    start_r: &str,
    start_w: [f64; 3],
    end_p: &str,
    end_v: [f64; 3],
    end_r: &str,
    end_w: [f64; 3],
    #[pyo3(from_py_with = crate::max_iterations_arg)] max_iterations: usize,
    tolerance: f64,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<(NativeMotion, usize, f64)> {
    guard(|| {
        let o = InterpolateOptions { curve: options(form, extrapolate, keep_signs)?, max_iterations, tolerance, ..Default::default() };
        let start = KeyframeEnd { position: end_condition(start_p, start_v, "start")?, orientation: end_condition(start_r, start_w, "start")? };
        let end = KeyframeEnd { position: end_condition(end_p, end_v, "end")?, orientation: end_condition(end_r, end_w, "end")? };
        let (ts, ps, qs) = (times(&t)?, vec3s(&positions, "positions")?, quats(&rotations, "rotations")?);
        let (m, rep) = maybe_detach(py, ts.len(), || RigidMotion::interpolate_with(&ts, &ps, &qs, order, start, end, &o)).map_err(err)?;
        Ok((motion(m), rep.iterations, rep.max_keyframe_error))
    })
}

/// The motion of a position curve and an orientation curve over the same domain (the curves are
/// shared, not copied; a Python callable seen as a curve is refused).
#[pyfunction]
pub fn motion_from_curves(position: &NativePosition, orientation: &NativeCurve) -> PyResult<NativeMotion> {
    guard(|| {
        let Some(q) = orientation.shared() else {
            return Err(PyValueError::new_err("orientation_curve: a Python callable cannot be part of a RigidMotion"));
        };
        let (a, b) = (position.inner.domain(), orientation.curve().domain());
        RigidMotion::new(position.inner.clone(), q).map(motion).map_err(|e| match e {
            quatcurve::Error::InvalidValue { arg: "orientation", .. } => PyValueError::new_err(format!(
                "orientation_curve: its domain ({:?}, {:?}) differs from position_curve's ({:?}, {:?})",
                b.0, b.1, a.0, a.1
            )),
            e => err(e),
        })
    })
}

/// Least-squares B-spline position curve of `order` on `knots` (measured from `t0`) through
/// `points` at `t` (`weights` one per sample or `None`; `smoothing` λ on `∫|p''|² dt`): `(curve,
/// controls (n, 3), rms)`.
#[pyfunction]
#[pyo3(signature = (t, points, order, knots, weights = None, smoothing = 0.0, t0 = 0.0))]
pub fn position_fit<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    points: PyReadonlyArray2<'py, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    knots: PyReadonlyArray1<'py, f64>,
    weights: Option<PyReadonlyArray1<'py, f64>>,
    smoothing: f64,
    t0: f64,
) -> PyResult<(NativePosition, Bound<'py, PyArray2<f64>>, f64)> {
    guard(|| {
        let w = weights.as_ref().map(times).transpose()?;
        let (ts, pts, kn) = (times(&t)?, vec3s(&points, "positions")?, times(&knots)?);
        let (c, rms) =
            maybe_detach(py, ts.len(), || PositionBSpline::fit_from(t0, order, &kn, &ts, &pts, w.as_deref(), smoothing)).map_err(err)?;
        let ctrl = rows3(c.control_points().iter().copied()).into_pyarray(py);
        Ok((NativePosition { inner: Arc::new(c) }, ctrl, rms))
    })
}

/// `(vertices (V, 3), faces (F, 3))` as numpy arrays.
pub type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// Sweeps a 2-D `profile` (m, 2) along `motion` at times `t`: `(vertices (V, 3), faces (F, 3))`.
#[pyfunction]
#[pyo3(signature = (motion, profile, t, closed = true, caps = false, u = None, v = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    motion: &NativeMotion,
    profile: PyReadonlyArray2<'py, f64>,
    t: PyReadonlyArray1<'py, f64>,
    closed: bool,
    caps: bool,
    u: Option<PyReadonlyArray1<'py, f64>>,
    v: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<MeshArrays<'py>> {
    guard(|| {
        let p = profile.as_array();
        if p.ncols() != 2 {
            return Err(PyValueError::new_err(format!("profile must have shape (m, 2), got {:?}", p.shape())));
        }
        let prof: Vec<[f64; 2]> = p.rows().into_iter().map(|r| [r[0], r[1]]).collect();
        let mut opts = SweepOptions { closed, caps, ..Default::default() };
        if let Some(u) = u {
            opts.u = vec3(&u, "u")?;
        }
        if let Some(v) = v {
            opts.v = vec3(&v, "v")?;
        }
        let mesh = core_sweep(&motion.inner, &prof, &times(&t)?, opts).map_err(err)?;
        let nf = mesh.faces.len();
        let faces: Vec<i64> = mesh.faces.iter().flat_map(|f| f.map(i64::from)).collect();
        let faces = Array2::from_shape_vec((nf, 3), faces).expect("F x 3");
        Ok((rows3(mesh.vertices.into_iter()).into_pyarray(py), faces.into_pyarray(py)))
    })
}

/// Registers this module's classes and functions on `_native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativePosition>()?;
    m.add_class::<NativeMotion>()?;
    m.add_function(wrap_pyfunction!(position_bspline_knots, m)?)?;
    m.add_function(wrap_pyfunction!(position_bspline_uniform, m)?)?;
    m.add_function(wrap_pyfunction!(position_bezier, m)?)?;
    m.add_function(wrap_pyfunction!(position_cubic_hermite, m)?)?;
    m.add_function(wrap_pyfunction!(position_interpolate, m)?)?;
    m.add_function(wrap_pyfunction!(motion_bspline_knots, m)?)?;
    m.add_function(wrap_pyfunction!(motion_bspline_uniform, m)?)?;
    m.add_function(wrap_pyfunction!(motion_bezier, m)?)?;
    m.add_function(wrap_pyfunction!(motion_hermite, m)?)?;
    m.add_function(wrap_pyfunction!(motion_hermite_spline, m)?)?;
    m.add_function(wrap_pyfunction!(motion_interpolate, m)?)?;
    m.add_function(wrap_pyfunction!(motion_from_curves, m)?)?;
    m.add_function(wrap_pyfunction!(position_fit, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    Ok(())
}

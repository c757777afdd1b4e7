//! Bindings of the comparison baselines (`quatcurve::baselines`) and of the basis values used by
//! the report's figures. Conversion and error mapping only (pattern: see the crate docs).

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::{err, guard, options, quats, times, vec3, NativeCurve};
use quatcurve::baselines::{EndRates, SchlagBSpline, ShoemakeSpline, SlerpBezier, Squad};
use quatcurve::{BernsteinBasis, CumulativeBasis, KnotBasis};

/// Shoemake's slerp de Casteljau Bézier over `[t0, t1]` (baseline).
#[pyfunction]
#[pyo3(signature = (rotations, t0, t1, extrapolate = "raise", keep_signs = false))]
fn slerp_bezier(rotations: PyReadonlyArray2<'_, f64>, t0: f64, t1: f64, extrapolate: &str, keep_signs: bool) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let c = SlerpBezier::new(&q, (t0, t1), options("local", extrapolate, keep_signs)?).map_err(err)?;
        Ok(NativeCurve::new(c, "slerp_bezier"))
    })
}

/// The optional end body rates `start_rate`, `end_rate` (each shape (3,), rad/s).
fn end_rates(start: Option<PyReadonlyArray1<'_, f64>>, end: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<EndRates> {
    Ok(EndRates {
        start: start.map(|a| vec3(&a, "start_rate")).transpose()?,
        end: end.map(|a| vec3(&a, "end_rate")).transpose()?,
    })
}

/// Shoemake's spline through keyframes with Bisect/Double control points, `shortening` in (0, 1],
/// optional end body rates.
#[pyfunction]
#[pyo3(signature = (times, rotations, shortening = 1.0 / 3.0, extrapolate = "raise", keep_signs = false, start_rate = None, end_rate = None))]
#[allow(clippy::too_many_arguments)]
fn shoemake_spline(
    times: PyReadonlyArray1<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    shortening: f64,
    extrapolate: &str,
    keep_signs: bool,
    start_rate: Option<PyReadonlyArray1<'_, f64>>,
    end_rate: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let ts = self::times(&times)?;
        let rates = end_rates(start_rate, end_rate)?;
        let c = ShoemakeSpline::with_end_rates(&ts, &q, shortening, rates, options("local", extrapolate, keep_signs)?).map_err(err)?;
        Ok(NativeCurve::new(c, "shoemake_spline"))
    })
}

/// Squad through keyframes (baseline), optional end body rates.
#[pyfunction]
#[pyo3(signature = (times, rotations, extrapolate = "raise", keep_signs = false, start_rate = None, end_rate = None))]
fn squad(
    times: PyReadonlyArray1<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    extrapolate: &str,
    keep_signs: bool,
    start_rate: Option<PyReadonlyArray1<'_, f64>>,
    end_rate: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let ts = self::times(&times)?;
        let rates = end_rates(start_rate, end_rate)?;
        let c = Squad::with_end_rates(&ts, &q, rates, options("local", extrapolate, keep_signs)?).map_err(err)?;
        Ok(NativeCurve::new(c, "squad"))
    })
}

/// Schlag's slerp de Boor cubic B-spline: control rotations at `t0 + i·dt` (or at `times`, the
/// non-uniform construction), or (`interpolate`) through keyframes at those times.
#[pyfunction]
#[pyo3(signature = (rotations, t0 = 0.0, dt = 1.0, interpolate = false, tol = 1e-12, max_iter = 500, extrapolate = "raise", keep_signs = false, times = None))]
#[allow(clippy::too_many_arguments)]
fn schlag_bspline(
    rotations: PyReadonlyArray2<'_, f64>,
    t0: f64,
    dt: f64,
    interpolate: bool,
    tol: f64,
    #[pyo3(from_py_with = crate::max_iter_arg)] max_iter: usize,
    extrapolate: &str,
    keep_signs: bool,
    times: Option<PyReadonlyArray1<'_, f64>>,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let o = options("local", extrapolate, keep_signs)?;
        let ts = times.as_ref().map(|t| self::times(t)).transpose()?;
        let c = match (ts, interpolate) {
            (Some(ts), true) => SchlagBSpline::interpolate_times(&q, &ts, tol, max_iter, o),
            (Some(ts), false) => SchlagBSpline::with_times(&q, &ts, o),
            (None, true) => SchlagBSpline::interpolate(&q, t0, dt, tol, max_iter, o),
            (None, false) => SchlagBSpline::new(&q, t0, dt, o),
        }
        .map_err(err)?;
        Ok(NativeCurve::new(c, "schlag_bspline"))
    })
}

/// The core's dense cumulative rows at `t` as an (m, n+1) array.
fn cumulative_rows<'py, B: CumulativeBasis>(py: Python<'py>, b: &B, t: &[f64]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = quatcurve::dense_cumulative_values(b, "t", t).map_err(err)?;
    Ok(numpy::PyArray1::from_vec(py, v).reshape([t.len(), b.num_controls()])?)
}

/// Cumulative Bernstein basis `β̃_{i,n}` of degree `n` on `[t0, t1]` at times `t`: shape (m, n+1).
#[pyfunction]
fn bernstein_basis_values<'py>(py: Python<'py>, #[pyo3(from_py_with = crate::degree_arg)] degree: usize, t0: f64, t1: f64, t: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let b = BernsteinBasis::new(degree, t0, t1).map_err(err)?;
        cumulative_rows(py, &b, &times(&t)?)
    })
}

/// Cumulative B-spline basis `B̃_{i,k}` on `knots` for `num_controls` controls: shape (m, n+1).
#[pyfunction]
fn bspline_basis_values<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    knots: PyReadonlyArray1<'py, f64>,
    #[pyo3(from_py_with = crate::num_controls_arg)] num_controls: usize,
    t: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let b = KnotBasis::new(order, &times(&knots)?, num_controls).map_err(err)?;
        cumulative_rows(py, &b, &times(&t)?)
    })
}

/// Registers this module's functions in `_native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(slerp_bezier, m)?)?;
    m.add_function(wrap_pyfunction!(shoemake_spline, m)?)?;
    m.add_function(wrap_pyfunction!(squad, m)?)?;
    m.add_function(wrap_pyfunction!(schlag_bspline, m)?)?;
    m.add_function(wrap_pyfunction!(bernstein_basis_values, m)?)?;
    m.add_function(wrap_pyfunction!(bspline_basis_values, m)?)?;
    Ok(())
}

//! Bindings of `BSpline::minimum_energy` (minimum-energy curves through keyframes). Conversion
//! and error mapping only.

use numpy::{PyArrayDyn, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::{end_condition, err, maybe_detach, options, quat_rows, quats, NativeCurve};
use quatcurve::energy::Energy;
use quatcurve::{BSpline, Error, FitOptions, FitReport, Loss, MinimumEnergyOptions, MinimumEnergyReport};

pyo3::create_exception!(
    _native,
    ConvergenceError,
    pyo3::exceptions::PyValueError,
    "An iterative solver stopped before its tolerance (a ValueError); a fit's and a minimum-energy curve's carry `.report`."
);

/// The fit's report as the tuple `bspline_fit` returns: `(iterations, converged, cost,
/// rms_orientation, rms_angular_velocity, gyro_bias, smoothing, effective_dof, gcv)`.
pub(crate) fn fit_stats(r: &FitReport) -> FitStats {
    (
        r.iterations,
        r.converged,
        r.cost,
        r.rms_orientation,
        r.rms_angular_velocity,
        [r.gyro_bias.x, r.gyro_bias.y, r.gyro_bias.z],
        r.smoothing,
        r.effective_dof,
        r.gcv,
    )
}

/// A [`FitReport`] as the Python layer reads it (`FitReport(*stats)`, the bias as an array).
pub(crate) type FitStats = (usize, bool, f64, f64, f64, [f64; 3], f64, f64, f64);

/// A core error as a Python exception: a fit's and a minimum-energy curve's non-convergence →
/// [`ConvergenceError`] with their report tuple as `.report` (which the Python layer turns into
/// a `FitReport` / `MinimumEnergyReport`), anything else as [`err`] (which maps the other
/// solvers' non-convergence to a `ConvergenceError` too).
pub(crate) fn fit_err(py: Python<'_>, e: Error) -> PyErr {
    match &e {
        Error::FitNoConvergence(r) => {
            let pe = ConvergenceError::new_err(e.to_string());
            // setting an attribute on a fresh exception instance cannot fail short of memory
            let _ = pe.value(py).setattr("report", fit_stats(r));
            pe
        }
        Error::MinimumEnergyNoConvergence(r) => {
            let pe = ConvergenceError::new_err(e.to_string());
            let _ = pe.value(py).setattr("report", minimum_energy_stats(r));
            pe
        }
        _ => err(e),
    }
}

type MinimumEnergyStats = (f64, f64, usize, f64, f64, usize, usize, usize);

/// A [`MinimumEnergyReport`] as the tuple `bspline_minimum_energy` returns: `(energy,
/// start_energy, iterations, max_keyframe_error, max_rate_error, starts, chosen_start, merged_starts)`.
fn minimum_energy_stats(r: &MinimumEnergyReport) -> MinimumEnergyStats {
    (r.energy, r.start_energy, r.iterations, r.max_keyframe_error, r.max_rate_error, r.starts, r.chosen_start, r.merged_starts)
}

/// The fit options the smoothing, robust-loss and gyro arguments set: `inertia` (None: the
/// acceleration energy; a 3×3 tensor: the torque), `loss` one of "linear", "huber", "cauchy".
pub(crate) fn fit_options<'a>(
    inertia: Option<PyReadonlyArray2<'_, f64>>,
    loss: &str,
    loss_scale: f64,
    gyro_times: Option<&'a [f64]>,
    estimate_gyro_bias: bool,
    allow_unconverged: bool,
) -> PyResult<FitOptions<'a>> {
    let energy = match inertia {
        Some(i) => Energy::Torque(crate::dynamics_py::inertia(Some(i))?),
        None => Energy::Acceleration,
    };
    let loss = match loss {
        "linear" => Loss::Linear,
        "huber" => Loss::Huber,
        "cauchy" => Loss::Cauchy,
        _ => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "loss must be one of ('linear', 'huber', 'cauchy'), got {loss:?}"
            )))
        }
    };
    Ok(FitOptions {
        energy,
        loss,
        loss_scale,
        gyro_times,
        estimate_gyro_bias,
        allow_unconverged,
        ..Default::default()
    })
}

/// The B-spline through `rotations[j]` at `times[j]` of least `∫|Ω̇|²` (`inertia = None`) or
/// `∫|τ|²` (`inertia` a 3×3 tensor), with `knots_per_interval` spans between keyframes and end
/// conditions as `bspline_interpolate`'s. Returns `(curve, controls, knots, (energy,
/// start_energy, iterations, max_keyframe_error, max_rate_error, starts, chosen_start,
/// merged_starts))`.
#[pyfunction]
#[pyo3(signature = (times, rotations, order, start, start_w, end, end_w, knots_per_interval = 4, inertia = None, max_iterations = 100, tolerance = 1e-12, form = "local", extrapolate = "raise"))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn bspline_minimum_energy<'py>(
    py: Python<'py>,
    times: PyReadonlyArray1<'py, f64>,
    rotations: PyReadonlyArray2<'py, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    start: &str,
    start_w: [f64; 3],
    end: &str,
    end_w: [f64; 3],
    #[pyo3(from_py_with = crate::knots_per_interval_arg)] knots_per_interval: usize,
    inertia: Option<PyReadonlyArray2<'py, f64>>,
    #[pyo3(from_py_with = crate::max_iterations_arg)] max_iterations: usize,
    tolerance: f64,
    form: &str,
    extrapolate: &str,
) -> PyResult<(
    NativeCurve,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, numpy::PyArray1<f64>>,
    MinimumEnergyStats,
    f64,
)> {
    crate::guard(|| {
        let q = quats(&rotations, "rotations")?;
        let ts = crate::times(&times)?;
        let (s, e) = (end_condition(start, start_w, "start")?, end_condition(end, end_w, "end")?);
        let energy = match inertia {
            Some(i) => Energy::Torque(crate::dynamics_py::inertia(Some(i))?),
            None => Energy::Acceleration,
        };
        let o = MinimumEnergyOptions {
            energy,
            order,
            knots_per_interval,
            max_iterations,
            tolerance,
            curve: options(form, extrapolate, false)?,
        };
        let ts_ref: &[f64] = &ts;
        let (c, rep) = maybe_detach(py, ts_ref.len(), || BSpline::minimum_energy(ts_ref, &q, s, e, &o)).map_err(|e| fit_err(py, e))?;
        let (ctrl, knots) = (
            quat_rows(py, &c.control_rotations())?,
            numpy::PyArray1::from_slice(py, c.basis().knots()),
        );
        let origin = c.basis().origin();
        Ok((NativeCurve::cumulative(c, "bspline_minimum_energy"), ctrl, knots, minimum_energy_stats(&rep), origin))
    })
}

/// `∂E/∂δ_i` (shape `(n, 3)`) of the Gauss–Legendre energy (`inertia = None`: `∫|Ω̇|²`, else
/// `∫|τ|²`) under `q_i ← q_i Exp(δ_i)`, for a curve with a control-rotation Jacobian; the rule of
/// the solvers for a curve of this `order` (`Energy::points_per_span`).
#[pyfunction]
#[pyo3(signature = (curve, inertia = None, order = 4))]
fn energy_gradient<'py>(
    py: Python<'py>,
    curve: &NativeCurve,
    inertia: Option<PyReadonlyArray2<'py, f64>>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    crate::guard(|| {
        let jac = curve
            .jac
            .as_ref()
            .ok_or_else(|| pyo3::exceptions::PyValueError::new_err(format!("{} curves have no control-rotation Jacobian", curve.kind)))?;
        let energy = match inertia {
            Some(i) => Energy::Torque(crate::dynamics_py::inertia(Some(i))?),
            None => Energy::Acceleration,
        };
        let p = energy.points_per_span(order.clamp(2, 32));
        let g = quatcurve::energy::energy_gradient_of(&*curve.inner, &**jac, &energy, p).map_err(err)?;
        let rows: Vec<Vec<f64>> = g.iter().map(|v| vec![v.x, v.y, v.z]).collect();
        numpy::PyArray2::from_vec2(py, &rows).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(energy_gradient, m)?)?;
    m.add_function(wrap_pyfunction!(bspline_minimum_energy, m)?)?;
    m.add("ConvergenceError", m.py().get_type::<ConvergenceError>())?;
    Ok(())
}

//! Bindings of `BSpline::minimum_energy` (minimum-energy curves through keyframes). Conversion
//! and error mapping only.

use numpy::{PyArrayDyn, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::{end_condition, err, maybe_detach, options, quat_rows, quats, NativeCurve};
use quatcurve::energy::Energy;
use quatcurve::{BSpline, MinimumEnergyOptions};

/// The B-spline through `rotations[j]` at `times[j]` of least `∫|Ω̇|²` (`inertia = None`) or
/// `∫|τ|²` (`inertia` a 3×3 tensor), with `knots_per_interval` spans between keyframes and end
/// conditions as `bspline_interpolate`'s. Returns `(curve, controls, knots, (energy,
/// start_energy, iterations, max_keyframe_error, max_rate_error))`.
#[pyfunction]
#[pyo3(signature = (times, rotations, order, start, start_w, end, end_w, knots_per_interval = 4, inertia = None, max_iterations = 100, tolerance = 1e-12, form = "local", extrapolate = "raise"))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn bspline_minimum_energy<'py>(
    py: Python<'py>,
    times: PyReadonlyArray1<'py, f64>,
    rotations: PyReadonlyArray2<'py, f64>,
    order: usize,
    start: &str,
    start_w: [f64; 3],
    end: &str,
    end_w: [f64; 3],
    knots_per_interval: usize,
    inertia: Option<PyReadonlyArray2<'py, f64>>,
    max_iterations: usize,
    tolerance: f64,
    form: &str,
    extrapolate: &str,
) -> PyResult<(NativeCurve, Bound<'py, PyArrayDyn<f64>>, Bound<'py, numpy::PyArray1<f64>>, (f64, f64, usize, f64, f64))> {
    let q = quats(&rotations, "rotations")?;
    let ts = crate::times(&times);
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
    let (c, rep) = maybe_detach(py, ts_ref.len(), || BSpline::minimum_energy(ts_ref, &q, s, e, &o)).map_err(err)?;
    let (ctrl, knots) = (quat_rows(py, &c.control_rotations())?, numpy::PyArray1::from_slice(py, c.basis().knots()));
    let stats = (rep.energy, rep.start_energy, rep.iterations, rep.max_keyframe_error, rep.max_rate_error);
    Ok((NativeCurve::cumulative(c, "bspline_minimum_energy"), ctrl, knots, stats))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bspline_minimum_energy, m)?)?;
    Ok(())
}

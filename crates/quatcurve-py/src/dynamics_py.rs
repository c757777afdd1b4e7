//! Bindings of `quatcurve::dynamics`: torque, energies, peaks, joint jumps, summaries, break points
//! of any native curve. Conversion and error mapping only.

use numpy::{PyArray1, PyArray2, PyArrayDyn, PyReadonlyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::{err, guard, NativeCurve};
use quatcurve::dynamics::{self, Inertia, QuadratureOptions};

pub(crate) fn inertia(m: Option<PyReadonlyArray2<'_, f64>>) -> PyResult<Inertia> {
    let Some(m) = m else { return Ok(Inertia::default()) };
    let a = m.as_array();
    if a.shape() != [3, 3] {
        return Err(PyValueError::new_err(format!("inertia must have shape (3, 3), got {:?}", a.shape())));
    }
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = a[[i, j]];
        }
    }
    Inertia::new(r).map_err(err)
}

fn quad(rel_tol: f64, abs_tol: f64) -> QuadratureOptions {
    QuadratureOptions { rel_tol, abs_tol, ..Default::default() }
}

/// `∫|Ω̇|² dt` → `(value, error_estimate, evaluations)`.
#[pyfunction]
#[pyo3(signature = (curve, rel_tol = 1e-11, abs_tol = 1e-24))]
fn acceleration_energy(py: Python<'_>, curve: PyRef<'_, NativeCurve>, rel_tol: f64, abs_tol: f64) -> PyResult<(f64, f64, usize)> {
    guard(|| {
        let c = curve.curve();
        let r = curve.checked(py.detach(|| dynamics::acceleration_energy(c, &quad(rel_tol, abs_tol))))?;
        Ok((r.value, r.error_estimate, r.evaluations))
    })
}

/// `∫|τ|² dt`, `τ = IΩ̇ + Ω × IΩ` → `(value, error_estimate, evaluations)`.
#[pyfunction]
#[pyo3(signature = (curve, inertia = None, rel_tol = 1e-11, abs_tol = 1e-24))]
fn torque_energy(
    py: Python<'_>,
    curve: PyRef<'_, NativeCurve>,
    inertia: Option<PyReadonlyArray2<'_, f64>>,
    rel_tol: f64,
    abs_tol: f64,
) -> PyResult<(f64, f64, usize)> {
    guard(|| {
        let i = self::inertia(inertia)?;
        let c = curve.curve();
        let r = curve.checked(py.detach(|| dynamics::torque_energy(c, &i, &quad(rel_tol, abs_tol))))?;
        Ok((r.value, r.error_estimate, r.evaluations))
    })
}

/// `max|Ω̇|` → `(value, t)`.
#[pyfunction]
#[pyo3(signature = (curve, samples = 64))]
fn peak_acceleration(py: Python<'_>, curve: PyRef<'_, NativeCurve>, #[pyo3(from_py_with = crate::samples_arg)] samples: usize) -> PyResult<(f64, f64)> {
    guard(|| {
        let c = curve.curve();
        let p = curve.checked(py.detach(|| dynamics::peak(c, 2, &|k| k.alpha.norm(), samples)))?;
        Ok((p.value, p.t))
    })
}

/// `max|τ|` → `(value, t)`.
#[pyfunction]
#[pyo3(signature = (curve, inertia = None, samples = 64))]
fn peak_torque(py: Python<'_>, curve: PyRef<'_, NativeCurve>, inertia: Option<PyReadonlyArray2<'_, f64>>, #[pyo3(from_py_with = crate::samples_arg)] samples: usize) -> PyResult<(f64, f64)> {
    guard(|| {
        let i = self::inertia(inertia)?;
        let c = curve.curve();
        let p = curve.checked(py.detach(|| dynamics::peak(c, 2, &|k| dynamics::torque(k, &i).norm(), samples)))?;
        Ok((p.value, p.t))
    })
}

/// Torque at every time: shape `t.shape + (3,)`, body frame (or world).
#[pyfunction]
#[pyo3(signature = (curve, t, inertia = None, world = false))]
fn torque<'py>(
    py: Python<'py>,
    curve: PyRef<'py, NativeCurve>,
    t: PyReadonlyArrayDyn<'py, f64>,
    inertia: Option<PyReadonlyArray2<'py, f64>>,
    world: bool,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    guard(|| {
        let i = self::inertia(inertia)?;
        let write = move |j: usize, k: &quatcurve::Kinematics, o: &mut [&mut [f64]]| {
            crate::put_vec(o[0], j, if world { dynamics::torque_world(k, &i) } else { dynamics::torque(k, &i) })
        };
        Ok(curve.batch(py, &t, 2, &[3], write)?.remove(0))
    })
}

/// Rows `[t, |ΔΩ|, |ΔΩ̇|, |Ω| scale, |Ω̇| scale]` for every interior break point, or for the
/// times `at` when given.
#[pyfunction]
#[pyo3(signature = (curve, at = None))]
fn joint_jumps<'py>(
    py: Python<'py>,
    curve: PyRef<'py, NativeCurve>,
    at: Option<numpy::PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    guard(|| {
        let jumps = curve.checked(match at {
            None => Ok(dynamics::joint_jumps(curve.curve())),
            Some(at) => dynamics::joint_jumps_at(curve.curve(), &crate::times(&at)?),
        })?;
        let rows: Vec<Vec<f64>> = jumps.iter().map(|j| vec![j.t, j.omega, j.alpha, j.omega_scale, j.alpha_scale]).collect();
        if rows.is_empty() {
            return Ok(PyArray2::zeros(py, [0, 5], false));
        }
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    })
}

/// `quatcurve::dynamics::summarize_with_ends` → `(acceleration_energy, torque_energy,
/// peak_acceleration, peak_torque, max_omega_jump, max_alpha_jump, joint_impulse,
/// start_rate_miss, end_rate_miss)` (the misses `None` when that end's rate is not given).
#[pyfunction]
#[pyo3(signature = (curve, inertia = None, start_rate = None, end_rate = None))]
#[allow(clippy::type_complexity)]
fn summarize(
    py: Python<'_>,
    curve: PyRef<'_, NativeCurve>,
    inertia: Option<PyReadonlyArray2<'_, f64>>,
    start_rate: Option<numpy::PyReadonlyArray1<'_, f64>>,
    end_rate: Option<numpy::PyReadonlyArray1<'_, f64>>,
) -> PyResult<(f64, f64, f64, f64, f64, f64, f64, Option<f64>, Option<f64>)> {
    guard(|| {
        let i = self::inertia(inertia)?;
        let a = start_rate.map(|r| crate::vec3(&r, "start_rate")).transpose()?;
        let b = end_rate.map(|r| crate::vec3(&r, "end_rate")).transpose()?;
        let c = curve.curve();
        let s = curve.checked(py.detach(|| dynamics::summarize_with_ends(c, &i, a, b)))?;
        Ok((
            s.acceleration_energy,
            s.torque_energy,
            s.peak_acceleration,
            s.peak_torque,
            s.max_omega_jump,
            s.max_alpha_jump,
            s.joint_impulse,
            s.start_rate_miss,
            s.end_rate_miss,
        ))
    })
}

/// The curve's break points (domain ends included).
#[pyfunction]
fn breakpoints<'py>(py: Python<'py>, curve: PyRef<'py, NativeCurve>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, curve.curve().breakpoints())
}

/// Registers this module's functions in `_native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(acceleration_energy, m)?)?;
    m.add_function(wrap_pyfunction!(torque_energy, m)?)?;
    m.add_function(wrap_pyfunction!(peak_acceleration, m)?)?;
    m.add_function(wrap_pyfunction!(peak_torque, m)?)?;
    m.add_function(wrap_pyfunction!(torque, m)?)?;
    m.add_function(wrap_pyfunction!(joint_jumps, m)?)?;
    m.add_function(wrap_pyfunction!(breakpoints, m)?)?;
    m.add_function(wrap_pyfunction!(summarize, m)?)?;
    Ok(())
}

//! A Python callable with scipy `RotationSpline`'s `(t, order)` interface seen as a core
//! [`Curve`], so that `quatcurve::dynamics` measures any such curve. Conversion only.
//!
//! `f(t)` is a rotation (anything with `as_quat()`, scalar-last), `f(t, 1)` the body angular
//! velocity Ω (rad/s, shape (3,)), `f(t, 2)` the body angular acceleration Ω̇ (rad/s²) and, when
//! `max_order` is 3, `f(t, 3)` the body angular jerk Ω̈ (rad/s³). The core's measures ask for a
//! batch of times at once (a quadrature round, a golden-section step of every piece): the
//! callable is then called once per order with the array of times, as scipy's splines allow; a
//! callable that does not take arrays (its array call raises or returns the wrong shape) is
//! called time by time instead. Single times' results are kept by time, so that measures that
//! visit the same times call it once per time. A Python error raised inside a call is kept and raised after the core
//! returns; the calls after it return NaN, which ends the core's work quickly.

use std::collections::HashMap;
use std::sync::Mutex;

use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::{err, guard, NativeCurve};
use quatcurve::{Curve, Error, Extrapolate, Kinematics, Quat, Vec3};

/// The callable, its domain (first and last break point) and break points.
pub struct CallableCurve {
    f: Py<PyAny>,
    breaks: Vec<f64>,
    max_order: usize,
    error: Mutex<Option<PyErr>>,
    /// Results by the bits of `t`: the order they go up to and the kinematics.
    seen: Mutex<HashMap<u64, (usize, Kinematics)>>,
}

/// At most this many results are kept (then they are dropped and kept afresh).
const KEEP: usize = 1 << 16;

/// `k` with the rates above `order` zeroed (the [`Curve`] contract).
fn up_to(mut k: Kinematics, order: usize) -> Kinematics {
    if order < 3 {
        k.jerk = Vec3::ZERO;
    }
    if order < 2 {
        k.alpha = Vec3::ZERO;
    }
    if order < 1 {
        k.omega = Vec3::ZERO;
    }
    k
}

impl CallableCurve {
    /// The first Python error raised by a call since the last `take_error`, if any.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().map(|mut e| e.take()).unwrap_or(None)
    }

    /// `f` at all of `ts` at once, one call per order; `None` when the callable does not take an
    /// array of times (it raised, or the result has the wrong type or shape).
    fn call_many(&self, py: Python<'_>, ts: &[f64], order: usize) -> Option<Vec<Kinematics>> {
        if order > self.max_order {
            return None; // the single-time path reports it
        }
        let f = self.f.bind(py);
        let t = PyArray1::from_slice(py, ts);
        let rows = |obj: Bound<'_, PyAny>, width: usize| -> Option<Vec<f64>> {
            let a = obj.extract::<PyReadonlyArray2<'_, f64>>().ok()?;
            (a.shape() == [ts.len(), width]).then(|| a.as_array().iter().copied().collect())
        };
        let q = rows(f.call1((&t,)).ok()?.call_method0("as_quat").ok()?, 4)?;
        let mut ks: Vec<Kinematics> =
            q.chunks(4).map(|q| Kinematics { q: Quat::new(q[3], q[0], q[1], q[2]), ..Default::default() }).collect();
        for d in 1..=order {
            let v = rows(f.call1((&t, d)).ok()?, 3)?;
            for (k, v) in ks.iter_mut().zip(v.chunks(3)) {
                let v = Vec3::new(v[0], v[1], v[2]);
                match d {
                    1 => k.omega = v,
                    2 => k.alpha = v,
                    _ => k.jerk = v,
                }
            }
        }
        Some(ks)
    }

    fn call(&self, py: Python<'_>, t: f64, order: usize) -> PyResult<Kinematics> {
        let f = self.f.bind(py);
        let q: [f64; 4] = f.call1((t,))?.call_method0("as_quat")?.extract()?;
        let mut k = Kinematics { q: Quat::new(q[3], q[0], q[1], q[2]), ..Default::default() };
        let rates = [&mut k.omega, &mut k.alpha, &mut k.jerk];
        for (d, slot) in rates.into_iter().enumerate().take(order) {
            if d + 1 > self.max_order {
                return Err(PyValueError::new_err(format!(
                    "curve: order {} is needed here but the callable gives orders up to {} (max_order)",
                    d + 1,
                    self.max_order
                )));
            }
            let v: [f64; 3] = f.call1((t, d + 1))?.extract()?;
            *slot = Vec3::new(v[0], v[1], v[2]);
        }
        Ok(k)
    }
}

impl Curve for CallableCurve {
    fn domain(&self) -> (f64, f64) {
        (self.breaks[0], self.breaks[self.breaks.len() - 1])
    }

    fn extrapolate(&self) -> Extrapolate {
        Extrapolate::Error
    }

    fn breakpoints(&self) -> Vec<f64> {
        self.breaks.clone()
    }

    fn max_order(&self) -> usize {
        self.max_order
    }

    fn for_each_kinematics(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Kinematics)) -> quatcurve::Result<()> {
        quatcurve::check_derivative_order(order, 0, 3)?;
        let (a, b) = self.domain();
        if let Some(i) = ts.iter().position(|t| !(*t >= a && *t <= b)) {
            return Err(Error::OutOfDomain { arg: "t", index: i, t: ts[i], start: a, end: b });
        }
        let fresh = self.error.lock().map_or(false, |e| e.is_none());
        match fresh.then(|| Python::attach(|py| self.call_many(py, ts, order))).flatten() {
            Some(ks) => ks.iter().enumerate().for_each(|(i, k)| f(i, k)),
            None => ts.iter().enumerate().for_each(|(i, &t)| f(i, &self.kinematics_in_domain(t, order, &mut 0))),
        }
        Ok(())
    }

    fn kinematics_in_domain(&self, t: f64, order: usize, _hint: &mut usize) -> Kinematics {
        let nan = Vec3::new(f64::NAN, f64::NAN, f64::NAN);
        let failed = Kinematics { q: Quat::new(f64::NAN, f64::NAN, f64::NAN, f64::NAN), omega: nan, alpha: nan, jerk: nan };
        // The lock is not held during the call: the callable may evaluate this curve itself.
        if self.error.lock().map_or(true, |e| e.is_some()) {
            return failed;
        }
        if let Some(&(o, k)) = self.seen.lock().ok().as_ref().and_then(|m| m.get(&t.to_bits())) {
            if o >= order {
                return up_to(k, order);
            }
        }
        match Python::attach(|py| self.call(py, t, order)) {
            Ok(k) => {
                if let Ok(mut m) = self.seen.lock() {
                    if m.len() >= KEEP {
                        m.clear();
                    }
                    m.insert(t.to_bits(), (order, k));
                }
                k
            }
            Err(e) => {
                if let Ok(mut slot) = self.error.lock() {
                    slot.get_or_insert(e);
                }
                failed
            }
        }
    }
}

/// A native curve around the Python callable `f` (see the module docs) with break points
/// `breakpoints` (sorted, at least two; the first and last are the domain) and rates up to
/// `max_order` (2 or 3).
#[pyfunction]
#[pyo3(signature = (f, breakpoints, max_order = 2))]
fn callable_curve(f: Py<PyAny>, breakpoints: PyReadonlyArray1<'_, f64>, #[pyo3(from_py_with = crate::max_order_arg)] max_order: usize) -> PyResult<NativeCurve> {
    guard(|| {
        let breaks = crate::times(&breakpoints)?.into_owned();
        if breaks.len() < 2 {
            return Err(err(Error::TooFew { arg: "breakpoints", got: breaks.len(), need: 2 }));
        }
        let c = CallableCurve { f, breaks, max_order: max_order.min(3), error: Mutex::new(None), seen: Mutex::new(HashMap::new()) };
        Ok(NativeCurve::callable(c))
    })
}

/// Registers this module's function in `_native`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(callable_curve, m)?)?;
    Ok(())
}

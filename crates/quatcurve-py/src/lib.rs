//! `quatcurve._native`: the PyO3 bindings of the quatcurve core. Conversion and error mapping
//! only — every number comes from the `quatcurve` crate.
//!
//! # The pattern (extend it this way)
//!
//! * One Python class, [`NativeCurve`], holds any core curve as `Arc<dyn Curve + Send + Sync>`.
//!   A new curve kind needs **only a constructor**: a `#[pyfunction]` that converts its
//!   arguments (see [`quats`], [`options`], [`times`]), calls the core constructor, maps the
//!   error with [`err`] and returns `NativeCurve::new(curve)`. Register it in [`_native`].
//!   The Python layer (`python/quatcurve/`) wraps it in a subclass of `quatcurve.Curve`.
//! * Batch methods take a float64 numpy array of times of any shape and return
//!   `t.shape + (4,)` (quaternions, scalar-last unless `scalar_first`) or `t.shape + (3,)`
//!   (physical angular rates). Results are written straight into the freshly allocated output
//!   array from [`Curve::for_each_kinematics`]: no intermediate buffer (times are copied only if
//!   the input is not C-contiguous). For batches of [`DETACH_MIN`] times or more the GIL is
//!   released while the core runs.
//!   Batches run in chunks of about [`WORK_PER_CHECK`] active factors (so a degree-30,000
//!   Bézier checks as often as a cubic), with `Python::check_signals` between chunks: Ctrl-C
//!   raises `KeyboardInterrupt` promptly ([`chunked`]).
//! * Errors: `quatcurve::Error` → `ValueError` with the core's message (it names the argument
//!   and the first bad index), `Error::OutOfMemory` → `MemoryError`; a wrong type is a
//!   `TypeError` raised by PyO3's conversion. Integer arguments go through [`count_arg`]
//!   (`#[pyo3(from_py_with = ...)]`): a negative or too large count is a `ValueError` naming the
//!   argument. Output sizes are checked before allocating ([`checked_len`], [`empty_array`]).
//!   Every function and method body runs inside [`guard`]: a panic (a bug) becomes a
//!   `RuntimeError` asking for a report, never a `PanicException`.
//! * Quaternion arrays crossing this boundary are scalar-last `(x, y, z, w)` rows; the core's
//!   `Quat` is `{w, x, y, z}`.

mod baselines_py;
mod callable_py;
mod clip_py;
mod dynamics_py;
mod energy_py;
mod motion_py;

use std::borrow::Cow;
use std::sync::Arc;
use std::time::Instant;

use numpy::ndarray::Dimension;
use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArray, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::marker::Ungil;
use pyo3::prelude::*;
use pyo3::types::{PyInt, PyTuple};
use quatcurve::{
    BSpline, Bezier, Curve, CurveJacobian, CurveOptions, EndCondition, Error, Extrapolate, FitKnots, FitOptions,
    Form, HermiteSpline, InterpolateOptions, Jacobian, Kinematics, Quat, TimeOrigin, UniformBSpline,
    Vec3,
};

/// Batches at least this long run with the GIL released.
pub const DETACH_MIN: usize = 4096;

/// Any core curve, shareable across threads.
pub type DynCurve = dyn Curve + Send + Sync;

/// The Jacobian side of a cumulative core curve.
pub type DynJacobian = dyn CurveJacobian + Send + Sync;

/// A core curve shared with another owner (a `RigidMotion` holding a `NativeCurve`'s curve).
pub(crate) struct Shared<C: ?Sized>(pub(crate) Arc<C>);

impl<C: Curve + ?Sized> Curve for Shared<C> {
    fn domain(&self) -> (f64, f64) {
        self.0.domain()
    }
    fn extrapolate(&self) -> Extrapolate {
        self.0.extrapolate()
    }
    fn kinematics_in_domain(&self, t: f64, order: usize, hint: &mut usize) -> Kinematics {
        self.0.kinematics_in_domain(t, order, hint)
    }
    fn eval_in_domain(&self, t: f64, hint: &mut usize) -> Quat {
        self.0.eval_in_domain(t, hint)
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.0.breakpoints()
    }
    fn work_per_point(&self) -> usize {
        self.0.work_per_point()
    }
    fn max_order(&self) -> usize {
        self.0.max_order()
    }
    fn for_each_kinematics(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Kinematics)) -> quatcurve::Result<()> {
        self.0.for_each_kinematics(ts, order, f)
    }
}

/// Maps a core error to `ValueError` carrying the core's message unchanged
/// ([`Error::OutOfMemory`]: `MemoryError`; [`Error::NoConvergence`]: `ConvergenceError`, a
/// `ValueError`).
pub fn err(e: Error) -> PyErr {
    match e {
        Error::OutOfMemory { .. } => PyMemoryError::new_err(e.to_string()),
        Error::NoConvergence { .. } => energy_py::ConvergenceError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// The last-resort safety net of every function and method of the module: runs `f` and turns a
/// Rust panic (a bug: causes are fixed where they are found) into a `RuntimeError` saying it is
/// an internal error to report, so that no `PanicException` reaches Python.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned());
            Err(PyRuntimeError::new_err(format!(
                "internal error in quatcurve (please report it with the call that caused it): {}",
                msg.unwrap_or_else(|| "panic".into())
            )))
        }
    }
}

/// A non-negative integer argument `arg`: a negative or too large value is a `ValueError`
/// naming it, a non-integer a `TypeError` naming it (PyO3's own conversion raises
/// `OverflowError` without the name).
pub fn count_arg(obj: &Bound<'_, PyAny>, arg: &str) -> PyResult<usize> {
    if let Ok(v) = obj.extract::<usize>() {
        return Ok(v);
    }
    let Ok(i) = obj.call_method0("__index__").and_then(|i| i.cast_into::<PyInt>().map_err(PyErr::from)) else {
        let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        return Err(PyTypeError::new_err(format!("{arg} must be an integer, got {ty}")));
    };
    if i.lt(0)? {
        return Err(PyValueError::new_err(format!("{arg} must be >= 0, got {i}")));
    }
    Err(PyValueError::new_err(format!("{arg} = {i} is too large")))
}

/// An `i32` argument `arg` (revolutions): out of range is a `ValueError` naming it.
pub fn i32_arg(obj: &Bound<'_, PyAny>, arg: &str) -> PyResult<i32> {
    if let Ok(v) = obj.extract::<i32>() {
        return Ok(v);
    }
    if obj.call_method0("__index__").is_err() {
        let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        return Err(PyTypeError::new_err(format!("{arg} must be an integer, got {ty}")));
    }
    Err(PyValueError::new_err(format!("{arg} = {obj} is out of range [-2**31, 2**31)")))
}

/// The per-argument converters for `#[pyo3(from_py_with = ...)]` (PyO3 passes no name).
macro_rules! count_args {
    ($($f:ident => $name:literal),* $(,)?) => {
        $(
            #[doc = concat!("`", $name, "` as a count (see [`count_arg`]).")]
            pub(crate) fn $f(o: &Bound<'_, PyAny>) -> PyResult<usize> {
                count_arg(o, $name)
            }
        )*
    };
}
count_args!(
    order_arg => "order",
    num_control_arg => "num_control",
    num_controls_arg => "num_controls",
    max_iterations_arg => "max_iterations",
    max_iter_arg => "max_iter",
    max_order_arg => "max_order",
    degree_arg => "degree",
    samples_arg => "samples",
    repeats_arg => "repeats",
    knots_per_interval_arg => "knots_per_interval",
);

/// `order` of a rate (`derivative`): a count (see [`count_arg`]) of at least 1. The core takes
/// order 0 too (the orientation alone), but a rate starts at order 1; orders above 3 are the
/// core's to refuse.
pub(crate) fn rate_order_arg(o: &Bound<'_, PyAny>) -> PyResult<usize> {
    match count_arg(o, "order")? {
        0 => Err(err(Error::OrderOutOfRange { arg: "order", got: 0, min: 1, max: 3 })),
        order => Ok(order),
    }
}

/// `revolutions` as an `i32` (see [`i32_arg`]).
pub(crate) fn revolutions_arg(o: &Bound<'_, PyAny>) -> PyResult<i32> {
    i32_arg(o, "revolutions")
}

/// Work (active factors) between two interrupt checks of a batch: ~0.5 ms here.
pub const WORK_PER_CHECK: usize = 1 << 16;

/// Runs `f(range)` over `0..n` in chunks of about [`WORK_PER_CHECK`] work (`work` per item),
/// checking for signals (Ctrl-C: `KeyboardInterrupt`) between chunks, re-attaching to the
/// interpreter for the check when the caller runs detached. Errors of `f` are mapped by `map`;
/// its indices are the batch's own (`range.start` added by `f`).
pub fn chunked<E>(
    n: usize,
    work: usize,
    mut f: impl FnMut(core::ops::Range<usize>) -> Result<(), E>,
    map: impl Fn(E) -> PyErr,
) -> PyResult<()> {
    let step = (WORK_PER_CHECK / work.max(1)).max(1);
    let mut start = 0;
    while start < n {
        let end = n.min(start.saturating_add(step));
        f(start..end).map_err(&map)?;
        start = end;
        if start < n {
            Python::attach(|py| py.check_signals())?;
        }
    }
    Ok(())
}

/// An error of a chunk of a batch with the batch index of its time (`t[index]`) restored.
pub fn shift_time_index(e: Error, by: usize) -> Error {
    match e {
        Error::OutOfDomain { arg, index, t, start, end } => Error::OutOfDomain { arg, index: index + by, t, start, end },
        Error::NonFinite { arg: "t", index } => Error::NonFinite { arg: "t", index: index + by },
        e => e,
    }
}

/// Elements of an output of shape `dims`, or `MemoryError` when its bytes overflow or exceed
/// the memory available (checked before allocating: `quatcurve::error::check_available`).
pub fn checked_len(dims: &[usize], arg: &'static str) -> PyResult<usize> {
    let len = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    let bytes = len.and_then(|l| l.checked_mul(8)).ok_or_else(|| err(Error::OutOfMemory { arg, bytes: usize::MAX }))?;
    quatcurve::error::check_available(arg, bytes).map_err(err)?;
    Ok(len.unwrap_or(0))
}

/// An uninitialised float64 array of shape `dims`, allocated fallibly: sizes are checked first
/// ([`checked_len`]) and large arrays come from `numpy.empty`, whose failure is `MemoryError`
/// (numpy's C constructor in the `numpy` crate panics instead).
///
/// # Safety
/// The caller writes every element before the array is read.
pub unsafe fn empty_array<'py>(py: Python<'py>, dims: Vec<usize>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let len = checked_len(&dims, "output")?;
    if len < 1 << 20 {
        // SAFETY: the caller's contract; a small array cannot exhaust memory.
        return Ok(unsafe { PyArrayDyn::<f64>::new(py, dims, false) });
    }
    let np = py.import("numpy")?;
    let a = np.getattr("empty")?.call1((PyTuple::new(py, dims)?, np.getattr("float64")?))?;
    Ok(a.cast_into::<PyArrayDyn<f64>>()?)
}

/// A new array of shape `dims` (a few elements) filled by `fill`, which writes every element.
fn small_array<'py>(py: Python<'py>, dims: Vec<usize>, fill: impl FnOnce(&mut [f64])) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    // SAFETY: `fill` writes every element before the array is returned; nobody else holds it yet.
    let a = unsafe { PyArrayDyn::<f64>::new(py, dims, false) };
    fill(unsafe { a.as_slice_mut() }.map_err(|e| PyRuntimeError::new_err(e.to_string()))?);
    Ok(a)
}

/// Runs `f` with the GIL released when the batch has `n ≥ DETACH_MIN` elements.
pub(crate) fn maybe_detach<T: Ungil, F: Ungil + FnOnce() -> T>(py: Python<'_>, n: usize, f: F) -> T {
    if n >= DETACH_MIN {
        py.detach(f)
    } else {
        f()
    }
}

/// Reads an `(n, 4)` scalar-last array as quaternions (`arg` names it in errors).
pub fn quats(arr: &PyReadonlyArray2<'_, f64>, arg: &str) -> PyResult<Vec<Quat>> {
    let a = arr.as_array();
    if a.ncols() != 4 {
        return Err(PyValueError::new_err(format!("{arg} must have shape (n, 4), got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| Quat::new(r[3], r[0], r[1], r[2])).collect())
}

/// Reads a length-4 scalar-last array as one quaternion.
pub fn quat1(arr: &PyReadonlyArray1<'_, f64>, arg: &str) -> PyResult<Quat> {
    let a = arr.as_array();
    if a.len() != 4 {
        return Err(PyValueError::new_err(format!("{arg} must have shape (4,), got {:?}", a.shape())));
    }
    Ok(Quat::new(a[3], a[0], a[1], a[2]))
}

/// Reads a length-3 array as a vector.
pub fn vec3(arr: &PyReadonlyArray1<'_, f64>, arg: &str) -> PyResult<Vec3> {
    let a = arr.as_array();
    if a.len() != 3 {
        return Err(PyValueError::new_err(format!("{arg} must have shape (3,), got {:?}", a.shape())));
    }
    Ok(Vec3::new(a[0], a[1], a[2]))
}

/// Reads an `(n, 3)` array as vectors (`arg` names it in errors).
pub fn vec3s(arr: &PyReadonlyArray2<'_, f64>, arg: &str) -> PyResult<Vec<Vec3>> {
    let a = arr.as_array();
    if a.ncols() != 3 {
        return Err(PyValueError::new_err(format!("{arg} must have shape (n, 3), got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect())
}

/// A float array of any shape as a flat slice in C order (copied only when not C-contiguous;
/// the copy is allocated fallibly: `MemoryError` when it cannot be).
pub fn times<'a, D: Dimension>(arr: &'a PyReadonlyArray<'_, f64, D>) -> PyResult<Cow<'a, [f64]>> {
    match arr.as_slice() {
        Ok(s) => Ok(Cow::Borrowed(s)),
        Err(_) => {
            let n = arr.len();
            quatcurve::error::check_available("t", n.saturating_mul(8)).map_err(err)?;
            let mut v = Vec::new();
            v.try_reserve_exact(n).map_err(|_| err(Error::OutOfMemory { arg: "t", bytes: n.saturating_mul(8) }))?;
            v.extend(arr.as_array().iter().copied());
            Ok(Cow::Owned(v))
        }
    }
}

/// The message "`arg` must be one of (`choices`), got `value`".
fn not_one_of(arg: &str, value: &str, choices: &[&str]) -> String {
    let list: Vec<String> = choices.iter().map(|c| format!("'{c}'")).collect();
    format!("{arg} must be one of ({}), got '{value}'", list.join(", "))
}

/// Parses `form` (`"local"` | `"global"`: the construction form of the product),
/// `extrapolate` (see [`extrapolation`]) and `keep_signs` into the core's options.
pub fn options(form: &str, extrapolate: &str, keep_signs: bool) -> PyResult<CurveOptions> {
    let form = match form {
        "local" => Form::Local,
        "global" => Form::Global,
        _ => return Err(PyValueError::new_err(not_one_of("form", form, &["local", "global"]))),
    };
    Ok(CurveOptions { form, extrapolate: extrapolation(extrapolate)?, keep_signs })
}

/// The Python names of [`Extrapolate`], in the order the docs list them.
pub const EXTRAPOLATE_NAMES: [&str; 4] = ["raise", "clamp", "extend", "wrap"];

/// The one place that maps the Python names of [`Extrapolate`] to the core's variants:
/// `"raise"` → `Error`, `"clamp"` → `Clamp`, `"extend"` → `Extend` (the end spans continued),
/// `"wrap"` → `Wrap` (periodic). `Err` holds the `ValueError` message.
fn extrapolate_variant(name: &str) -> Result<Extrapolate, String> {
    match name {
        "raise" => Ok(Extrapolate::Error),
        "clamp" => Ok(Extrapolate::Clamp),
        "extend" => Ok(Extrapolate::Extend),
        "wrap" => Ok(Extrapolate::Wrap),
        _ => Err(not_one_of("extrapolate", name, &EXTRAPOLATE_NAMES)),
    }
}

/// `extrapolate` as the core's [`Extrapolate`] (see [`extrapolate_variant`]).
pub fn extrapolation(name: &str) -> PyResult<Extrapolate> {
    extrapolate_variant(name).map_err(PyValueError::new_err)
}

/// Any quatcurve curve. Built by the module's constructor functions; the Python classes in
/// `quatcurve` wrap it.
#[pyclass(frozen, module = "quatcurve._native")]
pub struct NativeCurve {
    inner: Arc<DynCurve>,
    kind: &'static str,
    jac: Option<Arc<DynJacobian>>,
    /// Set for a Python callable seen as a curve: where its calls leave their errors.
    callable: Option<Arc<callable_py::CallableCurve>>,
}

impl NativeCurve {
    /// Wraps a core curve; `kind` shows in `repr`.
    pub fn new(curve: impl Curve + Send + Sync + 'static, kind: &'static str) -> Self {
        NativeCurve { inner: Arc::new(curve), kind, jac: None, callable: None }
    }

    /// Wraps a Python callable seen as a curve (see `callable_py`).
    pub(crate) fn callable(curve: callable_py::CallableCurve) -> Self {
        let a = Arc::new(curve);
        NativeCurve { inner: a.clone(), kind: "callable", jac: None, callable: Some(a) }
    }

    /// `Err` with the first error a Python callable curve raised during the last core call,
    /// else `result` (mapped to `ValueError` when it is a core error).
    pub(crate) fn checked<T>(&self, result: quatcurve::Result<T>) -> PyResult<T> {
        if let Some(e) = self.callable.as_ref().and_then(|c| c.take_error()) {
            return Err(e);
        }
        result.map_err(err)
    }

    /// Wraps a cumulative core curve: like [`NativeCurve::new`], plus its Jacobians.
    pub fn cumulative<C: Curve + CurveJacobian + Send + Sync + 'static>(curve: C, kind: &'static str) -> Self {
        let a = Arc::new(curve);
        NativeCurve { inner: a.clone(), kind, jac: Some(a), callable: None }
    }

    /// The wrapped core curve.
    pub fn curve(&self) -> &DynCurve {
        &*self.inner
    }

    /// The curve's Jacobians, or `ValueError` for curves that have none (the baselines).
    fn jacobian_of(&self) -> PyResult<&DynJacobian> {
        self.jac.as_deref().ok_or_else(|| PyValueError::new_err(format!("{} curves have no control-rotation Jacobian", self.kind)))
    }

    /// The wrapped core curve, shared (for a `RigidMotion`); `None` for a Python callable, whose
    /// calls need this object to report their errors.
    pub(crate) fn shared(&self) -> Option<Shared<DynCurve>> {
        self.callable.is_none().then(|| Shared(self.inner.clone()))
    }

    /// Evaluates kinematics up to `order` at every time of `t` and hands each to `write(i, k, out)`
    /// where `out` is the row block of the output arrays; returns arrays of shape `t.shape + (w,)`
    /// for each width in `widths`.
    pub(crate) fn batch<'py>(
        &self,
        py: Python<'py>,
        t: &PyReadonlyArrayDyn<'py, f64>,
        order: usize,
        widths: &[usize],
        write: impl Fn(usize, &Kinematics, &mut [&mut [f64]]) + Send + Sync,
    ) -> PyResult<Vec<Bound<'py, PyArrayDyn<f64>>>> {
        // Sizes first: every output, before anything is allocated.
        for &w in widths {
            let mut dims = t.shape().to_vec();
            dims.push(w);
            checked_len(&dims, "output")?;
        }
        let ts = times(t)?;
        let outs = widths
            .iter()
            .map(|&w| {
                let mut dims = t.shape().to_vec();
                dims.push(w);
                // SAFETY: every element is written below before the array is returned; on error
                // the array is dropped unread.
                unsafe { empty_array(py, dims) }
            })
            .collect::<PyResult<Vec<_>>>()?;
        let mut slices = Vec::with_capacity(outs.len());
        for a in &outs {
            // SAFETY: the arrays were just created here, are C-contiguous and not shared yet.
            slices.push(unsafe { a.as_slice_mut() }.map_err(|e| PyRuntimeError::new_err(e.to_string()))?);
        }
        let curve = self.curve();
        let ts_ref: &[f64] = &ts;
        // In chunks of about WORK_PER_CHECK work, checking for Ctrl-C in between.
        let r = maybe_detach(py, ts_ref.len(), move || {
            chunked(
                ts_ref.len(),
                curve.work_per_point(),
                |r| {
                    let off = r.start;
                    curve
                        .for_each_kinematics(&ts_ref[r], order, &mut |i, k| write(off + i, k, &mut slices))
                        .map_err(|e| shift_time_index(e, off))
                },
                err,
            )
        });
        if let Some(e) = self.callable.as_ref().and_then(|c| c.take_error()) {
            return Err(e);
        }
        r?;
        Ok(outs)
    }
}

impl NativeCurve {
    /// The kinematics up to `order` at the one time `t`, checked as the batches check theirs
    /// (errors name `t[0]`).
    fn one(&self, t: f64, order: usize) -> PyResult<Kinematics> {
        let mut out = Kinematics::default();
        let r = self.curve().for_each_kinematics(&[t], order, &mut |_, k| out = *k);
        self.checked(r)?;
        Ok(out)
    }
}

#[inline(always)]
fn put_quat(out: &mut [f64], i: usize, q: Quat, scalar_first: bool) {
    let o = &mut out[4 * i..4 * i + 4];
    if scalar_first {
        o.copy_from_slice(&[q.w, q.x, q.y, q.z]);
    } else {
        o.copy_from_slice(&[q.x, q.y, q.z, q.w]);
    }
}

/// The rate of derivative order `d` (1: Ω, 2: Ω̇, 3 and above: Ω̈) of `k`.
#[inline(always)]
fn rate(k: &Kinematics, d: usize) -> Vec3 {
    match d {
        1 => k.omega,
        2 => k.alpha,
        _ => k.jerk,
    }
}

#[inline(always)]
pub(crate) fn put_vec(out: &mut [f64], i: usize, v: Vec3) {
    out[3 * i..3 * i + 3].copy_from_slice(&[v.x, v.y, v.z]);
}

#[pymethods]
impl NativeCurve {
    /// `(t_start, t_end)`.
    fn domain(&self) -> (f64, f64) {
        self.inner.domain()
    }

    /// Unit quaternions at every time: shape `t.shape + (4,)`, scalar-last unless `scalar_first`.
    #[pyo3(signature = (t, scalar_first = false))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
        scalar_first: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let mut v = self.batch(py, &t, 0, &[4], move |i, k, o| put_quat(o[0], i, k.q, scalar_first))?;
            Ok(v.remove(0))
        })
    }

    /// [`NativeCurve::eval`] at one time given as a float (the commonest call, without the
    /// 0-d array and its borrow): shape `(4,)`, or `(1, 4)` when `stacked` (the array a single
    /// `Rotation` holds).
    #[pyo3(signature = (t, scalar_first = false, stacked = false))]
    fn eval_at<'py>(&self, py: Python<'py>, t: f64, scalar_first: bool, stacked: bool) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let q = self.one(t, 0)?.q;
            small_array(py, if stacked { vec![1, 4] } else { vec![4] }, |o| put_quat(o, 0, q, scalar_first))
        })
    }

    /// [`NativeCurve::derivative`] at one time given as a float: shape `(3,)`.
    #[pyo3(signature = (t, order, world = false))]
    fn derivative_at<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        #[pyo3(from_py_with = crate::rate_order_arg)] order: usize,
        world: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let k = self.one(t, order)?;
            let v = rate(&if world { k.to_world() } else { k }, order);
            small_array(py, vec![3], |o| put_vec(o, 0, v))
        })
    }

    /// The `order`-th physical angular rate (1: Ω rad/s, 2: Ω̇ rad/s², 3: Ω̈ rad/s³), body frame
    /// or world frame (`world`): shape `t.shape + (3,)`.
    #[pyo3(signature = (t, order, world = false))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
        #[pyo3(from_py_with = crate::rate_order_arg)] order: usize,
        world: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let mut v = self.batch(py, &t, order, &[3], move |i, k, o| {
                // (body rates by reference: copying the whole `Kinematics` and an array of its
                // rates per point took this closure to 12% of the samples of `c(t), c(t, 1),
                // c(t, 2)` under perf, 2% now; c(t, 1) 71 -> 61 ns per point, bench_python.py)
                let kw;
                let k = if world { kw = k.to_world(); &kw } else { k };
                put_vec(o[0], i, rate(k, order));
            })?;
            Ok(v.remove(0))
        })
    }

    /// Orientation and rates up to `order` in one pass: a tuple `(q, Ω, Ω̇, Ω̈)[:order + 1]` of
    /// arrays shaped `t.shape + (4,)` and `t.shape + (3,)`.
    #[pyo3(signature = (t, order, world = false, scalar_first = false))]
    fn kinematics<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
        #[pyo3(from_py_with = crate::order_arg)] order: usize,
        world: bool,
        scalar_first: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        guard(|| {
            let widths = [4, 3, 3, 3];
            // order > 3: the core refuses it before any write
            let v = self.batch(py, &t, order, &widths[..=order.min(3)], move |i, k, o| {
                let kw;
                let k = if world { kw = k.to_world(); &kw } else { k };
                put_quat(o[0], i, k.q, scalar_first);
                for d in 1..=order.min(3) {
                    put_vec(o[d], i, rate(k, d));
                }
            })?;
            PyTuple::new(py, v)
        })
    }

    /// `d^k q / dt^k` of the unit quaternion (k = `order`, 0..=3): shape `t.shape + (4,)`.
    #[pyo3(signature = (t, order, scalar_first = false))]
    fn quat_derivative<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
        #[pyo3(from_py_with = crate::order_arg)] order: usize,
        scalar_first: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let mut v = self.batch(py, &t, order, &[4], move |i, k, o| {
                put_quat(o[0], i, k.quat_derivative(order), scalar_first)
            })?;
            Ok(v.remove(0))
        })
    }

    /// Benchmark helper: seconds taken by each of `repeats` pure-Rust batch evaluations of the
    /// (1-D) times `t`, with the GIL released, each into a fresh output buffer:
    /// `api = "many"`: `Curve::eval_many` into `Vec<Quat>` (`order` 0) or
    /// `Curve::kinematics_many` into `Vec<Kinematics>` (`order` 1..=3);
    /// `api = "for_each"`: `Curve::for_each_kinematics` into a `Vec<f64>` holding exactly what
    /// the Python call returns (4 + 3·order numbers per time).
    #[pyo3(signature = (t, order = 0, repeats = 5, api = "many"))]
    fn bench_rust_batch(
        &self,
        py: Python<'_>,
        t: PyReadonlyArray1<'_, f64>,
        #[pyo3(from_py_with = crate::order_arg)] order: usize,
        #[pyo3(from_py_with = crate::repeats_arg)] repeats: usize,
        api: &str,
    ) -> PyResult<Vec<f64>> {
        guard(|| {
            let for_each = match api {
                "many" => false,
                "for_each" => true,
                _ => return Err(PyValueError::new_err(format!("api must be 'many' or 'for_each', got {api:?}"))),
            };
            if repeats > 10_000 {
                return Err(PyValueError::new_err(format!("repeats = {repeats} is out of range [0, 10000]")));
            }
            let ts = times(&t)?;
            let ts: &[f64] = &ts;
            let curve = self.curve();
            py.detach(move || {
                let mut secs = Vec::with_capacity(repeats);
                for _ in 0..repeats {
                    let start = Instant::now();
                    if for_each {
                        let w = 4 + 3 * order.min(3); // order > 3: refused by the core below
                        let mut out = quatcurve::error::try_vec("t", ts.len().saturating_mul(w), 0.0f64)?;
                        curve.for_each_kinematics(ts, order, &mut |i, k| {
                            let o = &mut out[w * i..w * i + w];
                            o[..4].copy_from_slice(&[k.q.x, k.q.y, k.q.z, k.q.w]);
                            for (j, v) in [k.omega, k.alpha, k.jerk].iter().enumerate().take(order) {
                                o[4 + 3 * j..7 + 3 * j].copy_from_slice(&[v.x, v.y, v.z]);
                            }
                        })?;
                        std::hint::black_box(&out);
                    } else if order == 0 {
                        let mut out = quatcurve::error::try_vec("t", ts.len(), Quat::IDENTITY)?;
                        curve.eval_many(ts, &mut out)?;
                        std::hint::black_box(&out);
                    } else {
                        let mut out = quatcurve::error::try_vec("t", ts.len(), Kinematics::default())?;
                        curve.kinematics_many(ts, order, &mut out)?;
                        std::hint::black_box(&out);
                    }
                    secs.push(start.elapsed().as_secs_f64());
                }
                Ok(secs)
            })
            .map_err(err)
        })
    }

    /// Jacobian blocks at one time `t` w.r.t. the active control rotations
    /// (`q_i ← q_i·exp(δ_i/2)`, δ_i physical): `(indices (m,), blocks (m, order + 1, 3, 3))` with
    /// `blocks[a, d]` = ∂(θ, Ω, Ω̇, Ω̈)[d]/∂δ of control `indices[a]` (θ the body rotation vector
    /// of the change of q(t)).
    #[pyo3(signature = (t, order = 2))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        #[pyo3(from_py_with = crate::order_arg)] order: usize,
    ) -> PyResult<(Bound<'py, numpy::PyArray1<i64>>, Bound<'py, PyArrayDyn<f64>>)> {
        guard(|| {
            let mut out = Jacobian::default();
            self.jacobian_of()?.jacobian_into(t, order, &mut 0, &mut out).map_err(err)?;
            let m = out.blocks.len();
            let mut flat = Vec::with_capacity(m * (order + 1) * 9);
            for b in &out.blocks {
                for blk in b.iter().take(order + 1) {
                    flat.extend(blk.iter().flatten());
                }
            }
            let idx: Vec<i64> = out.indices().map(|i| i as i64).collect();
            let blocks = numpy::PyArray1::from_vec(py, flat).reshape(vec![m, order + 1, 3, 3])?;
            Ok((numpy::PyArray1::from_vec(py, idx), blocks))
        })
    }

    /// Jacobian blocks at every time of `t` (any shape S), each widened to the curve's
    /// `jacobian_width()` k (`quatcurve::CumulativeCurve::jacobian_for_each`): `(indices S + (k,),
    /// blocks S + (k, order + 1, 3, 3))`. Errors name `t[i]` by flat index.
    #[pyo3(signature = (t, order = 2))]
    fn jacobian_many<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
        #[pyo3(from_py_with = crate::order_arg)] order: usize,
    ) -> PyResult<(Bound<'py, PyArrayDyn<i64>>, Bound<'py, PyArrayDyn<f64>>)> {
        guard(|| {
            let jc = self.jacobian_of()?;
            let k = jc.jacobian_width();
            let mut idx_dims = t.shape().to_vec();
            idx_dims.push(k);
            let n_idx = checked_len(&idx_dims, "indices")?;
            let mut blk_dims = idx_dims.clone();
            blk_dims.extend([order + 1, 3, 3]);
            checked_len(&blk_dims, "blocks")?;
            let ts = times(&t)?;
            // SAFETY: every element is written below (one Jacobian of k blocks per time) before
            // the array is returned; on error it is dropped unread.
            let blocks = unsafe { empty_array(py, blk_dims) }?;
            // SAFETY: just created here, C-contiguous, not shared yet.
            let flat = unsafe { blocks.as_slice_mut() }.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            let mut idx: Vec<i64> = Vec::new();
            idx.try_reserve_exact(n_idx).map_err(|_| err(Error::OutOfMemory { arg: "indices", bytes: n_idx.saturating_mul(8) }))?;
            let per = k * (order + 1) * 9;
            let ts_ref: &[f64] = &ts;
            let idx_ref = &mut idx;
            maybe_detach(py, ts_ref.len(), move || {
                chunked(
                    ts_ref.len(),
                    jc.jacobian_width().saturating_mul(order + 1),
                    |r| {
                        let off = r.start;
                        jc.jacobian_for_each(&ts_ref[r], order, &mut |i, j| {
                            let o = &mut flat[(off + i) * per..(off + i + 1) * per];
                            let mut w = 0;
                            for b in &j.blocks {
                                for blk in b.iter().take(order + 1) {
                                    for row in blk {
                                        o[w..w + 3].copy_from_slice(row);
                                        w += 3;
                                    }
                                }
                            }
                            idx_ref.extend(j.indices().map(|c| c as i64));
                        })
                        .map_err(|e| shift_time_index(e, off))
                    },
                    err,
                )
            })?;
            let idx = numpy::PyArray1::from_vec(py, idx).reshape(idx_dims)?;
            Ok((idx, blocks))
        })
    }

    /// `(k, n)`: the blocks per time of `jacobian_many` and the number of control rotations the
    /// Jacobian indices run over (phantom end rotations of uniform B-splines included).
    fn jacobian_shape(&self) -> PyResult<(usize, usize)> {
        let jc = self.jacobian_of()?;
        Ok((jc.jacobian_width(), jc.jacobian_controls()))
    }

    fn __repr__(&self) -> String {
        let (a, b) = self.inner.domain();
        format!("<quatcurve._native.NativeCurve {} on [{a}, {b}]>", self.kind)
    }
}

/// Cumulative Bézier curve of degree `n = len(rotations) − 1` over `[t0, t1]` (paper eq. 10).
#[pyfunction]
#[pyo3(signature = (rotations, t0, t1, form = "local", extrapolate = "raise", keep_signs = false))]
fn bezier(
    rotations: PyReadonlyArray2<'_, f64>,
    t0: f64,
    t1: f64,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let c = Bezier::new(&q, (t0, t1), options(form, extrapolate, keep_signs)?).map_err(err)?;
        Ok(NativeCurve::cumulative(c, "bezier"))
    })
}

/// Cubic Hermite curve from `q_a` at `t0` to `q_b` at `t1` with physical body angular velocities
/// `omega_a`, `omega_b` (rad/s) and `revolutions` extra whole turns (paper §5.2).
#[pyfunction]
#[pyo3(signature = (q_a, q_b, omega_a, omega_b, t0, t1, revolutions = 0, form = "local", extrapolate = "raise", keep_signs = false))]
#[allow(clippy::too_many_arguments)]
fn hermite(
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
) -> PyResult<NativeCurve> {
    guard(|| {
        let c = Bezier::hermite(
            quat1(&q_a, "q_a")?,
            quat1(&q_b, "q_b")?,
            vec3(&omega_a, "omega_a")?,
            vec3(&omega_b, "omega_b")?,
            (t0, t1),
            revolutions,
            options(form, extrapolate, keep_signs)?,
        )
        .map_err(err)?;
        Ok(NativeCurve::cumulative(c, "hermite"))
    })
}

/// Uniform B-spline of `order` with control rotation `i` at `t0 + i·dt`, phantom ends, domain
/// `[t0, t0 + n·dt]`; starts at `q_0`, ends at `q_n` (paper appendix).
#[pyfunction]
#[pyo3(signature = (rotations, order = 4, t0 = 0.0, dt = 1.0, form = "local", extrapolate = "raise", keep_signs = false))]
fn bspline_uniform(
    rotations: PyReadonlyArray2<'_, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    t0: f64,
    dt: f64,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let c = UniformBSpline::with_times(order, &q, t0, dt, options(form, extrapolate, keep_signs)?).map_err(err)?;
        Ok(NativeCurve::cumulative(c, "bspline_uniform"))
    })
}

/// B-spline of `order` on explicit non-decreasing `knots` (`len(rotations) + order` of them)
/// measured from the time `t0`, domain `t0 + [knots[order−1], knots[n+1]]` (paper §5.3).
#[pyfunction]
#[pyo3(signature = (rotations, order, knots, t0 = 0.0, form = "local", extrapolate = "raise", keep_signs = false))]
fn bspline_knots(
    rotations: PyReadonlyArray2<'_, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    knots: PyReadonlyArray1<'_, f64>,
    t0: f64,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let c = BSpline::new(order, &times(&knots)?, &q, options(form, extrapolate, keep_signs)?).map_err(err)?;
        let c = if t0 == 0.0 { c } else { c.with_time_origin(t0).map_err(err)? };
        Ok(NativeCurve::cumulative(c, "bspline_knots"))
    })
}

/// Piecewise slerp through `rotations[i]` at strictly increasing `times[i]` (paper §4.1).
#[pyfunction]
#[pyo3(signature = (times, rotations, form = "local", extrapolate = "raise", keep_signs = false))]
fn piecewise_slerp(
    times: PyReadonlyArray1<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let ts = self::times(&times)?;
        let c = BSpline::piecewise_slerp(&ts, &q, options(form, extrapolate, keep_signs)?).map_err(err)?;
        Ok(NativeCurve::cumulative(c, "piecewise_slerp"))
    })
}

pub(crate) fn end_condition(kind: &str, w: [f64; 3], arg: &str) -> PyResult<EndCondition> {
    match kind {
        "natural" => Ok(EndCondition::Natural),
        "periodic" => Ok(EndCondition::Periodic),
        "clamped" => Ok(EndCondition::Clamped(Vec3::new(w[0], w[1], w[2]))),
        _ => Err(PyValueError::new_err(format!("{arg} must be 'natural', 'periodic' or 'clamped', got {kind:?}"))),
    }
}

fn quat_rows<'py>(py: Python<'py>, qs: &[Quat]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let mut flat = Vec::with_capacity(4 * qs.len());
    qs.iter().for_each(|q| flat.extend_from_slice(&q.to_xyzw()));
    Ok(numpy::PyArray1::from_vec(py, flat).reshape(vec![qs.len(), 4])?)
}

/// Interpolating B-spline of `order` through `rotations[j]` at `times[j]` with end
/// conditions `start`, `end` (`"natural"`, `"periodic"`, `"clamped"` with body angular velocity
/// `start_w` / `end_w`, rad/s). Returns `(curve, controls, knots, iterations, max_error)`.
#[pyfunction]
#[pyo3(signature = (times, rotations, order, start, start_w, end, end_w, max_iterations = 50, tolerance = 1e-12, form = "local", extrapolate = "raise", keep_signs = false))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn bspline_interpolate<'py>(
    py: Python<'py>,
    times: PyReadonlyArray1<'py, f64>,
    rotations: PyReadonlyArray2<'py, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    start: &str,
    start_w: [f64; 3],
    end: &str,
    end_w: [f64; 3],
    #[pyo3(from_py_with = crate::max_iterations_arg)] max_iterations: usize,
    tolerance: f64,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<(NativeCurve, Bound<'py, PyArrayDyn<f64>>, Bound<'py, numpy::PyArray1<f64>>, usize, f64, f64)> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let ts = self::times(&times)?;
        let (s, e) = (end_condition(start, start_w, "start")?, end_condition(end, end_w, "end")?);
        let o = InterpolateOptions { curve: options(form, extrapolate, keep_signs)?, max_iterations, tolerance, ..Default::default() };
        let ts_ref: &[f64] = &ts;
        let (c, rep) = maybe_detach(py, ts_ref.len(), || BSpline::interpolate_with(ts_ref, &q, order, s, e, &o)).map_err(err)?;
        let (ctrl, knots) = (quat_rows(py, &c.control_rotations())?, numpy::PyArray1::from_slice(py, c.basis().knots()));
        let origin = c.basis().origin();
        Ok((NativeCurve::cumulative(c, "bspline_interpolate"), ctrl, knots, rep.iterations, rep.max_keyframe_error, origin))
    })
}

/// Least-squares B-spline fit: `knots` (explicit) or `num_control` (clamped uniform).
/// `auto_smoothing`: λ by generalised cross-validation (`smoothing` then 0).
/// Returns `(curve, controls, knots, (iterations, converged, cost, rms_orientation,
/// rms_angular_velocity, gyro_bias, smoothing, effective_dof, gcv))`; the fit options as
/// `energy_py::fit_options` reads them.
#[pyfunction]
#[pyo3(signature = (times, rotations, order, knots = None, num_control = 0, weights = None, smoothing = 0.0, angular_velocities = None, gyro_weight = 1.0, max_iterations = 50, tolerance = 1e-12, form = "local", extrapolate = "raise", inertia = None, loss = "linear", loss_scale = 1.0, gyro_times = None, estimate_gyro_bias = false, allow_unconverged = false, auto_smoothing = false))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn bspline_fit<'py>(
    py: Python<'py>,
    times: PyReadonlyArray1<'py, f64>,
    rotations: PyReadonlyArray2<'py, f64>,
    #[pyo3(from_py_with = crate::order_arg)] order: usize,
    knots: Option<PyReadonlyArray1<'py, f64>>,
    #[pyo3(from_py_with = crate::num_control_arg)] num_control: usize,
    weights: Option<PyReadonlyArray1<'py, f64>>,
    smoothing: f64,
    angular_velocities: Option<PyReadonlyArray2<'py, f64>>,
    gyro_weight: f64,
    #[pyo3(from_py_with = crate::max_iterations_arg)] max_iterations: usize,
    tolerance: f64,
    form: &str,
    extrapolate: &str,
    inertia: Option<PyReadonlyArray2<'py, f64>>,
    loss: &str,
    loss_scale: f64,
    gyro_times: Option<PyReadonlyArray1<'py, f64>>,
    estimate_gyro_bias: bool,
    allow_unconverged: bool,
    auto_smoothing: bool,
) -> PyResult<(NativeCurve, Bound<'py, PyArrayDyn<f64>>, Bound<'py, numpy::PyArray1<f64>>, energy_py::FitStats, f64)> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let ts = self::times(&times)?;
        let kn = knots.as_ref().map(|k| self::times(k).map(|c| c.into_owned())).transpose()?;
        let w = weights.as_ref().map(|w| self::times(w).map(|c| c.into_owned())).transpose()?;
        let gy = angular_velocities.as_ref().map(|a| vec3s(a, "angular_velocities")).transpose()?;
        let gt = gyro_times.as_ref().map(|g| self::times(g).map(|c| c.into_owned())).transpose()?;
        let o = FitOptions {
            order,
            weights: w.as_deref(),
            smoothing,
            auto_smoothing,
            angular_velocities: gy.as_deref(),
            gyro_weight,
            max_iterations,
            tolerance,
            curve: options(form, extrapolate, false)?,
            ..energy_py::fit_options(inertia, loss, loss_scale, gt.as_deref(), estimate_gyro_bias, allow_unconverged)?
        };
        let spec = match &kn {
            Some(k) => FitKnots::Knots(k),
            None => FitKnots::NumControl(num_control),
        };
        let ts_ref: &[f64] = &ts;
        let (c, rep) = maybe_detach(py, ts_ref.len(), || BSpline::fit(ts_ref, &q, spec, &o)).map_err(|e| energy_py::fit_err(py, e))?;
        let (ctrl, knots) = (quat_rows(py, &c.control_rotations())?, numpy::PyArray1::from_slice(py, c.basis().knots()));
        let origin = c.basis().origin();
        Ok((NativeCurve::cumulative(c, "bspline_fit"), ctrl, knots, energy_py::fit_stats(&rep), origin))
    })
}

/// Piecewise cubic Hermite spline through keyframes with body angular velocities `(n, 3)`
/// (rad/s) or, when `None`, the Catmull-Rom-like estimate.
#[pyfunction]
#[pyo3(signature = (times, rotations, angular_velocities = None, form = "local", extrapolate = "raise", keep_signs = false))]
fn hermite_spline(
    times: PyReadonlyArray1<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    angular_velocities: Option<PyReadonlyArray2<'_, f64>>,
    form: &str,
    extrapolate: &str,
    keep_signs: bool,
) -> PyResult<NativeCurve> {
    guard(|| {
        let q = quats(&rotations, "rotations")?;
        let ts = self::times(&times)?;
        let w = angular_velocities.as_ref().map(|a| vec3s(a, "angular_velocities")).transpose()?;
        let c = HermiteSpline::new(&ts, &q, w.as_deref(), options(form, extrapolate, keep_signs)?).map_err(err)?;
        Ok(NativeCurve::cumulative(c, "hermite_spline"))
    })
}

/// The extension's own allocations (not numpy's or Python's) come from mimalloc, which reuses
/// freed pages instead of handing them back to the system at once: with glibc's `malloc` every
/// large solve faulted in its ~50 MB of working memory afresh (about 20 ms of 100,000-keyframe
/// `BSpline.interpolate`; `benchmarks/bench_interp.py`). polars' extension likewise brings its own.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeCurve>()?;
    m.add_function(wrap_pyfunction!(bezier, m)?)?;
    m.add_function(wrap_pyfunction!(hermite, m)?)?;
    m.add_function(wrap_pyfunction!(bspline_uniform, m)?)?;
    m.add_function(wrap_pyfunction!(bspline_knots, m)?)?;
    m.add_function(wrap_pyfunction!(piecewise_slerp, m)?)?;
    m.add_function(wrap_pyfunction!(bspline_interpolate, m)?)?;
    m.add_function(wrap_pyfunction!(bspline_fit, m)?)?;
    m.add_function(wrap_pyfunction!(hermite_spline, m)?)?;
    baselines_py::register(m)?;
    callable_py::register(m)?;
    clip_py::register(m)?;
    dynamics_py::register(m)?;
    energy_py::register(m)?;
    motion_py::register(m)?;
    m.add("DETACH_MIN", DETACH_MIN)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_parse_and_reject() {
        let o = options("global", "clamp", true).unwrap();
        assert_eq!((o.form, o.extrapolate, o.keep_signs), (Form::Global, Extrapolate::Clamp, true));
        assert!(options("world", "raise", false).is_err());
        assert!(options("local", "sideways", false).is_err());
        assert_eq!(options("local", "extend", false).unwrap().extrapolate, Extrapolate::Extend);
        assert_eq!(options("local", "wrap", false).unwrap().extrapolate, Extrapolate::Wrap);
        assert!(extrapolate_variant("sideways").unwrap_err().starts_with("extrapolate must be one of ('raise', 'clamp', 'extend', 'wrap')"));
    }
}

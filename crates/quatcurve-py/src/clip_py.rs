//! Bindings of `quatcurve::clip` (glTF animation clips): conversion and error mapping only.
//! Times cross as 1-D float64 arrays; the Python layer (`quatcurve.clip`) handles shapes, node
//! names and `Rotation` objects. Outputs are `(m, nodes, w)` arrays written in place.

use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use quatcurve::clip::{Channel, Clip, Interpolation, Property, Transform};
use quatcurve::{Error, Quat, Vec3};

use crate::{chunked, empty_array, err, guard, times, DETACH_MIN};

/// `path` (`"translation"`, `"rotation"`, `"scale"`) as the core's [`Property`].
fn property(path: &str) -> PyResult<Property> {
    match path {
        "translation" => Ok(Property::Translation),
        "rotation" => Ok(Property::Rotation),
        "scale" => Ok(Property::Scale),
        _ => Err(PyValueError::new_err(format!("path must be one of ('translation', 'rotation', 'scale'), got '{path}'"))),
    }
}

/// `interpolation` (`"STEP"`, `"LINEAR"`, `"CUBICSPLINE"`) as the core's [`Interpolation`].
fn interpolation(name: &str) -> PyResult<Interpolation> {
    match name {
        "STEP" => Ok(Interpolation::Step),
        "LINEAR" => Ok(Interpolation::Linear),
        "CUBICSPLINE" => Ok(Interpolation::CubicSpline),
        _ => Err(PyValueError::new_err(format!("interpolation must be one of ('STEP', 'LINEAR', 'CUBICSPLINE'), got '{name}'"))),
    }
}

/// An error of a chunk of times with the batch index of its time restored.
fn shift(e: Error, by: usize) -> Error {
    match e {
        Error::InvalidValue { arg: "t", index: Some(i), reason } => Error::InvalidValue { arg: "t", index: Some(i + by), reason },
        e => crate::shift_time_index(e, by),
    }
}

/// One channel, checked by the core (see `quatcurve::clip::Channel::new`).
#[pyclass(frozen, module = "quatcurve._native")]
pub struct NativeChannel {
    inner: Channel,
}

/// A channel of `node`; `values` of any shape, read flat in C order (`k·w` or `3·k·w` numbers).
#[pyfunction]
fn clip_channel(
    #[pyo3(from_py_with = node_arg)] node: usize,
    path: &str,
    interpolation: &str,
    t: PyReadonlyArray1<'_, f64>,
    values: PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<NativeChannel> {
    guard(|| {
        let (p, i) = (property(path)?, self::interpolation(interpolation)?);
        let c = Channel::new(node, p, i, &times(&t)?, &times(&values)?).map_err(err)?;
        Ok(NativeChannel { inner: c })
    })
}

fn node_arg(o: &Bound<'_, PyAny>) -> PyResult<usize> {
    crate::count_arg(o, "node")
}

/// A clip (see `quatcurve::clip::Clip::new`): `parents` (n,), `rest` (n, 10) rows
/// `translation (3), rotation x y z w (4), scale (3)`, the channels.
#[pyfunction]
fn clip_new(parents: PyReadonlyArray1<'_, i64>, rest: PyReadonlyArray2<'_, f64>, channels: Vec<PyRef<'_, NativeChannel>>) -> PyResult<NativeClip> {
    guard(|| {
        let r = rest.as_array();
        if r.ncols() != 10 {
            return Err(PyValueError::new_err(format!("rest must have shape (n, 10), got {:?}", r.shape())));
        }
        let rest: Vec<Transform> = r
            .rows()
            .into_iter()
            .map(|x| Transform {
                translation: Vec3::new(x[0], x[1], x[2]),
                rotation: Quat::new(x[6], x[3], x[4], x[5]),
                scale: Vec3::new(x[7], x[8], x[9]),
            })
            .collect();
        let channels = channels.iter().map(|c| c.inner.clone()).collect();
        let parents: Vec<i64> = parents.as_array().iter().copied().collect();
        let clip = Clip::new(&parents, &rest, channels).map_err(err)?;
        Ok(NativeClip { inner: clip })
    })
}

/// A clip of many nodes.
#[pyclass(frozen, module = "quatcurve._native")]
pub struct NativeClip {
    inner: Clip,
}

/// Fresh float64 arrays of shape `(m,) + tail` for each tail, and their slices.
fn outputs<'py>(py: Python<'py>, m: usize, tails: &[&[usize]]) -> PyResult<Vec<Bound<'py, PyArrayDyn<f64>>>> {
    for tail in tails {
        let mut dims = vec![m];
        dims.extend_from_slice(tail);
        crate::checked_len(&dims, "output")?;
    }
    tails
        .iter()
        .map(|tail| {
            let mut dims = vec![m];
            dims.extend_from_slice(tail);
            // SAFETY: every element is written by the caller before the array is returned; on
            // error the array is dropped unread.
            unsafe { empty_array(py, dims) }
        })
        .collect()
}

fn slices<'a>(arrays: &'a [Bound<'_, PyArrayDyn<f64>>]) -> PyResult<Vec<&'a mut [f64]>> {
    arrays
        .iter()
        // SAFETY: the arrays were just created by `outputs`, are C-contiguous and not shared yet.
        .map(|a| unsafe { a.as_slice_mut() }.map_err(|e| PyRuntimeError::new_err(e.to_string())))
        .collect()
}

/// Runs `f(range)` over the times in chunks (Ctrl-C checked between them), detached from the
/// interpreter for large batches; errors get their batch time index.
fn run(py: Python<'_>, m: usize, work: usize, f: impl FnMut(core::ops::Range<usize>) -> quatcurve::Result<()> + Send) -> PyResult<()> {
    let mut f = f;
    let mut go = move || chunked(m, work, |r| { let off = r.start; f(r).map_err(|e| shift(e, off)) }, err);
    if m.saturating_mul(work) >= DETACH_MIN {
        py.detach(go)
    } else {
        go()
    }
}

#[pymethods]
impl NativeClip {
    /// `(earliest first key, latest last key)`.
    fn domain(&self) -> (f64, f64) {
        self.inner.domain()
    }

    /// Parent index of each node (−1 for roots).
    fn parents(&self) -> Vec<i64> {
        self.inner.parents().iter().map(|p| p.map_or(-1, |p| p as i64)).collect()
    }

    /// `path` of `node` at every time: order 0 the value `(m, w)` (rotations `x y z w`), order
    /// 1 or 2 the first or second derivative `(m, 3)` (rotations: body Ω, Ω̇).
    fn sample<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = node_arg)] node: usize,
        path: &str,
        t: PyReadonlyArray1<'py, f64>,
        #[pyo3(from_py_with = crate::order_arg)] order: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        guard(|| {
            let p = property(path)?;
            let ts = times(&t)?;
            let w = if order == 0 { p.width() } else { 3 };
            let out = outputs(py, ts.len(), &[&[w]])?;
            let mut o = slices(&out)?;
            let o = &mut *o[0];
            let clip = &self.inner;
            let ts: &[f64] = &ts;
            run(py, ts.len(), 1, |r| {
                let off = r.start;
                clip.for_each_sample(node, p, &ts[r], order, &mut |i, s| {
                    let row = &mut o[(off + i) * w..(off + i + 1) * w];
                    match order {
                        0 => row.copy_from_slice(&s.value[..w]),
                        1 => row.copy_from_slice(&s.d1.to_array()),
                        _ => row.copy_from_slice(&s.d2.to_array()),
                    }
                })
            })?;
            Ok(out.into_iter().next().expect("one output"))
        })
    }

    /// Local transforms of every node: `(translations (m, n, 3), rotations (m, n, 4), scales (m, n, 3))`.
    fn local<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyTuple>> {
        guard(|| {
            let n = self.inner.node_count();
            let ts = times(&t)?;
            let out = outputs(py, ts.len(), &[&[n, 3], &[n, 4], &[n, 3]])?;
            let mut o = slices(&out)?;
            let [ot, or, os] = &mut o[..] else { unreachable!("three outputs") };
            let clip = &self.inner;
            let ts: &[f64] = &ts;
            run(py, ts.len(), n.max(1), |r| {
                let off = r.start;
                clip.for_each_local(&ts[r], &mut |i, local| {
                    let base = (off + i) * n;
                    for (j, l) in local.iter().enumerate() {
                        ot[3 * (base + j)..3 * (base + j) + 3].copy_from_slice(&l.translation.to_array());
                        or[4 * (base + j)..4 * (base + j) + 4].copy_from_slice(&l.rotation.to_xyzw());
                        os[3 * (base + j)..3 * (base + j) + 3].copy_from_slice(&l.scale.to_array());
                    }
                })
            })?;
            PyTuple::new(py, out)
        })
    }

    /// World poses of every node: `(positions (m, n, 3), rotations (m, n, 4))`, or with
    /// `matrices` the world matrices `(m, n, 4, 4)`.
    #[pyo3(signature = (t, matrices = false))]
    fn world<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>, matrices: bool) -> PyResult<Bound<'py, PyTuple>> {
        guard(|| {
            let n = self.inner.node_count();
            let ts = times(&t)?;
            let (mat, pos, rot) = ([n, 4, 4], [n, 3], [n, 4]);
            let tails: Vec<&[usize]> = if matrices { vec![&mat[..]] } else { vec![&pos[..], &rot[..]] };
            let out = outputs(py, ts.len(), &tails)?;
            let mut o = slices(&out)?;
            let clip = &self.inner;
            let ts: &[f64] = &ts;
            run(py, ts.len(), 2 * n.max(1), |r| {
                let off = r.start;
                clip.for_each_world(&ts[r], &mut |i, world| {
                    let base = (off + i) * n;
                    for (j, w) in world.iter().enumerate() {
                        let k = base + j;
                        if matrices {
                            let m = &mut o[0][16 * k..16 * k + 16];
                            let p = w.position.to_array();
                            for r in 0..3 {
                                m[4 * r..4 * r + 3].copy_from_slice(&w.linear[r]);
                                m[4 * r + 3] = p[r];
                            }
                            m[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
                        } else {
                            o[0][3 * k..3 * k + 3].copy_from_slice(&w.position.to_array());
                            o[1][4 * k..4 * k + 4].copy_from_slice(&w.rotation.to_xyzw());
                        }
                    }
                })
            })?;
            PyTuple::new(py, out)
        })
    }
}

/// Registers the clip classes and constructors.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeChannel>()?;
    m.add_class::<NativeClip>()?;
    m.add_function(wrap_pyfunction!(clip_channel, m)?)?;
    m.add_function(wrap_pyfunction!(clip_new, m)?)?;
    Ok(())
}

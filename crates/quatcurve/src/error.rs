//! The crate's one error type. Every variant names the argument and, where there is one, the
//! first offending index, so bindings can pass the message on unchanged.

use core::fmt;

/// What went wrong, with the argument name and first bad index.
///
/// Fields mean the same in every variant: `arg` is the argument's name, `index` the first
/// offending element, `got` / `need` / `expected` / `min` / `max` counts or bounds.
#[derive(Clone, Debug, PartialEq)]
#[allow(missing_docs)] // the fields are described above and in each variant's doc
pub enum Error {
    /// An element of `arg` is NaN or infinite.
    NonFinite { arg: &'static str, index: usize },
    /// A quaternion in `arg` has zero norm.
    ZeroQuaternion { arg: &'static str, index: usize },
    /// `arg` has `got` elements but at least `need` are required.
    TooFew { arg: &'static str, got: usize, need: usize },
    /// `arg` has the wrong number of elements.
    WrongCount { arg: &'static str, got: usize, expected: usize },
    /// `arg[index] < arg[index - 1]` (or `<=` where strictly increasing values are required).
    NotIncreasing { arg: &'static str, index: usize, strict: bool },
    /// An order or degree outside the supported range.
    OrderOutOfRange { arg: &'static str, got: usize, min: usize, max: usize },
    /// A time outside the curve's domain (and extrapolation was not asked for).
    OutOfDomain { arg: &'static str, index: usize, t: f64, start: f64, end: f64 },
    /// A numeric argument outside its allowed range (a message says which).
    InvalidValue { arg: &'static str, index: Option<usize>, reason: &'static str },
    /// An iterative solver stopped before reaching its tolerance.
    NoConvergence { what: &'static str, iterations: usize, residual: f64 },
    /// [`BSpline::fit`](crate::BSpline::fit) stopped before its tolerance (out of iterations);
    /// the report of where it stopped (unless `FitOptions::allow_unconverged`).
    FitNoConvergence(Box<crate::fit::FitReport>),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { arg, index } => write!(f, "{arg}[{index}] is not finite (NaN or infinity)"),
            Error::ZeroQuaternion { arg, index } => write!(f, "{arg}[{index}] is a zero quaternion"),
            Error::TooFew { arg, got, need } => write!(f, "{arg} has {got} elements, at least {need} are needed"),
            Error::WrongCount { arg, got, expected } => write!(f, "{arg} has {got} elements, expected {expected}"),
            Error::NotIncreasing { arg, index, strict: true } => {
                write!(f, "{arg} must be strictly increasing: {arg}[{index}] <= {arg}[{}]", index.saturating_sub(1))
            }
            Error::NotIncreasing { arg, index, strict: false } => {
                write!(f, "{arg} must be non-decreasing: {arg}[{index}] < {arg}[{}]", index.saturating_sub(1))
            }
            Error::OrderOutOfRange { arg, got, min, max } => {
                write!(f, "{arg} = {got} is out of range [{min}, {max}]")
            }
            Error::OutOfDomain { arg, index, t, start, end } => {
                write!(f, "{arg}[{index}] = {t} is outside the domain [{start}, {end}]")
            }
            Error::InvalidValue { arg, index: Some(i), reason } => write!(f, "{arg}[{i}]: {reason}"),
            Error::InvalidValue { arg, index: None, reason } => write!(f, "{arg}: {reason}"),
            Error::NoConvergence { what, iterations, residual } => {
                write!(f, "{what} did not converge after {iterations} iterations (residual {residual:e})")
            }
            Error::FitNoConvergence(ref r) => write!(
                f,
                "B-spline fit did not converge after {} iterations (cost {:e}, RMS orientation residual {:e} rad); \
                 raise max_iterations or allow the unconverged result",
                r.iterations, r.cost, r.rms_orientation
            ),
        }
    }
}

impl std::error::Error for Error {}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, Error>;

/// Checks that `values` are finite and non-decreasing (`strict`: increasing).
pub(crate) fn check_times(arg: &'static str, values: &[f64], strict: bool) -> Result<()> {
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(Error::NonFinite { arg, index: i });
        }
        if i > 0 {
            let p = values[i - 1];
            if v < p || (strict && v == p) {
                return Err(Error::NotIncreasing { arg, index: i, strict });
            }
        }
    }
    Ok(())
}

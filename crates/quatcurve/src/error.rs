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
    /// Memory for `arg` (at least `bytes` bytes; `usize::MAX`: more than can be addressed) could
    /// not be allocated. Python bindings raise `MemoryError`.
    OutOfMemory { arg: &'static str, bytes: usize },
    /// [`BSpline::fit`](crate::BSpline::fit) stopped before its tolerance (out of iterations);
    /// the report of where it stopped (unless `FitOptions::allow_unconverged`).
    FitNoConvergence(Box<crate::fit::FitReport>),
    /// [`BSpline::minimum_energy`](crate::BSpline::minimum_energy) reached no curve meeting its
    /// tolerance (out of iterations, or the keyframe error above the tolerance) from any start;
    /// the report of the attempt that ended with the least energy.
    MinimumEnergyNoConvergence(Box<crate::minimum_energy::MinimumEnergyReport>),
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
            Error::OutOfMemory { arg, bytes: usize::MAX } => write!(f, "{arg}: too large to allocate"),
            Error::OutOfMemory { arg, bytes } => write!(f, "{arg}: cannot allocate {bytes} bytes"),
            Error::NoConvergence { what, iterations, residual } => {
                write!(f, "{what} did not converge after {iterations} iterations (residual {residual:e})")
            }
            Error::FitNoConvergence(ref r) => write!(
                f,
                "B-spline fit did not converge after {} iterations (cost {:e}, RMS orientation residual {:e} rad); \
                 raise max_iterations or allow the unconverged result",
                r.iterations, r.cost, r.rms_orientation
            ),
            Error::MinimumEnergyNoConvergence(ref r) => write!(
                f,
                "minimum-energy curve did not converge after {} iterations (energy {:e}, keyframe error {:e} rad); \
                 raise max_iterations or the tolerance",
                r.iterations, r.energy, r.max_keyframe_error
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

/// The largest S³ angle (radians) a factor or increment may have: `|ω|·span` above it cannot be
/// represented (at 1e12 rad the spacing of doubles is ~1e-4 rad, so the orientation is noise,
/// and far above it `|ω|²` overflows in the angle math). Rates are checked against it as
/// `|Ω|·h/2 ≤ MAX_ANGLE`.
pub(crate) const MAX_ANGLE: f64 = 1e12;

/// Checks that a piece of length `h` (argument `arg`, index `index`: the piece's end) with
/// derivative scale `scale/h` (`scale`: the degree, or 1) is representable: `h` finite (knots
/// far apart can overflow their difference) and `(scale/h)³` finite (the derivatives up to the
/// third; a subnormal span overflows `1/h` itself).
pub(crate) fn check_span(arg: &'static str, index: usize, h: f64, scale: f64) -> Result<()> {
    if !h.is_finite() {
        return Err(Error::InvalidValue { arg, index: Some(index), reason: "difference to the previous value overflows (not representable)" });
    }
    let s = scale / h;
    if h > 0.0 && !(s * s * s).is_finite() {
        return Err(Error::InvalidValue {
            arg,
            index: Some(index),
            reason: "too close to the previous value: the time derivatives (degree/span)^3 overflow (not representable)",
        });
    }
    Ok(())
}

/// Checks that sorted keyframe `times` (argument `arg`) span a representable range and that every
/// interval is a representable span for derivatives of scale `scale` (the degree; interpolating
/// knot vectors of odd order put knots at midpoints, so callers pass twice the degree there).
pub(crate) fn check_time_spans(arg: &'static str, times: &[f64], scale: f64) -> Result<()> {
    if let (Some(first), Some(last)) = (times.first(), times.last()) {
        check_range(arg, times.len() - 1, last - first)?;
    }
    for i in 1..times.len() {
        check_span(arg, i, times[i] - times[i - 1], scale)?;
    }
    Ok(())
}

/// Checks that the range `h = last − first` of the values of `arg` (index `index`: the last)
/// does not overflow (values near ±1e308 whose spread is not representable).
pub(crate) fn check_range(arg: &'static str, index: usize, h: f64) -> Result<()> {
    if !h.is_finite() {
        return Err(Error::InvalidValue { arg, index: Some(index), reason: "the range from the first value overflows (not representable)" });
    }
    Ok(())
}

/// Checks a body rate `omega` (rad/s; argument `arg`, index `index`) over a span `h` (s):
/// finite, and its angle `|Ω|·h/2` at most [`MAX_ANGLE`].
pub(crate) fn check_rate(arg: &'static str, index: usize, omega: crate::quat::Vec3, h: f64) -> Result<()> {
    if !omega.is_finite() {
        return Err(Error::NonFinite { arg, index });
    }
    let m = omega.x.abs().max(omega.y.abs()).max(omega.z.abs());
    if !(m * h.abs() * 0.5 <= MAX_ANGLE) {
        return Err(Error::InvalidValue {
            arg,
            index: Some(index),
            reason: "rate times span exceeds 1e12 rad: the turn angle is not representable",
        });
    }
    Ok(())
}

/// A vector of `len` copies of `fill` for argument `arg`, allocated fallibly: a size whose bytes
/// overflow, exceed the memory the system has available (Linux: `MemAvailable` + `SwapFree`,
/// so the process is refused rather than killed) or that the allocator refuses is
/// [`Error::OutOfMemory`].
pub fn try_vec<T: Clone>(arg: &'static str, len: usize, fill: T) -> Result<Vec<T>> {
    let bytes = len.checked_mul(core::mem::size_of::<T>()).ok_or(Error::OutOfMemory { arg, bytes: usize::MAX })?;
    check_available(arg, bytes)?;
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| Error::OutOfMemory { arg, bytes })?;
    v.resize(len, fill);
    Ok(v)
}

/// [`Error::OutOfMemory`] when `bytes` (for argument `arg`) exceed the memory the system reports
/// available (Linux `/proc/meminfo`: `MemAvailable` + `SwapFree`); sizes under 64 MiB and
/// systems without that file always pass.
pub fn check_available(arg: &'static str, bytes: usize) -> Result<()> {
    if bytes < 64 << 20 {
        return Ok(());
    }
    let Ok(info) = std::fs::read_to_string("/proc/meminfo") else { return Ok(()) };
    let field = |name: &str| -> Option<u64> {
        let line = info.lines().find(|l| l.starts_with(name))?;
        line[name.len()..].trim().trim_end_matches("kB").trim().parse::<u64>().ok()
    };
    let Some(avail) = field("MemAvailable:") else { return Ok(()) };
    let kib = avail + field("SwapFree:").unwrap_or(0);
    if bytes as u64 / 1024 > kib {
        return Err(Error::OutOfMemory { arg, bytes });
    }
    Ok(())
}

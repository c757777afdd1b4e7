//! Solving on times relative to the first one, so that far-off absolute times lose nothing.
//!
//! Unix times (about 1.4·10⁹ s) are 0.24 µs apart as doubles: knots placed between them
//! (`t0 + (t1 − t0)·j/m`) round to that grid, which is a relative error of 10⁻⁵ in a 20 ms knot
//! spacing and shows in Ω̇. The solvers that place knots therefore work on `t − t0`, exact when every
//! time is within a factor of two of `t0` (Sterbenz), and return a curve whose knots are measured from
//! `t0` ([`KnotBasis::with_origin`]): the same curve, to the bit, as the one built on relative times,
//! evaluated at the same instants.

use crate::basis::KnotBasis;
use crate::curve::{CumulativeCurve, Curve};
use crate::error::{Error, Result};

/// The origin to measure `times` (and the `others` given with them: knots, gyro times) from: the
/// first time, when it is non-zero and every value is within a factor of two of it with the same
/// sign, so that each `t − t0` and `t0 + (t − t0)` is exact; `None` otherwise (times near zero
/// need no origin).
pub(crate) fn origin_of(times: &[f64], others: &[&[f64]]) -> Option<f64> {
    let t0 = *times.first()?;
    let exact = |t: &f64| if t0 > 0.0 { *t >= 0.5 * t0 && *t <= 2.0 * t0 } else { *t <= 0.5 * t0 && *t >= 2.0 * t0 };
    let all = times.iter().all(exact) && others.iter().all(|v| v.iter().all(exact));
    (t0 != 0.0 && t0.is_finite() && all).then_some(t0)
}

/// `t − origin` for each time.
pub(crate) fn relative(times: &[f64], origin: f64) -> Vec<f64> {
    times.iter().map(|&t| t - origin).collect()
}

/// An error of a solve on relative times, with its times absolute again.
pub(crate) fn absolute_error(e: Error, origin: f64) -> Error {
    match e {
        Error::OutOfDomain { arg, index, t, start, end } => {
            Error::OutOfDomain { arg, index, t: t + origin, start: start + origin, end: end + origin }
        }
        e => e,
    }
}

/// `solve(times, 0)` when the times need no origin ([`origin_of`] with `others`), else
/// `solve(times − t0, t0)` (the closure shifts `others` itself), with the curve's knots then
/// measured from `t0` and errors in absolute times.
pub(crate) fn solve_relative<T: TimeOrigin>(times: &[f64], others: &[&[f64]], solve: impl FnOnce(&[f64], f64) -> Result<T>) -> Result<T> {
    match origin_of(times, others) {
        Some(t0) => solve_from(t0, times, |ts| solve(ts, t0)),
        None => solve(times, 0.0),
    }
}

/// `solve(times − origin)` with the curve's knots then measured from `origin` and errors in
/// absolute times (`origin` from [`origin_of`], or 0: nothing to shift).
pub(crate) fn solve_from<T: TimeOrigin>(origin: f64, times: &[f64], solve: impl FnOnce(&[f64]) -> Result<T>) -> Result<T> {
    if origin == 0.0 {
        return solve(times);
    }
    solve(&relative(times, origin)).map_err(|e| absolute_error(e, origin))?.with_time_origin(origin)
}

/// A curve on knots that can be measured from another time origin.
pub trait TimeOrigin: Sized {
    /// The same curve with its knots measured from `origin` ([`KnotBasis::with_origin`]): its
    /// value at `t` is this curve's at `t − origin`.
    fn with_time_origin(self, origin: f64) -> Result<Self>;
}

/// A solver's curve and its report: the curve measured from `origin`.
impl<C: TimeOrigin, R> TimeOrigin for (C, R) {
    fn with_time_origin(self, origin: f64) -> Result<Self> {
        Ok((self.0.with_time_origin(origin)?, self.1))
    }
}

impl TimeOrigin for CumulativeCurve<KnotBasis> {
    fn with_time_origin(self, origin: f64) -> Result<Self> {
        let basis = self.basis().clone().with_origin(origin)?;
        let (form, extrapolate) = (self.form(), self.extrapolate());
        Ok(self.with_basis(basis, form, extrapolate))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn origin_only_where_the_differences_are_exact() {
        assert_eq!(origin_of(&[1.4e9, 1.4e9 + 20.0], &[]), Some(1.4e9));
        assert_eq!(origin_of(&[1.4e9, 1.4e9 + 20.0], &[&[0.0]]), None); // a knot at 0
        assert_eq!(origin_of(&[-3.0, -2.0], &[]), Some(-3.0));
        assert_eq!(origin_of(&[0.0, 1.0], &[]), None);
        assert_eq!(origin_of(&[1.0, 2.5], &[]), None); // 2.5 − 1 is exact, but 2.5 is beyond 2·t0
        assert_eq!(origin_of(&[-1.0, 1.0], &[]), None);
        assert_eq!(origin_of(&[f64::NAN, 1.0], &[]), None);
        assert_eq!(origin_of(&[], &[]), None);
        for t in [1.4e9 + 0.123456, 1.4e9 + 19.9] {
            let d = t - 1.4e9;
            assert_eq!(1.4e9 + d, t);
        }
    }

    #[test]
    fn errors_come_back_in_absolute_times() {
        let e = absolute_error(Error::OutOfDomain { arg: "times", index: 3, t: 2.0, start: 0.0, end: 1.0 }, 10.0);
        assert!(matches!(e, Error::OutOfDomain { index: 3, t, start, end, .. } if t == 12.0 && start == 10.0 && end == 11.0));
    }
}

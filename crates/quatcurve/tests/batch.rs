//! Batch APIs (eval_many, kinematics_many, for_each_kinematics) over sorted, shuffled and reversed
//! times equal pointwise evaluation bit for bit; Extrapolate::Clamp; NaN / infinite times; the
//! batch is checked before anything is written.

mod common;
use common::*;
use quatcurve::{Bezier, Curve, CurveOptions, Error, Extrapolate, Kinematics, Quat, UniformBSpline};

/// Times over the domain: a grid, every break point, and the ends.
fn batch_times(c: &dyn Curve, breaks: &[f64]) -> Vec<f64> {
    let (a, b) = c.domain();
    let mut ts: Vec<f64> = (0..97).map(|i| a + (b - a) * (i as f64 / 97.0).powf(1.1)).collect();
    ts.extend_from_slice(breaks);
    ts.push(b);
    ts.sort_by(|x, y| x.partial_cmp(y).unwrap());
    ts
}

fn shuffled(ts: &[f64], rng: &mut Rng) -> Vec<f64> {
    let mut v = ts.to_vec();
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i + 1));
    }
    v
}

#[test]
fn batches_equal_pointwise_evaluation_bit_for_bit() {
    let mut rng = Rng::new(61);
    for case in all_cases() {
        let c: &dyn Curve = &*case.curve;
        let sorted = batch_times(c, &case.breaks);
        let orders = [sorted.clone(), shuffled(&sorted, &mut rng), sorted.iter().rev().cloned().collect()];
        for ts in &orders {
            let mut out = vec![Quat::new(9.0, 9.0, 9.0, 9.0); ts.len()];
            c.eval_many(ts, &mut out).unwrap();
            for (t, q) in ts.iter().zip(&out) {
                assert_eq!(*q, c.eval(*t).unwrap(), "{} eval_many t={t}", case.name);
            }
            for order in 0..=3 {
                let mut ks = vec![Kinematics::default(); ts.len()];
                c.kinematics_many(ts, order, &mut ks).unwrap();
                let mut seen = vec![false; ts.len()];
                c.for_each_kinematics(ts, order, &mut |i, k| {
                    assert_eq!(*k, ks[i], "{} for_each_kinematics i={i}", case.name);
                    seen[i] = true;
                })
                .unwrap();
                assert!(seen.iter().all(|&s| s));
                for (t, k) in ts.iter().zip(&ks) {
                    assert_eq!(*k, c.kinematics(*t, order).unwrap(), "{} kinematics_many order {order} t={t}", case.name);
                }
            }
        }
    }
}

fn cubic() -> (Vec<Quat>, Bezier) {
    let mut rng = Rng::new(62);
    let rots = rng.chain(4, 1.0);
    let c = Bezier::new(&rots, (1.0, 3.0), Default::default()).unwrap();
    (rots, c)
}

#[test]
fn out_of_domain_is_an_error_naming_the_first_bad_index_and_nothing_is_written() {
    let (_, c) = cubic();
    assert_eq!(c.eval(0.5), Err(Error::OutOfDomain { arg: "t", index: 0, t: 0.5, start: 1.0, end: 3.0 }));
    assert!(matches!(c.kinematics(3.0 + 1e-12, 2), Err(Error::OutOfDomain { index: 0, .. })));
    let ts = [1.0, 2.0, 2.5, 3.5, 0.0];
    let sentinel = Quat::new(7.0, 7.0, 7.0, 7.0);
    let mut out = vec![sentinel; ts.len()];
    assert_eq!(c.eval_many(&ts, &mut out), Err(Error::OutOfDomain { arg: "t", index: 3, t: 3.5, start: 1.0, end: 3.0 }));
    assert!(out.iter().all(|&q| q == sentinel), "eval_many wrote before failing");
    let mut ks = vec![Kinematics { q: sentinel, ..Default::default() }; ts.len()];
    assert!(matches!(c.kinematics_many(&ts, 3, &mut ks), Err(Error::OutOfDomain { index: 3, .. })));
    assert!(ks.iter().all(|k| k.q == sentinel), "kinematics_many wrote before failing");
    let mut calls = 0;
    assert!(c.for_each_kinematics(&ts, 1, &mut |_, _| calls += 1).is_err());
    assert_eq!(calls, 0);
}

#[test]
fn nan_and_infinite_times_are_errors_even_when_clamping() {
    let (_, c) = cubic();
    for e in [Extrapolate::Error, Extrapolate::Clamp] {
        let c = c.clone().with_extrapolate(e);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(c.eval(bad), Err(Error::NonFinite { arg: "t", index: 0 }), "{e:?} {bad}");
            assert_eq!(c.kinematics(bad, 3), Err(Error::NonFinite { arg: "t", index: 0 }));
            let ts = [1.5, 2.0, bad, 2.5];
            let mut out = vec![Quat::IDENTITY; 4];
            assert_eq!(c.eval_many(&ts, &mut out), Err(Error::NonFinite { arg: "t", index: 2 }));
            let mut ks = vec![Kinematics::default(); 4];
            assert_eq!(c.kinematics_many(&ts, 1, &mut ks), Err(Error::NonFinite { arg: "t", index: 2 }));
        }
    }
}

#[test]
fn clamp_holds_the_end_orientation_with_zero_derivatives() {
    let mut rng = Rng::new(63);
    let rots = rng.chain(6, 1.0);
    let curves: Vec<Box<dyn Curve>> = vec![
        Box::new(cubic().1.with_extrapolate(Extrapolate::Clamp)),
        Box::new(UniformBSpline::new(4, &rots, CurveOptions { extrapolate: Extrapolate::Clamp, ..Default::default() }).unwrap()),
    ];
    for c in &curves {
        assert_eq!(c.extrapolate(), Extrapolate::Clamp);
        let (a, b) = c.domain();
        let (qa_, qb_) = (c.eval(a).unwrap(), c.eval(b).unwrap());
        for (t, want) in [(a - 1e-9, qa_), (a - 100.0, qa_), (f64::MIN, qa_), (b + 1e-9, qb_), (b + 3.0, qb_), (f64::MAX, qb_)] {
            assert_eq!(c.eval(t).unwrap(), want, "t={t}");
            for order in 0..=3 {
                let k = c.kinematics(t, order).unwrap();
                assert_eq!(k, Kinematics { q: want, ..Default::default() }, "t={t} order {order}");
            }
        }
        // inside the domain nothing changes, and the ends themselves keep their derivatives
        let kb = c.kinematics(b, 1).unwrap();
        assert!(kb.omega.norm() > 0.0);
        // batches clamp the same way, mixed with in-domain times
        let ts = [a - 5.0, a, (a + b) / 2.0, b, b + 5.0];
        let mut out = vec![Quat::IDENTITY; ts.len()];
        c.eval_many(&ts, &mut out).unwrap();
        let mut ks = vec![Kinematics::default(); ts.len()];
        c.kinematics_many(&ts, 3, &mut ks).unwrap();
        for i in 0..ts.len() {
            assert_eq!(out[i], c.eval(ts[i]).unwrap());
            assert_eq!(ks[i], c.kinematics(ts[i], 3).unwrap());
        }
        assert_eq!(ks[0].omega, quatcurve::Vec3::ZERO);
        assert_eq!(ks[4].alpha, quatcurve::Vec3::ZERO);
    }
}

#[test]
fn batch_buffer_length_and_order_are_checked() {
    let (_, c) = cubic();
    let ts = [1.0, 2.0, 3.0];
    let mut short = vec![Quat::IDENTITY; 2];
    assert_eq!(c.eval_many(&ts, &mut short), Err(Error::WrongCount { arg: "out", got: 2, expected: 3 }));
    let mut long = vec![Kinematics::default(); 4];
    assert_eq!(c.kinematics_many(&ts, 1, &mut long), Err(Error::WrongCount { arg: "out", got: 4, expected: 3 }));
    let mut ks = vec![Kinematics::default(); 3];
    assert_eq!(c.kinematics_many(&ts, 4, &mut ks), Err(Error::OrderOutOfRange { arg: "order", got: 4, min: 0, max: 3 }));
    assert_eq!(c.kinematics(2.0, 4), Err(Error::OrderOutOfRange { arg: "order", got: 4, min: 0, max: 3 }));
    assert!(c.for_each_kinematics(&ts, 7, &mut |_, _| {}).is_err());
    // empty batches are fine
    c.eval_many(&[], &mut []).unwrap();
    c.kinematics_many(&[], 3, &mut []).unwrap();
}

/// The parallel batches (feature `rayon`) equal the serial ones bit for bit, and check the
/// batch the same way.
#[cfg(feature = "rayon")]
#[test]
fn parallel_batches_equal_serial_ones() {
    use quatcurve::{par_eval_many, par_kinematics_many};
    let mut rng = Rng::new(64);
    for case in all_cases().into_iter().step_by(5) {
        let c: &(dyn Curve + Sync) = &*case.curve;
        let (a, b) = c.domain();
        // more than one 4096-point chunk, unsorted
        let ts: Vec<f64> = (0..9000).map(|_| rng.range(a, b)).collect();
        let mut p = vec![Quat::IDENTITY; ts.len()];
        let mut s = vec![Quat::IDENTITY; ts.len()];
        par_eval_many(c, &ts, &mut p).unwrap();
        c.eval_many(&ts, &mut s).unwrap();
        assert!(p == s, "{}", case.name);
        let mut pk = vec![Kinematics::default(); ts.len()];
        let mut sk = vec![Kinematics::default(); ts.len()];
        par_kinematics_many(c, &ts, 3, &mut pk).unwrap();
        c.kinematics_many(&ts, 3, &mut sk).unwrap();
        assert!(pk == sk, "{}", case.name);
        let bad = [a, f64::NAN];
        assert_eq!(par_eval_many(c, &bad, &mut p[..2]), Err(Error::NonFinite { arg: "t", index: 1 }));
    }
}

//! Shoemake's spline and squad with requested end body rates (the slew case): the built curves
//! leave and reach the keyframes at those rates, keep their interiors, and refuse bad rates.

use quatcurve::baselines::{EndRates, ShoemakeSpline, Squad};
use quatcurve::{Curve, Quat, Vec3};

fn keys() -> (Vec<f64>, Vec<Quat>) {
    let rv = [Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.9, 0.4, -0.2), Vec3::new(1.1, 1.3, 0.5), Vec3::new(0.2, 1.9, 1.4)];
    (vec![0.0, 0.7, 2.0, 2.6], rv.iter().map(|&r| Quat::from_rotation_vector(r)).collect())
}

fn rates() -> EndRates {
    EndRates { start: Some(Vec3::new(0.8, -1.5, 0.4)), end: Some(Vec3::new(-0.3, 0.2, 2.1)) }
}

fn end_rate_miss(c: &impl Curve, r: EndRates, t0: f64, t1: f64) -> f64 {
    let a = c.kinematics(t0, 1).unwrap().omega - r.start.unwrap();
    let b = c.kinematics(t1, 1).unwrap().omega - r.end.unwrap();
    a.norm().max(b.norm())
}

#[test]
fn shoemake_and_squad_meet_the_end_rates_and_pass_the_keyframes() {
    let (t, q) = keys();
    let sh = ShoemakeSpline::with_end_rates(&t, &q, 1.0 / 3.0, rates(), Default::default()).unwrap();
    let sq = Squad::with_end_rates(&t, &q, rates(), Default::default()).unwrap();
    for (name, miss) in [("shoemake", end_rate_miss(&sh, rates(), t[0], t[3])), ("squad", end_rate_miss(&sq, rates(), t[0], t[3]))] {
        assert!(miss < 1e-12, "{name}: end-rate miss {miss}");
    }
    for (ti, qi) in t.iter().zip(&q) {
        assert!(sh.eval(*ti).unwrap().dot(*qi).abs() > 1.0 - 1e-14);
        assert!(sq.eval(*ti).unwrap().dot(*qi).abs() > 1.0 - 1e-14);
    }
    // without rates the ends differ (the test can tell the two apart), the interior segment not
    let plain = Squad::new(&t, &q, Default::default()).unwrap();
    assert!(end_rate_miss(&plain, rates(), t[0], t[3]) > 0.1);
    let mid = 1.3;
    assert!(plain.eval(mid).unwrap().dot(sq.eval(mid).unwrap()).abs() > 1.0 - 1e-15);
    assert_eq!(plain.inner_rotations()[1..3], sq.inner_rotations()[1..3]);
}

#[test]
fn one_end_only_leaves_the_other_as_before() {
    let (t, q) = keys();
    let start = EndRates { start: rates().start, end: None };
    let a = ShoemakeSpline::with_end_rates(&t, &q, 1.0 / 3.0, start, Default::default()).unwrap();
    let b = ShoemakeSpline::new(&t, &q, Default::default()).unwrap();
    assert_eq!(a.segments()[2], b.segments()[2]);
    assert!((a.kinematics(0.0, 1).unwrap().omega - rates().start.unwrap()).norm() < 1e-12);
}

#[test]
fn bad_end_rates_are_errors_naming_the_argument() {
    let (t, q) = keys();
    let nan = EndRates { start: None, end: Some(Vec3::new(0.0, f64::NAN, 0.0)) };
    let e = Squad::with_end_rates(&t, &q, nan, Default::default()).unwrap_err().to_string();
    assert!(e.contains("end_rate[1]"), "{e}");
    let fast = EndRates { start: Some(Vec3::new(40.0, 0.0, 0.0)), end: None }; // h Ω / 6 = 4.7 > π
    let e = ShoemakeSpline::with_end_rates(&t, &q, 1.0 / 3.0, fast, Default::default()).unwrap_err().to_string();
    assert!(e.contains("start_rate"), "{e}");
    let e = Squad::with_end_rates(&t, &q, fast, Default::default()).unwrap_err().to_string();
    assert!(e.contains("start_rate"), "{e}");
}

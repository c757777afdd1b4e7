//! Far-off absolute times (Unix seconds) give the curve of the relative times, to the bit.

use quatcurve::{BSpline, Curve, EndCondition, FitKnots, FitOptions, PositionBSpline, PositionPath, Quat, Vec3};

const T0: f64 = 1_403_636_579.763_555_5; // a EuRoC first stamp, in seconds

fn samples(n: usize, hz: f64) -> (Vec<f64>, Vec<Quat>) {
    let rel: Vec<f64> = (0..n).map(|i| i as f64 / hz + 1e-4 * ((i * 7919) % 13) as f64 / 13.0 / hz).collect();
    let q = rel.iter().map(|&t| Quat::from_rotation_vector(Vec3::new((0.7 * t).sin(), 0.5 * (0.3 * t).cos(), 0.2 * t))).collect();
    (rel, q)
}

/// `(abs, rel)`: absolute times and their exact differences from the first.
fn absolute(rel: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let abs: Vec<f64> = rel.iter().map(|t| T0 + t).collect();
    let exact = abs.iter().map(|t| t - abs[0]).collect();
    (abs, exact)
}

fn same_curve(a: &BSpline, b: &BSpline, abs: &[f64], rel: &[f64]) {
    assert_eq!(a.domain(), (abs[0], abs[abs.len() - 1]));
    for (ta, tr) in abs.iter().zip(rel).step_by(7) {
        let (ka, kb) = (a.kinematics(*ta, 2).unwrap(), b.kinematics(*tr, 2).unwrap());
        assert_eq!(ka.q, kb.q, "q at {ta}");
        assert_eq!(ka.omega, kb.omega, "omega at {ta}");
        assert_eq!(ka.alpha, kb.alpha, "alpha at {ta}");
    }
}

#[test]
fn fit_at_unix_times_is_the_fit_of_relative_times() {
    let (rel0, ys) = samples(2000, 200.0);
    let (abs, rel) = absolute(&rel0);
    let opts = FitOptions { smoothing: 1e-6, ..FitOptions::default() };
    let (a, ra) = BSpline::fit(&abs, &ys, FitKnots::NumControl(300), &opts).unwrap();
    let (b, rb) = BSpline::fit(&rel, &ys, FitKnots::NumControl(300), &opts).unwrap();
    assert_eq!(ra.cost, rb.cost);
    assert_eq!(a.basis().origin(), abs[0]);
    assert_eq!(a.basis().knots(), b.basis().knots());
    same_curve(&a, &b, &abs, &rel);
    // Without the origin the knots t0 + (t1 − t0)·j/m round to the 0.24 µs grid of doubles at
    // 1.4·10⁹ s: the curve differs (this is what the origin is for).
    let rounded: Vec<f64> = b.basis().knots().iter().map(|k| abs[0] + k).collect();
    let (c, _) = BSpline::fit(&abs, &ys, FitKnots::Knots(&rounded), &FitOptions { smoothing: 1e-6, ..FitOptions::default() }).unwrap();
    assert_ne!(c.basis().knots(), b.basis().knots());
}

#[test]
fn interpolation_at_unix_times_is_that_of_relative_times() {
    let (rel0, ys) = samples(300, 100.0);
    let (abs, rel) = absolute(&rel0);
    for order in [3, 4, 5] {
        let a = BSpline::interpolate(&abs, &ys, order, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
        let b = BSpline::interpolate(&rel, &ys, order, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
        same_curve(&a, &b, &abs, &rel);
    }
}

#[test]
fn position_fit_at_unix_times_is_that_of_relative_times() {
    let (rel0, _) = samples(500, 100.0);
    let (abs, rel) = absolute(&rel0);
    let ps: Vec<Vec3> = rel.iter().map(|&t| Vec3::new(t.sin(), t * t, 1.0)).collect();
    let n = 40;
    let kr: Vec<f64> = (0..n + 4).map(|j| rel[rel.len() - 1] * ((j as f64 - 3.0).clamp(0.0, (n - 3) as f64) / (n - 3) as f64)).collect();
    let ka: Vec<f64> = kr.iter().map(|k| abs[0] + k).collect();
    let (a, _) = PositionBSpline::fit_from(abs[0], 4, &kr, &abs, &ps, None, 1e-6).unwrap();
    let (b, _) = PositionBSpline::fit(4, &kr, &rel, &ps, None, 1e-6).unwrap();
    for (ta, tr) in abs.iter().zip(&rel).step_by(11) {
        assert_eq!(a.position_kinematics(*ta, 2).unwrap().acceleration, b.position_kinematics(*tr, 2).unwrap().acceleration);
    }
    // `fit` on absolute knots finds the origin itself (and knots given absolutely are shifted exactly).
    let (c, _) = PositionBSpline::fit(4, &ka, &abs, &ps, None, 1e-6).unwrap();
    assert_eq!(c.basis().origin(), abs[0]);
}

#[test]
fn an_out_of_domain_error_names_the_absolute_time() {
    let (rel0, ys) = samples(100, 100.0);
    let (abs, _) = absolute(&rel0);
    let knots: Vec<f64> = [0.0, 0.0, 0.0, 0.0, 0.5, 0.9, 0.9, 0.9, 0.9].iter().map(|k| abs[0] + k).collect();
    let e = BSpline::fit(&abs, &ys, FitKnots::Knots(&knots), &FitOptions::default()).unwrap_err();
    match e {
        quatcurve::Error::OutOfDomain { t, end, .. } => {
            assert!(abs.contains(&t), "{t} is one of the given times");
            assert_eq!(end, knots[5]);
        }
        e => panic!("{e}"),
    }
}

#[test]
fn minimum_energy_at_unix_times_is_that_of_relative_times() {
    let (rel0, ys) = samples(40, 4.0);
    let (abs, rel) = absolute(&rel0);
    let o = quatcurve::MinimumEnergyOptions { knots_per_interval: 3, ..Default::default() };
    let nat = EndCondition::Natural;
    let (a, _) = BSpline::minimum_energy(&abs, &ys, nat, nat, &o).unwrap();
    let (b, _) = BSpline::minimum_energy(&rel, &ys, nat, nat, &o).unwrap();
    same_curve(&a, &b, &abs, &rel);
}

#[test]
fn not_a_knot_position_interpolation_at_unix_times_is_that_of_relative_times() {
    let (rel0, _) = samples(200, 100.0);
    let (abs, rel) = absolute(&rel0);
    let ps: Vec<Vec3> = rel.iter().map(|&t| Vec3::new((3.0 * t).sin(), t * t, (2.0 * t).cos())).collect();
    for order in [3, 4, 5] {
        let a = PositionBSpline::interpolate(order, &abs, &ps).unwrap();
        let b = PositionBSpline::interpolate(order, &rel, &ps).unwrap();
        assert_eq!(a.basis().origin(), abs[0]);
        for (ta, tr) in abs.iter().zip(&rel).step_by(3) {
            let (ka, kb) = (a.position_kinematics(*ta, 2).unwrap(), b.position_kinematics(*tr, 2).unwrap());
            assert_eq!((ka.position, ka.velocity, ka.acceleration), (kb.position, kb.velocity, kb.acceleration), "order {order} at {ta}");
        }
    }
}

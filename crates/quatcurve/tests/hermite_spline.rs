//! HermiteSpline: keyframes and rates hit, C1, Catmull-Rom estimate, single-axis reference, errors.

use quatcurve::{catmull_rom_velocities, Curve, CurveOptions, Error, Form, HermiteSpline, Quat, Vec3};

fn keys(n: usize) -> (Vec<f64>, Vec<Quat>, Vec<Vec3>) {
    let mut q = Quat::IDENTITY;
    let (mut ts, mut qs, mut ws) = (Vec::new(), Vec::new(), Vec::new());
    let mut t = 0.0;
    for i in 0..n {
        let f = i as f64;
        ts.push(t);
        qs.push(q);
        ws.push(Vec3::new((0.7 * f).sin(), 1.0 - 0.2 * f, (1.9 * f).cos()));
        t += 0.4 + 0.3 * (2.1 * f).sin().abs();
        q = q * Quat::from_rotation_vector(Vec3::new(0.5, (1.1 * f).cos(), 0.3 * f.sin()));
    }
    (ts, qs, ws)
}

fn angle(a: Quat, b: Quat) -> f64 {
    (a.conj() * b).to_rotation_vector().norm()
}

#[test]
fn keyframes_and_given_rates_hit_on_both_sides() {
    let (ts, qs, ws) = keys(7);
    for form in [Form::Local, Form::Global] {
        let c = HermiteSpline::new(&ts, &qs, Some(&ws), CurveOptions { form, ..Default::default() }).unwrap();
        let eps = 1e-7;
        for i in 0..7 {
            let k = c.kinematics(ts[i], 1).unwrap();
            assert!(angle(k.q, qs[i]) < 1e-12, "{form:?} key {i}");
            assert!((k.omega - ws[i]).norm() < 1e-9, "{form:?} key {i}: {:?} vs {:?}", k.omega, ws[i]);
            if i > 0 {
                let l = c.kinematics(ts[i] - eps, 1).unwrap();
                assert!((l.omega - ws[i]).norm() < 1e-5, "left limit at {i}");
            }
        }
    }
}

#[test]
fn c1_but_not_c2_at_keyframes() {
    let (ts, qs, _) = keys(6);
    let c = HermiteSpline::new(&ts, &qs, None, Default::default()).unwrap();
    let eps = 1e-8;
    let mut alpha_jump = 0.0f64;
    for &t in &ts[1..5] {
        let (l, r) = (c.kinematics(t - eps, 2).unwrap(), c.kinematics(t + eps, 2).unwrap());
        assert!((l.omega - r.omega).norm() < 1e-5);
        alpha_jump = alpha_jump.max((l.alpha - r.alpha).norm());
    }
    assert!(alpha_jump > 1e-3, "a Hermite spline is generally only C1");
}

#[test]
fn catmull_rom_estimate_matches_the_documented_formula() {
    let (ts, qs, _) = keys(5);
    let est = catmull_rom_velocities(&ts, &qs);
    let chord = |i: usize| (qs[i - 1].conj() * qs[i]).to_rotation_vector() / (ts[i] - ts[i - 1]);
    assert!((est[0] - chord(1)).norm() < 1e-14);
    assert!((est[4] - chord(4)).norm() < 1e-14);
    for i in 1..4 {
        let (hl, hr) = (ts[i] - ts[i - 1], ts[i + 1] - ts[i]);
        let want = (chord(i) * hr + chord(i + 1) * hl) / (hl + hr);
        assert!((est[i] - want).norm() < 1e-14);
    }
    let c = HermiteSpline::new(&ts, &qs, None, Default::default()).unwrap();
    for i in 0..5 {
        assert!((c.kinematics(ts[i], 1).unwrap().omega - est[i]).norm() < 1e-9);
    }
    // two keyframes: the slerp (constant rate)
    let c2 = HermiteSpline::new(&ts[..2], &qs[..2], None, Default::default()).unwrap();
    let w = c2.kinematics(0.5 * (ts[0] + ts[1]), 2).unwrap();
    assert!((w.omega - chord(1)).norm() < 1e-12 && w.alpha.norm() < 1e-9);
}

#[test]
fn single_axis_is_the_scalar_cubic_hermite() {
    let ts = [0.0, 0.7, 2.0, 2.4];
    let ang = [0.0, 2.5, 0.5, 3.0];
    let rate = [1.0, -2.0, 4.0, 0.0];
    let axis = Vec3::new(0.0, 0.6, 0.8);
    let qs: Vec<Quat> = ang.iter().map(|a| Quat::from_rotation_vector(axis * *a)).collect();
    let ws: Vec<Vec3> = rate.iter().map(|r| axis * *r).collect();
    let c = HermiteSpline::new(&ts, &qs, Some(&ws), Default::default()).unwrap();
    for n in 0..=100 {
        let t = 2.4 * n as f64 / 100.0;
        let i = (0..3).find(|&i| t <= ts[i + 1]).unwrap();
        let h = ts[i + 1] - ts[i];
        let u = (t - ts[i]) / h;
        let (h00, h10, h01, h11) =
            (2.0 * u.powi(3) - 3.0 * u * u + 1.0, u.powi(3) - 2.0 * u * u + u, -2.0 * u.powi(3) + 3.0 * u * u, u.powi(3) - u * u);
        let y = h00 * ang[i] + h10 * h * rate[i] + h01 * ang[i + 1] + h11 * h * rate[i + 1];
        assert!(angle(c.eval(t).unwrap(), Quat::from_rotation_vector(axis * y)) < 1e-12, "t={t}");
    }
}

#[test]
fn bad_input_is_an_error() {
    let (ts, qs, ws) = keys(4);
    let d = CurveOptions::default();
    assert!(matches!(HermiteSpline::new(&ts[..1], &qs[..1], None, d), Err(Error::TooFew { arg: "times", .. })));
    assert!(matches!(HermiteSpline::new(&ts, &qs[..3], None, d), Err(Error::WrongCount { arg: "rotations", .. })));
    assert!(matches!(
        HermiteSpline::new(&ts, &qs, Some(&ws[..2]), d),
        Err(Error::WrongCount { arg: "angular_velocities", .. })
    ));
    let mut bad = ws.clone();
    bad[2].y = f64::NAN;
    assert_eq!(HermiteSpline::new(&ts, &qs, Some(&bad), d).unwrap_err(), Error::NonFinite { arg: "angular_velocities", index: 2 });
    let mut rep = ts.clone();
    rep[3] = rep[2];
    assert_eq!(HermiteSpline::new(&rep, &qs, None, d).unwrap_err(), Error::NotIncreasing { arg: "times", index: 3, strict: true });
    let mut z = qs.clone();
    z[1] = Quat::new(0.0, 0.0, 0.0, 0.0);
    assert_eq!(HermiteSpline::new(&ts, &z, None, d).unwrap_err(), Error::ZeroQuaternion { arg: "rotations", index: 1 });
}

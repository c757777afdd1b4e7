//! BSpline::minimum_energy: the 1-D variational result (the natural cubic spline of the angles),
//! energy never above interpolation's, convergence as the knots refine, isotropic torque = the
//! acceleration optimum, anisotropic torque strictly lower, ends, forms, and the errors.

use quatcurve::dynamics::{acceleration_energy, peak_torque, torque_energy, Inertia, QuadratureOptions};
use quatcurve::energy::Energy;
use quatcurve::{BSpline, Bezier, Curve, CurveOptions, EndCondition, Error, Form, MinimumEnergyOptions, Quat, Vec3};

mod common;
use common::Xorshift as Rng;

const NAT: EndCondition = EndCondition::Natural;

fn opts(k_per: usize) -> MinimumEnergyOptions {
    MinimumEnergyOptions { knots_per_interval: k_per, ..Default::default() }
}

fn angle(a: Quat, b: Quat) -> f64 {
    (a.conj() * b).to_rotation_vector().norm()
}

/// Random keyframes: `n` times with gaps in [0.5, 1.5], steps of up to `step` rad.
fn keyframes(rng: &mut Rng, n: usize, step: f64) -> (Vec<f64>, Vec<Quat>) {
    let mut t = 0.0;
    let mut q = Quat::IDENTITY;
    let (mut ts, mut qs) = (Vec::new(), Vec::new());
    for _ in 0..n {
        ts.push(t);
        qs.push(q);
        t += rng.range(0.5, 1.5);
        q = q * Quat::from_rotation_vector(rng.cube_vec3(step / 3f64.sqrt()));
    }
    (ts, qs)
}

fn exact_energy(c: &dyn Curve) -> f64 {
    acceleration_energy(c, &QuadratureOptions::default()).unwrap().value
}

/// The natural cubic spline of `(x, y)` (second derivatives from the tridiagonal system, solved
/// by the Thomas algorithm): value and first derivative at `t`.
fn natural_cubic<'a>(x: &'a [f64], y: &'a [f64]) -> impl Fn(f64) -> (f64, f64) + 'a {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let mut m = vec![0.0; n];
    if n > 2 {
        // rows i = 1..n-2: h_{i-1} M_{i-1} + 2(h_{i-1}+h_i) M_i + h_i M_{i+1} = 6(Δ_i − Δ_{i-1})
        let k = n - 2;
        let (mut diag, mut rhs) = (vec![0.0; k], vec![0.0; k]);
        for r in 0..k {
            let i = r + 1;
            diag[r] = 2.0 * (h[i - 1] + h[i]);
            rhs[r] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
        }
        for r in 1..k {
            let w = h[r] / diag[r - 1];
            diag[r] -= w * h[r];
            rhs[r] -= w * rhs[r - 1];
        }
        for r in (0..k).rev() {
            let upper = if r + 1 < k { h[r + 1] * m[r + 2] } else { 0.0 };
            m[r + 1] = (rhs[r] - upper) / diag[r];
        }
    }
    move |t: f64| {
        let i = x.partition_point(|&v| v <= t).clamp(1, n - 1) - 1;
        let (a, b) = (x[i + 1] - t, t - x[i]);
        let hi = h[i];
        let v = m[i] * a * a * a / (6.0 * hi) + m[i + 1] * b * b * b / (6.0 * hi) + (y[i] / hi - m[i] * hi / 6.0) * a + (y[i + 1] / hi - m[i + 1] * hi / 6.0) * b;
        let d = -m[i] * a * a / (2.0 * hi) + m[i + 1] * b * b / (2.0 * hi) - (y[i] / hi - m[i] * hi / 6.0) + (y[i + 1] / hi - m[i + 1] * hi / 6.0);
        (v, d)
    }
}

#[test]
fn about_one_axis_it_is_the_natural_cubic_spline_of_the_angles() {
    let mut rng = Rng(0x5eed);
    let axis = Vec3::new(0.36, -0.48, 0.8);
    let mut t = 0.0;
    let (mut ts, mut th) = (Vec::new(), Vec::new());
    let mut a = 0.3;
    for _ in 0..9 {
        ts.push(t);
        th.push(a);
        t += rng.range(0.4, 1.6);
        a += rng.range(-1.2, 1.2);
    }
    let keys: Vec<Quat> = th.iter().map(|&a| Quat::from_rotation_vector(axis * a)).collect();
    let spline = natural_cubic(&ts, &th);
    let interp = BSpline::interpolate(&ts, &keys, 4, NAT, NAT, Default::default()).unwrap();
    let tm = ts[ts.len() - 1];
    for k_per in [1, 4] {
        let (c, rep) = BSpline::minimum_energy(&ts, &keys, NAT, NAT, &opts(k_per)).map_err(|e| format!("K = {k_per}: {e}")).unwrap();
        assert!(rep.max_keyframe_error <= 1e-10, "{rep:?}");
        let (mut worst_q, mut worst_w, mut worst_i) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..=400 {
            let t = (tm * i as f64 / 400.0).min(tm);
            let (v, d) = spline(t);
            let k = c.kinematics(t, 1).unwrap();
            worst_q = worst_q.max(angle(k.q, Quat::from_rotation_vector(axis * v)));
            worst_w = worst_w.max((k.omega - axis * d).norm());
            worst_i = worst_i.max(angle(k.q, interp.eval(t).unwrap()));
        }
        assert!(worst_q < 1e-9 && worst_w < 1e-8, "K = {k_per}: off the natural spline by {worst_q} rad, {worst_w} rad/s");
        assert!(worst_i < 1e-9, "K = {k_per}: off BSpline::interpolate (natural) by {worst_i}");
        // its energy is the spline's: ∫ θ''² (piecewise linear θ'': the 4-point rule is exact)
        assert!((rep.energy - exact_energy(&c)).abs() < 1e-9 * rep.energy);
    }
}

#[test]
fn energy_is_never_above_interpolation_on_random_trials() {
    let mut rng = Rng(42);
    let mut worst_ratio = 0.0f64;
    for trial in 0..12 {
        let n = 4 + trial % 7;
        let step = [0.3, 0.8, 1.5][trial % 3];
        let (ts, qs) = keyframes(&mut rng, n, step);
        let interp = BSpline::interpolate(&ts, &qs, 4, NAT, NAT, Default::default()).unwrap();
        let e_interp = exact_energy(&interp);
        for k_per in [1, 4] {
            let (c, rep) = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &opts(k_per)).unwrap();
            assert!(rep.max_keyframe_error <= 1e-10, "trial {trial}: {rep:?}");
            for (t, q) in ts.iter().zip(&qs) {
                assert!(angle(c.eval(*t).unwrap(), *q) <= 1e-10);
            }
            let e = exact_energy(&c);
            let ratio = e / e_interp;
            eprintln!("trial {trial} n={n} step={step} K={k_per}: energy {e:.6e} vs interpolate {e_interp:.6e} (ratio {ratio:.6}), {} iterations", rep.iterations);
            assert!(e <= e_interp * (1.0 + 1e-9), "trial {trial} K={k_per}: {e} > {e_interp}");
            if k_per == 1 {
                // (the start is then interpolation's curve itself, feasible)
                assert!(rep.energy <= rep.start_energy * (1.0 + 1e-12));
            }
            worst_ratio = worst_ratio.max(ratio);
        }
    }
    assert!(worst_ratio <= 1.0 + 1e-9);
}

#[test]
fn energy_falls_as_the_knots_refine() {
    let mut rng = Rng(7);
    for trial in 0..3 {
        let (ts, qs) = keyframes(&mut rng, 6, 1.2);
        let mut last = f64::INFINITY;
        let mut row = String::new();
        for k_per in [1, 2, 4, 8, 16] {
            let (c, rep) = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &opts(k_per)).unwrap();
            let e = exact_energy(&c);
            row += &format!(" K={k_per}: {e:.8} ({} it)", rep.iterations);
            assert!(e <= last * (1.0 + 1e-9), "trial {trial} K={k_per}: {e} > {last}");
            last = e;
        }
        eprintln!("trial {trial}:{row}");
    }
}

#[test]
fn isotropic_torque_is_the_acceleration_optimum_and_anisotropic_is_lower() {
    let mut rng = Rng(99);
    let (ts, qs) = keyframes(&mut rng, 7, 1.0);
    let (acc, rep_acc) = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &opts(4)).unwrap();
    let iso = Energy::Torque(Inertia::diagonal(2.5, 2.5, 2.5).unwrap());
    let (tq, rep) = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &MinimumEnergyOptions { energy: iso, ..opts(4) }).unwrap();
    let tm = ts[ts.len() - 1];
    let worst = (0..=300).map(|i| (tm * i as f64 / 300.0).min(tm)).map(|t| angle(acc.eval(t).unwrap(), tq.eval(t).unwrap())).fold(0.0, f64::max);
    assert!(worst < 1e-10, "isotropic torque optimum differs by {worst} rad");
    assert!((rep.energy - 6.25 * rep_acc.energy).abs() < 1e-9 * rep.energy, "{} vs 6.25 × {}", rep.energy, rep_acc.energy);
    let inertia = Inertia::new([[4.0, 0.3, 0.0], [0.3, 1.0, 0.1], [0.0, 0.1, 0.3]]).unwrap();
    let aniso = Energy::Torque(inertia);
    let (tq, rep) = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &MinimumEnergyOptions { energy: aniso, ..opts(4) }).unwrap();
    assert!(rep.max_keyframe_error <= 1e-10);
    let q = QuadratureOptions::default();
    let (e_tq, e_acc) = (torque_energy(&tq, &inertia, &q).unwrap().value, torque_energy(&acc, &inertia, &q).unwrap().value);
    eprintln!("anisotropic ∫|τ|²: torque optimum {e_tq:.6e}, acceleration optimum {e_acc:.6e} ({:.4})", e_tq / e_acc);
    assert!(e_tq < (1.0 - 1e-3) * e_acc, "{e_tq} vs {e_acc}");
}

#[test]
fn clamped_and_periodic_ends_and_the_global_form() {
    let mut rng = Rng(5);
    let (ts, qs) = keyframes(&mut rng, 6, 0.9);
    let (wa, wb) = (Vec3::new(0.5, -0.2, 1.0), Vec3::new(0.0, 0.3, -0.4));
    let cl = (EndCondition::Clamped(wa), EndCondition::Clamped(wb));
    let (c, rep) = BSpline::minimum_energy(&ts, &qs, cl.0, cl.1, &opts(4)).unwrap();
    let tm = ts[ts.len() - 1];
    assert!((c.kinematics(0.0, 1).unwrap().omega - wa).norm() < 1e-9 && (c.kinematics(tm, 1).unwrap().omega - wb).norm() < 1e-9, "{rep:?}");
    let ci = BSpline::interpolate(&ts, &qs, 4, cl.0, cl.1, Default::default()).unwrap();
    assert!(exact_energy(&c) <= exact_energy(&ci));
    // periodic: the last keyframe is the first; C² across the seam
    let mut qp = qs.clone();
    qp[5] = qp[0];
    let per = EndCondition::Periodic;
    let (c, rep) = BSpline::minimum_energy(&ts, &qp, per, per, &opts(3)).unwrap();
    assert!(rep.max_keyframe_error <= 1e-10, "{rep:?}");
    let (k0, k1) = (c.kinematics(0.0, 2).unwrap(), c.kinematics(tm, 2).unwrap());
    assert!(angle(k0.q, k1.q) < 1e-10 && (k0.omega - k1.omega).norm() < 1e-8 && (k0.alpha - k1.alpha).norm() < 1e-7, "{k0:?} {k1:?}");
    let cp = BSpline::interpolate(&ts, &qp, 4, per, per, Default::default()).unwrap();
    assert!(exact_energy(&c) <= exact_energy(&cp));
    // the global form: through the keyframes, no more energy than its interpolation
    let global = CurveOptions { form: Form::Global, ..Default::default() };
    let (c, rep) = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &MinimumEnergyOptions { curve: global, ..opts(4) }).unwrap();
    assert_eq!(c.form(), Form::Global);
    for (t, q) in ts.iter().zip(&qs) {
        assert!(angle(c.eval(*t).unwrap(), *q) <= 1e-10, "{rep:?}");
    }
    let cg = BSpline::interpolate(&ts, &qs, 4, NAT, NAT, global).unwrap();
    assert!(exact_energy(&c) <= exact_energy(&cg) * (1.0 + 1e-9));
}

#[test]
fn errors_name_the_argument() {
    let ts = [0.0, 1.0, 2.0];
    let qs = [Quat::IDENTITY; 3];
    let me = |t: &[f64], q: &[Quat], s: EndCondition, e: EndCondition, o: &MinimumEnergyOptions| BSpline::minimum_energy(t, q, s, e, o).map(|_| ());
    let d = MinimumEnergyOptions::default();
    assert!(matches!(me(&ts[..1], &qs[..1], NAT, NAT, &d), Err(Error::TooFew { arg: "times", .. })));
    assert!(matches!(me(&ts, &qs[..2], NAT, NAT, &d), Err(Error::WrongCount { arg: "rotations", .. })));
    assert_eq!(me(&[0.0, 1.0, 1.0], &qs, NAT, NAT, &d), Err(Error::NotIncreasing { arg: "times", index: 2, strict: true }));
    assert!(matches!(me(&ts, &qs, NAT, NAT, &MinimumEnergyOptions { order: 2, ..d }), Err(Error::OrderOutOfRange { arg: "order", .. })));
    assert!(matches!(me(&ts, &qs, NAT, NAT, &MinimumEnergyOptions { knots_per_interval: 0, ..d }), Err(Error::OrderOutOfRange { arg: "knots_per_interval", .. })));
    let bad = Energy::Torque(Inertia::diagonal(1.0, 0.0, 1.0).unwrap());
    assert!(matches!(me(&ts, &qs, NAT, NAT, &MinimumEnergyOptions { energy: bad, ..d }), Err(Error::InvalidValue { arg: "inertia", .. })));
    let mut nanq = qs;
    nanq[1].x = f64::NAN;
    assert_eq!(me(&ts, &nanq, NAT, NAT, &d), Err(Error::NonFinite { arg: "rotations", index: 1 }));
    let per = EndCondition::Periodic;
    assert!(matches!(me(&ts, &qs, per, NAT, &d), Err(Error::InvalidValue { arg: "start", .. })));
    let other = [Quat::IDENTITY, Quat::IDENTITY, Quat::from_rotation_vector(Vec3::new(0.0, 0.0, 1.0))];
    assert!(matches!(me(&ts, &other, per, per, &d), Err(Error::InvalidValue { arg: "rotations", index: Some(2), .. })));
    assert!(matches!(me(&ts, &qs, per, per, &MinimumEnergyOptions { order: 5, ..d }), Err(Error::InvalidValue { arg: "order", .. })));
    let w = EndCondition::Clamped(Vec3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(me(&ts, &qs, w, NAT, &d), Err(Error::NonFinite { arg: "start", .. })));
}

#[test]
fn a_slew_between_two_attitudes_with_end_rates_takes_less_torque_than_the_hermite_segment() {
    // the spacecraft case: rest-to-spin slew over 10 s, clamped body rates at both ends
    let (qa, qb) = (Quat::IDENTITY, Quat::from_rotation_vector(Vec3::new(0.4, -1.1, 2.0)));
    let (wa, wb) = (Vec3::ZERO, Vec3::new(0.1, 0.0, 0.3));
    let ts = [0.0, 10.0];
    let inertia = Inertia::diagonal(1200.0, 900.0, 400.0).unwrap();
    let o = MinimumEnergyOptions { energy: Energy::Torque(inertia), knots_per_interval: 16, ..Default::default() };
    let (c, rep) = BSpline::minimum_energy(&ts, &[qa, qb], EndCondition::Clamped(wa), EndCondition::Clamped(wb), &o).unwrap();
    assert!(rep.max_keyframe_error <= 1e-10 && rep.max_rate_error <= 1e-9, "{rep:?}");
    let h = Bezier::hermite(qa, qb, wa, wb, (0.0, 10.0), 0, Default::default()).unwrap();
    let q = QuadratureOptions::default();
    let (e_min, e_h) = (torque_energy(&c, &inertia, &q).unwrap().value, torque_energy(&h, &inertia, &q).unwrap().value);
    let (p_min, p_h) = (peak_torque(&c, &inertia).unwrap().value, peak_torque(&h, &inertia).unwrap().value);
    eprintln!("slew: ∫|τ|² {e_min:.4e} vs Hermite {e_h:.4e} ({:.3}); peak |τ| {p_min:.3} vs {p_h:.3} N·m", e_min / e_h);
    assert!(e_min < e_h, "{e_min} vs {e_h}");
}

#[test]
fn hard_inputs_give_a_curve_through_the_keyframes_or_an_error_never_a_panic() {
    // near-half-turn steps, very uneven spacing, every order and several K, open and periodic
    let mut rng = Rng(2024);
    let mut ok = 0;
    for case in 0..24 {
        let n = 3 + case % 5;
        let mut t = 0.0;
        let (mut ts, mut qs) = (Vec::new(), Vec::new());
        let mut q = Quat::IDENTITY;
        for j in 0..n {
            ts.push(t);
            qs.push(q);
            t += if case % 3 == 0 && j % 2 == 0 { 1e-3 } else { rng.range(0.5, 50.0) };
            let step = if case % 2 == 0 { 3.1 } else { 1.5 };
            q = q * Quat::from_rotation_vector(rng.cube_vec3(1.0).normalized_or_zero() * step);
        }
        let periodic = case % 4 == 3;
        if periodic {
            let last = qs.len() - 1;
            qs[last] = -qs[0];
        }
        let order = if periodic { [4, 6][case % 2] } else { 3 + case % 4 };
        let ends = if periodic { (EndCondition::Periodic, EndCondition::Periodic) } else { (NAT, EndCondition::Clamped(Vec3::new(0.0, 0.0, 0.1))) };
        let o = MinimumEnergyOptions { order, knots_per_interval: 1 + case % 3, max_iterations: 60, ..Default::default() };
        match BSpline::minimum_energy(&ts, &qs, ends.0, ends.1, &o) {
            Ok((c, rep)) => {
                ok += 1;
                assert!(rep.max_keyframe_error <= 1e-10 && rep.energy.is_finite(), "case {case}: {rep:?}");
                for (t, q) in ts.iter().zip(&qs) {
                    assert!(angle(c.eval(*t).unwrap(), *q) <= 1e-10, "case {case}");
                }
            }
            Err(e) => {
                assert!(matches!(e, Error::NoConvergence { .. } | Error::MinimumEnergyNoConvergence(_)), "case {case}: {e}")
            }
        }
    }
    assert!(ok >= 12, "only {ok} of 24 converged");
}

#[test]
fn a_fast_slew_reaches_below_the_hermite_segment_and_never_ends_above_its_start() {
    // (issue 17) LONG_SLEW of the report: from interpolation's curve alone the SQP stopped at
    // ∫|τ|² ≈ 0.30 (K = 8), twice the Hermite segment's (0.152); the Hermite start reaches ≈ 0.052
    let (qa, qb) = (Quat::from_rotation_vector(Vec3::new(-1.05, 0.93, 1.8)), Quat::from_rotation_vector(Vec3::new(2.37, -0.75, -0.89)));
    let (wa, wb) = (Vec3::new(0.27, -0.33, 0.15), Vec3::new(-0.37, -0.25, 0.08));
    let ts = [0.0, 18.0];
    let inertia = Inertia::diagonal(1.0, 2.0, 3.0).unwrap();
    let q = QuadratureOptions::default();
    let h = Bezier::hermite(qa, qb, wa, wb, (0.0, 18.0), 0, Default::default()).unwrap();
    let e_h = torque_energy(&h, &inertia, &q).unwrap().value;
    for k_per in [2, 8] {
        let o = MinimumEnergyOptions { energy: Energy::Torque(inertia), knots_per_interval: k_per, ..Default::default() };
        let (c, rep) = BSpline::minimum_energy(&ts, &[qa, qb], EndCondition::Clamped(wa), EndCondition::Clamped(wb), &o).unwrap();
        eprintln!("K={k_per}: {rep:?}, Hermite segment {e_h:.5}");
        assert!(rep.max_keyframe_error <= 1e-12 && rep.max_rate_error <= 1e-12, "{rep:?}");
        assert!(rep.energy <= rep.start_energy, "{rep:?}");
        assert_eq!(rep.starts, 2);
        if k_per == 8 {
            assert!(torque_energy(&c, &inertia, &q).unwrap().value < e_h, "{rep:?} vs {e_h}");
        }
    }
    // the acceleration has one start
    let o = MinimumEnergyOptions { knots_per_interval: 2, ..Default::default() };
    let (_, rep) = BSpline::minimum_energy(&ts, &[qa, qb], EndCondition::Clamped(wa), EndCondition::Clamped(wb), &o).unwrap();
    assert_eq!((rep.starts, rep.chosen_start), (1, 0));
    assert!(rep.energy <= rep.start_energy, "{rep:?}");
}

#[test]
fn out_of_iterations_it_raises_with_the_report_of_its_best_attempt() {
    // (issue 17) torque on an open curve: two starts, each a restoration and an SQP run of at
    // most `max_iterations` steps; 3 steps are too few to reach the tolerance from either
    let mut rng = Rng(9);
    let (ts, qs) = keyframes(&mut rng, 7, 1.0);
    let energy = Energy::Torque(Inertia::diagonal(1.0, 2.0, 3.0).unwrap());
    let o = MinimumEnergyOptions { energy, max_iterations: 3, ..opts(4) };
    let e = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &o).unwrap_err();
    assert!(e.to_string().contains("did not converge"), "{e}");
    let Error::MinimumEnergyNoConvergence(rep) = &e else { panic!("{e:?}") };
    assert_eq!(rep.starts, 2, "{rep:?}");
    assert!(rep.chosen_start < 2, "{rep:?}");
    // every start ran its SQP to the limit (a restoration may stop early, feasible)
    assert!(rep.iterations >= 2 * 3 && rep.iterations <= 2 * (3 + 3), "{rep:?}");
    assert!(rep.energy.is_finite() && rep.energy > 0.0 && rep.start_energy.is_finite(), "{rep:?}");
    // the attempt's keyframe error is the one of a curve near the keyframes, but above what the
    // converged run reaches, whose energy is lower (the optimum)
    let (_, done) = BSpline::minimum_energy(&ts, &qs, NAT, NAT, &MinimumEnergyOptions { max_iterations: 100, ..o }).unwrap();
    assert!(rep.max_keyframe_error < 1e-2, "{rep:?}");
    assert!(done.energy < rep.energy, "{done:?} vs {rep:?}");
    // with the same iterations allowed, the message reports the attempt's numbers
    assert!(e.to_string().contains(&format!("after {} iterations", rep.iterations)), "{e}");
}

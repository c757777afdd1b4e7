//! The quadrature energy the solvers minimise (`energy::quadrature_energy`) against an
//! independent composite Simpson rule on the curve's own kinematics, for the acceleration and the
//! torque energies, about one axis (where the Gauss rule is exact) and off it.

use quatcurve::dynamics::Inertia;
use quatcurve::energy::{quadrature_energy, Energy};
use quatcurve::{BSpline, Curve, CurveOptions, Quat, Vec3};

fn spline(order: usize, axis: Option<Vec3>) -> BSpline {
    let n = 9;
    let mut q = Quat::IDENTITY;
    let qs: Vec<Quat> = (0..n)
        .map(|i| {
            let f = i as f64;
            let step = match axis {
                Some(a) => a * (0.8 * (1.1 * f).sin() + 0.3),
                None => Vec3::new((1.3 * f).sin(), (0.7 * f).cos(), 0.5) * 0.7,
            };
            q = q * Quat::from_rotation_vector(step);
            q
        })
        .collect();
    let mut kn = vec![0.0; order];
    let inner = n - order;
    kn.extend((1..=inner).map(|j| 3.0 * j as f64 / (inner + 1) as f64 + 0.05 * (j as f64).cos()));
    kn.extend(vec![3.0; order]);
    BSpline::new(order, &kn, &qs, CurveOptions::default()).unwrap()
}

/// Composite Simpson with `per_span` (even) intervals on every knot span.
fn simpson(c: &BSpline, energy: &Energy, per_span: usize) -> f64 {
    let f = |t: f64| {
        let k = c.kinematics(t, 2).unwrap();
        match energy {
            Energy::Acceleration => k.alpha.norm_squared(),
            Energy::Torque(i) => (i.apply(k.alpha) + k.omega.cross(i.apply(k.omega))).norm_squared(),
        }
    };
    let bp = c.breakpoints();
    let mut total = 0.0;
    for p in bp.windows(2) {
        let h = (p[1] - p[0]) / per_span as f64;
        // one-sided at the ends of the span: evaluate just inside (the jerk jumps at knots)
        let at = |j: usize| {
            let t = p[0] + h * j as f64;
            f(t.clamp(p[0] + 1e-12, p[1] - 1e-12))
        };
        let mut s = at(0) + at(per_span);
        for j in 1..per_span {
            s += if j % 2 == 1 { 4.0 } else { 2.0 } * at(j);
        }
        total += s * h / 3.0;
    }
    total
}

#[test]
fn quadrature_energy_matches_simpson_on_the_kinematics() {
    let inertia = Inertia::new([[3.0, 0.2, 0.0], [0.2, 1.5, -0.3], [0.0, -0.3, 0.8]]).unwrap();
    for order in [3, 4, 5] {
        for energy in [Energy::Acceleration, Energy::Torque(inertia)] {
            for axis in [None, Some(Vec3::new(0.0, 0.6, 0.8))] {
                let c = spline(order, axis);
                let gauss = quadrature_energy(&c, &energy, energy.points_per_span(order)).unwrap();
                let reference = simpson(&c, &energy, 2000);
                let rel = (gauss - reference).abs() / reference;
                // about one axis the rule is exact (Simpson's own error ~1e-12 here)
                let tol = if axis.is_some() { 1e-9 } else { 1e-4 };
                assert!(reference > 1e-3, "trivial curve");
                assert!(rel < tol, "order {order} {energy:?} axis {axis:?}: gauss {gauss} vs simpson {reference} (rel {rel:e})");
            }
        }
    }
}

#[test]
fn too_few_points_are_not_exact_about_one_axis() {
    // the order-5 acceleration integrand has degree 4: two points (exact to degree 3) miss it,
    // so the comparison above can fail
    let c = spline(5, Some(Vec3::new(1.0, 0.0, 0.0)));
    let exact = quadrature_energy(&c, &Energy::Acceleration, 5).unwrap();
    let coarse = quadrature_energy(&c, &Energy::Acceleration, 2).unwrap();
    assert!((coarse - exact).abs() > 1e-6 * exact, "{coarse} vs {exact}");
    assert!(matches!(quadrature_energy(&c, &Energy::Acceleration, 0), Err(quatcurve::Error::OrderOutOfRange { .. })));
}

/// `energy_gradient` against central finite differences of `quadrature_energy` under
/// `q_i ← q_i Exp(h e_j)`, both forms, acceleration and an anisotropic torque.
#[test]
fn energy_gradient_matches_finite_differences() {
    use quatcurve::energy::energy_gradient;
    use quatcurve::Form;
    let inertia = Inertia::new([[3.0, 0.2, 0.0], [0.2, 1.5, -0.3], [0.0, -0.3, 0.8]]).unwrap();
    let mut checked = 0;
    for form in [Form::Local, Form::Global] {
        let base = spline(4, None);
        let qs = base.control_rotations();
        let opts = CurveOptions { form, keep_signs: true, ..Default::default() };
        let c = BSpline::new(4, base.basis().knots(), &qs, opts).unwrap();
        for energy in [Energy::Acceleration, Energy::Torque(inertia)] {
            let p = energy.points_per_span(4);
            let g = energy_gradient(&c, &energy, p).unwrap();
            assert_eq!(g.len(), qs.len());
            for i in 0..qs.len() {
                for col in 0..3 {
                    let h = 1e-6;
                    let e = |s: f64| {
                        let mut d = Vec3::ZERO;
                        match col {
                            0 => d.x = h * s,
                            1 => d.y = h * s,
                            _ => d.z = h * s,
                        }
                        let mut qp = qs.clone();
                        qp[i] = qp[i] * Quat::from_rotation_vector(d);
                        let cp = BSpline::new(4, base.basis().knots(), &qp, opts).unwrap();
                        quadrature_energy(&cp, &energy, p).unwrap()
                    };
                    let fd = (e(1.0) - e(-1.0)) / (2.0 * h);
                    let an = [g[i].x, g[i].y, g[i].z][col];
                    assert!((an - fd).abs() < 1e-5 * (1.0 + fd.abs()), "{form:?} {energy:?} control {i} col {col}: {an} vs {fd}");
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 2 * 2 * 9 * 3);
}

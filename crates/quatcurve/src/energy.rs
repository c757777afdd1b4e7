//! Energies of orientation curves as sums of residual blocks, for the solver: the fit's
//! smoothing term and the minimum-energy curves.
//!
//! Two energies ([`Energy`]), both over the curve's domain:
//!
//! * `∫ |Ω̇|² dt` (rad²/s³), `Ω̇` the body angular acceleration ([`Energy::Acceleration`]);
//! * `∫ |τ|² dt` ((N·m)²·s), `τ = I Ω̇ + Ω × I Ω` the body torque of a rigid body with the
//!   symmetric positive-definite inertia tensor `I` (kg·m², body frame) ([`Energy::Torque`]).
//!
//! **Quadrature.** `n`-point Gauss–Legendre on every piece between the curve's break points (the
//! knot spans of a B-spline, where the integrand is analytic): `E ≈ Σ_q W_q |r(t_q)|²`, `W_q` the
//! rule's weight times the half-length of the piece, `r = Ω̇` or `τ`. For an order-`k` B-spline
//! ([`Energy::points_per_span`]) `n = k` for the acceleration and `n = 2k − 2` for the torque
//! (`k` for an isotropic inertia, whose torque is `aΩ̇`).
//! About one axis `Ω̇` is a polynomial of degree `k − 3` on a span and `τ = IΩ̇ + ω²(a × Ia)` one of
//! degree `2k − 4`, so the integrands have degrees `2k − 6` and `4k − 8`, and the rules (exact to
//! degree `2n − 1`: `2k − 1` and `4k − 5`) integrate them exactly with margin; off one axis the
//! integrand is analytic on each span and the same rules agree with a fine Simpson rule to
//! ~1e−5 relative on cubic spans turning by 0.7 rad per control, ~1e−14 and better about one
//! axis (`tests/energy.rs`). The solvers minimise this sum itself.
//!
//! **Residual blocks.** Each node is one residual `√W_q r(t_q)` with its exact Jacobian blocks
//! on the `k` active controls (perturbations `c_i ← c_i Exp(δ_i)`, [`crate::jacobian`]):
//! `∂Ω̇/∂δ` directly, and for the torque `∂τ/∂δ = I ∂Ω̇/∂δ + ([Ω]× I − [IΩ]×) ∂Ω/∂δ`, so that
//! the normal equations of any problem adding them stay banded.

use crate::basis::CumulativeBasis;
use crate::curve::{CumulativeCurve, Curve, Kinematics};
use crate::dynamics::{gauss_legendre, torque, Inertia};
use crate::error::{Error, Result};
use crate::jacobian::Jacobian;
use crate::quat::Vec3;
use crate::solve::band as m3;
use crate::Mat3;

/// What an energy integrates (see the [module docs](self)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Energy {
    /// `∫ |Ω̇|² dt`, rad²/s³ (the covariant-acceleration energy).
    #[default]
    Acceleration,
    /// `∫ |τ|² dt`, `τ = I Ω̇ + Ω × I Ω` with this inertia (symmetric positive definite, kg·m²).
    Torque(Inertia),
}

impl Energy {
    /// Checks the inertia of [`Energy::Torque`]: positive definite (leading principal minors
    /// `> 1e−12 ×` the matching power of its largest entry), as [`Inertia::new`] already made it
    /// symmetric and finite.
    pub fn check(&self) -> Result<()> {
        if let Energy::Torque(i) = self {
            let m = i.matrix();
            let s = m.iter().flatten().fold(0.0f64, |a, &v| a.max(v.abs()));
            let d1 = m[0][0];
            let d2 = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            let d3 = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
            if !(s > 0.0 && d1 > 1e-12 * s && d2 > 1e-12 * s * s && d3 > 1e-12 * s * s * s) {
                return Err(Error::InvalidValue { arg: "inertia", index: None, reason: "must be positive definite" });
            }
        }
        Ok(())
    }

    /// Gauss–Legendre points per span for an order-`k` B-spline: `k` for the acceleration and
    /// for the torque of an isotropic inertia `aI` (where `Ω × IΩ = 0` and `τ = aΩ̇`, so its
    /// optimum is exactly the acceleration's), `2k − 2` for any other torque (see the
    /// [module docs](self)).
    pub fn points_per_span(&self, order: usize) -> usize {
        match self {
            Energy::Torque(i) if !is_isotropic(i) => (2 * order).saturating_sub(2).max(2),
            _ => order.max(2),
        }
    }

    /// The integrand's vector `r`: `Ω̇` or `τ` (body frame).
    pub(crate) fn residual(&self, k: &Kinematics) -> Vec3 {
        match self {
            Energy::Acceleration => k.alpha,
            Energy::Torque(i) => torque(k, i),
        }
    }

    /// The torque's gyroscopic curvature: the symmetric `S` with `rᵀ d²(Ω × IΩ) = dΩᵀ S dΩ`,
    /// `S = I[r]× − [r]×I` at the residual `r` (`None` for the acceleration, linear in `Ω̇`). The
    /// Hessian of `½ w|r|²` is then `w (BᵀB + (∂Ω/∂δ)ᵀ S ∂Ω/∂δ + …)`, the dots the curve's own
    /// second derivatives, which Gauss–Newton leaves out.
    pub(crate) fn gyroscopic_curvature(&self, r: Vec3) -> Option<Mat3> {
        match self {
            Energy::Torque(i) if !is_isotropic(i) => {
                let im = i.matrix();
                let rx = m3::skew(r);
                Some(m3::sub(&m3::mul(&im, &rx), &m3::mul(&rx, &im)))
            }
            _ => None,
        }
    }

    /// `∂r/∂δ_a` for each active control of `jac` (computed to order 2 at the kinematics `k`)
    /// into `out[..jac.blocks.len()]`.
    pub(crate) fn residual_blocks(&self, k: &Kinematics, jac: &Jacobian, out: &mut [Mat3]) {
        match self {
            Energy::Acceleration => {
                for (o, b) in out.iter_mut().zip(&jac.blocks) {
                    *o = b[2];
                }
            }
            Energy::Torque(i) => {
                let im = i.matrix();
                // dτ = I dΩ̇ + dΩ × IΩ + Ω × I dΩ = I dΩ̇ + ([Ω]× I − [IΩ]×) dΩ
                let coupling = m3::sub(&m3::cross_m(k.omega, &im), &m3::skew(i.apply(k.omega)));
                for (o, b) in out.iter_mut().zip(&jac.blocks) {
                    *o = m3::add(&m3::mul(&im, &b[2]), &m3::mul(&coupling, &b[1]));
                }
            }
        }
    }
}

/// Whether `I = aI₃` exactly (zero off-diagonal entries, equal diagonal ones).
fn is_isotropic(i: &Inertia) -> bool {
    let m = i.matrix();
    m[0][1] == 0.0 && m[0][2] == 0.0 && m[1][2] == 0.0 && m[0][0] == m[1][1] && m[1][1] == m[2][2]
}

/// Quadrature nodes `(t_q, W_q)` of one basis with its rows there, evaluated once: a solve's
/// nodes never move, so every iteration's Jacobians start from these rows
/// ([`CumulativeCurve::jacobian_kinematics_rows`]) instead of locating and evaluating the basis.
pub(crate) struct NodeRows {
    pub(crate) nodes: Vec<(f64, f64)>,
    /// Per node: the first active control and the range of its rows in `rows`.
    first: Vec<(usize, usize, usize)>,
    /// `B̃_j` and its first two derivatives for each active control of each node.
    rows: Vec<[f64; 4]>,
}

impl NodeRows {
    /// The rows of `basis` (orders 0..=2) at `nodes` (inside its domain).
    pub(crate) fn new<B: CumulativeBasis>(basis: &B, nodes: Vec<(f64, f64)>) -> Self {
        let mut buf = vec![[0.0f64; 4]; basis.max_active().max(1)];
        let (mut first, mut rows) = (Vec::with_capacity(nodes.len()), Vec::new());
        let mut hint = 0;
        for &(t, _) in &nodes {
            hint = basis.locate(t, hint);
            let a = basis.eval(hint, t, 2, &mut buf);
            first.push((a.first, rows.len(), rows.len() + a.count));
            rows.extend_from_slice(&buf[..a.count]);
        }
        NodeRows { nodes, first, rows }
    }
}

/// Calls `f(first, blocks, r, W_q, jac)` for every node `(t_q, W_q)` of `nodes` (rows of
/// `curve`'s basis): the residual `r = r(t_q)` and its blocks `∂r/∂δ_a` for the controls `first,
/// first + 1, …` (perturbations `q_i ← q_i Exp(δ_i)` of the curve's control rotations, in its
/// form), with the curve's Jacobian there (orders 0..=2; the rates come with the Jacobian, one
/// evaluation of the curve per node).
pub(crate) fn for_each_residual<B: CumulativeBasis>(
    curve: &CumulativeCurve<B>,
    energy: &Energy,
    nodes: &NodeRows,
    mut f: impl FnMut(usize, &[Mat3], Vec3, f64, &Jacobian),
) {
    let mut jac = Jacobian::default();
    let mut blocks = Vec::new();
    for (&(_, w), &(first, a, b)) in nodes.nodes.iter().zip(&nodes.first) {
        let k = curve.jacobian_kinematics_rows::<2>(first, &nodes.rows[a..b], &mut jac);
        blocks.resize(jac.blocks.len(), m3::ZERO);
        energy.residual_blocks(&k, &jac, &mut blocks);
        f(jac.first, &blocks, energy.residual(&k), w, &jac);
    }
}

/// `Σ_q W_q |r(t_q)|²` over `nodes` (the quadrature sum of [`quadrature_energy`]).
pub(crate) fn energy_sum<C: Curve + ?Sized>(curve: &C, energy: &Energy, nodes: &[(f64, f64)]) -> f64 {
    let mut hint = 0;
    nodes.iter().map(|&(t, w)| w * energy.residual(&curve.kinematics_in_domain(t, 2, &mut hint)).norm_squared()).sum()
}

/// Quadrature nodes `(t_q, W_q)`: `points`-point Gauss–Legendre on every piece between
/// consecutive `breakpoints` (pieces of zero length skipped).
pub(crate) fn span_nodes(breakpoints: &[f64], points: usize) -> Vec<(f64, f64)> {
    let (x, w) = gauss_legendre(points);
    let mut nodes = Vec::with_capacity(points * breakpoints.len().saturating_sub(1));
    for p in breakpoints.windows(2) {
        let (a, b) = (p[0], p[1]);
        if !(b > a) {
            continue;
        }
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        nodes.extend(x.iter().zip(&w).map(|(x, w)| (m + h * x, h * w)));
    }
    nodes
}

/// The energy as the solvers minimise it: `Σ_q W_q |r(t_q)|²` on the nodes of the
/// `points_per_span`-point Gauss–Legendre rule on every piece between `curve.breakpoints()` (see
/// the [module docs](self)); units as [`Energy`]'s.
///
/// ```
/// use quatcurve::{BSpline, EndCondition, Quat, Vec3};
/// use quatcurve::energy::{quadrature_energy, Energy};
/// // about one axis the cubic's Ω̇ is piecewise linear: the 4-point rule is exact
/// let keys: Vec<Quat> = [0.0, 1.0, 0.5, 2.0].iter().map(|&a| Quat::from_rotation_vector(Vec3::new(0.0, 0.0, a))).collect();
/// let c = BSpline::interpolate(&[0.0, 1.0, 2.0, 3.0], &keys, 4, EndCondition::Natural, EndCondition::Natural, Default::default()).unwrap();
/// let e = quadrature_energy(&c, &Energy::Acceleration, 4).unwrap();
/// assert!(e > 0.0);
/// ```
pub fn quadrature_energy<C: Curve + ?Sized>(curve: &C, energy: &Energy, points_per_span: usize) -> Result<f64> {
    energy.check()?;
    if !(1..=64).contains(&points_per_span) {
        return Err(Error::OrderOutOfRange { arg: "points_per_span", got: points_per_span, min: 1, max: 64 });
    }
    Ok(energy_sum(curve, energy, &span_nodes(&curve.breakpoints(), points_per_span)))
}

/// The gradient of [`quadrature_energy`] with respect to the control rotations: for each control
/// `q_i` the 3-vector `∂E/∂δ_i` under `q_i ← q_i Exp(δ_i)` (`δ_i` a physical rotation vector,
/// body side, as [`crate::jacobian`]), `E = Σ_q W_q |r(t_q)|²`, so `2 Σ_q W_q (∂r/∂δ_i)ᵀ r(t_q)`
/// — for users' own optimisers. Units: those of the energy per radian.
///
/// ```
/// use quatcurve::{BSpline, Quat, Vec3};
/// use quatcurve::energy::{energy_gradient, Energy};
/// let q: Vec<Quat> = (0..6).map(|i| Quat::from_rotation_vector(Vec3::new(0.3 * i as f64, 0.1 * (i * i) as f64, 0.0))).collect();
/// let knots = [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0];
/// let c = BSpline::new(4, &knots, &q, Default::default()).unwrap();
/// let g = energy_gradient(&c, &Energy::Acceleration, 4).unwrap();
/// assert_eq!(g.len(), 6);
/// ```
pub fn energy_gradient<B: CumulativeBasis>(curve: &CumulativeCurve<B>, energy: &Energy, points_per_span: usize) -> Result<Vec<Vec3>> {
    energy.check()?;
    if !(1..=64).contains(&points_per_span) {
        return Err(Error::OrderOutOfRange { arg: "points_per_span", got: points_per_span, min: 1, max: 64 });
    }
    let n = curve.basis().num_controls();
    let nodes = NodeRows::new(curve.basis(), span_nodes(&curve.breakpoints(), points_per_span));
    let mut g = vec![Vec3::ZERO; n];
    for_each_residual(curve, energy, &nodes, |first, blocks, r, w, _| {
        for (a, b) in blocks.iter().enumerate() {
            g[first + a] += m3::mat_t_vec(b, r) * (2.0 * w);
        }
    });
    Ok(g)
}

/// [`energy_gradient`] of a curve seen through its two traits (as the bindings hold curves): its
/// kinematics from `curve`, its control-rotation Jacobian from `jac` (the same curve); one entry
/// per control up to the last active one.
pub fn energy_gradient_of<C: Curve + ?Sized, J: crate::CurveJacobian + ?Sized>(
    curve: &C,
    jac: &J,
    energy: &Energy,
    points_per_span: usize,
) -> Result<Vec<Vec3>> {
    energy.check()?;
    if !(1..=64).contains(&points_per_span) {
        return Err(Error::OrderOutOfRange { arg: "points_per_span", got: points_per_span, min: 1, max: 64 });
    }
    let mut g: Vec<Vec3> = Vec::new();
    let mut j = Jacobian::default();
    let mut blocks = Vec::new();
    let (mut hint, mut hint_k) = (0, 0);
    for (t, w) in span_nodes(&curve.breakpoints(), points_per_span) {
        jac.jacobian_into(t, 2, &mut hint, &mut j)?;
        let k = curve.kinematics_in_domain(t, 2, &mut hint_k);
        blocks.resize(j.blocks.len(), m3::ZERO);
        energy.residual_blocks(&k, &j, &mut blocks);
        let r = energy.residual(&k);
        if g.len() < j.first + blocks.len() {
            g.resize(j.first + blocks.len(), Vec3::ZERO);
        }
        for (a, b) in blocks.iter().enumerate() {
            g[j.first + a] += m3::mat_t_vec(b, r) * (2.0 * w);
        }
    }
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BSpline, CumulativeCurve, CurveOptions, Quat};

    fn curve(n: usize, step: f64) -> BSpline {
        let mut q = Quat::IDENTITY;
        let qs: Vec<Quat> = (0..n)
            .map(|i| {
                let f = i as f64;
                q = q * Quat::from_rotation_vector(Vec3::new((1.3 * f).sin(), (0.7 * f).cos(), 0.5) * step);
                q
            })
            .collect();
        let mut kn = vec![0.0; 4];
        kn.extend((1..n - 3).map(|j| 2.0 * j as f64 / (n - 3) as f64 + 0.1 * (j as f64).sin()));
        kn.extend([2.0; 4]);
        BSpline::new(4, &kn, &qs, CurveOptions { keep_signs: true, ..Default::default() }).unwrap()
    }

    /// The residual blocks (acceleration and an anisotropic, non-diagonal torque) against
    /// central finite differences of the residual under `c_i ← c_i Exp(h e_j)`.
    #[test]
    fn residual_blocks_match_finite_differences() {
        let c = curve(9, 0.6);
        let qs = c.control_rotations();
        let inertia = Inertia::new([[2.0, 0.3, -0.1], [0.3, 1.0, 0.2], [-0.1, 0.2, 0.5]]).unwrap();
        let mut checked = 0;
        for energy in [Energy::Acceleration, Energy::Torque(inertia)] {
            for &t in &[0.0, 0.13, 0.77, 1.31, 1.99] {
                let mut jac = Jacobian::default();
                let k = c.kinematics(t, 2).unwrap();
                c.jacobian_into(t, 2, &mut 0, &mut jac).unwrap();
                let mut blocks = vec![m3::ZERO; jac.blocks.len()];
                energy.residual_blocks(&k, &jac, &mut blocks);
                for (a, i) in jac.indices().enumerate() {
                    for col in 0..3 {
                        let h = 1e-6;
                        let r = |s: f64| {
                            let mut e = Vec3::ZERO;
                            match col {
                                0 => e.x = h * s,
                                1 => e.y = h * s,
                                _ => e.z = h * s,
                            }
                            let mut qp = qs.clone();
                            qp[i] = qp[i] * Quat::from_rotation_vector(e);
                            let opts = CurveOptions { keep_signs: true, ..Default::default() };
                            let cp = CumulativeCurve::from_rotations(c.basis().clone(), &qp, opts).unwrap();
                            energy.residual(&cp.kinematics(t, 2).unwrap())
                        };
                        let fd = (r(1.0) - r(-1.0)) / (2.0 * h);
                        let an = Vec3::new(blocks[a][0][col], blocks[a][1][col], blocks[a][2][col]);
                        let scale = 1.0 + fd.norm();
                        assert!((an - fd).norm() < 1e-5 * scale, "{energy:?} t={t} ctrl {i} col {col}: {an:?} vs {fd:?}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked >= 2 * 5 * 4 * 3);
    }

    #[test]
    fn nodes_cover_every_span_with_its_length() {
        let c = curve(9, 0.6);
        let bp = c.breakpoints();
        let nodes = span_nodes(&bp, 4);
        assert_eq!(nodes.len(), 4 * (bp.len() - 1));
        let total: f64 = nodes.iter().map(|n| n.1).sum();
        assert!((total - 2.0).abs() < 1e-14, "{total}");
        assert!(nodes.iter().all(|n| n.0 > 0.0 && n.0 < 2.0));
        // a repeated break point (zero-length piece) is skipped
        assert_eq!(span_nodes(&[0.0, 1.0, 1.0, 2.0], 3).len(), 6);
    }

    #[test]
    fn inertia_must_be_positive_definite() {
        for m in [[[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]], [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [[0.0; 3]; 3]] {
            let e = Energy::Torque(Inertia::new(m).unwrap());
            assert!(matches!(e.check(), Err(Error::InvalidValue { arg: "inertia", .. })), "{m:?}");
        }
        assert!(Energy::Torque(Inertia::diagonal(1.0, 2.0, 3.0).unwrap()).check().is_ok());
        assert!(Energy::Acceleration.check().is_ok());
    }
}

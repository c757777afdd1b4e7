//! Where the solver starts: the commutative solution of the same band, and the continuation's
//! intermediate keyframes.

use super::iterate::Solver;
use super::state::{complete, increment_near};
use super::{Kind, System, Work};
use crate::basis::CumulativeBasis;
use crate::curve::CumulativeCurve;
use crate::error::Result;
use crate::quat::{Quat, Vec3};
use crate::threads::collect_halves;

/// Keyframes part-way along the homotopy `s ∈ (0, 1]`: every step `Log(r_{j−1}⁻¹ r_j)` scaled by
/// `s` (exactly the keyframes at `s = 1`).
pub(crate) fn scaled_keys(keys: &[Quat], s: f64) -> Vec<Quat> {
    let mut out = Vec::with_capacity(keys.len());
    out.push(keys[0]);
    for j in 1..keys.len() {
        let d = (keys[j - 1].conj() * keys[j]).log();
        let p = out[j - 1];
        out.push(p * Quat::exp(d * s));
    }
    out
}

/// Moves a solution for keyframes `from` towards keyframes `to`: each control is carried by the
/// rotation `to_j from_j⁻¹` of the keyframe it belongs to (the curve near a keyframe moves with it).
pub(crate) fn transport(sys: &System, st: &mut Work<'_>, from: &[Quat], to: &[Quat]) {
    let key_of = sys.key_of(from.len() - 1);
    for (q, &j) in st.raw_parts_mut().0.iter_mut().zip(&key_of) {
        *q = to[j] * from[j].conj() * *q;
    }
    complete(sys, st, |_, a, b, w| increment_near(a, b, w));
}

impl<'a> Solver<'a>{
    /// The commutative start: scalar collocation solve on the unwrapped rotation vectors.
    pub(crate) fn initial(&mut self, keys: &[Quat], rs: f64) -> Result<Work<'a>> {
        let sys = self.sys;
        let (nu, m) = (sys.n_unknowns, keys.len() - 1);
        // v_j = Σ_{i ≤ j} Log(r_{i−1}⁻¹ r_i): the steps (in parallel), then their running sum
        let mut v = collect_halves(sys.par, keys.len(), |j| {
            if j > 0 {
                let (axis, angle) = increment_near(keys[j - 1], keys[j], Vec3::ZERO);
                axis * (2.0 * angle)
            } else {
                Vec3::ZERO
            }
        });
        for j in 1..v.len() {
            v[j] = v[j - 1] + v[j];
        }
        let wrap = v[m];
        // right-hand sides in matrix order (periodic: the controls past the seam are the first
        // ones continued by whole turns `wrap`)
        let mut rhs = collect_halves(sys.par, nu, |r| {
            let ri = self.row_order[r];
            let row = &sys.rows[ri];
            let mut b = match row.kind {
                Kind::Key(j) => v[j as usize],
                Kind::Rate(_, i) => sys.targets[i as usize] * rs,
            };
            if sys.periodic {
                for (i, w) in self.rb.weights(self.row_span[ri] as usize, row.order()).filter(|&(i, _)| i >= nu) {
                    b -= wrap * (w * (i / nu) as f64);
                }
            }
            b
        });
        self.scalar.solve(&mut rhs);
        let p = |s: usize| rhs[sys.pos(s)];
        // Each control relative to its own keyframe (c_s = r_j Exp(P_s − v_j) in the commutative
        // picture), so approximation errors stay local instead of accumulating along the curve;
        // increments on the branch the linear solve suggests, ω_s ≈ (P_s − P_{s−1})/2 (they may
        // exceed 2π). A periodic control whose row's column wrapped around the seam (s < j)
        // belongs to its keyframe one period earlier: `v_j − wrap`, and `r_j` times the wrap sign.
        let key_of = sys.key_of(m);
        let n = sys.basis.num_controls();
        // (the repeated controls of a periodic curve are set by `complete`)
        let controls = collect_halves(sys.par, n, |s| {
            if s >= nu {
                return Quat::IDENTITY;
            }
            let j = key_of[s];
            if sys.periodic && s < j {
                keys[j] * Quat::from_rotation_vector(p(s) - (v[j] - wrap)) * sys.wrap_sign
            } else {
                keys[j] * Quat::from_rotation_vector(p(s) - v[j])
            }
        });
        let (axes, angles) = (collect_halves(sys.par, n, |_| Vec3::ZERO), collect_halves(sys.par, n, |_| 0.0));
        let mut c = CumulativeCurve::solver_state(self.rb, controls, axes, angles);
        complete(sys, &mut c, |s, a, b, _| {
            increment_near(a, b, if s < nu { (p(s) - p(s - 1)) * 0.5 } else { (p(0) + wrap - p(nu - 1)) * 0.5 })
        });
        Ok(c)
    }
}

/// The least-squares start: each control the sample nearest its Greville abscissa
/// `(t_{i+1} + … + t_{i+k−1})/(k − 1)`, sign-aligned with the one before.
pub(crate) fn greville_start(basis: &crate::basis::KnotBasis, times: &[f64], ys: &[Quat]) -> Vec<Quat> {
    let (n, k) = (basis.num_controls(), basis.order());
    let kn = basis.knots();
    let mut u: Vec<Quat> = Vec::with_capacity(n);
    for i in 0..n {
        let gr = kn[i + 1..i + k].iter().sum::<f64>() / (k - 1).max(1) as f64;
        let s = times.partition_point(|&t| t < gr).min(times.len() - 1);
        let s = if s > 0 && (gr - times[s - 1]) < (times[s] - gr) { s - 1 } else { s };
        let mut q = ys[s];
        if let Some(p) = u.last() {
            if q.dot(*p) < 0.0 {
                q = -q;
            }
        }
        u.push(q);
    }
    u
}

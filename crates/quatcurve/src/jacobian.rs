//! Jacobians of any cumulative curve with respect to its control rotations.
//!
//! Perturb control `q_i ← q_i · exp(δ_i/2)` (`δ_i` a *physical* rotation vector, body side). At a
//! time `t` only the active controls `first .. first + count` matter. For each of them this
//! module returns the 3×3 blocks
//!
//! * `∂θ/∂δ_i` — the orientation change as a body rotation vector: `q(t) ← q(t) · exp(θ/2)`,
//! * `∂Ω/∂δ_i`, `∂Ω̇/∂δ_i` (and `∂Ω̈/∂δ_i` in the local frame) — physical body angular velocity,
//!   acceleration (and jerk).
//!
//! Math (local frame, physical units). With `φ_j = 2ω_j` the physical increments, `λ_j = B̃_j(t)`,
//! `A_j = Exp(λ_j φ_j)` and the running body rates `Ω_j = U_j + λ'_j φ_j`, `U_j = A_jᵀ Ω_{j−1}`,
//! `V_j = A_jᵀ Ω̇_{j−1}` (the engine's recursion), a change `dφ_j` acts on factor `j` as
//! `A_j ← A_j Exp(ρ)`, `ρ = λ_j J_r(λ_j φ_j) dφ_j`, and then
//!
//! ```text
//! dθ_j = ρ,   dΩ_j = U_j × ρ + λ'_j dφ_j,
//! dΩ̇_j = V_j × ρ + λ'_j ((U_j × ρ) × φ_j + U_j × dφ_j) + λ''_j dφ_j
//! ```
//!
//! (in factor `j`'s form). The product `Q_j = A_{j+1} ⋯ A_last` of the later factors does not
//! depend on `φ_j`, and `Ω = R(Q_j)ᵀ Ω_j + Ω_{Q_j}`; so with `G_j = R(Q_j)ᵀ` and `Δ_j = Ω_{Q_j}`
//! (the later factors' own rate) the changes at `t` are `G_j dθ_j`, `G_j dΩ_j` and
//! `G_j dΩ̇_j − Δ_j × G_j dΩ_j` (Ω̈ likewise, see `add_blocks`). Everything is done in the frame
//! at `t`: one backward pass for the `G_j`, one forward pass for the rates (sums of `λ'_j G_j φ_j`
//! terms), then `O(1)` block work per factor. The stored prefix control moves `θ` by
//! `(Π A_j)ᵀ δ`.
//! Finally `φ_j = Log(q_{j−1}⁻¹ q_j)` changes by `J_r⁻¹(φ_j) δ_j − J_l⁻¹(φ_j) δ_{j−1}`
//! (`J_l⁻¹ = J_r⁻¹ᵀ`). `J_r(x) = I − (1−cos|x|)/|x|² [x]× + (|x|−sin|x|)/|x|³ [x]×²` and
//! `J_r⁻¹(φ) = I + ½[φ]× + (1 − (|φ|/2)cot(|φ|/2)) [φ̂]×²`. The global frame follows from
//! `q = p⁻¹` (p the local curve of the inverses). Cost O(k) for `k` active factors, no allocation
//! once the output has been sized.

use crate::solve::band::{self as m3};
use crate::Mat3;
use crate::basis::{scratch_tiers, ActiveSpan, CumulativeBasis};
use crate::curve::{check_derivative_order, inverse_kinematics, rate_step, CumulativeCurve, Curve, Form, Kinematics};
use crate::error::Result;
use crate::quat::{Quat, Vec3};

/// Jacobian blocks of one evaluation (see the [module docs](self)).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Jacobian {
    /// Index of the first active control rotation.
    pub first: usize,
    /// Derivative order computed (0: orientation only, 1: + Ω, 2: + Ω̇, 3: + Ω̈).
    pub order: usize,
    /// `blocks[a][d]` for control `first + a`: `d = 0` `∂θ/∂δ` (rad/rad), `1` `∂Ω/∂δ` (1/s),
    /// `2` `∂Ω̇/∂δ` (1/s²), `3` `∂Ω̈/∂δ` (1/s³); blocks above `order` are zero.
    pub blocks: Vec<[Mat3; 4]>,
}

impl Jacobian {
    /// The active control indices `first .. first + blocks.len()`.
    pub fn indices(&self) -> core::ops::Range<usize> {
        self.first..self.first + self.blocks.len()
    }
}

/// Curves whose Jacobian blocks with respect to their control rotations are available: every
/// [`CumulativeCurve`] (object-safe, for bindings that hold curves behind `dyn`).
pub trait CurveJacobian {
    /// See [`CumulativeCurve::jacobian_into`].
    fn jacobian_into(&self, t: f64, order: usize, hint: &mut usize, out: &mut Jacobian) -> Result<()>;

    /// See [`CumulativeCurve::jacobian_width`].
    fn jacobian_width(&self) -> usize;

    /// See [`CumulativeCurve::jacobian_controls`].
    fn jacobian_controls(&self) -> usize;

    /// See [`CumulativeCurve::jacobian_for_each`].
    fn jacobian_for_each(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Jacobian)) -> Result<()>;
}

impl<B: CumulativeBasis> CurveJacobian for CumulativeCurve<B> {
    fn jacobian_into(&self, t: f64, order: usize, hint: &mut usize, out: &mut Jacobian) -> Result<()> {
        CumulativeCurve::jacobian_into(self, t, order, hint, out)
    }

    fn jacobian_width(&self) -> usize {
        CumulativeCurve::jacobian_width(self)
    }

    fn jacobian_controls(&self) -> usize {
        CumulativeCurve::jacobian_controls(self)
    }

    fn jacobian_for_each(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Jacobian)) -> Result<()> {
        CumulativeCurve::jacobian_for_each(self, ts, order, f)
    }
}

/// `(s²/h, 1 − s c/h)` with `s, c = sin h, cos h`: the `[x̂]×` and `[x̂]×²` coefficients of
/// `J_r(x)` for `|x| = 2h` (signed `h` allowed).
#[inline(always)]
fn jr_coeffs(h: f64, s: f64, c: f64) -> (f64, f64) {
    if h.abs() < 0.02 {
        let h2 = h * h;
        (h * (1.0 - h2 / 3.0 * (1.0 - 2.0 * h2 / 15.0)), h2 * (2.0 / 3.0 - h2 * (2.0 / 15.0 - h2 * 4.0 / 315.0)))
    } else {
        let r = 1.0 / h;
        (s * s * r, 1.0 - s * c * r)
    }
}

/// `I + p [a]× + q [a]×²` for a unit axis `a` (`[a]×² = a aᵀ − I`).
#[inline(always)]
fn axis_poly(ax: Vec3, p: f64, q: f64) -> Mat3 {
    let (x, y, z) = (ax.x, ax.y, ax.z);
    [
        [1.0 + q * (x * x - 1.0), q * x * y - p * z, q * x * z + p * y],
        [q * x * y + p * z, 1.0 + q * (y * y - 1.0), q * y * z - p * x],
        [q * x * z - p * y, q * y * z + p * x, 1.0 + q * (z * z - 1.0)],
    ]
}

/// `J_r⁻¹(φ)` for `φ = 2 th · ax` (`th ≥ 0` the S³ angle).
#[inline(always)]
pub(crate) fn jr_inv(ax: Vec3, th: f64) -> Mat3 {
    axis_poly(ax, th, jr_inv_coeff(th))
}

/// The `[x̂]×²` coefficient `1 − th cot th` of `J_r⁻¹(φ)` for `|φ| = 2 th` (its `[x̂]×`
/// coefficient is `th`).
#[inline(always)]
fn jr_inv_coeff(th: f64) -> f64 {
    jr_inv_coeff_sc(th, || crate::trig::sin_cos(th))
}

/// [`jr_inv_coeff`] with `(sin th, cos th)` from `sc` (called only when needed).
#[inline(always)]
fn jr_inv_coeff_sc(th: f64, sc: impl FnOnce() -> (f64, f64)) -> f64 {
    if th < 0.05 {
        let t2 = th * th;
        t2 * (1.0 / 3.0 + t2 * (1.0 / 45.0 + t2 * 2.0 / 945.0))
    } else {
        let (s, c) = sc();
        1.0 - th * c / s
    }
}

/// `(I + p₁K + q₁K²)(I + p₂K + q₂K²) = I + pK + qK²` for `K = [a]×`, `|a| = 1` (so `K³ = −K`):
/// products of matrices about one axis commute and stay in this form.
#[inline(always)]
fn axis_poly_mul(p1: f64, q1: f64, p2: f64, q2: f64) -> (f64, f64) {
    (p1 + p2 - p1 * q2 - q1 * p2, q1 + q2 + p1 * p2 - q1 * q2)
}

impl<B: CumulativeBasis> CumulativeCurve<B> {
    /// The Jacobian blocks at `t` up to `order` (0..=2 in either frame; 3 in the local frame).
    /// See [`CumulativeCurve::jacobian_into`].
    ///
    /// ```
    /// use quatcurve::{BSpline, Quat, Vec3};
    /// let q: Vec<Quat> = (0..6).map(|i| Quat::from_rotation_vector(Vec3::new(0.3 * i as f64, 0.1, 0.0))).collect();
    /// let knots = [0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0];
    /// let c = BSpline::new(4, &knots, &q, Default::default()).unwrap();
    /// let j = c.jacobian(1.5, 2).unwrap();
    /// assert_eq!(j.indices(), 1..5); // a cubic has 4 active control rotations
    /// ```
    pub fn jacobian(&self, t: f64, order: usize) -> Result<Jacobian> {
        let mut out = Jacobian::default();
        self.jacobian_into(t, order, &mut 0, &mut out)?;
        Ok(out)
    }

    /// Writes the Jacobian blocks at `t` into `out` (its buffer is reused: no allocation once it
    /// has held this many blocks). `hint` is the span-search state as in
    /// [`Curve::kinematics_in_domain`]. Outside the domain the curve's [`crate::Extrapolate`]
    /// applies: with `Clamp` the end orientation's blocks are returned and the rate blocks are
    /// zero; with `Extend` the blocks of the continued end span; with `Wrap` those at the wrapped
    /// time.
    pub fn jacobian_into(&self, t: f64, order: usize, hint: &mut usize, out: &mut Jacobian) -> Result<()> {
        self.jacobian_at(t, 0, order, hint, out)
    }

    /// The number of control rotations the Jacobian indices run over (`0 .. jacobian_controls()`;
    /// for uniform B-splines the phantom end rotations included).
    pub fn jacobian_controls(&self) -> usize {
        self.raw_parts().0.len()
    }

    /// The number of blocks [`CumulativeCurve::jacobian_for_each`] gives at every time: the most
    /// controls any time can have active (`max_active + 1`, the stored prefix control included),
    /// at most [`CumulativeCurve::jacobian_controls`].
    pub fn jacobian_width(&self) -> usize {
        (self.basis().max_active() + 1).min(self.jacobian_controls())
    }

    /// The Jacobian at every time of `ts`, handed to `f(i, jacobian)` in order, each with exactly
    /// [`CumulativeCurve::jacobian_width`] blocks: where fewer controls are active (a Bézier curve
    /// at its end, where the first factor has folded into the prefix) the index range is widened
    /// to consecutive neighbouring controls with zero blocks, which is their exact derivative.
    /// Every time is checked before `f` is called (errors name `t[i]`); the span search carries
    /// over from one time to the next, so sorted times cost amortised O(1) search each.
    pub fn jacobian_for_each(&self, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Jacobian)) -> Result<()> {
        check_derivative_order(order, 0, if self.form() == Form::Local { 3 } else { 2 })?;
        for (i, &t) in ts.iter().enumerate() {
            self.resolve_time(t, i)?;
        }
        let (width, n) = (self.jacobian_width(), self.jacobian_controls());
        let (mut out, mut hint) = (Jacobian::default(), 0);
        for (i, &t) in ts.iter().enumerate() {
            self.jacobian_at(t, i, order, &mut hint, &mut out)?;
            widen(&mut out, width, n);
            f(i, &out);
        }
        Ok(())
    }

    /// [`CumulativeCurve::jacobian_into`] with `index`, the position of `t` named in errors.
    fn jacobian_at(&self, t: f64, index: usize, order: usize, hint: &mut usize, out: &mut Jacobian) -> Result<()> {
        check_derivative_order(order, 0, if self.form() == Form::Local { 3 } else { 2 })?;
        let (t, clamped) = self.resolve_time(t, index)?;
        match order {
            0 => self.jacobian_in::<0>(t, hint, out),
            1 => self.jacobian_in::<1>(t, hint, out),
            2 => self.jacobian_in::<2>(t, hint, out),
            _ => self.jacobian_in::<3>(t, hint, out),
        };
        out.order = order;
        // blocks above the order (and all rate blocks when clamped) are zero
        let keep = if clamped { 1 } else { order + 1 };
        for b in out.blocks.iter_mut() {
            b[keep..].fill(m3::ZERO);
        }
        Ok(())
    }

    /// Jacobian at `t` inside the domain (no checks), for the crate's solvers. Only the blocks
    /// up to `ORDER` are written (those above hold whatever they held). Returns the orientation
    /// `q(t)`, which comes with it.
    pub(crate) fn jacobian_in<const ORDER: usize>(&self, t: f64, hint: &mut usize, out: &mut Jacobian) -> Quat {
        self.jacobian_kinematics_in::<ORDER>(t, hint, out).q
    }

    /// [`jacobian_in`](Self::jacobian_in) returning the curve's kinematics at `t` up to
    /// `min(ORDER, 2)` (the rates come with the blocks; `jerk` is zero), as
    /// [`Curve::kinematics_in_domain`] gives them up to round-off: the solvers that need both
    /// evaluate the curve once.
    pub(crate) fn jacobian_kinematics_in<const ORDER: usize>(&self, t: f64, hint: &mut usize, out: &mut Jacobian) -> Kinematics {
        let m = self.basis().max_active();
        if ORDER == 0 {
            // orientation only: no factor scratch
            return scratch_tiers!(m, |buf| self.jacobian_scratch::<0>(t, hint, out, &mut [], buf));
        }
        scratch_tiers!(m, Factor::default(), |buf, fs| self.jacobian_scratch::<ORDER>(t, hint, out, fs, buf))
    }

    /// [`jacobian_kinematics_in`](Self::jacobian_kinematics_in) (`ORDER ≥ 1`) from the basis rows
    /// at the time, given: `rows[j]` for control `first + j`, as [`CumulativeBasis::eval`] writes
    /// them (to `ORDER`) — for solvers that evaluate at the same times every iteration
    /// ([`crate::energy::NodeRows`]). The same arithmetic, so the same results bit for bit.
    pub(crate) fn jacobian_kinematics_rows<const ORDER: usize>(&self, first: usize, rows: &[[f64; 4]], out: &mut Jacobian) -> Kinematics {
        let m = self.basis().max_active();
        scratch_tiers!(m, Factor::default(), |_buf, fs| self.jacobian_of_rows::<ORDER>(first, rows.len(), out, fs, rows))
    }

    /// The kinematics from the local product `p` of the active factors after `first − 1` and
    /// its physical body rates `om`, `omd` (zero below the order computed).
    #[inline(always)]
    fn kinematics_of(&self, first: usize, p: Quat, om: Vec3, omd: Vec3) -> Kinematics {
        let q = self.raw_parts().0[first - 1] * p;
        let k = Kinematics { q, omega: om, alpha: omd, jerk: Vec3::ZERO };
        if self.form() == Form::Global { inverse_kinematics::<2>(&k) } else { k }
    }

    #[inline(always)]
    fn jacobian_scratch<const ORDER: usize>(
        &self,
        t: f64,
        hint: &mut usize,
        out: &mut Jacobian,
        fs: &mut [Factor],
        buf: &mut [[f64; 4]],
    ) -> Kinematics {
        let basis = self.basis();
        let span = basis.locate(t, *hint);
        *hint = span;
        let ActiveSpan { first, count } = basis.eval(span, t, ORDER, buf);
        self.jacobian_of_rows::<ORDER>(first, count, out, fs, buf)
    }

    /// The Jacobian and kinematics from the basis rows `buf[..count]` of the active controls
    /// `first ..` (the body of [`jacobian_scratch`](Self::jacobian_scratch)).
    #[inline(always)]
    fn jacobian_of_rows<const ORDER: usize>(
        &self,
        first: usize,
        count: usize,
        out: &mut Jacobian,
        fs: &mut [Factor],
        buf: &[[f64; 4]],
    ) -> Kinematics {
        let (controls, axes, angles) = self.raw_parts();
        reset_blocks::<ORDER>(out, first, count);
        // Backward pass: G_j = S_jᵀ and the axes in the frame at t. Orientation blocks need nothing
        // else, so ORDER = 0 adds them here (skipping factors with B̃ = 0: identities that move
        // nothing); the rate blocks wait for the rates.
        let mut suf = Quat::IDENTITY;
        let mut suf_is_identity = true;
        for j in (0..count).rev() {
            let b = buf[j];
            if ORDER == 0 && b[0] == 0.0 {
                continue;
            }
            let (ax, th) = (axes[first + j], angles[first + j]);
            let (s, c) = crate::trig::sin_cos(th * b[0]);
            let g = if suf_is_identity { m3::diag(1.0) } else { m3::transpose(&suf.to_rotation_matrix()) };
            // J_r⁻¹'s coefficient from the stored step c_{i−1}⁻¹ c_i = (cos th, sin th · a)
            let qi = jr_inv_coeff_sc(th, || {
                let (q0, q1) = (controls[first + j - 1], controls[first + j]);
                ((q0.conj() * q1).vec().dot(ax), q0.dot(q1))
            });
            let ax_t = if suf_is_identity { ax } else { m3::mat_vec(&g, ax) };
            let f = Factor { g, ax0: ax, ax: ax_t, th, qi, sc: (s, c), b, ..Default::default() };
            if ORDER == 0 {
                add_blocks::<0>(out, j, &f, Vec3::ZERO, Vec3::ZERO);
            } else {
                fs[j] = f;
            }
            suf = Quat::new(c, ax.x * s, ax.y * s, ax.z * s) * suf;
            suf_is_identity = false;
        }
        let p = suf; // product of the active factors
        // Prefix control: θ moves by (Π A_j)ᵀ δ; the rates do not depend on it.
        out.blocks[0][0] = m3::add(&out.blocks[0][0], &m3::transpose(&p.to_rotation_matrix()));
        if ORDER == 0 {
            self.global_fix::<0>(first, p, Vec3::ZERO, Vec3::ZERO, out);
            return self.kinematics_of(first, p, Vec3::ZERO, Vec3::ZERO);
        }
        // Forward pass: the engine's rate recursion in the frame at t (no rotation between
        // factors), S³ units; each factor keeps the physical rates before it.
        let fs = &mut fs[..count];
        let (mut om, mut omd, mut omdd) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
        for f in fs.iter_mut() {
            (f.u, f.v, f.w) = (om * 2.0, omd * 2.0, omdd * 2.0);
            (om, omd, omdd) = rate_step::<ORDER>(om, omd, omdd, f.ax * f.th, f.b);
        }
        let (om, omd) = (om * 2.0, omd * 2.0);
        // Blocks: the rates after factor j are Ω_j' = u_{j+1}; the later factors turn at
        // Δ = Ω − Ω_j' with Δ̇ = Ω̇ − Ω̇_j' + Δ × Ω_j'.
        for j in 0..count {
            let f = &fs[j];
            let (u1, v1) = match fs.get(j + 1) {
                Some(g) => (g.u, g.v),
                None => (om, omd),
            };
            let delta = om - u1;
            let delta_dot = if ORDER >= 3 { omd - v1 + delta.cross(u1) } else { Vec3::ZERO };
            add_blocks::<ORDER>(out, j, f, delta, delta_dot);
        }
        self.global_fix::<ORDER>(first, p, om, omd, out);
        self.kinematics_of(first, p, om, if ORDER >= 2 { omd } else { Vec3::ZERO })
    }

    /// The global frame from the local blocks: `q = p⁻¹`, controls stored as `c_i = q_i⁻¹`.
    #[inline(always)]
    fn global_fix<const ORDER: usize>(&self, first: usize, p: Quat, om: Vec3, omd: Vec3, out: &mut Jacobian) {
        if self.form() != Form::Global {
            return;
        }
        let (controls, _, _) = self.raw_parts();
        // q = p⁻¹, controls stored as c_i = q_i⁻¹: δ_c = −R(c_i)ᵀ δ, θ_q = −R(p) θ_p,
        // Ω_q = −R(p) Ω_p, and R(q)ᵀ in Ω_q = R(q)ᵀ Ω_w rotates with θ_q.
        let full = controls[first - 1] * p;
        let mm = full.to_rotation_matrix();
        let k = inverse_kinematics::<2>(&Kinematics { q: full, omega: om, alpha: omd, jerk: Vec3::ZERO });
        let (om_q, omd_q) = (k.omega, k.alpha);
        for (a, blk) in out.blocks.iter_mut().enumerate() {
            let ct = m3::transpose(&controls[first - 1 + a].to_rotation_matrix());
            let jt = m3::mul(&m3::mul(&mm, &blk[0]), &ct);
            if ORDER >= 1 {
                blk[1] = m3::add(&m3::mul(&m3::mul(&mm, &blk[1]), &ct), &m3::cross_m(om_q, &jt));
            }
            if ORDER >= 2 {
                blk[2] = m3::add(&m3::mul(&m3::mul(&mm, &blk[2]), &ct), &m3::cross_m(omd_q, &jt));
            }
            blk[0] = jt;
        }
    }
}

/// One active factor seen from the frame at `t`.
#[derive(Clone, Copy, Default)]
struct Factor {
    /// `G = S_jᵀ`, `S_j = A_{j+1} ⋯ A_last`: from the factor's frame to the frame at `t`.
    g: Mat3,
    /// The factor's unit axis `a_j` in its own frame and in the frame at `t` (`G a_j`).
    ax0: Vec3,
    ax: Vec3,
    /// Its S³ angle `θ_j = |φ_j|/2` and `J_r⁻¹(φ_j)`'s `[a]×²` coefficient (`jr_inv_coeff`).
    th: f64,
    qi: f64,
    /// sin, cos of `θ_j B̃_j`.
    sc: (f64, f64),
    /// `B̃_j` and its time derivatives.
    b: [f64; 4],
    /// Ω, Ω̇, Ω̈ of the product before this factor, in the frame at `t`.
    u: Vec3,
    v: Vec3,
    w: Vec3,
}

/// Adds factor `j`'s share to the blocks of controls `j` and `j + 1` (indices into `out`).
///
/// In the factor's form `dθ = ρ = R dφ` with `R = λ J_r(λφ)`, `dΩ = [U]×R dφ + λ' dφ` and
/// `dΩ̇ = ([V]×R + λ'([U]× − [φ]×[U]×R) + λ'' I) dφ` (and `dΩ̈` likewise); `G` carries them
/// to the frame at `t`, where the later factors turn at `Δ`: `dΩ ← G dΩ`,
/// `dΩ̇ ← G dΩ̇ − Δ × G dΩ`, `dΩ̈ ← G dΩ̈ − 2Δ × G dΩ̇ − Δ̇ × G dΩ + Δ × (Δ × G dΩ)`. Then
/// `dφ = J_r⁻¹ δ_{j+1} − J_r⁻¹ᵀ δ_j`; every `I + p[a]× + q[a]×²` right factor about the
/// axis `a` is `G + p X + q Y` with `X = [Ga]× G`, `Y = [Ga]× X` (since `G[a]× = [Ga]× G`).
#[inline(always)]
fn add_blocks<const ORDER: usize>(out: &mut Jacobian, j: usize, f: &Factor, delta: Vec3, delta_dot: Vec3) {
    let (b, th) = (f.b, f.th);
    let (cp, cq) = jr_coeffs(th * b[0], f.sc.0, f.sc.1);
    let qi = f.qi;
    let x = m3::cross_m(f.ax, &f.g);
    let y = {
        // [a]×² G = a (Gᵀa)ᵀ − G, and Gᵀa is the factor's own axis
        let (a, a0) = (f.ax, f.ax0);
        let mut y = m3::ZERO;
        for (r, ar) in [a.x, a.y, a.z].into_iter().enumerate() {
            y[r] = [ar * a0.x - f.g[r][0], ar * a0.y - f.g[r][1], ar * a0.z - f.g[r][2]];
        }
        y
    };
    // s (G + p X + q Y)
    let comb = |p: f64, q: f64, s: f64| -> Mat3 {
        let (p, q) = (s * p, s * q);
        let mut m = m3::ZERO;
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] = s * f.g[r][c] + p * x[r][c] + q * y[r][c];
            }
        }
        m
    };
    let phi = f.ax * (2.0 * th);
    // dΩ̇ = L_R R + L_J J with L_R = [v]× − [c]×[u]× = [v]× − u cᵀ + (c·u) I, c = λ'φ + Δ, and
    // L_J = [λ'(u − Δ)]× + λ'' I (the same for both controls)
    let (l_r, w_j) = if ORDER >= 2 {
        let (u, c) = (f.u, phi * b[1] + delta);
        let cu = c.dot(u);
        let mut l = m3::skew(f.v);
        for (r, ur) in [u.x, u.y, u.z].into_iter().enumerate() {
            l[r][0] -= ur * c.x;
            l[r][1] -= ur * c.y;
            l[r][2] -= ur * c.z;
            l[r][r] += cu;
        }
        (l, (f.u - delta) * b[1])
    } else {
        (m3::ZERO, Vec3::ZERO)
    };
    for (sign, jri_p) in [(1.0, th), (-1.0, -th)] {
        // G R J and G J with J = J_r⁻¹ (added to control j + 1) or J_r⁻¹ᵀ (subtracted from control j)
        let (pp, qp) = axis_poly_mul(-cp, cq, jri_p, qi);
        let rj = comb(pp, qp, b[0]);
        let mut e = [rj, m3::ZERO, m3::ZERO, m3::ZERO];
        if ORDER >= 1 {
            let jm = comb(jri_p, qi, 1.0);
            let ur = m3::cross_m(f.u, &rj);
            e[1] = m3::add(&ur, &m3::scale(&jm, b[1]));
            if ORDER >= 2 {
                let mut e2 = m3::mul(&l_r, &rj);
                let wj = m3::cross_m(w_j, &jm);
                for r in 0..3 {
                    for c in 0..3 {
                        e2[r][c] += wj[r][c] + b[2] * jm[r][c];
                    }
                }
                if ORDER >= 3 {
                    let de1 = m3::cross_m(delta, &e[1]);
                    let e2_frame = m3::add(&e2, &de1); // G dΩ̇ before the later factors' turn
                    let uj = m3::cross_m(f.u, &jm);
                    let pur = m3::cross_m(phi, &ur);
                    let u_term = m3::sub(&uj, &pur); // [u]×J − [φ]×[u]×R
                    let vr = m3::cross_m(f.v, &rj);
                    let v_term = m3::sub(&m3::cross_m(f.v, &jm), &m3::cross_m(phi, &vr));
                    let sq = m3::add(
                        &m3::sub(&m3::cross_m(phi, &pur), &m3::cross_m(phi, &uj)),
                        &m3::cross_m(f.u.cross(phi), &jm),
                    );
                    let e3 = m3::add(
                        &m3::add(&m3::cross_m(f.w, &rj), &m3::scale(&v_term, 2.0 * b[1])),
                        &m3::add(&m3::scale(&u_term, b[2]), &m3::add(&m3::scale(&sq, b[1] * b[1]), &m3::scale(&jm, b[3]))),
                    );
                    let corr = m3::sub(
                        &m3::add(&m3::scale(&m3::cross_m(delta, &e2_frame), 2.0), &m3::cross_m(delta_dot, &e[1])),
                        &m3::cross_m(delta, &de1),
                    );
                    e[3] = m3::sub(&e3, &corr);
                }
                e[2] = e2;
            }
        }
        let blk = &mut out.blocks[if sign > 0.0 { j + 1 } else { j }];
        for k in 0..=ORDER {
            blk[k] = if sign > 0.0 { m3::add(&blk[k], &e[k]) } else { m3::sub(&blk[k], &e[k]) };
        }
    }
}

/// Sizes `out` for the controls `first − 1 .. first + count` and zeroes their blocks up to
/// `ORDER` (the others are left as they are: cheaper for the solvers, which read only those).
#[inline(always)]
/// Widens `out` to `width` consecutive controls within `0..n` (zero blocks for the added ones),
/// keeping its own range inside.
fn widen(out: &mut Jacobian, width: usize, n: usize) {
    let have = out.blocks.len();
    if have >= width {
        return;
    }
    let first = out.first.min(n - width);
    out.blocks.resize(width, [m3::ZERO; 4]);
    out.blocks.rotate_right(out.first - first); // (the added blocks are all zero)
    out.first = first;
}

fn reset_blocks<const ORDER: usize>(out: &mut Jacobian, first: usize, count: usize) {
    out.first = first - 1;
    out.blocks.resize(count + 1, [m3::ZERO; 4]);
    for b in out.blocks.iter_mut() {
        b[..=ORDER].fill(m3::ZERO);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BSpline, Bezier, CurveOptions, Error, UniformBSpline};

    fn rots(n: usize, step: f64) -> Vec<Quat> {
        let mut q = Quat::IDENTITY;
        (0..n)
            .map(|i| {
                let f = i as f64;
                q = q * Quat::from_rotation_vector(Vec3::new((1.3 * f).sin(), (0.7 * f).cos(), 0.5) * step);
                q
            })
            .collect()
    }

    /// Finite-difference Jacobian of (θ, Ω, Ω̇, Ω̈) at t w.r.t. control a's body perturbation.
    fn fd_blocks<Bs: CumulativeBasis + Clone>(
        basis: &Bs,
        qs: &[Quat],
        opts: CurveOptions,
        t: f64,
        ctrl: usize,
        order: usize,
    ) -> [Mat3; 4] {
        let h = 1e-6;
        let mut out = [m3::ZERO; 4];
        let c0 = CumulativeCurve::from_rotations(basis.clone(), qs, opts).unwrap();
        let k0 = c0.kinematics(t, order.min(3)).unwrap();
        for col in 0..3 {
            let mut e = Vec3::ZERO;
            match col {
                0 => e.x = h,
                1 => e.y = h,
                _ => e.z = h,
            }
            let eval = |sgn: f64| -> Kinematics {
                let mut qp = qs.to_vec();
                qp[ctrl] = qp[ctrl] * Quat::from_rotation_vector(e * sgn);
                let c = CumulativeCurve::from_rotations(basis.clone(), &qp, CurveOptions { keep_signs: true, ..opts })
                    .unwrap();
                c.kinematics(t, order.min(3)).unwrap()
            };
            let (kp, km) = (eval(1.0), eval(-1.0));
            let dth = ((k0.q.conj() * kp.q).log() - (k0.q.conj() * km.q).log()) * (2.0 / (2.0 * h));
            let cols = [dth, (kp.omega - km.omega) / (2.0 * h), (kp.alpha - km.alpha) / (2.0 * h), (kp.jerk - km.jerk) / (2.0 * h)];
            for d in 0..4 {
                out[d][0][col] = cols[d].x;
                out[d][1][col] = cols[d].y;
                out[d][2][col] = cols[d].z;
            }
        }
        out
    }

    fn check<Bs: CumulativeBasis + Clone>(basis: Bs, qs: &[Quat], opts: CurveOptions, ts: &[f64], order: usize) {
        let qs = crate::curve::normalize_rotations("r", qs, false).unwrap();
        let c = CumulativeCurve::from_rotations(basis.clone(), &qs, opts).unwrap();
        let mut checked = 0;
        for &t in ts {
            let j = c.jacobian(t, order).unwrap();
            for (a, idx) in j.indices().enumerate() {
                let fd = fd_blocks(&basis, &qs, opts, t, idx, order);
                for d in 0..=order {
                    let scale = 1.0 + fd[d].iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                    for r in 0..3 {
                        for col in 0..3 {
                            let (x, y) = (j.blocks[a][d][r][col], fd[d][r][col]);
                            assert!(
                                (x - y).abs() < 2e-5 * scale,
                                "t={t} ctrl={idx} d={d} ({r},{col}): analytic {x} vs fd {y}"
                            );
                        }
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 0);
    }

    #[test]
    fn bspline_jacobians_match_finite_differences_local_and_global() {
        let qs = rots(8, 0.9);
        let knots = [0.0, 0.0, 0.0, 0.0, 0.6, 1.1, 2.0, 2.4, 3.0, 3.0, 3.0, 3.0];
        for form in [Form::Local, Form::Global] {
            let opts = CurveOptions { form, ..Default::default() };
            let basis = crate::KnotBasis::new(4, &knots, 8).unwrap();
            let order = if form == Form::Local { 3 } else { 2 };
            check(basis, &qs, opts, &[0.0, 0.3, 1.1, 1.7, 2.9, 3.0], order);
        }
        let knots5 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.8, 1.5, 2.2, 3.0, 3.0, 3.0, 3.0, 3.0];
        let basis = crate::KnotBasis::new(5, &knots5, 8).unwrap();
        check(basis, &qs, Default::default(), &[0.2, 1.0, 2.6], 3);
    }

    #[test]
    fn jacobians_outside_the_domain_under_extend_match_finite_differences() {
        // Extrapolate::Extend: the end spans' polynomials continue, and so do the blocks.
        let qs = rots(8, 0.9);
        let knots = [0.0, 0.0, 0.0, 0.0, 0.6, 1.1, 2.0, 2.4, 3.0, 3.0, 3.0, 3.0];
        for form in [Form::Local, Form::Global] {
            let opts = CurveOptions { form, extrapolate: crate::Extrapolate::Extend, ..Default::default() };
            let basis = crate::KnotBasis::new(4, &knots, 8).unwrap();
            let order = if form == Form::Local { 3 } else { 2 };
            check(basis, &qs, opts, &[-0.2, 3.3], order);
        }
    }

    #[test]
    fn orientation_only_blocks_match_finite_differences_and_the_rate_path() {
        // ORDER = 0 has its own one-pass code: check it at knots (a factor with B̃ = 0) and inside
        // spans, in both frames, against finite differences and against the θ blocks of order 2.
        let qs = rots(8, 0.9);
        let knots = [0.0, 0.0, 0.0, 0.0, 0.6, 1.1, 2.0, 2.4, 3.0, 3.0, 3.0, 3.0];
        let ts = [0.0, 0.3, 0.6, 1.1, 1.7, 2.4, 3.0];
        for form in [Form::Local, Form::Global] {
            let opts = CurveOptions { form, ..Default::default() };
            let basis = crate::KnotBasis::new(4, &knots, 8).unwrap();
            check(basis.clone(), &qs, opts, &ts, 0);
            let c = CumulativeCurve::from_rotations(basis, &qs, opts).unwrap();
            for &t in &ts {
                let (j0, j2) = (c.jacobian(t, 0).unwrap(), c.jacobian(t, 2).unwrap());
                assert_eq!(j0.indices(), j2.indices());
                for (a, b) in j0.blocks.iter().zip(&j2.blocks) {
                    for r in 0..3 {
                        for col in 0..3 {
                            assert!((a[0][r][col] - b[0][r][col]).abs() < 1e-13, "t={t}");
                        }
                    }
                    assert_eq!(a[1], m3::ZERO);
                }
                // the orientation the solvers take from the Jacobian pass is the curve's
                let q = c.eval(t).unwrap();
                let mut out = Jacobian::default();
                for qj in [c.jacobian_in::<0>(t, &mut 0, &mut out), c.jacobian_in::<2>(t, &mut 0, &mut out)] {
                    assert!((qj - q).norm() < 1e-15, "t={t} {qj:?} {q:?}");
                }
                // and so are the rates (the energy's residual pass takes them from it too)
                let k = c.kinematics(t, 2).unwrap();
                let kj = c.jacobian_kinematics_in::<2>(t, &mut 0, &mut out);
                assert!((kj.q - k.q).norm() < 1e-15, "t={t}");
                assert!((kj.omega - k.omega).norm() < 1e-13 * (1.0 + k.omega.norm()), "t={t} {:?} {:?}", kj.omega, k.omega);
                assert!((kj.alpha - k.alpha).norm() < 1e-13 * (1.0 + k.alpha.norm()), "t={t} {:?} {:?}", kj.alpha, k.alpha);
                let k1 = c.jacobian_kinematics_in::<1>(t, &mut 0, &mut out);
                assert!((k1.omega - k.omega).norm() < 1e-13 * (1.0 + k.omega.norm()) && k1.alpha == Vec3::ZERO, "t={t}");
            }
        }
    }

    #[test]
    fn bezier_and_uniform_jacobians_match_finite_differences() {
        let qs = rots(4, 1.2);
        let c = Bezier::new(&qs, (0.0, 2.0), Default::default()).unwrap();
        check(c.basis().clone(), &qs, Default::default(), &[0.0, 0.7, 1.9], 3);
        let qs = rots(7, 0.7);
        let u = UniformBSpline::new(4, &qs, Default::default()).unwrap();
        let full = u.control_rotations();
        check(u.basis().clone(), &full, Default::default(), &[0.5, 2.5, 4.1], 2);
        let _ = (BSpline::new, Bezier::hermite);
    }

    #[test]
    fn jacobian_errors_and_clamp() {
        let qs = rots(4, 0.5);
        let c = Bezier::new(&qs, (0.0, 1.0), Default::default()).unwrap();
        assert!(matches!(c.jacobian(2.0, 1), Err(Error::OutOfDomain { .. })));
        assert!(matches!(c.jacobian(0.5, 4), Err(Error::OrderOutOfRange { .. })));
        assert!(matches!(c.jacobian(f64::NAN, 1), Err(Error::NonFinite { .. })));
        let g = Bezier::new(&qs, (0.0, 1.0), CurveOptions { form: Form::Global, ..Default::default() }).unwrap();
        assert!(matches!(g.jacobian(0.5, 3), Err(Error::OrderOutOfRange { .. })));
        let cl = c.clone().with_extrapolate(crate::Extrapolate::Clamp);
        let j = cl.jacobian(5.0, 2).unwrap();
        let j1 = c.jacobian(1.0, 2).unwrap();
        assert_eq!(j.blocks.len(), j1.blocks.len());
        for (a, b) in j.blocks.iter().zip(&j1.blocks) {
            assert_eq!(a[0], b[0]);
            assert_eq!(a[1], m3::ZERO);
        }
    }

    #[test]
    fn batch_jacobians_are_the_single_ones_widened_to_one_width() {
        // A Bézier curve of degree ≥ 5 keeps only a window of factors at its ends (their basis
        // functions are 0 or 1 there to rounding): the batch widens it with zero blocks for the
        // others; elsewhere it equals the single-time Jacobian.
        let qs = rots(7, 0.6);
        let c = Bezier::new(&qs, (0.0, 1.0), Default::default()).unwrap();
        let ts = [1.0, 0.0, 0.4, 1.0, 0.9];
        let (w, n) = (c.jacobian_width(), c.jacobian_controls());
        assert_eq!((w, n), (7, 7));
        assert_eq!(c.jacobian(1.0, 2).unwrap().blocks.len(), 5, "the case the widening is for");
        assert_eq!(c.jacobian(0.0, 2).unwrap().blocks.len(), 5);
        let mut seen = 0;
        c.jacobian_for_each(&ts, 2, &mut |i, j| {
            seen += 1;
            assert_eq!(j.blocks.len(), w);
            let single = c.jacobian(ts[i], 2).unwrap();
            for (a, idx) in j.indices().enumerate() {
                match single.indices().position(|k| k == idx) {
                    Some(b) => assert_eq!(j.blocks[a], single.blocks[b], "t={}", ts[i]),
                    None => assert_eq!(j.blocks[a], [m3::ZERO; 4], "t={}", ts[i]),
                }
            }
        })
        .unwrap();
        assert_eq!(seen, ts.len());
        // every time is checked before any is handed out, and errors name t[i]
        let mut calls = 0;
        let e = c.jacobian_for_each(&[0.5, f64::NAN, 3.0], 1, &mut |_, _| calls += 1).unwrap_err();
        assert_eq!((e, calls), (Error::NonFinite { arg: "t", index: 1 }, 0));
        let e = c.jacobian_for_each(&[0.5, 0.2, 3.0], 1, &mut |_, _| calls += 1).unwrap_err();
        assert!(matches!(e, Error::OutOfDomain { arg: "t", index: 2, .. }), "{e:?}");
    }
}

//! Animation clips as glTF 2.0 evaluates them: keyframe channels (`STEP`, `LINEAR`,
//! `CUBICSPLINE`) of node translation, rotation and scale, the node hierarchy, and the local and
//! world poses of every node at many times.
//!
//! # The sampler formulas (glTF 2.0, Appendix C)
//! Keys `t_1 < … < t_n` with values `v_k`; on the segment `t_k ≤ t < t_{k+1}` let
//! `t_d = t_{k+1} − t_k` and `u = (t − t_k)/t_d`:
//! - `STEP`: `v = v_k`.
//! - `LINEAR`: `v = (1 − u) v_k + u v_{k+1}`; for rotations the spec's slerp with
//!   `a = arccos|v_k·v_{k+1}|`, `s = sign(v_k·v_{k+1})`:
//!   `q = sin(a(1 − u))/sin a · v_k + s · sin(a u)/sin a · v_{k+1}` — the short way: a negative
//!   dot product turns towards `−v_{k+1}` (the same rotation), so a `q`/`−q` pair holds still and
//!   a key pair more than 180° apart turns the other way round. Near `a = 0` the weights become
//!   `(1 − u, u)`, as the spec notes. Rotation keys are normalised once, at construction.
//! - `CUBICSPLINE` (per key: in-tangent `a_k`, value `v_k`, out-tangent `b_k`):
//!   `v = (2u³ − 3u² + 1) v_k + t_d(u³ − 2u² + u) b_k + (−2u³ + 3u²) v_{k+1} + t_d(u³ − u²) a_{k+1}`,
//!   tangents in value units per second; rotations are this 4-vector `p` normalised, `q = p/|p|`.
//!
//! At a key time the key's value is used as stored (the spec's rule; for rotations normalised),
//! before `t_1` the value is `v_1` and after `t_n` it is `v_n` (the spec's clamping).
//!
//! # Rates (time derivatives in the file's units, seconds)
//! Translation and scale: `v'`, `v''` of the formulas above. Rotation: the physical body angular
//! velocity `Ω = 2 q⁻¹ q'` (rad/s) and its derivative `Ω̇` (rad/s²): for `LINEAR`,
//! `Ω = 2 log(v_k⁻¹ · s v_{k+1}) / t_d`, `Ω̇ = 0`; for `CUBICSPLINE` with `q = p/|p|`,
//! `Ω = 2 vec(p̄ p′)/|p|²` and `Ω̇ = 2 vec(p̄ p″)/|p|² − 4 (p·p′) vec(p̄ p′)/|p|⁴`.
//! On a key the rates are those of the segment that starts there, at the last key those of the
//! last segment; `STEP` channels and the clamped ends have zero rates (the jumps of `STEP` are
//! not represented).
//!
//! # Poses
//! A node's local transform is `M = T·R·S` (translation, rotation, scale; channels that are absent
//! hold the node's rest value) and its world transform `W = W_parent · M`. With the world linear
//! part `A` (3×3), world position `p` and the product of rotations `q`:
//! `A = A_parent R(q_local) diag(s_local)`, `p = p_parent + A_parent t_local`, `q = q_parent q_local`.
//! `A` and `p` are exact for any scales; `q` is the world rotation when the ancestors' scales are
//! uniform (with a non-uniform ancestor scale `A` has shear and `q` is the product of the local
//! rotations, not a factor of `A`).
//!
//! ```
//! use quatcurve::clip::{Channel, Clip, Interpolation, Property, Transform};
//! use quatcurve::{Quat, Vec3};
//! // one node turning 90° about z in one second, LINEAR (slerp)
//! let s = std::f64::consts::FRAC_1_SQRT_2;
//! let turn = Channel::new(0, Property::Rotation, Interpolation::Linear, &[0.0, 1.0],
//!                         &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, s, s]).unwrap();
//! let clip = Clip::new(&[-1], &[Transform::IDENTITY], vec![turn]).unwrap();
//! let mut omega = Vec3::ZERO;
//! clip.for_each_sample(0, Property::Rotation, &[0.5], 1, &mut |_, k| omega = k.d1).unwrap();
//! assert!((omega.z - std::f64::consts::FRAC_PI_2).abs() < 1e-14); // rad/s
//! ```

use crate::error::{Error, Result};
use crate::quat::{Quat, Vec3};
use crate::solve::band::{mat_vec, mul};
use crate::Mat3;

/// How a channel interpolates between keys (the glTF sampler's `interpolation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Hold the value of the previous key.
    Step,
    /// Linear interpolation; the spec's slerp for rotations.
    Linear,
    /// The spec's cubic Hermite with stored in/out tangents.
    CubicSpline,
}

/// The node property a channel animates (the glTF channel's `target.path`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Property {
    /// Translation (3 components).
    Translation,
    /// Rotation, a quaternion stored `x, y, z, w` (4 components).
    Rotation,
    /// Scale (3 components).
    Scale,
}

impl Property {
    /// Components per value: 4 for rotations, 3 otherwise.
    pub const fn width(self) -> usize {
        match self {
            Property::Rotation => 4,
            _ => 3,
        }
    }

    const fn slot(self) -> usize {
        match self {
            Property::Translation => 0,
            Property::Rotation => 1,
            Property::Scale => 2,
        }
    }
}

/// A node's local transform `T·R·S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Translation.
    pub translation: Vec3,
    /// Rotation (unit quaternion).
    pub rotation: Quat,
    /// Scale per axis.
    pub scale: Vec3,
}

impl Transform {
    /// No translation, no rotation, unit scale.
    pub const IDENTITY: Transform =
        Transform { translation: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3 { x: 1.0, y: 1.0, z: 1.0 } };
}

/// A node's pose in the world (the root's frame): see the module doc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldPose {
    /// World position of the node's origin.
    pub position: Vec3,
    /// Product of the rotations from the root down to the node.
    pub rotation: Quat,
    /// World linear part `A` (row-major): rotations and scales of the node and its ancestors.
    pub linear: Mat3,
}

/// A channel's value and its first two time derivatives at one time. Rotations: `value` is the
/// unit quaternion `[x, y, z, w]`, `d1` the body angular velocity (rad/s), `d2` the body angular
/// acceleration (rad/s²). Translation and scale: `value[..3]`, its velocity and acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The value (`value[3] = 0` for 3-vectors).
    pub value: [f64; 4],
    /// First derivative (rotations: Ω, body frame).
    pub d1: Vec3,
    /// Second derivative (rotations: Ω̇, body frame).
    pub d2: Vec3,
}

/// One animated property of one node: keyframe times and values with their interpolation.
#[derive(Clone, Debug)]
pub struct Channel {
    node: usize,
    property: Property,
    interpolation: Interpolation,
    times: Vec<f64>,
    /// One entry per key, or three (`a_k, v_k, b_k`) for `CUBICSPLINE`; 3-vectors padded with 0.
    /// `STEP`/`LINEAR` rotation keys are normalised.
    values: Vec<[f64; 4]>,
    /// `LINEAR` rotations, per segment: `[a, s, cos a / sin a, 1 / sin a]` (`[a, s, 0, 0]` below
    /// `a = 1e-9`, where the weights are `1 − u, u`), so a sample costs one `sin_cos`.
    slerp: Vec<[f64; 4]>,
}

/// Where a time falls among a channel's keys.
#[derive(Clone, Copy)]
struct Place {
    /// Segment `k` (keys `k`, `k + 1`); 0 for a single key.
    k: usize,
    /// `(t − t_k)/t_d` in `[0, 1]`.
    u: f64,
    /// Outside `[t_1, t_n]` (or a single key): the end value, zero rates.
    held: bool,
}

impl Channel {
    /// A channel of `node` animating `property`. `values` is flat, as glTF stores it: `k · w`
    /// numbers for `STEP`/`LINEAR`, `3 · k · w` for `CUBICSPLINE` (per key: in-tangent, value,
    /// out-tangent), `w` = [`Property::width`], rotations `x, y, z, w`.
    ///
    /// # Errors
    /// `times` empty (fewer than 2 for `CUBICSPLINE`), not finite or not strictly increasing;
    /// `values` of the wrong length or not finite; a zero rotation key (`values` index: the row).
    pub fn new(node: usize, property: Property, interpolation: Interpolation, times: &[f64], values: &[f64]) -> Result<Channel> {
        let need = if interpolation == Interpolation::CubicSpline { 2 } else { 1 };
        if times.len() < need {
            return Err(Error::TooFew { arg: "times", got: times.len(), need });
        }
        crate::error::check_times("times", times, true)?;
        crate::error::check_time_spans("times", times, 3.0)?;
        let w = property.width();
        let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
        let expected = times.len() * per_key * w;
        if values.len() != expected {
            return Err(Error::WrongCount { arg: "values", got: values.len(), expected });
        }
        let mut rows = crate::error::try_vec("values", times.len() * per_key, [0.0; 4])?;
        for (i, (row, v)) in rows.iter_mut().zip(values.chunks_exact(w)).enumerate() {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(Error::NonFinite { arg: "values", index: i });
            }
            row[..w].copy_from_slice(v);
            if property == Property::Rotation && i % per_key == per_key / 2 {
                let q = Quat::from_xyzw(*row);
                let Some(n) = q.try_normalize() else { return Err(Error::ZeroQuaternion { arg: "values", index: i }) };
                if per_key == 1 {
                    *row = n.to_xyzw();
                }
            }
        }
        let slerp = if property == Property::Rotation && interpolation == Interpolation::Linear {
            rows.windows(2).map(|w| slerp_segment(w[0], w[1])).collect()
        } else {
            Vec::new()
        };
        Ok(Channel { node, property, interpolation, times: times.to_vec(), values: rows, slerp })
    }

    /// The animated node.
    pub fn node(&self) -> usize {
        self.node
    }

    /// The animated property.
    pub fn property(&self) -> Property {
        self.property
    }

    /// The interpolation.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Finds the segment of `t` (finite), starting the search at `hint` (updated).
    fn place(&self, t: f64, hint: &mut usize) -> Place {
        let ts = &self.times;
        let n = ts.len();
        if n == 1 || t < ts[0] {
            return Place { k: 0, u: 0.0, held: true };
        }
        if t >= ts[n - 1] {
            return Place { k: n - 2, u: 1.0, held: t > ts[n - 1] };
        }
        let mut k = (*hint).min(n - 2);
        if !(ts[k] <= t && t < ts[k + 1]) {
            k = if k + 2 < n && ts[k + 1] <= t && t < ts[k + 2] { k + 1 } else { ts.partition_point(|&x| x <= t) - 1 };
        }
        *hint = k;
        Place { k, u: (t - ts[k]) / (ts[k + 1] - ts[k]), held: false }
    }

    /// Value of key `k` (for `CUBICSPLINE` the middle entry).
    fn key(&self, k: usize) -> [f64; 4] {
        match self.interpolation {
            Interpolation::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        }
    }

    /// Value and derivatives up to `order` (≤ 2) at the finite time `t`; `None` when a
    /// `CUBICSPLINE` rotation interpolates to a zero quaternion.
    fn sample(&self, t: f64, order: usize, hint: &mut usize) -> Option<Sample> {
        let Place { k, u, held } = self.place(t, hint);
        let zero = Vec3::ZERO;
        let rot = self.property == Property::Rotation;
        let at_key = |k: usize| {
            let mut v = self.key(k);
            if rot && self.interpolation == Interpolation::CubicSpline {
                v = Quat::from_xyzw(v).try_normalize().unwrap_or(Quat::IDENTITY).to_xyzw();
            }
            v
        };
        let still = |value| Some(Sample { value, d1: zero, d2: zero });
        if held || self.interpolation == Interpolation::Step {
            let j = if u == 1.0 { k + 1 } else { k };
            return still(at_key(j));
        }
        // Inside [t_1, t_n]: a key's own value where the time is a key (u = 0: segment k starts
        // there; u = 1: the last key), the rates of segment k.
        let exact = if u == 0.0 { Some(at_key(k)) } else if u == 1.0 { Some(at_key(k + 1)) } else { None };
        if order == 0 {
            if let Some(v) = exact {
                return still(v);
            }
        }
        let td = self.times[k + 1] - self.times[k];
        let mut s = match (self.interpolation, rot) {
            (Interpolation::Linear, false) => linear_vec(self.values[k], self.values[k + 1], u, td),
            (Interpolation::Linear, true) => slerp_spec(self.values[k], self.values[k + 1], self.slerp[k], u, td, order),
            (_, false) => {
                let [p, d1, d2] = hermite(&self.values[3 * k..3 * k + 6], u, td);
                Sample { value: p, d1: head(d1), d2: head(d2) }
            }
            (_, true) => cubic_rotation(hermite(&self.values[3 * k..3 * k + 6], u, td))?,
        };
        if let Some(v) = exact {
            s.value = v;
        }
        Some(s)
    }
}

fn head(a: [f64; 4]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// `LINEAR` for 3-vectors: `(1 − u) v_k + u v_{k+1}`, velocity `(v_{k+1} − v_k)/t_d`.
fn linear_vec(a: [f64; 4], b: [f64; 4], u: f64, td: f64) -> Sample {
    let mut value = [0.0; 4];
    for i in 0..3 {
        value[i] = (1.0 - u) * a[i] + u * b[i];
    }
    let d = Vec3::new(b[0] - a[0], b[1] - a[1], b[2] - a[2]) / td;
    Sample { value, d1: d, d2: Vec3::ZERO }
}

/// The constants of the spec's slerp between unit keys `a`, `b`: `[a, s, cot a, 1/sin a]`, with
/// the angle `a = arccos|a·b|` taken as `atan2(|vec r|, r_w)` of `r = a⁻¹ · s b` (accurate at
/// every angle) and `s` the sign of `a·b` (`+1` for 0).
fn slerp_segment(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let (qa, qb) = (Quat::from_xyzw(a), Quat::from_xyzw(b));
    let s = if qa.dot(qb) < 0.0 { -1.0 } else { 1.0 };
    let r = qa.conj() * (qb * s);
    let sin_a = r.vec().norm();
    let ang = sin_a.atan2(r.w);
    if ang < 1e-9 {
        [ang, s, 0.0, 0.0]
    } else {
        [ang, s, r.w / sin_a, 1.0 / sin_a]
    }
}

/// The spec's slerp (module doc) with the segment constants `seg` of [`slerp_segment`]:
/// `sin(a(1 − u))/sin a = cos(au) − cot a · sin(au)`; the body rate `2 log(a⁻¹ s b)/t_d` when
/// `order > 0`.
fn slerp_spec(a: [f64; 4], b: [f64; 4], seg: [f64; 4], u: f64, td: f64, order: usize) -> Sample {
    let (qa, qb) = (Quat::from_xyzw(a), Quat::from_xyzw(b));
    let [ang, s, cot, inv_sin] = seg;
    let (wa, wb) = if inv_sin == 0.0 {
        (1.0 - u, u)
    } else {
        let (sn, cs) = crate::trig::sin_cos(ang * u);
        (cs - cot * sn, sn * inv_sin)
    };
    let q = qa * wa + qb * (s * wb);
    let mut omega = Vec3::ZERO;
    if order > 0 {
        let r = qa.conj() * (qb * s);
        let sin_a = r.vec().norm();
        if sin_a > 0.0 {
            omega = r.vec() * (2.0 * ang / (sin_a * td));
        }
    }
    Sample { value: q.to_xyzw(), d1: omega, d2: Vec3::ZERO }
}

/// The spec's cubic Hermite on one segment: `seg = [a_k, v_k, b_k, a_{k+1}, v_{k+1}, b_{k+1}]`;
/// returns the value and its first two time derivatives (per second).
fn hermite(seg: &[[f64; 4]], u: f64, td: f64) -> [[f64; 4]; 3] {
    let (u2, u3) = (u * u, u * u * u);
    let h = [2.0 * u3 - 3.0 * u2 + 1.0, td * (u3 - 2.0 * u2 + u), -2.0 * u3 + 3.0 * u2, td * (u3 - u2)];
    let h1 = [(6.0 * u2 - 6.0 * u) / td, 3.0 * u2 - 4.0 * u + 1.0, (-6.0 * u2 + 6.0 * u) / td, 3.0 * u2 - 2.0 * u];
    let h2 = [(12.0 * u - 6.0) / (td * td), (6.0 * u - 4.0) / td, (-12.0 * u + 6.0) / (td * td), (6.0 * u - 2.0) / td];
    let (v0, b0, v1, a1) = (seg[1], seg[2], seg[4], seg[3]);
    let mut out = [[0.0; 4]; 3];
    for (o, w) in out.iter_mut().zip([h, h1, h2]) {
        for i in 0..4 {
            o[i] = w[0] * v0[i] + w[1] * b0[i] + w[2] * v1[i] + w[3] * a1[i];
        }
    }
    out
}

/// `q = p/|p|` and the body rates of a `CUBICSPLINE` rotation (module doc); `None` when `|p| = 0`.
fn cubic_rotation([p, dp, ddp]: [[f64; 4]; 3]) -> Option<Sample> {
    let (p, dp, ddp) = (Quat::from_xyzw(p), Quat::from_xyzw(dp), Quat::from_xyzw(ddp));
    let n2 = p.dot(p);
    if !(n2 >= f64::MIN_POSITIVE) || !n2.is_finite() {
        return None;
    }
    let w1 = (p.conj() * dp).vec();
    let d1 = w1 * (2.0 / n2);
    let d2 = (p.conj() * ddp).vec() * (2.0 / n2) - w1 * (4.0 * p.dot(dp) / (n2 * n2));
    Some(Sample { value: (p * (1.0 / n2.sqrt())).to_xyzw(), d1, d2 })
}

/// A set of channels on a node hierarchy: see the module doc.
#[derive(Clone, Debug)]
pub struct Clip {
    parents: Vec<Option<usize>>,
    /// Nodes, parents before children.
    order: Vec<usize>,
    rest: Vec<Transform>,
    channels: Vec<Channel>,
    /// Per node, the channel of each property (translation, rotation, scale).
    by_node: Vec<[Option<usize>; 3]>,
    domain: (f64, f64),
}

impl Clip {
    /// A clip of `parents.len()` nodes: `parents[i]` is the parent of node `i` (−1 for a root,
    /// as glTF and the Python API spell it), `rest[i]` its transform where a property has no
    /// channel (rotations are normalised), `channels` the animated properties (at most one per
    /// node and property).
    ///
    /// # Errors
    /// `rest` of another length than `parents`, a parent that is not a node or a cycle of parents
    /// (`parents[i]`), a rest value that is not finite or a zero rotation (`rest[i]`), no channel,
    /// a channel on a node that is not in the clip or a second channel for the same node and
    /// property (`channels[c]`).
    pub fn new(parents: &[i64], rest: &[Transform], channels: Vec<Channel>) -> Result<Clip> {
        let n = parents.len();
        if rest.len() != n {
            return Err(Error::WrongCount { arg: "rest", got: rest.len(), expected: n });
        }
        if channels.is_empty() {
            return Err(Error::TooFew { arg: "channels", got: 0, need: 1 });
        }
        let mut par = Vec::with_capacity(n);
        for (i, &p) in parents.iter().enumerate() {
            par.push(match p {
                -1 => None,
                p if p >= 0 && (p as u64) < n as u64 => Some(p as usize),
                _ => return Err(Error::InvalidValue { arg: "parents", index: Some(i), reason: "is not a node index (or -1 for a root)" }),
            });
        }
        let order = topological(&par)?;
        let mut rest = rest.to_vec();
        for (i, r) in rest.iter_mut().enumerate() {
            if !(r.translation.is_finite() && r.rotation.is_finite() && r.scale.is_finite()) {
                return Err(Error::NonFinite { arg: "rest", index: i });
            }
            r.rotation = r.rotation.try_normalize().ok_or(Error::ZeroQuaternion { arg: "rest", index: i })?;
        }
        let mut by_node = vec![[None; 3]; n];
        let mut domain = (f64::INFINITY, f64::NEG_INFINITY);
        for (c, ch) in channels.iter().enumerate() {
            let Some(slots) = by_node.get_mut(ch.node) else {
                return Err(Error::InvalidValue { arg: "channels", index: Some(c), reason: "targets a node that is not in the clip" });
            };
            let slot = &mut slots[ch.property.slot()];
            if slot.is_some() {
                return Err(Error::InvalidValue { arg: "channels", index: Some(c), reason: "targets the same node and property as an earlier channel" });
            }
            *slot = Some(c);
            domain = (domain.0.min(ch.times[0]), domain.1.max(ch.times[ch.times.len() - 1]));
        }
        Ok(Clip { parents: par, order, rest, channels, by_node, domain })
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.parents.len()
    }

    /// The parent of each node (`None` for a root).
    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// The rest transforms (rotations normalised).
    pub fn rest(&self) -> &[Transform] {
        &self.rest
    }

    /// The channels, in the order given.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// `(earliest first key, latest last key)` over the channels. The clip is defined at every
    /// time (clamped outside each channel's keys); glTF plays an animation from `t = 0`.
    pub fn domain(&self) -> (f64, f64) {
        self.domain
    }

    /// Value and rates up to `order` (0..=2) of `property` of `node` at every time of `ts`
    /// (any order), handed to `f(i, sample)`; a property without a channel is the node's rest
    /// value with zero rates.
    ///
    /// # Errors
    /// `node` not in the clip, `order > 2`, a time that is not finite (`t[i]`), or a
    /// `CUBICSPLINE` rotation that interpolates to a zero quaternion at `t[i]`.
    pub fn for_each_sample(&self, node: usize, property: Property, ts: &[f64], order: usize, f: &mut dyn FnMut(usize, &Sample)) -> Result<()> {
        if node >= self.node_count() {
            return Err(Error::InvalidValue { arg: "node", index: Some(node), reason: "is not a node of the clip" });
        }
        if order > 2 {
            return Err(Error::OrderOutOfRange { arg: "order", got: order, min: 0, max: 2 });
        }
        check_finite(ts)?;
        match self.by_node[node][property.slot()] {
            Some(c) => {
                let ch = &self.channels[c];
                let mut hint = 0;
                for (i, &t) in ts.iter().enumerate() {
                    f(i, &ch.sample(t, order, &mut hint).ok_or_else(|| zero_rotation(i))?);
                }
            }
            None => {
                let r = &self.rest[node];
                let value = match property {
                    Property::Translation => pad(r.translation),
                    Property::Rotation => r.rotation.to_xyzw(),
                    Property::Scale => pad(r.scale),
                };
                let s = Sample { value, d1: Vec3::ZERO, d2: Vec3::ZERO };
                for i in 0..ts.len() {
                    f(i, &s);
                }
            }
        }
        Ok(())
    }

    /// The local transforms of all nodes (in node order) at every time of `ts`, handed to
    /// `f(i, transforms)`.
    ///
    /// # Errors
    /// A time that is not finite, or a `CUBICSPLINE` rotation that interpolates to a zero
    /// quaternion (`t[i]`).
    pub fn for_each_local(&self, ts: &[f64], f: &mut dyn FnMut(usize, &[Transform])) -> Result<()> {
        self.for_each_block(ts, &mut |start, rows| {
            for (r, local) in rows.chunks_exact(self.node_count().max(1)).enumerate() {
                f(start + r, local);
            }
        })
    }

    /// The world poses of all nodes (in node order) at every time of `ts`, handed to
    /// `f(i, poses)`: `W = W_parent · T·R·S` (module doc).
    ///
    /// # Errors
    /// As [`Clip::for_each_local`].
    pub fn for_each_world(&self, ts: &[f64], f: &mut dyn FnMut(usize, &[WorldPose])) -> Result<()> {
        let mut world = vec![WorldPose { position: Vec3::ZERO, rotation: Quat::IDENTITY, linear: [[0.0; 3]; 3] }; self.node_count()];
        self.for_each_block(ts, &mut |start, rows| {
            for (r, local) in rows.chunks_exact(self.node_count().max(1)).enumerate() {
                self.compose(local, &mut world);
                f(start + r, &world);
            }
        })
    }

    /// World poses from local transforms, parents first.
    fn compose(&self, local: &[Transform], world: &mut [WorldPose]) {
        for &j in &self.order {
            let l = &local[j];
            let m = l.rotation.to_rotation_matrix();
            let s = l.scale.to_array();
            let lin: Mat3 = core::array::from_fn(|r| core::array::from_fn(|c| m[r][c] * s[c]));
            world[j] = match self.parents[j] {
                None => WorldPose { position: l.translation, rotation: l.rotation, linear: lin },
                Some(p) => {
                    let wp = world[p];
                    WorldPose {
                        position: wp.position + mat_vec(&wp.linear, l.translation),
                        rotation: wp.rotation * l.rotation,
                        linear: mul(&wp.linear, &lin),
                    }
                }
            };
        }
    }

    /// The local transforms at blocks of [`BLOCK`] times, channel by channel within a block (each
    /// channel's keys stay in cache), handed to `f(first index, rows)` with `rows` the block's
    /// transforms, `node_count` per time. Properties without a channel keep their rest values.
    fn for_each_block(&self, ts: &[f64], f: &mut dyn FnMut(usize, &[Transform])) -> Result<()> {
        check_finite(ts)?;
        let n = self.node_count();
        let mut rows = Vec::with_capacity(BLOCK.min(ts.len()) * n);
        for _ in 0..BLOCK.min(ts.len()) {
            rows.extend_from_slice(&self.rest);
        }
        let mut hints = vec![0usize; self.channels.len()];
        for (b, block) in ts.chunks(BLOCK).enumerate() {
            let mut bad = usize::MAX; // first time of the block with a zero CUBICSPLINE rotation
            for (ch, hint) in self.channels.iter().zip(hints.iter_mut()) {
                for (r, &t) in block.iter().enumerate() {
                    let Some(v) = ch.sample(t, 0, hint) else {
                        bad = bad.min(r);
                        break;
                    };
                    let l = &mut rows[r * n + ch.node];
                    let v = v.value;
                    match ch.property {
                        Property::Translation => l.translation = Vec3::new(v[0], v[1], v[2]),
                        Property::Rotation => l.rotation = Quat::from_xyzw(v),
                        Property::Scale => l.scale = Vec3::new(v[0], v[1], v[2]),
                    }
                }
            }
            if bad != usize::MAX {
                return Err(zero_rotation(b * BLOCK + bad));
            }
            f(b * BLOCK, &rows[..block.len() * n]);
        }
        Ok(())
    }
}

/// Times per block of [`Clip::for_each_block`].
const BLOCK: usize = 64;

fn pad(v: Vec3) -> [f64; 4] {
    [v.x, v.y, v.z, 0.0]
}

fn check_finite(ts: &[f64]) -> Result<()> {
    match ts.iter().position(|t| !t.is_finite()) {
        Some(i) => Err(Error::NonFinite { arg: "t", index: i }),
        None => Ok(()),
    }
}

fn zero_rotation(i: usize) -> Error {
    Error::InvalidValue {
        arg: "t",
        index: Some(i),
        reason: "a CUBICSPLINE rotation channel interpolates to a zero quaternion at this time (its keys and tangents cancel)",
    }
}

/// The nodes ordered parents first; `Err` naming a node on a cycle of parents.
fn topological(parents: &[Option<usize>]) -> Result<Vec<usize>> {
    // depth[i]: 0 unknown, usize::MAX on the current path, else 1 + depth of the parent
    let n = parents.len();
    let mut depth = vec![0usize; n];
    let mut path = Vec::new();
    for start in 0..n {
        let mut j = start;
        while depth[j] == 0 {
            depth[j] = usize::MAX;
            path.push(j);
            match parents[j] {
                Some(p) => j = p,
                None => break,
            }
        }
        if depth[j] == usize::MAX && parents[j].is_some() {
            return Err(Error::InvalidValue { arg: "parents", index: Some(j), reason: "the parents form a cycle through this node" });
        }
        // unwind: each node on the path is one deeper than its parent
        while let Some(k) = path.pop() {
            depth[k] = match parents[k] {
                None => 1,
                Some(p) => depth[p] + 1,
            };
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| depth[i]);
    Ok(order)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chan(p: Property, i: Interpolation, t: &[f64], v: &[f64]) -> Channel {
        Channel::new(0, p, i, t, v).unwrap()
    }

    fn sample(c: &Channel, t: f64, order: usize) -> Sample {
        c.sample(t, order, &mut 0).unwrap()
    }

    #[test]
    fn cubic_vector_rates_match_finite_differences() {
        let v = [0.1, 0.2, 0.3, 1.0, -1.0, 0.5, 0.4, 0.0, 2.0, -0.3, 0.7, 0.2, 2.0, 1.0, 0.0, 0.5, 0.5, 0.5];
        let c = chan(Property::Translation, Interpolation::CubicSpline, &[0.5, 1.7], &v);
        let h = 1e-6;
        for &t in &[0.6, 1.0, 1.5] {
            let (a, b, s) = (sample(&c, t - h, 2), sample(&c, t + h, 2), sample(&c, t, 2));
            let fd = head([0, 1, 2, 3].map(|i| (b.value[i] - a.value[i]) / (2.0 * h)));
            assert!((fd - s.d1).norm() < 1e-7, "{t}: {fd:?} vs {:?}", s.d1);
            assert!(((b.d1 - a.d1) / (2.0 * h) - s.d2).norm() < 1e-6);
        }
        // the keys' values at the keys, and the ends held
        assert_eq!(sample(&c, 0.5, 0).value[..3], [1.0, -1.0, 0.5]);
        assert_eq!(sample(&c, 1.7, 0).value[..3], [2.0, 1.0, 0.0]);
        assert_eq!(sample(&c, -3.0, 1).d1, Vec3::ZERO);
        assert_eq!(sample(&c, 9.0, 0).value[..3], [2.0, 1.0, 0.0]);
    }

    #[test]
    fn cubic_rotation_rates_match_finite_differences() {
        let v = [0.0, 0.3, 0.0, 0.1, 0.0, 0.0, 0.0, 1.0, 0.4, 0.0, 0.2, 0.0, 0.0, 0.0, -0.5, 0.3, 0.0, 0.6, 0.0, 0.8, 0.1, 0.1, 0.0, 0.0];
        let c = chan(Property::Rotation, Interpolation::CubicSpline, &[0.0, 2.0], &v);
        let h = 1e-6;
        for &t in &[0.3, 1.1, 1.9] {
            let (a, b, s) = (sample(&c, t - h, 2), sample(&c, t + h, 2), sample(&c, t, 2));
            let (qa, qb, q) = (Quat::from_xyzw(a.value), Quat::from_xyzw(b.value), Quat::from_xyzw(s.value));
            let fd = (q.conj() * (qb - qa)).vec() * (2.0 / (2.0 * h));
            assert!((fd - s.d1).norm() < 1e-7, "{t}: {fd:?} vs {:?}", s.d1);
            assert!(((b.d1 - a.d1) / (2.0 * h) - s.d2).norm() < 1e-6);
            assert!((q.norm() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn slerp_takes_the_short_way_and_holds_a_sign_flip() {
        // identity → 190° about z: the short way is −170°
        let h = (95.0f64).to_radians();
        let c = chan(Property::Rotation, Interpolation::Linear, &[0.0, 1.0], &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, h.sin(), h.cos()]);
        let s = sample(&c, 0.5, 1);
        let rv = Quat::from_xyzw(s.value).to_rotation_vector();
        assert!((rv.z + 85f64.to_radians()).abs() < 1e-13, "{rv:?}");
        assert!((s.d1.z + 170f64.to_radians()).abs() < 1e-13);
        // q then −q: no motion
        let q = [0.1, 0.2, 0.3, 0.9];
        let mq = q.map(|x| -x);
        let c = chan(Property::Rotation, Interpolation::Linear, &[0.0, 1.0], &[q, mq].concat());
        let s = sample(&c, 0.3, 1);
        let n = Quat::from_xyzw(q).try_normalize().unwrap();
        assert!((Quat::from_xyzw(s.value) - n).norm() < 1e-15 && s.d1.norm() < 1e-15, "{s:?}");
        // at the last key: its value as stored (normalised), not −q
        assert_eq!(sample(&c, 1.0, 0).value, (-n).to_xyzw());
    }

    #[test]
    fn world_pose_composes_parent_then_child() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let turn = Channel::new(0, Property::Rotation, Interpolation::Step, &[0.0], &[0.0, 0.0, s, s]).unwrap();
        let rest = [Transform { scale: Vec3::new(2.0, 2.0, 2.0), ..Transform::IDENTITY }, Transform { translation: Vec3::new(1.0, 0.0, 0.0), ..Transform::IDENTITY }];
        let clip = Clip::new(&[-1, 0], &rest, vec![turn]).unwrap();
        let mut got = Vec::new();
        clip.for_each_world(&[0.0], &mut |_, w| got = w.to_vec()).unwrap();
        // child at parent's rotation (90° z) of parent's scale (2) times (1, 0, 0)
        assert!((got[1].position - Vec3::new(0.0, 2.0, 0.0)).norm() < 1e-15);
        assert!((got[1].rotation - Quat::new(s, 0.0, 0.0, s)).norm() < 1e-15);
    }

    #[test]
    fn bad_input_is_named() {
        let e = Channel::new(0, Property::Scale, Interpolation::Linear, &[0.0, 0.0], &[1.0; 6]).unwrap_err();
        assert_eq!(e, Error::NotIncreasing { arg: "times", index: 1, strict: true });
        let e = Channel::new(0, Property::Scale, Interpolation::CubicSpline, &[0.0, 1.0], &[1.0; 6]).unwrap_err();
        assert_eq!(e, Error::WrongCount { arg: "values", got: 6, expected: 18 });
        let e = Channel::new(0, Property::Rotation, Interpolation::Step, &[0.0], &[0.0; 4]).unwrap_err();
        assert_eq!(e, Error::ZeroQuaternion { arg: "values", index: 0 });
        let c = Channel::new(1, Property::Scale, Interpolation::Step, &[0.0], &[1.0; 3]).unwrap();
        let rest = [Transform::IDENTITY; 3];
        assert!(matches!(Clip::new(&[-1, 2, 1], &rest, vec![c.clone()]), Err(Error::InvalidValue { arg: "parents", index: Some(1), .. })));
        assert!(matches!(Clip::new(&[-1, 5, 1], &rest, vec![c.clone()]), Err(Error::InvalidValue { arg: "parents", index: Some(1), .. })));
        assert!(matches!(Clip::new(&[-1, 0], &rest[..2], vec![c.clone(), c.clone()]), Err(Error::InvalidValue { arg: "channels", index: Some(1), .. })));
        let clip = Clip::new(&[-1, 0, 1], &rest, vec![c]).unwrap();
        assert_eq!(clip.order, vec![0, 1, 2]);
        assert_eq!(clip.for_each_local(&[0.0, f64::NAN], &mut |_, _| {}), Err(Error::NonFinite { arg: "t", index: 1 }));
    }
}

//! Sweep surfaces: a 2D profile carried along a rigid motion, as a triangle mesh.
//!
//! Profile point `(a, b)` is the body point `x = a·u + b·v` (by default `u`, `v` = body x, y: the
//! profile lies in the body's z = 0 plane) and at sample time `t_i` it is at `p(t_i) + R(t_i) x`.
//!
//! Layout and orientation (fixed, tested):
//! - vertex `i·m + j` is profile point `j` (of `m`) at sample `i` (of `s`);
//! - each quad `(i, j) → (i, j+1) → (i+1, j+1) → (i+1, j)` is split into the triangles
//!   `[(i,j), (i,j+1), (i+1,j+1)]` and `[(i,j), (i+1,j+1), (i+1,j)]`;
//! - so the face normal `(x_{j+1} − x_j) × (x_{i+1} − x_i)` points to the right of the profile's
//!   direction when the body moves along `+R(u × v)`: a counter-clockwise profile moving along its
//!   plane's normal gets outward normals; reversing the profile or the motion flips all faces.
//! - a closed profile (`closed = true`, the default; do not repeat the first point — an exact
//!   repeat is dropped) wraps `j = m−1 → 0` and gives a tube: every interior edge is shared by
//!   exactly two faces in opposite directions, the boundary is the two end loops, Euler
//!   characteristic `V − E + F = 0`. With `caps` the two end loops are triangulated (ear
//!   clipping, no new vertices), wound to agree with the sides: the mesh is closed and
//!   consistently oriented, `V − E + F = 2`.
//! - an open profile gives a strip (`m ≥ 2`, no caps).
//!
//! ```
//! use quatcurve::{sweep, CurveOptions, Quat, RigidMotion, SweepOptions, Vec3};
//! use quatcurve::sweep::sample_times;
//! let p = [Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.5, 0.0, 2.0), Vec3::new(0.5, 0.5, 3.0)];
//! let q = [Quat::IDENTITY; 4];
//! let m = RigidMotion::bezier(&p, &q, (0.0, 1.0), CurveOptions::default()).unwrap();
//! let square = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]];
//! let times = sample_times(m.domain(), 10).unwrap();
//! let mesh = sweep(&m, &square, &times, SweepOptions { caps: true, ..Default::default() }).unwrap();
//! assert_eq!(mesh.vertices.len(), 40);
//! assert_eq!(mesh.faces.len(), 2 * 9 * 4 + 2 * 2);
//! ```

use crate::error::{check_times, Error, Result};
use crate::motion::{Pose, RigidMotion};
use crate::quat::Vec3;

/// A triangle mesh: vertices and counter-clockwise (see the [module docs](self)) index triples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions (world frame).
    pub vertices: Vec<Vec3>,
    /// Triangles as vertex index triples, wound as the [module docs](self) say.
    pub faces: Vec<[u32; 3]>,
}

/// How a profile is swept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOptions {
    /// The profile is a closed loop (tube) rather than an open polyline (strip).
    pub closed: bool,
    /// Triangulate the end loops of a closed profile (closed surface).
    pub caps: bool,
    /// Body-frame direction of the profile's first coordinate.
    pub u: Vec3,
    /// Body-frame direction of the profile's second coordinate.
    pub v: Vec3,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions { closed: true, caps: false, u: Vec3::new(1.0, 0.0, 0.0), v: Vec3::new(0.0, 1.0, 0.0) }
    }
}

/// `samples ≥ 2` equally spaced times over the motion's domain, ends included.
pub fn sample_times(domain: (f64, f64), samples: usize) -> Result<Vec<f64>> {
    if samples < 2 {
        return Err(Error::TooFew { arg: "samples", got: samples, need: 2 });
    }
    let (a, b) = domain;
    Ok((0..samples).map(|i| if i + 1 == samples { b } else { a + (b - a) * i as f64 / (samples - 1) as f64 }).collect())
}

/// Sweeps `profile` along `motion` at `times` (strictly increasing, ≥ 2, inside the domain).
pub fn sweep(motion: &RigidMotion, profile: &[[f64; 2]], times: &[f64], opts: SweepOptions) -> Result<Mesh> {
    if let Some(i) = profile.iter().position(|p| !p[0].is_finite() || !p[1].is_finite()) {
        return Err(Error::NonFinite { arg: "profile", index: i });
    }
    if !opts.u.is_finite() || !opts.v.is_finite() {
        return Err(Error::NonFinite { arg: "plane", index: 0 });
    }
    let mut prof = profile.to_vec();
    if opts.closed && prof.len() > 1 && prof[0] == prof[prof.len() - 1] {
        prof.pop();
    }
    let need = if opts.closed { 3 } else { 2 };
    if prof.len() < need {
        return Err(Error::TooFew { arg: "profile", got: prof.len(), need });
    }
    if opts.caps && !opts.closed {
        return Err(Error::InvalidValue { arg: "caps", index: None, reason: "end caps need a closed profile" });
    }
    if times.len() < 2 {
        return Err(Error::TooFew { arg: "times", got: times.len(), need: 2 });
    }
    check_times("times", times, true)?;
    let (a, b) = motion.domain();
    for (i, &t) in times.iter().enumerate() {
        if t < a || t > b {
            return Err(Error::OutOfDomain { arg: "times", index: i, t, start: a, end: b });
        }
    }
    let (s, m) = (times.len(), prof.len());
    if s.checked_mul(m).map_or(true, |v| v as u64 > u32::MAX as u64) {
        return Err(Error::InvalidValue { arg: "samples", index: None, reason: "mesh too large for 32-bit indices" });
    }
    // The whole mesh's memory (vertices, two triangles per quad, poses), checked before any of it
    // is allocated; then each buffer is reserved fallibly.
    let bytes = s * m * (24 + 24) + s * core::mem::size_of::<Pose>();
    crate::error::check_available("samples", bytes)?;
    let oom = |bytes: usize| Error::OutOfMemory { arg: "samples", bytes };
    let body: Vec<Vec3> = prof.iter().map(|p| opts.u * p[0] + opts.v * p[1]).collect();
    let mut poses = crate::error::try_vec("samples", s, Pose::default())?;
    motion.poses(times, &mut poses)?;
    let mut vertices = Vec::new();
    vertices.try_reserve_exact(s * m).map_err(|_| oom(s * m * 24))?;
    for pose in &poses {
        vertices.extend(body.iter().map(|&x| pose.transform_point(x)));
    }
    let cols = if opts.closed { m } else { m - 1 };
    let nf = 2 * (s - 1) * cols + if opts.caps { 2 * (m - 2) } else { 0 };
    let mut faces = Vec::new();
    faces.try_reserve_exact(nf).map_err(|_| oom(nf * 12))?;
    let id = |i: usize, j: usize| (i * m + j % m) as u32;
    for i in 0..s - 1 {
        for j in 0..cols {
            faces.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    if opts.caps {
        let tris = ear_clip(&prof).ok_or(Error::InvalidValue {
            arg: "profile",
            index: None,
            reason: "a capped profile must enclose a non-zero area",
        })?;
        let last = s - 1;
        for t in &tris {
            faces.push([id(0, t[2]), id(0, t[1]), id(0, t[0])]);
        }
        for t in &tris {
            faces.push([id(last, t[0]), id(last, t[1]), id(last, t[2])]);
        }
    }
    Ok(Mesh { vertices, faces })
}

/// Triangulates a simple polygon by ear clipping. Triangles are listed in the polygon's own
/// order (their edges run `j → j+1` along the boundary). `None` for a zero-area polygon.
fn ear_clip(poly: &[[f64; 2]]) -> Option<Vec<[usize; 3]>> {
    let n = poly.len();
    let area2: f64 = (0..n).map(|i| {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        p[0] * q[1] - q[0] * p[1]
    }).sum();
    if !(area2.abs() > 0.0) {
        return None;
    }
    let sgn = area2.signum();
    let cross = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let mut idx: Vec<usize> = (0..n).collect();
    let mut out = Vec::with_capacity(n - 2);
    while idx.len() > 3 {
        let k = idx.len();
        let mut best: Option<(usize, f64)> = None;
        let mut ear = None;
        for e in 0..k {
            let (ia, ib, ic) = (idx[(e + k - 1) % k], idx[e], idx[(e + 1) % k]);
            let (a, b, c) = (poly[ia], poly[ib], poly[ic]);
            let turn = sgn * cross(a, b, c);
            if best.map_or(true, |(_, t)| turn > t) {
                best = Some((e, turn));
            }
            if turn <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&o| {
                if o == ia || o == ib || o == ic {
                    return false;
                }
                let p = poly[o];
                sgn * cross(a, b, p) >= 0.0 && sgn * cross(b, c, p) >= 0.0 && sgn * cross(c, a, p) >= 0.0
            });
            if !inside {
                ear = Some(e);
                break;
            }
        }
        // A polygon that is not simple may have no ear: clip the most convex corner anyway.
        let e = ear.or(best.map(|b| b.0))?;
        out.push([idx[(e + k - 1) % k], idx[e], idx[(e + 1) % k]]);
        idx.remove(e);
    }
    out.push([idx[0], idx[1], idx[2]]);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quat::Quat;
    use std::collections::HashMap;

    fn motion() -> RigidMotion {
        let t = [0.0, 1.0, 2.0, 3.5];
        let p: Vec<Vec3> = t.iter().map(|&x: &f64| Vec3::new(0.3 * x.sin(), 0.2 * x, 2.0 * x)).collect();
        let q: Vec<Quat> = t.iter().map(|&x| Quat::from_rotation_vector(Vec3::new(0.1 * x, -0.1 * x, 0.4 * x))).collect();
        RigidMotion::interpolate(&t, &p, &q, Default::default()).unwrap()
    }

    /// Directed-edge counts; returns (undirected edges, boundary edges, consistently oriented).
    fn edge_check(mesh: &Mesh) -> (usize, usize, bool) {
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        for f in &mesh.faces {
            for k in 0..3 {
                *directed.entry((f[k], f[(k + 1) % 3])).or_default() += 1;
            }
        }
        let mut ok = directed.values().all(|&c| c == 1);
        let mut und: HashMap<(u32, u32), usize> = HashMap::new();
        for &(a, b) in directed.keys() {
            *und.entry((a.min(b), a.max(b))).or_default() += 1;
        }
        ok &= und.values().all(|&c| c <= 2);
        let boundary = und.values().filter(|&&c| c == 1).count();
        (und.len(), boundary, ok)
    }

    fn star(m: usize) -> Vec<[f64; 2]> {
        (0..m).map(|j| {
            let a = std::f64::consts::TAU * j as f64 / m as f64;
            let r = if j % 2 == 0 { 1.0 } else { 0.45 };
            [r * a.cos(), r * a.sin()]
        }).collect()
    }

    #[test]
    fn capped_tube_is_closed_and_oriented_with_euler_two() {
        let m = motion();
        let times = sample_times(m.domain(), 17).unwrap();
        for prof in [star(10), star(10).into_iter().rev().collect::<Vec<_>>()] {
            let mesh = sweep(&m, &prof, &times, SweepOptions { caps: true, ..Default::default() }).unwrap();
            let (e, boundary, ok) = edge_check(&mesh);
            assert!(ok);
            assert_eq!(boundary, 0);
            let chi = mesh.vertices.len() as i64 - e as i64 + mesh.faces.len() as i64;
            assert_eq!(chi, 2);
        }
    }

    #[test]
    fn tube_and_strip_topology_and_outward_normals() {
        let m = motion();
        let times = sample_times(m.domain(), 9).unwrap();
        let circle: Vec<[f64; 2]> = (0..12).map(|j| {
            let a = std::f64::consts::TAU * j as f64 / 12.0;
            [a.cos(), a.sin()]
        }).collect();
        let mesh = sweep(&m, &circle, &times, Default::default()).unwrap();
        let (e, boundary, ok) = edge_check(&mesh);
        assert!(ok);
        assert_eq!(boundary, 24);
        assert_eq!(mesh.vertices.len() as i64 - e as i64 + mesh.faces.len() as i64, 0);
        // The body moves along +z (u × v) mostly, the circle is counter-clockwise: normals point
        // away from the axis (the motion's position) at each ring.
        let poses: Vec<Pose> = times.iter().map(|&t| m.pose(t).unwrap()).collect();
        for f in &mesh.faces {
            let [a, b, c] = f.map(|i| mesh.vertices[i as usize]);
            let nrm = (b - a).cross(c - a);
            let ring = f[0] as usize / 12;
            let centre = (a + b + c) / 3.0 - poses[ring].position;
            assert!(nrm.dot(centre) > 0.0);
        }
        let open = sweep(&m, &circle[..5], &times, SweepOptions { closed: false, ..Default::default() }).unwrap();
        assert_eq!(open.faces.len(), 2 * 8 * 4);
        assert!(edge_check(&open).2);
    }

    #[test]
    fn bad_input_is_reported() {
        let m = motion();
        let times = sample_times(m.domain(), 5).unwrap();
        let tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(matches!(sweep(&m, &tri[..2], &times, Default::default()), Err(Error::TooFew { arg: "profile", .. })));
        assert!(matches!(sweep(&m, &[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]], &times, Default::default()), Err(Error::NonFinite { arg: "profile", index: 1 })));
        assert!(matches!(sweep(&m, &tri, &[0.0, 0.0], Default::default()), Err(Error::NotIncreasing { arg: "times", .. })));
        assert!(matches!(sweep(&m, &tri, &[0.0, 99.0], Default::default()), Err(Error::OutOfDomain { arg: "times", index: 1, .. })));
        let line = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert!(sweep(&m, &line, &times, SweepOptions { caps: true, ..Default::default() }).is_err());
        assert!(sample_times((0.0, 1.0), 1).is_err());
        // an exact repeat of the first point is dropped
        let rep = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]];
        assert_eq!(sweep(&m, &rep, &times, Default::default()).unwrap().vertices.len(), 15);
    }
}

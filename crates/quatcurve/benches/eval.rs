//! Batch evaluation benchmarks (issues 2 and 20): 1,000 control rotations, 1,000,000 sorted times,
//! one thread. Run `cargo bench -p quatcurve --bench eval`; per-point time = reported time / 1e6
//! (criterion also prints the throughput in points per second).
//!
//! On Linux the time measured is the benchmark thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`),
//! not the wall clock: on a shared, loaded machine the wall clock mostly measures the other
//! processes (set `QUATCURVE_BENCH_WALL=1` to measure the wall clock instead).
//!
//! Each B-spline group has, next to the batch paths (`eval_many`, `kinematics_many`), a
//! `reference/…` entry: the plain loop of one `eval_in_domain` / `kinematics_in_domain` call per
//! time, so the ratio of the batch path to the per-point path is seen in one run. The
//! `…_unsorted` group takes the same times shuffled (every group of four times spans several
//! spans).

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use quatcurve::{BSpline, Bezier, Curve, Kinematics, Quat, UniformBSpline, Vec3};
use std::hint::black_box;
use std::time::{Duration, Instant};

const POINTS: usize = 1_000_000;

/// The calling thread's CPU time (Linux `clock_gettime(CLOCK_THREAD_CPUTIME_ID)`), or the wall
/// clock elsewhere and when `QUATCURVE_BENCH_WALL` is set.
struct ThreadTime {
    wall: bool,
    origin: Instant,
}

impl ThreadTime {
    fn new() -> Self {
        let wall = !cfg!(target_os = "linux") || std::env::var_os("QUATCURVE_BENCH_WALL").is_some();
        ThreadTime { wall, origin: Instant::now() }
    }

    fn now(&self) -> Duration {
        #[cfg(target_os = "linux")]
        if !self.wall {
            #[repr(C)]
            struct Timespec {
                sec: i64,
                nsec: i64,
            }
            extern "C" {
                fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
            }
            const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
            let mut ts = Timespec { sec: 0, nsec: 0 };
            // SAFETY: `ts` is a valid timespec (64-bit Linux layout) for the call to fill.
            let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
            assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
            return Duration::new(ts.sec as u64, ts.nsec as u32);
        }
        self.origin.elapsed()
    }
}

static WALL: WallTime = WallTime;

impl Measurement for ThreadTime {
    type Intermediate = Duration;
    type Value = Duration;
    fn start(&self) -> Duration {
        self.now()
    }
    fn end(&self, start: Duration) -> Duration {
        self.now().saturating_sub(start)
    }
    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }
    fn zero(&self) -> Duration {
        Duration::ZERO
    }
    fn to_f64(&self, v: &Duration) -> f64 {
        v.as_nanos() as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        WALL.formatter()
    }
}

/// Deterministic xorshift numbers in [−0.5, 0.5).
fn uniform_stream(mut s: u64) -> impl FnMut() -> f64 {
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

fn rotations(n: usize) -> Vec<Quat> {
    // deterministic pseudo-random walk with ~0.3 rad steps
    let mut next = uniform_stream(0x9E3779B97F4A7C15);
    let mut q = Quat::IDENTITY;
    (0..n)
        .map(|_| {
            q = q * Quat::from_rotation_vector(Vec3::new(next(), next(), next()) * 0.6);
            q
        })
        .collect()
}

/// Clamped knots for `n` controls of order `k`, interior gaps uniform in [0.5, 1.5).
fn nonuniform_knots(k: usize, n: usize) -> Vec<f64> {
    let mut next = uniform_stream(0x2545F4914F6CDD1D);
    let mut knots = vec![0.0; k];
    let mut t = 0.0;
    for _ in 0..n - k + 1 {
        t += 1.0 + next();
        knots.push(t);
    }
    knots.extend(std::iter::repeat(t).take(k - 1));
    knots
}

fn times(a: f64, b: f64) -> Vec<f64> {
    (0..POINTS).map(|i| a + (b - a) * i as f64 / (POINTS - 1) as f64).collect()
}

const ORDERS: [(usize, &str); 3] = [(0, "orientation"), (2, "orientation+omega+alpha"), (3, "orientation+omega+alpha+jerk")];

/// The same times in a pseudo-random order (Fisher–Yates with the xorshift stream).
fn shuffled(mut ts: Vec<f64>) -> Vec<f64> {
    let mut next = uniform_stream(0x5DEECE66D);
    for i in (1..ts.len()).rev() {
        let j = (((next() + 0.5) * (i + 1) as f64) as usize).min(i);
        ts.swap(i, j);
    }
    ts
}

fn bench_curve<C: Curve>(c: &mut Criterion<ThreadTime>, name: &str, curve: &C, reference: bool) {
    let (a, b) = curve.domain();
    bench_times(c, name, curve, &times(a, b), reference);
}

fn bench_times<C: Curve>(c: &mut Criterion<ThreadTime>, name: &str, curve: &C, ts: &[f64], reference: bool) {
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(POINTS as u64));
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    let mut qs = vec![Quat::IDENTITY; POINTS];
    let mut ks = vec![Kinematics::default(); POINTS];
    for (order, label) in ORDERS {
        if order == 0 {
            g.bench_function(label, |bch| bch.iter(|| curve.eval_many(black_box(ts), &mut qs).unwrap()));
        } else {
            g.bench_function(label, |bch| bch.iter(|| curve.kinematics_many(black_box(ts), order, &mut ks).unwrap()));
        }
        if !reference {
            continue;
        }
        // The per-point path: one call per time, the span hint carried along.
        g.bench_function(format!("reference/{label}"), |bch| {
            bch.iter(|| {
                let mut hint = 0;
                if order == 0 {
                    for (o, &t) in qs.iter_mut().zip(black_box(ts)) {
                        *o = curve.eval_in_domain(t, &mut hint);
                    }
                } else {
                    for (o, &t) in ks.iter_mut().zip(black_box(ts)) {
                        *o = curve.kinematics_in_domain(t, order, &mut hint);
                    }
                }
            })
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion<ThreadTime>) {
    let q = rotations(1000);
    let uniform = UniformBSpline::new(4, &q, Default::default()).unwrap();
    bench_curve(c, "uniform_cubic_bspline_1000", &uniform, true);
    // Unsorted times: lanes mostly in different spans (the batch goes time by time there).
    let (a, b) = uniform.domain();
    bench_times(c, "uniform_cubic_bspline_1000_unsorted", &uniform, &shuffled(times(a, b)), true);
    let nonuniform = BSpline::new(4, &nonuniform_knots(4, q.len()), &q, Default::default()).unwrap();
    bench_curve(c, "nonuniform_cubic_bspline_1000", &nonuniform, true);
    for k in [5, 6] {
        let c5 = UniformBSpline::new(k, &q, Default::default()).unwrap();
        bench_curve(c, &format!("uniform_order{k}_bspline_1000"), &c5, true);
    }
    let bez = Bezier::new(&q[..4], (0.0, 1.0), Default::default()).unwrap();
    bench_curve(c, "bezier_cubic", &bez, false);
    let her = Bezier::hermite(q[0], q[1], Vec3::new(1.0, 2.0, 3.0), Vec3::new(-2.0, 0.5, 1.0), (0.0, 1.0), 1, Default::default()).unwrap();
    bench_curve(c, "hermite", &her, false);
}

criterion_group! {
    name = benches_group;
    config = Criterion::default().with_measurement(ThreadTime::new());
    targets = benches
}
criterion_main!(benches_group);

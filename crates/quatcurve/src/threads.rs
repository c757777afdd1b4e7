//! Two-thread helpers for the solvers' O(n) passes (std only).
//!
//! A pass over `n` independent items is split in two halves, the second on another thread, when
//! `n` is large enough to repay the hand-over and the machine has a second core. The arithmetic
//! per item is the same either way, so results are bit-for-bit the same.
//!
//! The second halves run on one persistent helper thread, started on first use, which waits for
//! the next pass spinning (yielding) for up to [`SPIN`], then asleep: spawning a thread per pass
//! took about 80 µs before the new thread ran (measured on the 2-core CI machine, about 30 passes
//! per interpolation), and waking a sleeping core of the virtual machine often 100 µs or more. When the
//! helper is taken (another `join` in flight, on any thread, or nested) or cannot be started, or
//! in a forked child (which has no helper thread), a scoped thread is spawned as before.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, OnceLock};
use std::thread::{self, Thread};

/// Whether a pass over `n` items is worth two threads here: `n ≥ 20,000` and a second core.
pub(crate) fn two_threads(n: usize) -> bool {
    static CORES: OnceLock<usize> = OnceLock::new();
    n >= 20_000 && *CORES.get_or_init(|| thread::available_parallelism().map_or(1, |p| p.get())) >= 2
}

/// A job handed to the helper: runs a `join`'s second closure and signals its caller.
type Job = Box<dyn FnOnce() + Send + 'static>;

/// The persistent helper thread's mailbox.
struct Helper {
    /// The process that started the thread (a forked child inherits this value, not the thread).
    pid: u32,
    /// Claimed by the one `join` whose job the helper runs.
    busy: AtomicBool,
    /// Set with `job` (read without the lock while spinning).
    has_job: AtomicBool,
    job: Mutex<Option<Job>>,
    posted: Condvar,
}

impl Helper {
    /// The helper of this process, started on first use; `None` if no thread could be started
    /// or in a forked child.
    fn get() -> Option<&'static Helper> {
        static HELPER: OnceLock<Option<&'static Helper>> = OnceLock::new();
        let h = *HELPER.get_or_init(|| {
            let h: &'static Helper = Box::leak(Box::new(Helper {
                pid: std::process::id(),
                busy: AtomicBool::new(false),
                has_job: AtomicBool::new(false),
                job: Mutex::new(None),
                posted: Condvar::new(),
            }));
            thread::Builder::new().name("quatcurve-helper".into()).spawn(move || h.serve()).ok().map(|_| h)
        });
        h.filter(|h| h.pid == std::process::id())
    }

    fn serve(&self) {
        loop {
            spin_until(SPIN, || self.has_job.load(Ordering::Acquire));
            let mut slot = self.job.lock().unwrap_or_else(|e| e.into_inner());
            let job = loop {
                match slot.take() {
                    Some(job) => break job,
                    None => slot = self.posted.wait(slot).unwrap_or_else(|e| e.into_inner()),
                }
            };
            self.has_job.store(false, Ordering::Relaxed);
            drop(slot);
            job(); // never unwinds: the job catches the closure's panic
        }
    }

    /// `(a(), b())` with `b` on the helper (claimed by the caller).
    fn join<A, B: Send>(&self, a: impl FnOnce() -> A, b: impl FnOnce() -> B + Send) -> (A, B) {
        let done = AtomicBool::new(false);
        let mut out_b: Option<thread::Result<B>> = None;
        {
            let (done, out_b, caller): (&AtomicBool, &mut Option<thread::Result<B>>, Thread) = (&done, &mut out_b, thread::current());
            let job: Box<dyn FnOnce() + Send + '_> = Box::new(move || {
                *out_b = Some(catch_unwind(AssertUnwindSafe(b)));
                // the last touch of the caller's stack: it may return as soon as it sees this
                done.store(true, Ordering::Release);
                caller.unpark();
            });
            // SAFETY: the job borrows this frame (`b`'s captures, `done`, `out_b`); the frame is
            // not left before `done` is set, which is the job's last access to it (even when
            // `a` panics: its panic is caught and re-raised only after the wait below).
            let job: Job = unsafe { core::mem::transmute::<Box<dyn FnOnce() + Send + '_>, Job>(job) };
            *self.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(job);
            self.has_job.store(true, Ordering::Release);
            self.posted.notify_one();
        }
        let ra = catch_unwind(AssertUnwindSafe(a));
        spin_until(SPIN, || done.load(Ordering::Acquire));
        while !done.load(Ordering::Acquire) {
            thread::park();
        }
        self.busy.store(false, Ordering::Release);
        let rb = out_b.expect("the helper finished the job");
        match (ra, rb) {
            (Ok(ra), Ok(rb)) => (ra, rb),
            (Err(e), _) | (_, Err(e)) => resume_unwind(e),
        }
    }
}

/// How long the helper (for the next job) and a caller (for its job's end) spin before they sleep:
/// passes follow each other closely, and a sleeping core of a virtual machine can take 100 µs or
/// more to wake.
const SPIN: std::time::Duration = std::time::Duration::from_micros(1000);

/// Spins (yielding to other threads) until `ready()` or for `limit`.
fn spin_until(limit: std::time::Duration, ready: impl Fn() -> bool) {
    let t0 = std::time::Instant::now();
    while !ready() && t0.elapsed() < limit {
        thread::yield_now();
    }
}

/// `(a(), b())`, with `b` on a second thread when `par` (the helper thread when free, otherwise
/// a scoped thread). A panic in either is re-raised once both have finished.
pub(crate) fn join<A: Send, B: Send>(par: bool, a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    if !par {
        return (a(), b());
    }
    if let Some(h) = Helper::get() {
        if h.busy.compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed).is_ok() {
            return h.join(a, b);
        }
    }
    thread::scope(|scope| {
        let hb = scope.spawn(b);
        let ra = a();
        (ra, hb.join().unwrap_or_else(|e| resume_unwind(e)))
    })
}

/// `f(start, chunk)` on the two halves of `v` (on two threads when `par`), returning both results.
pub(crate) fn for_halves<T: Send, R: Send>(par: bool, v: &mut [T], f: impl Fn(usize, &mut [T]) -> R + Sync) -> (R, R) {
    let mid = if par { v.len() / 2 } else { v.len() };
    let (a, b) = v.split_at_mut(mid);
    join(par, || f(0, a), || f(mid, b))
}

/// `(0..n).map(f).collect()`, each half of the new vector computed (and its memory first touched)
/// on its own thread when `par`.
pub(crate) fn collect_halves<T: Send>(par: bool, n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    for_halves(par, &mut v.spare_capacity_mut()[..n], |from, chunk| {
        for (k, slot) in chunk.iter_mut().enumerate() {
            slot.write(f(from + k));
        }
    });
    // SAFETY: the two halves cover the first `n` slots, each written once above (a panic in `f`
    // is re-raised before this line: the written items then leak, nothing is read).
    unsafe { v.set_len(n) };
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_cover_every_item_once_with_their_offsets() {
        for par in [false, true] {
            let mut v = vec![0usize; 1001];
            let (a, b) = for_halves(par, &mut v, |from, chunk| {
                for (k, x) in chunk.iter_mut().enumerate() {
                    *x += from + k + 1;
                }
                chunk.len()
            });
            assert_eq!(a + b, 1001);
            assert!(v.iter().enumerate().all(|(i, &x)| x == i + 1));
        }
        assert!(!two_threads(19_999));
        for par in [false, true] {
            let v = collect_halves(par, 1001, |i| (i * 3) as u64);
            assert_eq!(v, (0..1001).map(|i| (i * 3) as u64).collect::<Vec<_>>());
            assert!(collect_halves(par, 0, |i| i).is_empty());
        }
    }

    #[test]
    fn joins_from_many_threads_and_nested_joins_all_finish_with_their_own_results() {
        let sums: Vec<u64> = thread::scope(|s| {
            let hs: Vec<_> = (0..4u64)
                .map(|k| {
                    s.spawn(move || {
                        let mut total = 0;
                        for i in 0..200u64 {
                            let v: Vec<u64> = (0..100).map(|x| x * k + i).collect();
                            let (a, (b, c)) = join(
                                true,
                                || v[..50].iter().sum::<u64>(),
                                || join(true, || v[50..75].iter().sum::<u64>(), || v[75..].iter().sum::<u64>()),
                            );
                            assert_eq!(a + b + c, v.iter().sum::<u64>());
                            total += a + b + c;
                        }
                        total
                    })
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (k, &t) in sums.iter().enumerate() {
            let want: u64 = (0..200u64).map(|i| (0..100u64).map(|x| x * k as u64 + i).sum::<u64>()).sum();
            assert_eq!(t, want);
        }
    }

    #[test]
    fn a_panic_on_either_side_is_raised_after_both_sides_finished() {
        use std::sync::atomic::AtomicUsize;
        let finished = AtomicUsize::new(0);
        let r = catch_unwind(AssertUnwindSafe(|| {
            join(true, || panic!("left"), || {
                thread::sleep(std::time::Duration::from_millis(20));
                finished.fetch_add(1, Ordering::SeqCst)
            })
        }));
        assert_eq!(*r.unwrap_err().downcast::<&str>().unwrap(), "left");
        assert_eq!(finished.load(Ordering::SeqCst), 1, "the right side ran to its end first");
        let r = catch_unwind(AssertUnwindSafe(|| join(true, || finished.fetch_add(1, Ordering::SeqCst), || panic!("right"))));
        assert_eq!(*r.unwrap_err().downcast::<&str>().unwrap(), "right");
        assert_eq!(finished.load(Ordering::SeqCst), 2);
        // the helper still serves joins afterwards (other tests may hold it for a moment)
        let on_helper = (0..1000).any(|_| {
            let (_, name) = join(true, || (), || thread::current().name().map(str::to_owned));
            name.as_deref() == Some("quatcurve-helper")
        });
        assert!(on_helper, "no join ran on the helper thread");
    }
}

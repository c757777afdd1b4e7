//! Two-way parallel passes for the solver and the batch constructors: rayon when the `rayon`
//! feature is on, scoped threads otherwise.
//!
//! A pass over `n` independent items is split in two halves, the second possibly on another
//! thread, when `n` is large enough to repay the hand-over ([`two_threads`]). The arithmetic per
//! item is the same either way, so results are bit-for-bit the same on one thread or two.
//!
//! With the `rayon` feature the halves go to `rayon::join`, on the caller's rayon pool (the
//! global one unless the caller installed its own): no thread or pool of ours. Without it, and in
//! a child forked after the pool was used (rayon is not fork-safe), the second half runs on a
//! scoped thread (`std::thread::scope`), started per pass and joined by blocking, never by
//! spinning.

/// Whether a pass over `n` items is worth two threads here: `n ≥ 20,000` and a second core (with
/// rayon: a second thread in the current pool).
pub(crate) fn two_threads(n: usize) -> bool {
    n >= 20_000 && threads_available() >= 2
}

#[cfg(feature = "rayon")]
fn threads_available() -> usize {
    rayon::current_num_threads()
}

#[cfg(not(feature = "rayon"))]
fn threads_available() -> usize {
    // (the query reads the CPU set and cgroup limits each time: asked once)
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |p| p.get()))
}

/// `(a(), b())`, with `b` possibly on a second thread when `par`. A panic in either is re-raised
/// once both have finished.
pub(crate) fn join<A: Send, B: Send>(par: bool, a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    if !par {
        return (a(), b());
    }
    #[cfg(feature = "rayon")]
    if rayon_pool_is_ours() {
        return rayon::join(a, b);
    }
    std::thread::scope(|scope| {
        let hb = scope.spawn(b);
        let ra = a();
        (ra, hb.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
    })
}

/// Whether this process may use rayon's pool: the process that first used it here. A child
/// forked after that has the parent's pool without its threads (rayon is not fork-safe: a `join`
/// there waits forever), so it takes the scoped threads instead.
#[cfg(feature = "rayon")]
fn rayon_pool_is_ours() -> bool {
    static OWNER: std::sync::OnceLock<u32> = std::sync::OnceLock::new();
    *OWNER.get_or_init(std::process::id) == std::process::id()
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
    use std::panic::{catch_unwind, AssertUnwindSafe};
    use std::sync::atomic::{AtomicUsize, Ordering};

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
    fn nested_joins_from_many_threads_all_finish_with_their_own_results() {
        let sums: Vec<u64> = std::thread::scope(|s| {
            let hs: Vec<_> = (0..4u64)
                .map(|k| {
                    s.spawn(move || {
                        let mut total = 0;
                        for i in 0..50u64 {
                            let v: Vec<u64> = (0..100).map(|x| x * k + i).collect();
                            let (a, (b, c)) = join(
                                true,
                                || v[..50].iter().sum::<u64>(),
                                || join(true, || v[50..75].iter().sum::<u64>(), || v[75..].iter().sum::<u64>()),
                            );
                            total += a + b + c;
                        }
                        total
                    })
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (k, &t) in sums.iter().enumerate() {
            let want: u64 = (0..50u64).map(|i| (0..100u64).map(|x| x * k as u64 + i).sum::<u64>()).sum();
            assert_eq!(t, want);
        }
    }

    #[test]
    fn a_panic_on_either_side_is_raised_after_both_sides_finished() {
        let finished = AtomicUsize::new(0);
        let r = catch_unwind(AssertUnwindSafe(|| {
            join(true, || panic!("left"), || {
                std::thread::sleep(std::time::Duration::from_millis(20));
                finished.fetch_add(1, Ordering::SeqCst)
            })
        }));
        assert_eq!(*r.unwrap_err().downcast::<&str>().unwrap(), "left");
        assert_eq!(finished.load(Ordering::SeqCst), 1, "the right side ran to its end first");
        let r = catch_unwind(AssertUnwindSafe(|| join(true, || finished.fetch_add(1, Ordering::SeqCst), || panic!("right"))));
        assert_eq!(*r.unwrap_err().downcast::<&str>().unwrap(), "right");
        assert_eq!(finished.load(Ordering::SeqCst), 2);
    }
}

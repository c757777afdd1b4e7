//! Two-thread helpers for the solvers' O(n) passes (std only: `std::thread::scope`).
//!
//! A pass over `n` independent items is split in two halves, the second on a scoped thread, when
//! `n` is large enough to repay the thread (about 20 µs) and the machine has a second core. The
//! arithmetic per item is the same either way, so results are bit-for-bit the same.

/// Whether a pass over `n` items is worth two threads here: `n ≥ 20,000` and a second core.
pub(crate) fn two_threads(n: usize) -> bool {
    n >= 20_000 && std::thread::available_parallelism().is_ok_and(|p| p.get() >= 2)
}

/// `(a(), b())`, with `b` on a second thread when `par`. A panic in either is re-raised.
pub(crate) fn join<A: Send, B: Send>(par: bool, a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    if !par {
        return (a(), b());
    }
    std::thread::scope(|scope| {
        let hb = scope.spawn(b);
        let ra = a();
        (ra, hb.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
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
}

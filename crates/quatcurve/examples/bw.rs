fn main() {
    for mb in [8usize, 32, 128] {
        let n = mb * 1024 * 1024 / 8;
        let v: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut w = vec![0.0f64; n];
        let mut best = f64::MAX; let mut bestc = f64::MAX;
        for _ in 0..10 {
            let t = std::time::Instant::now();
            let s: f64 = v.chunks(4).map(|c| c[0] + c[1] + c[2] + c[3]).sum();
            std::hint::black_box(s);
            best = best.min(t.elapsed().as_secs_f64());
            let t = std::time::Instant::now();
            w.copy_from_slice(&v); std::hint::black_box(&w);
            bestc = bestc.min(t.elapsed().as_secs_f64());
        }
        let t = std::time::Instant::now();
        let z = vec![1.0f64; n]; std::hint::black_box(&z);
        let fresh = t.elapsed().as_secs_f64();
        println!("{mb} MB: read {:.1} GB/s, copy {:.1} GB/s (r+w), fresh alloc+fill {:.1} ms", mb as f64 / 1024.0 / best, 2.0 * mb as f64 / 1024.0 / bestc, fresh * 1e3);
    }
}

//! n = m = 5000, 6 channels: full and banded (w = 500) DTW, distance only and with path,
//! single-threaded. Goal: at least 3× faster than dtaidistance's C implementation on the
//! same arrays in the same run, which `cargo xtask bench-peers --only dtw` measures
//! (docs/methods.md, "DTW and alignment", has its figures). The group `dtw_5000x5000x6_2_threads`
//! runs the same four on two threads (`dtw_parallel`, `dtw_distance_parallel`), reported
//! apart from the single-thread figures.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use forcegen_align::{DtwOptions, dtw, dtw_distance, dtw_distance_parallel, dtw_parallel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 5000;
const C: usize = 6;
const W: usize = 500;

fn walk(rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut x = vec![0.0; C];
    (0..N)
        .flat_map(|_| {
            x.iter_mut().for_each(|v| *v += rng.random_range(-1.0..1.0));
            x.clone()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (a, b) = (walk(&mut rng), walk(&mut rng));
    let full = DtwOptions::default();
    let banded = DtwOptions { band: Some(W), ..Default::default() };
    let band_cells: u64 =
        (0..N).map(|i| ((i + W).min(N - 1) - i.saturating_sub(W) + 1) as u64).sum();

    let mut g = c.benchmark_group("dtw_5000x5000x6");
    g.sample_size(10);
    g.throughput(Throughput::Elements((N * N) as u64));
    g.bench_function("full_distance", |bch| bch.iter(|| dtw_distance(&a, &b, C, &full).unwrap()));
    g.bench_function("full_path", |bch| bch.iter(|| dtw(&a, &b, C, &full).unwrap().cost));
    g.throughput(Throughput::Elements(band_cells));
    g.bench_function("band500_distance", |bch| {
        bch.iter(|| dtw_distance(&a, &b, C, &banded).unwrap())
    });
    g.bench_function("band500_path", |bch| bch.iter(|| dtw(&a, &b, C, &banded).unwrap().cost));
    g.finish();

    let mut g = c.benchmark_group("dtw_5000x5000x6_2_threads");
    g.sample_size(10);
    g.throughput(Throughput::Elements((N * N) as u64));
    g.bench_function("full_distance", |bch| {
        bch.iter(|| dtw_distance_parallel(&a, &b, C, &full, 2).unwrap())
    });
    g.bench_function("full_path", |bch| {
        bch.iter(|| dtw_parallel(&a, &b, C, &full, 2).unwrap().cost)
    });
    g.throughput(Throughput::Elements(band_cells));
    g.bench_function("band500_distance", |bch| {
        bch.iter(|| dtw_distance_parallel(&a, &b, C, &banded, 2).unwrap())
    });
    g.bench_function("band500_path", |bch| {
        bch.iter(|| dtw_parallel(&a, &b, C, &banded, 2).unwrap().cost)
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

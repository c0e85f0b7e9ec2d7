//! The KSG mutual-information estimator on 10 000 samples: a bivariate Gaussian (ρ = 0.6)
//! and independent uniforms (the widest x-strips the sweep visits).
//! Run: `cargo bench -p forcegen-regress --bench mi -- --warm-up-time 1 --measurement-time 3`.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use forcegen_regress::MiParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const N: usize = 10_000;

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut normal = || {
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let a: Vec<f64> = (0..N).map(|_| normal()).collect();
    let b: Vec<f64> = a.iter().map(|v| 0.6 * v + 0.8 * normal()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let u: Vec<f64> = (0..N).map(|_| rng.random::<f64>()).collect();
    let v: Vec<f64> = (0..N).map(|_| rng.random::<f64>()).collect();

    let mut group = c.benchmark_group("mi_ksg");
    group.throughput(Throughput::Elements(N as u64));
    group.sample_size(20);
    for k in [3, 10] {
        let params = MiParams::default().k(k);
        group.bench_function(format!("gaussian_10000_k{k}"), |bench| {
            bench.iter(|| params.estimate(black_box(&a), black_box(&b)).unwrap())
        });
        group.bench_function(format!("independent_10000_k{k}"), |bench| {
            bench.iter(|| params.estimate(black_box(&u), black_box(&v)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! RFWR beside LWPR: updates and predictions per second of both on the same data, the
//! 2-D cross function of the LWPR bench (500 noisy samples, 20 shuffled epochs, defaults).
//! Run: `cargo bench -p forcegen-regress --bench rfwr -- --warm-up-time 1 --measurement-time 3`.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use faer::Mat;
use forcegen_regress::{Dataset, Fit, FitOrder, LwprParams, Predict, RfwrParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const N: usize = 500;
const EPOCHS: usize = 20;
const ORDER: FitOrder = FitOrder::Shuffled { seed: 1, stream: 0 };

fn cross(x1: f64, x2: f64) -> f64 {
    (-10.0 * x1 * x1)
        .exp()
        .max((-50.0 * x2 * x2).exp())
        .max(1.25 * (-5.0 * (x1 * x1 + x2 * x2)).exp())
}

fn data() -> (Mat<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut x = Mat::zeros(N, 2);
    let mut y = Vec::with_capacity(N);
    for i in 0..N {
        let (a, b): (f64, f64) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        x[(i, 0)] = a;
        x[(i, 1)] = b;
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        let noise = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        y.push(cross(a, b) + 0.1 * noise);
    }
    (x, y)
}

/// The steady-state update and prediction benches of one trained model.
macro_rules! bench_model {
    ($group:expr, $model:expr, $rows:expr, $y:expr, $queries:expr) => {{
        let model = $model;
        $group.throughput(Throughput::Elements(N as u64));
        $group.bench_function("update_trained", |b| {
            b.iter_batched(
                || model.clone(),
                |mut m| {
                    for (r, &t) in $rows.iter().zip($y) {
                        m.update(r, t).unwrap();
                    }
                    m
                },
                BatchSize::LargeInput,
            )
        });
        $group.throughput(Throughput::Elements($queries.len() as u64));
        $group.bench_function("predict_grid", |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for q in $queries {
                    acc += model.predict(black_box(q));
                }
                acc
            })
        });
    }};
}

fn bench(c: &mut Criterion) {
    let (x, y) = data();
    let set = Dataset::new(x.as_ref(), &y).unwrap();
    let rows: Vec<Vec<f64>> = (0..N).map(|i| vec![x[(i, 0)], x[(i, 1)]]).collect();
    let g: Vec<f64> = (0..41).map(|i| -1.0 + i as f64 * 0.05).collect();
    let queries: Vec<Vec<f64>> =
        g.iter().flat_map(|&a| g.iter().map(move |&b| vec![a, b])).collect();

    let mut group = c.benchmark_group("rfwr_vs_lwpr/rfwr");
    group.sample_size(20);
    group.throughput(Throughput::Elements((N * EPOCHS) as u64));
    let params = RfwrParams::default().epochs(EPOCHS).order(ORDER);
    group.bench_function("fit_20_epochs", |b| b.iter(|| params.fit(&set).unwrap()));
    bench_model!(group, params.fit(&set).unwrap(), rows, &y, &queries);
    group.finish();

    let mut group = c.benchmark_group("rfwr_vs_lwpr/lwpr");
    group.sample_size(20);
    group.throughput(Throughput::Elements((N * EPOCHS) as u64));
    let params = LwprParams::default().epochs(EPOCHS).order(ORDER);
    group.bench_function("fit_20_epochs", |b| b.iter(|| params.fit(&set).unwrap()));
    bench_model!(group, params.fit(&set).unwrap(), rows, &y, &queries);
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

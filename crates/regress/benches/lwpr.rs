//! LWPR throughput: updates and predictions per second on the 2-D cross function with the
//! library defaults, and on the same function seen through five redundant inputs.
//! Run: `cargo bench -p forcegen-regress --bench lwpr -- --warm-up-time 1 --measurement-time 3`.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use faer::Mat;
use forcegen_regress::{
    Dataset, Fit, FitOrder, LwprModel, LwprParams, LwprValidParams, ParamGuard, Predict,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const N: usize = 500;
const EPOCHS: usize = 20;

fn cross(x1: f64, x2: f64) -> f64 {
    (-10.0 * x1 * x1)
        .exp()
        .max((-50.0 * x2 * x2).exp())
        .max(1.25 * (-5.0 * (x1 * x1 + x2 * x2)).exp())
}

fn mix(a: f64, b: f64) -> [f64; 5] {
    [a, b, 0.5 * (a + b), 0.5 * (a - b), 0.8 * a - 0.2 * b]
}

/// 500 noisy cross samples (σ = 0.1), as inputs of dimension `dim` (2, or 5 redundant).
fn data(dim: usize) -> (Mat<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut x = Mat::zeros(N, dim);
    let mut y = Vec::with_capacity(N);
    for i in 0..N {
        let a: f64 = rng.random_range(-1.0..1.0);
        let b: f64 = rng.random_range(-1.0..1.0);
        let row = mix(a, b);
        for j in 0..dim {
            x[(i, j)] = row[j];
        }
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
        let noise = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        y.push(cross(a, b) + 0.1 * noise);
    }
    (x, y)
}

fn grid(dim: usize) -> Vec<Vec<f64>> {
    let g: Vec<f64> = (0..41).map(|i| -1.0 + i as f64 * 0.05).collect();
    g.iter().flat_map(|&a| g.iter().map(move |&b| mix(a, b)[..dim].to_vec())).collect()
}

fn params() -> LwprValidParams {
    LwprParams::default()
        .epochs(EPOCHS)
        .order(FitOrder::Shuffled { seed: 1, stream: 0 })
        .check()
        .unwrap()
}

fn trained(x: &Mat<f64>, y: &[f64]) -> LwprModel {
    params().fit(&Dataset::new(x.as_ref(), y).unwrap()).unwrap()
}

fn bench(c: &mut Criterion) {
    for (name, dim) in [("cross", 2), ("cross5d", 5)] {
        let (x, y) = data(dim);
        let mut group = c.benchmark_group(format!("lwpr/{name}"));
        // Whole training runs from an empty model, as the library's example measures it.
        group.throughput(Throughput::Elements((N * EPOCHS) as u64));
        group.sample_size(10);
        group.bench_function("fit_20_epochs", |b| {
            let (params, data) = (params(), Dataset::new(x.as_ref(), &y).unwrap());
            b.iter(|| params.fit(&data).unwrap())
        });
        let model = trained(&x, &y);
        // Steady-state updates of a trained model, cycling through the data.
        group.throughput(Throughput::Elements(N as u64));
        group.sample_size(20);
        let rows: Vec<Vec<f64>> = (0..N).map(|i| (0..dim).map(|j| x[(i, j)]).collect()).collect();
        group.bench_function("update_trained", |b| {
            b.iter_batched(
                || model.clone(),
                |mut m| {
                    for (r, &t) in rows.iter().zip(&y) {
                        m.update(r, t).unwrap();
                    }
                    m
                },
                BatchSize::LargeInput,
            )
        });
        let queries = grid(dim);
        group.throughput(Throughput::Elements(queries.len() as u64));
        group.sample_size(30);
        group.bench_function("predict_grid", |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for q in &queries {
                    acc += model.predict(black_box(q));
                }
                acc
            })
        });
        group.bench_function("predict_with_confidence_grid", |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for q in &queries {
                    acc += model.predict_with_confidence(black_box(q)).1;
                }
                acc
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

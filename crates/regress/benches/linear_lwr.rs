//! LR and LWR at the sizes of the paper's data: 3 demonstrations × ~5000 samples.
//!
//! Run: `cargo bench -p forcegen-regress --bench linear_lwr -- --warm-up-time 1 --measurement-time 3`.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::Mat;
use forcegen_regress::{Centres, Dataset, Fit, LrParams, LwrParams, ParamGuard, Predict};

/// n smooth, correlated rows of p inputs (like positions, velocities, accelerations along
/// a few trajectories) and a nonlinear target.
fn data(n: usize, p: usize) -> (Mat<f64>, Vec<f64>) {
    let x = Mat::from_fn(n, p, |i, j| {
        let t = i as f64 / n as f64 * 3.0;
        let demo = (i % 3) as f64;
        (t * (1.0 + 0.3 * j as f64) + 0.2 * demo).sin() * (1.0 + 0.1 * demo) + 0.05 * j as f64
    });
    let y = (0..n).map(|i| (2.0 * x[(i, 0)]).sin() + x[(i, 1)] * x[(i, p - 1)]).collect();
    (x, y)
}

fn bench(c: &mut Criterion) {
    let (x6, y6) = data(15_000, 6);
    c.bench_function("lr_fit_15000x6", |b| {
        b.iter(|| {
            let data = Dataset::new(black_box(x6.as_ref()), black_box(&y6)).unwrap();
            LrParams::default().fit(&data).unwrap()
        })
    });

    let (x5, y5) = data(15_000, 5);
    let lwr = LwrParams::default().fields(30).check().unwrap();
    c.bench_function("lwr_fit_30_fields_15000x5", |b| {
        b.iter(|| lwr.fit(&Dataset::new(black_box(x5.as_ref()), black_box(&y5)).unwrap()).unwrap())
    });

    let model = lwr.fit(&Dataset::new(x5.as_ref(), &y5).unwrap()).unwrap();
    // The same fit without the k-means++ placement: only the 30 local solves.
    let placed = Centres::Explicit {
        raw: model
            .centres_z()
            .iter()
            .map(|c| {
                let mut raw = vec![0.0; 5];
                model.standardizer().inverse_into(c, &mut raw);
                raw
            })
            .collect(),
    };
    let fixed = LwrParams::default().centres(placed).check().unwrap();
    c.bench_function("lwr_fit_30_given_centres_15000x5", |b| {
        b.iter(|| {
            fixed.fit(&Dataset::new(black_box(x5.as_ref()), black_box(&y5)).unwrap()).unwrap()
        })
    });
    let queries: Vec<[f64; 5]> = (0..1024)
        .map(|k| std::array::from_fn(|j| x5[((k * 14) % 15_000, j)] + 1e-3 * k as f64))
        .collect();
    let mut k = 0;
    c.bench_function("lwr_predict_30_fields_d5", |b| {
        b.iter(|| {
            k = (k + 1) % queries.len();
            model.predict(black_box(&queries[k]))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! `predict` of the fitted models must not allocate: it runs inside control loops.

use std::alloc::System;

use faer::Mat;
use forcegen_regress::{Centres, LinearRegression, Lwr, LwrParams, Predict};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

// One test function only: the counters are global, and a second test running on another
// thread would allocate inside our measured region.
#[test]
fn predict_does_not_allocate() {
    let n = 300;
    let x = Mat::from_fn(n, 5, |i, j| ((i * (j + 3)) % 17) as f64 * 0.1 + j as f64);
    let y: Vec<f64> =
        (0..n).map(|i| (x[(i, 0)] * 1.3).sin() + x[(i, 2)] - 0.2 * x[(i, 4)]).collect();
    let lr = LinearRegression.fit(x.as_ref(), &y).unwrap();
    let lwr = Lwr::new(LwrParams::default().fields(10)).fit(x.as_ref(), &y).unwrap();
    let odd = Lwr::new(
        LwrParams::default().odd(true).centres(Centres::Explicit { raw: vec![vec![1.0; 5]] }),
    )
    .fit(x.as_ref(), &y)
    .unwrap();
    let queries: Vec<[f64; 5]> =
        (0..50).map(|k| std::array::from_fn(|j| x[(k * 5, j)] + 0.01 * k as f64)).collect();
    // Far outside the data every weight underflows and the nearest-field branch answers.
    let far = [1e6; 5];

    let region = Region::new(GLOBAL);
    let mut acc = 0.0;
    for q in &queries {
        acc += lr.predict(q) + lwr.predict(q) + odd.predict(q) + lwr.max_weight(q);
    }
    acc += lwr.predict(&far) + odd.predict(&far);
    let stats = region.change();

    assert!(acc.is_finite());
    assert_eq!(stats.allocations, 0, "{stats:?}");
    assert_eq!(stats.reallocations, 0, "{stats:?}");
}

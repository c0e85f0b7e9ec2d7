//! `predict` and `evaluate` of the fitted models must not allocate: they run inside control
//! loops.

use std::alloc::System;

use faer::Mat;
use forcegen_regress::{Centres, Dataset, Fit, LrParams, LwprParams, LwrParams, Predict};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

// One test function only: the counters are global, and a second test running on another
// thread would allocate inside our measured region.
#[test]
fn predict_and_evaluate_do_not_allocate() {
    let n = 300;
    let x = Mat::from_fn(n, 5, |i, j| ((i * (j + 3)) % 17) as f64 * 0.1 + j as f64);
    let y: Vec<f64> =
        (0..n).map(|i| (x[(i, 0)] * 1.3).sin() + x[(i, 2)] - 0.2 * x[(i, 4)]).collect();
    let data = Dataset::new(x.as_ref(), &y).unwrap();
    let lr = LrParams::default().fit(&data).unwrap();
    let lwr = LwrParams::default().fields(10).fit(&data).unwrap();
    let odd = LwrParams::default()
        .odd(true)
        .centres(Centres::Explicit { raw: vec![vec![1.0; 5]] })
        .fit(&data)
        .unwrap();
    let lwpr = LwprParams::default().epochs(3).fit(&data).unwrap();
    let queries: Vec<[f64; 5]> =
        (0..50).map(|k| std::array::from_fn(|j| x[(k * 5, j)] + 0.01 * k as f64)).collect();
    // Far outside the data every weight underflows and the fallbacks answer.
    let far = [1e6; 5];

    // The fits run on rayon's pool, whose threads start when it is first used and may
    // still be allocating for themselves: every one of them has run this closure, and so
    // is idle, before the region opens.
    rayon::broadcast(|_| ());
    let region = Region::new(GLOBAL);
    let mut acc = 0.0;
    let mut supported = 0;
    for q in queries.iter().chain([&far]) {
        acc += lr.predict(q) + lwr.predict(q) + odd.predict(q) + lwr.max_weight(q);
        acc += lwpr.predict(q) + lwpr.predict_with_confidence(q).0;
        for p in [lr.evaluate(q), lwr.evaluate(q), odd.evaluate(q), lwpr.evaluate(q)] {
            acc += p.value;
            supported += usize::from(p.supported);
        }
    }
    let stats = region.change();

    assert!(acc.is_finite());
    // LR is always supported; far away neither LWR model nor LWPR is.
    assert!((51..4 * 51 - 3).contains(&supported), "{supported}");
    assert!(!lwr.evaluate(&far).supported && !odd.evaluate(&far).supported);
    assert!(!lwpr.evaluate(&far).supported);
    assert_eq!(stats.allocations, 0, "{stats:?}");
    assert_eq!(stats.reallocations, 0, "{stats:?}");
}

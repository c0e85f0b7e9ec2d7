//! `predict` and `predict_tracked` never allocate: a counting global allocator.

mod common;

use std::alloc::System;

use forcegen_generalize::{Cursor, Method, PolicyParams};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

// One test function only: the counters are global, and a test on another thread would
// allocate inside the measured region.
#[test]
fn predict_and_predict_tracked_do_not_allocate() {
    let demos = common::rich_demos(3, 120, 21, |i, s| s[0] * s[1] + (s[2] + i as f64).sin() + s[3]);
    let query = common::rich_demos(1, 120, 22, |_, _| 0.0);
    for method in Method::ALL {
        let policy = PolicyParams::new(method).check().unwrap().fit_aligned(&demos).unwrap();
        // The fit runs on rayon's pool, whose threads start when it is first used and may
        // still be allocating for themselves: every one of them has run this closure, and
        // so is idle, before the region opens.
        rayon::broadcast(|_| ());
        let s = policy.layout().inputs(0, query[0].trajectory()).unwrap();
        let ax = policy.axis(0).unwrap();
        let mut cursor = Cursor::default();
        let mut sum = 0.0;
        let mut state = policy.step_state();
        let tr = query[0].trajectory();
        let region = Region::new(GLOBAL);
        for r in 0..s.rows {
            sum += ax.predict_unchecked(s.row(r));
            sum += ax.predict_tracked_unchecked(s.row(r), &mut cursor);
            sum += ax.query_tracked_unchecked(s.row(r), &mut cursor).force;
            let k = r;
            policy
                .step(
                    &[tr.position(0)[k], tr.position(1)[k]],
                    &[tr.velocity(0)[k], tr.velocity(1)[k]],
                    &[tr.acceleration(0)[k], tr.acceleration(1)[k]],
                    &mut state,
                )
                .unwrap();
            sum += state.outputs()[1].force;
        }
        let stats = region.change();
        assert!(sum.is_finite());
        assert_eq!(stats.allocations + stats.reallocations, 0, "{method}: {stats:?}");
    }
}

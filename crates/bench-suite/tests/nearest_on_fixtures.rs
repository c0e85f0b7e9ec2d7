//! Eq. 9's tree search against the exhaustive scan on the real data: the committed
//! fixtures aligned onto demonstration 3, queried along every test case's desired
//! trajectory. Here the nearest point of `s_av` jumps hundreds of indices between
//! consecutive queries and many points are nearly equidistant, the conditions under which
//! a pruning mistake would show.

use std::path::PathBuf;

use forcegen_bench_suite::{CASES, SuiteConfig, desired_trajectory, load_fixtures};
use generalize::{Cursor, Method, NearestMetric, PolicyParams};

#[test]
fn tracked_and_tree_search_equal_the_exhaustive_scan_on_every_case() {
    let fixtures = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let raw: Vec<_> =
        load_fixtures(&fixtures).unwrap().into_iter().map(|f| f.demonstration).collect();
    let aligned =
        align::align_demonstrations(&raw, align::Reference::Index(2), &Default::default())
            .unwrap()
            .demonstrations;
    let reference = &raw[2];
    let axes = reference.axes().to_vec();
    let positions: Vec<Vec<f64>> =
        (0..axes.len()).map(|i| reference.trajectory().position(i).to_vec()).collect();
    let savgol = SuiteConfig::new(&fixtures).savgol;
    for metric in [NearestMetric::Raw, NearestMetric::Standardized] {
        let mut opts = PolicyParams::new(Method::Gwdl);
        opts = opts.nearest(metric);
        let policy = opts.clone().check().unwrap().fit_aligned(&aligned).unwrap();
        let mut jumps = 0usize;
        for case in CASES {
            let desired =
                desired_trajectory(case, &axes, reference.t(), &positions, &savgol).unwrap();
            for axis in 0..axes.len() {
                let path = policy.axis(axis).unwrap().average_path();
                let s = policy.layout().inputs(axis, &desired).unwrap();
                let mut cursor = Cursor::default();
                let mut previous = 0;
                for r in 0..s.rows {
                    let tracked = path.nearest_tracked(s.row(r), &mut cursor);
                    jumps += usize::from(tracked.abs_diff(previous) > 100);
                    previous = tracked;
                    // The scan costs N distances; every 10th query keeps the test short
                    // while the cursor still follows every query.
                    if r % 10 == 0 {
                        let want = path.nearest_exhaustive(s.row(r));
                        assert_eq!(tracked, want, "{metric} {} axis {axis} query {r}", case.name);
                        assert_eq!(path.nearest(s.row(r)), want);
                    }
                }
            }
        }
        // The property the test relies on: the answer does jump along these queries.
        assert!(jumps > 100, "{metric}: only {jumps} jumps of more than 100 indices");
    }
}

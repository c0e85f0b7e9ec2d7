//! The outlier check raises nothing on the plant's own demonstrations, plunge and stop
//! transients included, whichever way the derivatives are obtained.

use forcegen_motion::{
    DataWarning, DerivativeMode, Quantity, ReadOptions, find_outliers, outlier_fence,
    read_demonstration,
};

fn fixtures(derivatives: DerivativeMode) -> Vec<forcegen_motion::Demonstration> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let opts = ReadOptions { derivatives, ..Default::default() };
    (1..=3).map(|k| read_demonstration(&dir.join(format!("demo{k}.csv")), &opts).unwrap()).collect()
}

const ALL: [Quantity; 4] =
    [Quantity::Length, Quantity::Velocity, Quantity::Acceleration, Quantity::Force];

#[test]
fn the_fixtures_have_no_outlier_on_any_channel() {
    for mode in [DerivativeMode::Recompute, DerivativeMode::Logged] {
        let demos = fixtures(mode);
        let w = find_outliers(&demos, &ALL);
        assert!(w.is_empty(), "{mode}: {w:?}");
        // How close the extremes come to the fence, in spans of the quantiles (printed
        // with --nocapture; docs/decisions/0068-outlier-fence.md quotes them).
        for i in 0..2 {
            for q in ALL {
                let pooled: Vec<f64> = demos
                    .iter()
                    .flat_map(|d| match q {
                        Quantity::Length => d.trajectory().position(i).to_vec(),
                        Quantity::Velocity => d.trajectory().velocity(i).to_vec(),
                        Quantity::Acceleration => d.trajectory().acceleration(i).to_vec(),
                        _ => d.force(i).to_vec(),
                    })
                    .collect();
                let (lo, hi) = outlier_fence(&pooled).unwrap();
                let span = (hi - lo) / (1.0 + 2.0 * forcegen_motion::OUTLIER_FENCE_SPANS);
                let (qlo, qhi) = (lo + 3.0 * span, hi - 3.0 * span);
                let (mn, mx) = pooled
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
                println!(
                    "{mode} axis {i} {}: extremes {:.3} / {:.3} spans beyond the quantiles",
                    q.role(),
                    (qlo - mn) / span,
                    (mx - qhi) / span
                );
            }
        }
    }
}

#[test]
fn one_wild_row_in_demo1_is_found() {
    let mut demos = fixtures(DerivativeMode::Recompute);
    let d = &demos[0];
    let mut f: Vec<Vec<f64>> = (0..2).map(|i| d.force(i).to_vec()).collect();
    f[0][1234] = 1e99;
    demos[0] = forcegen_motion::Demonstration::new(d.trajectory().clone(), f).unwrap();
    let w = find_outliers(&demos, &ALL);
    assert!(
        matches!(&w[..], [DataWarning::Outlier { demonstration: 0, sample: 1234, value, .. }] if *value == 1e99),
        "{w:?}"
    );
}

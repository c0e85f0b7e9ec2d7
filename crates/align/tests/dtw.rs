//! Every fast path against a brute-force O(nm) dynamic program, plus the invariants of DTW.

use forcegen_align::{DtwOptions, Error, Normalization, dtw, dtw_distance, lb_keogh};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Z-scores (ddof 0; a constant channel, spread ≤ 1e-12 · |mean|, only shifted) and
/// weights, written straight from the definitions, independent of the crate's code.
fn normalize(series: &[&[f64]], c: usize, opts: &DtwOptions) -> Vec<Vec<f64>> {
    let stats = |set: &[&[f64]], k: usize| {
        let vals: Vec<f64> =
            set.iter().flat_map(|s| s.iter().skip(k).step_by(c)).copied().collect();
        let mean = vals.iter().sum::<f64>() / vals.len() as f64;
        let var = vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / vals.len() as f64;
        (mean, var.sqrt())
    };
    series
        .iter()
        .map(|s| {
            let mut out = s.to_vec();
            for k in 0..c {
                let (mean, std) = match opts.normalization {
                    Normalization::None => (0.0, 1.0),
                    Normalization::PerSeries => stats(&[s], k),
                    Normalization::Pooled => stats(series, k),
                };
                let w = opts.weights.as_ref().map_or(1.0, |w| w[k]).sqrt();
                for v in out.iter_mut().skip(k).step_by(c) {
                    let constant = !(std > 1e-12 * mean.abs() && std > 0.0);
                    *v = if constant { (*v - mean) * w } else { (*v - mean) / std * w };
                }
            }
            out
        })
        .collect()
}

struct Brute {
    cost: f64,
    path: Vec<(usize, usize)>,
    local: Vec<Vec<f64>>,
}

fn brute(a: &[f64], b: &[f64], c: usize, opts: &DtwOptions) -> Brute {
    let p = normalize(&[a, b], c, opts);
    let (n, m) = (a.len() / c, b.len() / c);
    let inside = |i: usize, j: usize| match opts.band {
        None => true,
        Some(w) => {
            let d = j as i64 - i as i64;
            let (w, n, m) = (w as i64, n as i64, m as i64);
            -w - (n - m).max(0) <= d && d <= w + (m - n).max(0)
        }
    };
    let local: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..m)
                .map(|j| (0..c).map(|k| (p[0][i * c + k] - p[1][j * c + k]).powi(2)).sum())
                .collect()
        })
        .collect();
    let mut d = vec![vec![f64::INFINITY; m]; n];
    for i in 0..n {
        for j in 0..m {
            if !inside(i, j) {
                continue;
            }
            let best = if i == 0 && j == 0 {
                0.0
            } else {
                let get = |i: Option<usize>, j: Option<usize>| match (i, j) {
                    (Some(i), Some(j)) => d[i][j],
                    _ => f64::INFINITY,
                };
                let (im, jm) = (i.checked_sub(1), j.checked_sub(1));
                get(im, jm).min(get(im, Some(j))).min(get(Some(i), jm))
            };
            d[i][j] = local[i][j] + best;
        }
    }
    let (mut i, mut j) = (n - 1, m - 1);
    let mut path = vec![(i, j)];
    while (i, j) != (0, 0) {
        let at = |i: usize, j: usize| d[i][j];
        let diag = if i > 0 && j > 0 { at(i - 1, j - 1) } else { f64::INFINITY };
        let up = if i > 0 { at(i - 1, j) } else { f64::INFINITY };
        let left = if j > 0 { at(i, j - 1) } else { f64::INFINITY };
        if diag <= up && diag <= left {
            i -= 1;
            j -= 1;
        } else if up <= left {
            i -= 1;
        } else {
            j -= 1;
        }
        path.push((i, j));
    }
    path.reverse();
    Brute { cost: d[n - 1][m - 1], path, local }
}

fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-9 * (1.0 + x.abs().max(y.abs()))
}

fn check_path(path: &[(usize, usize)], n: usize, m: usize) {
    assert_eq!(path.first(), Some(&(0, 0)));
    assert_eq!(path.last(), Some(&(n - 1, m - 1)));
    for w in path.windows(2) {
        let step = (w[1].0 - w[0].0, w[1].1 - w[0].1);
        assert!(matches!(step, (1, 1) | (1, 0) | (0, 1)), "bad step {w:?}");
    }
}

fn series(rng: &mut ChaCha8Rng, n: usize, c: usize) -> Vec<f64> {
    (0..n * c).map(|_| rng.random_range(-3.0..3.0)).collect()
}

fn options(rng: &mut ChaCha8Rng, c: usize, band: Option<usize>) -> DtwOptions {
    let normalization = [Normalization::None, Normalization::PerSeries, Normalization::Pooled]
        [rng.random_range(0..3)];
    let weights =
        rng.random_bool(0.5).then(|| (0..c).map(|_| rng.random_range(0.0..2.0)).collect());
    DtwOptions { band, normalization, weights, upper_bound: None, ..Default::default() }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fast_paths_match_brute_force(
        n in 1usize..60, m in 1usize..60, c in 1usize..=6,
        band in proptest::option::of(0usize..12), seed in any::<u64>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (a, b) = (series(&mut rng, n, c), series(&mut rng, m, c));
        let opts = options(&mut rng, c, band);
        let want = brute(&a, &b, c, &opts);
        let got = dtw(&a, &b, c, &opts).unwrap();
        prop_assert!(close(got.cost, want.cost), "{} vs {}", got.cost, want.cost);
        prop_assert_eq!(got.distance, got.cost.sqrt());
        check_path(&got.path, n, m);
        let along: f64 = got.path.iter().map(|&(i, j)| want.local[i][j]).sum();
        prop_assert!(close(along, want.cost), "path cost {} vs optimum {}", along, want.cost);
        if opts.normalization == Normalization::None && opts.weights.is_none() {
            prop_assert_eq!(&got.path, &want.path);
        }
        let d = dtw_distance(&a, &b, c, &opts).unwrap().unwrap();
        prop_assert!(close(d, want.cost.sqrt()), "{} vs {}", d, want.cost.sqrt());
        // Early abandoning: a bound at the distance keeps it, one below abandons.
        let at = DtwOptions { upper_bound: Some(d), ..opts.clone() };
        prop_assert_eq!(dtw_distance(&a, &b, c, &at).unwrap(), Some(d));
        if d > 0.0 {
            let below = DtwOptions { upper_bound: Some(d * 0.999), ..opts.clone() };
            prop_assert_eq!(dtw_distance(&a, &b, c, &below).unwrap(), None);
        }
    }

    #[test]
    fn symmetric_and_banded_at_least_full(
        n in 1usize..60, m in 1usize..60, c in 1usize..=6, w in 0usize..10, seed in any::<u64>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (a, b) = (series(&mut rng, n, c), series(&mut rng, m, c));
        let full = options(&mut rng, c, None);
        let banded = DtwOptions { band: Some(w), ..full.clone() };
        let ab = dtw_distance(&a, &b, c, &banded).unwrap().unwrap();
        let ba = dtw_distance(&b, &a, c, &banded).unwrap().unwrap();
        // Pooled statistics sum a and b in another order when swapped: equal to rounding.
        if full.normalization == Normalization::Pooled {
            prop_assert!(close(ab, ba), "{} vs {}", ab, ba);
        } else {
            prop_assert_eq!(ab, ba);
        }
        let pab = dtw(&a, &b, c, &banded).unwrap();
        let pba = dtw(&b, &a, c, &banded).unwrap();
        prop_assert!(close(pab.cost, pba.cost));
        let f = dtw_distance(&a, &b, c, &full).unwrap().unwrap();
        prop_assert!(ab >= f, "banded {} < full {}", ab, f);
    }

    #[test]
    fn lb_keogh_is_below_banded_dtw(
        n in 1usize..60, c in 1usize..=6, r in 0usize..12, seed in any::<u64>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (a, b) = (series(&mut rng, n, c), series(&mut rng, n, c));
        let opts = options(&mut rng, c, Some(r));
        let lb = lb_keogh(&a, &b, c, r, &opts).unwrap();
        let d = dtw_distance(&a, &b, c, &opts).unwrap().unwrap();
        prop_assert!(lb <= d * (1.0 + 1e-12) + 1e-12, "lb {} > dtw {}", lb, d);
    }

    #[test]
    fn time_warped_copy_is_at_zero_and_the_path_recovers_the_warp(
        len in 2usize..30, c in 1usize..=6, seed in any::<u64>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let base = series(&mut rng, len, c);
        // Non-decreasing maps onto every base index: repeats stretch time.
        let warp = |rng: &mut ChaCha8Rng| -> Vec<usize> {
            (0..len).flat_map(|k| std::iter::repeat_n(k, rng.random_range(1..4))).collect()
        };
        let (u, v) = (warp(&mut rng), warp(&mut rng));
        let take = |idx: &[usize]| -> Vec<f64> {
            idx.iter().flat_map(|&k| base[k * c..(k + 1) * c].to_vec()).collect()
        };
        let (a, b) = (take(&u), take(&v));
        let al = dtw(&a, &b, c, &DtwOptions::default()).unwrap();
        prop_assert_eq!(al.distance, 0.0);
        for &(i, j) in &al.path {
            prop_assert_eq!(u[i], v[j], "pair ({}, {}) matches different base samples", i, j);
        }
        prop_assert_eq!(dtw(&a, &a, c, &DtwOptions::default()).unwrap().distance, 0.0);
        let self_path = dtw(&a, &a, c, &DtwOptions::default()).unwrap().path;
        prop_assert!(self_path.iter().all(|&(i, j)| i == j));
    }
}

#[test]
fn distance_of_a_series_with_itself_is_zero_under_every_option() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let a = series(&mut rng, 40, 3);
    for normalization in [Normalization::None, Normalization::PerSeries, Normalization::Pooled] {
        for band in [None, Some(0), Some(5)] {
            let opts = DtwOptions { band, normalization, ..Default::default() };
            assert_eq!(dtw_distance(&a, &a, 3, &opts).unwrap(), Some(0.0));
        }
    }
}

#[test]
fn input_errors_are_typed_and_carry_the_sizes() {
    let o = DtwOptions::default();
    let e = dtw(&[], &[1.0], 1, &o).unwrap_err();
    assert!(matches!(e, Error::EmptySeries { .. }) && e.to_string().contains("`a`"), "{e}");
    let e = dtw_distance(&[1.0, 2.0], &[1.0, 2.0, 3.0], 2, &o).unwrap_err();
    assert!(matches!(e, Error::Ragged { len: 3, channels: 2, .. }), "{e}");
    let e = dtw(&[1.0, f64::INFINITY], &[1.0], 1, &o).unwrap_err();
    assert!(matches!(e, Error::NonFinite { row: 1, channel: 0, .. }), "{e}");
    let e = lb_keogh(&[1.0, 2.0, 3.0], &[1.0, 2.0], 1, 2, &o).unwrap_err();
    assert!(e.to_string().contains("3 samples") && e.to_string().contains("has 2"), "{e}");
    let w = DtwOptions { weights: Some(vec![1.0]), ..Default::default() };
    let e = dtw(&[1.0, 2.0], &[1.0, 2.0], 2, &w).unwrap_err();
    assert!(matches!(e, Error::WeightsLength { found: 1, channels: 2 }), "{e}");
    let nan = DtwOptions { upper_bound: Some(f64::NAN), ..Default::default() };
    assert!(matches!(dtw_distance(&[1.0], &[1.0], 1, &nan), Err(Error::InvalidParameter { .. })));
    let huge = [1e300, -1e300];
    assert!(matches!(dtw(&huge, &[-1e300, 1e300], 1, &o), Err(Error::Overflow { .. })));
}

#[test]
fn wide_series_use_the_generic_kernel_correctly() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for c in [9, 13] {
        for band in [None, Some(3)] {
            let (n, m) = (rng.random_range(1..40), rng.random_range(1..40));
            let (a, b) = (series(&mut rng, n, c), series(&mut rng, m, c));
            let opts = options(&mut rng, c, band);
            let want = brute(&a, &b, c, &opts);
            let got = dtw(&a, &b, c, &opts).unwrap();
            assert!(close(got.cost, want.cost), "c = {c}: {} vs {}", got.cost, want.cost);
            check_path(&got.path, n, m);
            let d = dtw_distance(&a, &b, c, &opts).unwrap().unwrap();
            assert!(close(d * d, want.cost));
        }
    }
}

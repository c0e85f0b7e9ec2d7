//! LR, WLS, LWR and the standardizer: analytic cases, properties and bad input.

use faer::Mat;
use forcegen_regress::{
    Centres, Dataset, Error, Fit, LinearModel, LrParams, LwrModel, LwrParams, ParamGuard, Predict,
    Result, Standardizer, WlsParams,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn lr(x: &Mat<f64>, y: &[f64]) -> Result<LinearModel> {
    LrParams::default().fit(&Dataset::new(x.as_ref(), y)?)
}

fn wls(params: &WlsParams, x: &Mat<f64>, y: &[f64], w: &[f64]) -> Result<LinearModel> {
    params.fit(&Dataset::new(x.as_ref(), y)?.with_weights(w)?)
}

fn lwr(params: LwrParams, x: &Mat<f64>, y: &[f64]) -> Result<LwrModel> {
    params.check()?.fit(&Dataset::new(x.as_ref(), y)?)
}

/// A deterministic, irregular design: n rows of p inputs in roughly [−2, 2].
fn design(n: usize, p: usize) -> Mat<f64> {
    Mat::from_fn(n, p, |i, j| {
        let t = (i as f64 + 0.5) * (0.618_033_988_75 + 0.1 * j as f64);
        2.0 * (t.fract() * 2.0 - 1.0) + 0.3 * ((i * (j + 2)) as f64).sin()
    })
}

fn linear(x: &Mat<f64>, b: &[f64], c: f64) -> Vec<f64> {
    (0..x.nrows()).map(|i| c + (0..x.ncols()).map(|j| b[j] * x[(i, j)]).sum::<f64>()).collect()
}

fn row(x: &Mat<f64>, i: usize) -> Vec<f64> {
    (0..x.ncols()).map(|j| x[(i, j)]).collect()
}

#[test]
fn lr_through_exact_points_recovers_the_coefficients() {
    let x = design(12, 3);
    let b = [1.5, -2.0, 0.25];
    let y = linear(&x, &b, 4.0);
    let m = lr(&x, &y).unwrap();
    for (got, want) in m.slopes().iter().zip(b) {
        assert!((got - want).abs() < 1e-12, "{m:?}");
    }
    assert!((m.intercept() - 4.0).abs() < 1e-12, "{m:?}");
    assert!((m.predict(&[1.0, 1.0, 1.0]) - 3.75).abs() < 1e-12);
}

#[test]
fn a_zero_weight_row_does_not_change_wls() {
    let x = design(15, 2);
    let y: Vec<f64> = (0..15).map(|i| (i as f64 * 0.7).cos() + x[(i, 0)]).collect();
    let w: Vec<f64> = (0..15).map(|i| 0.5 + (i % 4) as f64).collect();
    let params = WlsParams::default().ridge(0.1);
    let base = wls(&params, &x, &y, &w).unwrap();
    // The same data with a wild extra row of weight 0 in the middle.
    let x2 = Mat::from_fn(16, 2, |i, j| match i.cmp(&7) {
        std::cmp::Ordering::Less => x[(i, j)],
        std::cmp::Ordering::Equal => 1e6,
        std::cmp::Ordering::Greater => x[(i - 1, j)],
    });
    let mut y2 = y.clone();
    y2.insert(7, -1e9);
    let mut w2 = w.clone();
    w2.insert(7, 0.0);
    assert_eq!(wls(&params, &x2, &y2, &w2).unwrap(), base);
}

#[test]
fn wls_with_unit_weights_is_lr() {
    let x = design(30, 3);
    let y: Vec<f64> = (0..30).map(|i| (i as f64).sqrt() - x[(i, 1)]).collect();
    let a = lr(&x, &y).unwrap();
    let b = wls(&WlsParams::default(), &x, &y, &[1.0; 30]).unwrap();
    for (u, v) in a.slopes().iter().zip(b.slopes()) {
        assert!((u - v).abs() < 1e-12);
    }
}

#[test]
fn lwr_with_ridge_zero_reproduces_linear_functions() {
    let x = design(120, 3);
    let b = [0.7, -1.2, 2.5];
    let y = linear(&x, &b, -3.0);
    let queries = design(25, 3);
    let mut tested = 0;
    for fields in [1, 2, 5, 12, 30] {
        for bandwidth in [0.3, 0.7, 1.0, 3.0] {
            let params = LwrParams::default().fields(fields).bandwidth(bandwidth).ridge(0.0);
            let m = match lwr(params, &x, &y) {
                Ok(m) if m.skipped_fields().is_empty() => m,
                _ => continue,
            };
            tested += 1;
            for i in 0..queries.nrows() {
                let q = row(&queries, i);
                let want = -3.0 + b.iter().zip(&q).map(|(b, q)| b * q).sum::<f64>();
                let got = m.predict(&q);
                assert!(
                    (got - want).abs() <= 1e-8 * want.abs().max(1.0),
                    "M = {fields}, σ = {bandwidth}: {got} vs {want}"
                );
            }
        }
    }
    assert!(tested >= 12, "only {tested} (M, σ) pairs had every field usable");
}

#[test]
fn one_wide_lwr_field_is_lr() {
    let x = design(60, 2);
    let y: Vec<f64> = (0..60).map(|i| (x[(i, 0)] * 2.0).sin() + x[(i, 1)].powi(2)).collect();
    let lr = lr(&x, &y).unwrap();
    let lwr = lwr(LwrParams::default().fields(1).bandwidth(1e6).ridge(0.0), &x, &y).unwrap();
    assert_eq!(lwr.n_receptive_fields(), 1);
    for i in 0..60 {
        let q = row(&x, i);
        let (a, b) = (lr.predict(&q), lwr.predict(&q));
        assert!((a - b).abs() <= 1e-8 * a.abs().max(1.0), "row {i}: LR {a}, LWR {b}");
    }
}

#[test]
fn lwr_follows_a_curve_that_lr_cannot() {
    let x = Mat::from_fn(200, 1, |i, _| i as f64 * 0.05);
    let y: Vec<f64> = (0..200).map(|i| (x[(i, 0)]).sin()).collect();
    let m = lwr(LwrParams::default().fields(30).bandwidth(0.1), &x, &y).unwrap();
    let lr = lr(&x, &y).unwrap();
    let err =
        |f: &dyn Fn(f64) -> f64| (0..200).map(|i| (f(x[(i, 0)]) - y[i]).abs()).fold(0.0, f64::max);
    let (e_lwr, e_lr) = (err(&|v| m.predict(&[v])), err(&|v| lr.predict(&[v])));
    assert!(e_lwr < 0.05 && e_lr > 0.5, "max error LWR {e_lwr}, LR {e_lr}");
}

#[test]
fn arc_length_centres_span_the_reference_sequence() {
    let x = design(80, 2);
    let y = linear(&x, &[1.0, 1.0], 0.0);
    let seq: Vec<Vec<f64>> = (0..=10).map(|k| vec![-1.0 + 0.2 * k as f64, 0.5]).collect();
    let m = lwr(
        LwrParams::default().fields(6).centres(Centres::ArcLength { sequences: vec![seq] }),
        &x,
        &y,
    )
    .unwrap();
    let s = m.standardizer();
    let c = m.centres_z();
    assert_eq!(c.len(), 6);
    let mut ends = [[0.0; 2]; 2];
    s.transform_into(&[-1.0, 0.5], &mut ends[0]);
    s.transform_into(&[1.0, 0.5], &mut ends[1]);
    assert!((c[0][0] - ends[0][0]).abs() < 1e-12 && (c[5][0] - ends[1][0]).abs() < 1e-12);
    let gaps: Vec<f64> = c.windows(2).map(|w| w[1][0] - w[0][0]).collect();
    assert!(gaps.iter().all(|g| (g - gaps[0]).abs() < 1e-12), "{gaps:?}");
}

#[test]
fn odd_lwr_is_bit_exactly_odd_and_matches_the_free_fit_on_symmetric_data() {
    let half = design(60, 3);
    let f = |v: &[f64]| (v[0] * 1.7).sin() + v[1] * v[2] * v[0] + 0.4 * v[2];
    let x = Mat::from_fn(120, 3, |i, j| if i < 60 { half[(i, j)] } else { -half[(i - 60, j)] });
    let y: Vec<f64> = (0..120).map(|i| f(&row(&x, i))).collect();
    let raw = vec![vec![0.5, 0.2, -0.3], vec![1.2, -0.8, 0.4], vec![0.0, 0.0, 0.0]];
    let odd = lwr(
        LwrParams::default()
            .bandwidth(0.8)
            .odd(true)
            .centres(Centres::Explicit { raw: raw.clone() }),
        &x,
        &y,
    )
    .unwrap();
    assert_eq!(odd.n_receptive_fields(), 6);
    assert_eq!(odd.predict(&[0.0, 0.0, 0.0]), 0.0);
    for i in 0..60 {
        let q = row(&half, i);
        let nq: Vec<f64> = q.iter().map(|v| -v).collect();
        assert_eq!(odd.predict(&q).to_bits(), (-odd.predict(&nq)).to_bits(), "row {i}");
    }
    // Unconstrained, with both halves given and a zero-mean standardizer's data (the set is
    // symmetric, so its mean is zero and its standard deviation is the RMS).
    let both: Vec<Vec<f64>> =
        raw.iter().cloned().chain(raw.iter().map(|c| c.iter().map(|v| -v).collect())).collect();
    let free =
        lwr(LwrParams::default().bandwidth(0.8).centres(Centres::Explicit { raw: both }), &x, &y)
            .unwrap();
    for i in 0..60 {
        let q = row(&x, 2 * i);
        let (a, b) = (odd.predict(&q), free.predict(&q));
        assert!((a - b).abs() <= 1e-9 * a.abs().max(1.0), "row {i}: odd {a}, free {b}");
    }
}

#[test]
fn lwr_model_round_trips_through_serde() {
    let x = design(50, 2);
    let y: Vec<f64> = (0..50).map(|i| x[(i, 0)].exp()).collect();
    let m = lwr(LwrParams::default().fields(5), &x, &y).unwrap();
    let bytes = postcard::to_allocvec(&m).unwrap();
    let back: forcegen_regress::LwrModel = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(back, m);
    let text = serde_json::to_string(&m).unwrap();
    assert_eq!(back.predict(&[0.1, 0.2]), m.predict(&[0.1, 0.2]));
    assert!(
        serde_json::from_str::<forcegen_regress::LwrModel>(
            &text.replace("\"slopes\":[", "\"slopes\":[1.0,")
        )
        .is_err()
    );
}

// ---------------------------------------------------------------- bad input

#[test]
fn nan_in_inputs_or_targets_is_located() {
    let mut x = design(10, 2);
    let y = vec![1.0; 10];
    x[(3, 1)] = f64::NAN;
    for e in [
        lr(&x, &y).unwrap_err(),
        lwr(LwrParams::default(), &x, &y).unwrap_err(),
        wls(&WlsParams::default(), &x, &y, &[1.0; 10]).unwrap_err(),
    ] {
        assert!(matches!(e, Error::NonFinite { what: "inputs", row: 3, column: 1, .. }), "{e}");
        assert!(e.to_string().contains("row 3, column 1"), "{e}");
    }
    let x = design(10, 2);
    let mut y = vec![1.0; 10];
    y[7] = f64::INFINITY;
    let e = lr(&x, &y).unwrap_err();
    assert!(matches!(e, Error::NonFinite { what: "targets", row: 7, .. }), "{e}");
}

#[test]
fn mismatched_rows_are_an_error() {
    let x = design(10, 2);
    let e = lr(&x, &[1.0; 9]).unwrap_err();
    assert!(matches!(e, Error::DimensionMismatch { expected: 10, found: 9, .. }), "{e}");
    let e = wls(&WlsParams::default(), &x, &[1.0; 10], &[1.0; 11]).unwrap_err();
    assert!(matches!(e, Error::DimensionMismatch { expected: 10, found: 11, .. }), "{e}");
}

#[test]
fn fewer_rows_than_parameters_needs_a_ridge() {
    let x = design(3, 3);
    let y = [1.0, 2.0, 3.0];
    let e = lr(&x, &y).unwrap_err();
    assert!(matches!(e, Error::TooFewRows { found: 3, required: 4, .. }), "{e}");
    let w = [1.0, 1.0, 1.0];
    assert!(wls(&WlsParams::default(), &x, &y, &w).is_err());
    let ridged = wls(&WlsParams::default().ridge(1e-3), &x, &y, &w);
    assert!(ridged.is_ok(), "{ridged:?}");
    // Positive weights on only three rows of five is also too few.
    let x = design(5, 3);
    let e = wls(&WlsParams::default(), &x, &[1.0; 5], &[1.0, 0.0, 1.0, 0.0, 1.0]).unwrap_err();
    assert!(matches!(e, Error::TooFewRows { found: 3, required: 4, .. }), "{e}");
    let e = lwr(LwrParams::default().ridge(0.0), &design(3, 3), &y).unwrap_err();
    assert!(matches!(e, Error::NoUsableFields { required: 4, .. }), "{e}");
}

#[test]
fn bad_weights_are_errors() {
    let x = design(8, 1);
    let y = vec![0.0; 8];
    let params = WlsParams::default();
    let e = wls(&params, &x, &y, &[0.0; 8]).unwrap_err();
    assert_eq!(e, Error::ZeroTotalWeight);
    let mut w = vec![1.0; 8];
    w[5] = -0.5;
    let e = wls(&params, &x, &y, &w).unwrap_err();
    assert_eq!(e, Error::NegativeWeight { row: 5, value: -0.5 });
    assert!(e.to_string().contains("row 5"), "{e}");
    w[5] = f64::NAN;
    let e = wls(&params, &x, &y, &w).unwrap_err();
    assert!(matches!(e, Error::NonFinite { what: "weights", row: 5, .. }), "{e}");
}

#[test]
fn predict_checked_rejects_bad_queries() {
    let x = design(10, 2);
    let m = lr(&x, &linear(&x, &[1.0, 2.0], 0.0)).unwrap();
    assert!(matches!(m.predict_checked(&[1.0]), Err(Error::DimensionMismatch { .. })));
    assert!(matches!(m.predict_checked(&[1.0, f64::NAN]), Err(Error::NonFinite { .. })));
    let q = Mat::from_fn(3, 3, |_, _| 0.0);
    assert!(m.predict_batch(q.as_ref()).is_err());
}

#[test]
fn predict_batch_matches_predict_serial_and_parallel() {
    let x = design(200, 2);
    let y: Vec<f64> = (0..200).map(|i| (x[(i, 0)] - x[(i, 1)]).tanh()).collect();
    let m = lwr(LwrParams::default().fields(8), &x, &y).unwrap();
    let q = design(forcegen_regress::PARALLEL_BATCH_THRESHOLD + 10, 2);
    let batch = m.predict_batch(q.as_ref()).unwrap();
    for i in (0..q.nrows()).step_by(97) {
        assert_eq!(batch[i], m.predict(&row(&q, i)));
    }
}

// ---------------------------------------------------------------- properties

fn permuted(x: &Mat<f64>, y: &[f64], seed: u64) -> (Mat<f64>, Vec<f64>) {
    let n = x.nrows();
    let mut order: Vec<usize> = (0..n).collect();
    // A seeded Fisher–Yates shuffle from a small LCG: enough to scramble test rows.
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    for i in (1..n).rev() {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        order.swap(i, (s >> 33) as usize % (i + 1));
    }
    (Mat::from_fn(n, x.ncols(), |i, j| x[(order[i], j)]), order.iter().map(|&i| y[i]).collect())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn lr_recovers_random_linear_coefficients(
        p in 1usize..6,
        extra in 0usize..30,
        seed in 0u64..1000,
        coef in proptest::collection::vec(-5.0f64..5.0, 6),
        intercept in -10.0f64..10.0,
    ) {
        let n = 2 * (p + 1) + extra;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x = Mat::from_fn(n, p, |_, _| rng.random_range(-10.0..10.0));
        let b = &coef[..p];
        let y = linear(&x, b, intercept);
        let m = lr(&x, &y).unwrap();
        let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(intercept.abs()).max(1e-3);
        for (got, want) in m.slopes().iter().zip(b) {
            prop_assert!((got - want).abs() <= 1e-9 * norm, "{:?} vs {:?}", m.slopes(), b);
        }
        prop_assert!((m.intercept() - intercept).abs() <= 1e-9 * norm);
    }

    #[test]
    fn predictions_do_not_depend_on_row_order(seed in 0u64..1000) {
        let x = design(60, 2);
        let y: Vec<f64> = (0..60).map(|i| (x[(i, 0)] * 1.5).sin() + 0.3 * x[(i, 1)]).collect();
        let (xp, yp) = permuted(&x, &y, seed);
        let params = LwrParams::default().fields(6).bandwidth(0.7);
        let a = lwr(params.clone(), &x, &y).unwrap();
        let b = lwr(params, &xp, &yp).unwrap();
        let la = lr(&x, &y).unwrap();
        let lb = lr(&xp, &yp).unwrap();
        for i in 0..20 {
            let q = row(&x, i * 3);
            let (u, v) = (a.predict(&q), b.predict(&q));
            prop_assert!((u - v).abs() <= 1e-9 * u.abs().max(1.0), "LWR {} vs {}", u, v);
            let (u, v) = (la.predict(&q), lb.predict(&q));
            prop_assert!((u - v).abs() <= 1e-12 * u.abs().max(1.0), "LR {} vs {}", u, v);
        }
    }

    #[test]
    fn standardizer_round_trips(
        cols in proptest::collection::vec((-1e3f64..1e3, 1e-3f64..1e3), 1..6),
        n in 2usize..40,
    ) {
        let x = Mat::from_fn(n, cols.len(), |i, j| {
            cols[j].0 + cols[j].1 * (((i * 7 + j * 3) % 11) as f64 - 5.0)
        });
        let s = Standardizer::fit(x.as_ref()).unwrap();
        let z = s.transform(x.as_ref());
        let (mut zi, mut xi) = (vec![0.0; cols.len()], vec![0.0; cols.len()]);
        for i in 0..n {
            let r = row(&x, i);
            s.transform_into(&r, &mut zi);
            s.inverse_into(&zi, &mut xi);
            for j in 0..cols.len() {
                prop_assert_eq!(zi[j], z[(i, j)]);
                prop_assert!((xi[j] - r[j]).abs() <= 1e-12 * (r[j].abs() + s.scale()[j]));
            }
        }
        for j in 0..cols.len() {
            let mean = z.col(j).iter().sum::<f64>() / n as f64;
            let var = z.col(j).iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
            prop_assert!(mean.abs() < 1e-9);
            prop_assert!((var - 1.0).abs() < 1e-9 || var == 0.0);
        }
    }
}

#[test]
fn evaluate_is_predict_with_support() {
    let x = design(80, 2);
    let y: Vec<f64> = (0..80).map(|i| (x[(i, 0)] * 1.3).sin() - x[(i, 1)]).collect();
    let plain = lwr(LwrParams::default().fields(6).bandwidth(0.5), &x, &y).unwrap();
    let odd = lwr(
        LwrParams::default().odd(true).centres(Centres::Explicit { raw: vec![vec![0.5, 0.5]] }),
        &x,
        &y,
    )
    .unwrap();
    let linear = lr(&x, &y).unwrap();
    // From inside the data out to 1e4 standard deviations.
    for k in 0..40 {
        let q = [0.3 * 1.35f64.powi(k), -0.2 * 1.35f64.powi(k)];
        for m in [&plain as &dyn Predict, &odd, &linear] {
            let e = m.evaluate(&q);
            assert_eq!(e.value.to_bits(), m.predict(&q).to_bits(), "k = {k}");
        }
        // Support is exactly "some receptive field weighs at least LWR_MIN_WEIGHT".
        for m in [&plain, &odd] {
            assert_eq!(
                m.evaluate(&q).supported,
                m.max_weight(&q) >= forcegen_regress::LWR_MIN_WEIGHT
            );
        }
        assert!(linear.evaluate(&q).supported);
    }
    assert!(plain.evaluate(&[0.0, 0.0]).supported && !plain.evaluate(&[1e4, 1e4]).supported);
}

/// Receptive fields are accumulated several to a pass over the data; each field's local
/// model must be, bit for bit, the one it gets when fitted alone, wherever it sits in a
/// pass (11 fields: a full pass and a partial one), including a field so far from the
/// data that it is skipped.
#[test]
fn a_fields_fit_does_not_depend_on_the_fields_fitted_beside_it() {
    let x = design(700, 3);
    let y: Vec<f64> = (0..700).map(|i| (x[(i, 0)] * x[(i, 1)]).sin() + 0.3 * x[(i, 2)]).collect();
    let mut centres: Vec<Vec<f64>> = (0..10).map(|k| row(&x, 63 * k + 5)).collect();
    centres.insert(4, vec![40.0, -40.0, 40.0]);
    let params = LwrParams::default().bandwidth(0.7);
    let all =
        lwr(params.clone().centres(Centres::Explicit { raw: centres.clone() }), &x, &y).unwrap();
    assert_eq!(all.skipped_fields().len(), 1);
    assert_eq!(all.skipped_fields()[0].index, 4);
    let together = all.local_models();
    let alone: Vec<(Vec<f64>, f64)> = centres
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != 4)
        .map(|(_, c)| {
            let one =
                lwr(params.clone().centres(Centres::Explicit { raw: vec![c.clone()] }), &x, &y)
                    .unwrap();
            one.local_models().remove(0)
        })
        .collect();
    assert_eq!(together.len(), alone.len());
    for (k, (t, a)) in together.iter().zip(&alone).enumerate() {
        let bits =
            |m: &(Vec<f64>, f64)| m.0.iter().chain([&m.1]).map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(t), bits(a), "field {k}: {t:?} together, {a:?} alone");
    }
}

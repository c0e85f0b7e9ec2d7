//! RFWR on the cross function of the LWPR tests, beside LWPR; determinism, incremental
//! training, stored models and input checks.

use faer::Mat;
use forcegen_regress::{
    Dataset, Error, Fit, FitOrder, LwprParams, ParamGuard, Predict, RfwrModel, RfwrParams,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;
use common::{cross, gauss};

/// 500 uniform points of [−1, 1]², targets cross + 0.1·N(0, 1) (the LWPR tests' data).
fn cross_data() -> (Mat<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut x = Mat::zeros(500, 2);
    let mut y = Vec::with_capacity(500);
    for i in 0..500 {
        let (a, b) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        x[(i, 0)] = a;
        x[(i, 1)] = b;
        y.push(cross(a, b) + 0.1 * gauss(&mut rng));
    }
    (x, y)
}

/// RMSE of `predict` against the noise-free cross on a 41 × 41 grid of [−1, 1]².
fn cross_rmse(predict: impl Fn(f64, f64) -> f64) -> f64 {
    let grid: Vec<f64> = (0..41).map(|i| -1.0 + i as f64 * 0.05).collect();
    let mut se = 0.0;
    for &a in &grid {
        for &b in &grid {
            se += (predict(a, b) - cross(a, b)).powi(2);
        }
    }
    (se / (grid.len() * grid.len()) as f64).sqrt()
}

/// The 1-D sine of `tests/lwpr.rs` (`noisy_sine_1d`): 400 uniform points of [−1, 1],
/// targets `sin 3x + 0.1·N(0, 1)`.
fn sine_data() -> (Mat<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut x = Mat::zeros(400, 1);
    let mut y = Vec::with_capacity(400);
    for i in 0..400 {
        let a: f64 = rng.random_range(-1.0..1.0);
        x[(i, 0)] = a;
        y.push((3.0 * a).sin() + 0.1 * gauss(&mut rng));
    }
    (x, y)
}

/// RMSE against the noise-free sine on 201 points of [−0.95, 0.95] (as `noisy_sine_1d`).
fn sine_rmse(predict: impl Fn(f64) -> f64) -> f64 {
    let grid = (0..201).map(|i| -0.95 + 1.9 * i as f64 / 200.0);
    (grid.map(|g| (predict(g) - (3.0 * g).sin()).powi(2)).sum::<f64>() / 201.0).sqrt()
}

/// The LWPR C library (1.2.6, defaults, `lwpr_update` on the same 8000 rows in the same
/// order, `lwpr_predict` with cutoff 0.001) on this data and grid: RMSE 0.0460, 5 fields
/// (docs/methods.md, RFWR).
const LWPR_C_SINE_RMSE: f64 = 0.0460;

/// On LWPR's 1-D sine test, RFWR with its metric adapted is as accurate as the LWPR C
/// library and as LWPR here (measured RMSE 0.0465 against 0.0460 and 0.0460; asserted
/// within 1.25× of both), and better than the fixed metric (measured 0.0694; asserted
/// below 0.75× of it); every metric stays positive.
#[test]
fn sine_rmse_with_an_adapted_metric_matches_lwpr() {
    let (x, y) = sine_data();
    let data = Dataset::new(x.as_ref(), &y).unwrap();
    let order = FitOrder::Shuffled { seed: 2, stream: 0 };
    let lwpr = LwprParams::default().epochs(20).order(order).fit(&data).unwrap();
    let rfwr = RfwrParams::default().epochs(20).order(order).fit(&data).unwrap();
    let fixed = RfwrParams::default().update_d(false).epochs(20).order(order).fit(&data).unwrap();
    let (e_lwpr, e_rfwr, e_fixed) = (
        sine_rmse(|g| lwpr.predict(&[g])),
        sine_rmse(|g| rfwr.predict(&[g])),
        sine_rmse(|g| fixed.predict(&[g])),
    );
    eprintln!(
        "sine: RMSE LWPR C {LWPR_C_SINE_RMSE}, LWPR {e_lwpr:.4} ({} fields), RFWR {e_rfwr:.4} \
         ({} fields), RFWR fixed metric {e_fixed:.4} ({} fields)",
        lwpr.n_receptive_fields(),
        rfwr.n_receptive_fields(),
        fixed.n_receptive_fields()
    );
    assert!(e_rfwr < 1.25 * LWPR_C_SINE_RMSE, "RFWR {e_rfwr} vs LWPR C {LWPR_C_SINE_RMSE}");
    assert!(e_rfwr < 1.25 * e_lwpr, "RFWR {e_rfwr} vs LWPR {e_lwpr}");
    assert!(e_rfwr < 0.75 * e_fixed, "adapted {e_rfwr} vs fixed {e_fixed}");
    let metrics = rfwr.metric_diagonals();
    assert!(metrics.iter().flatten().all(|d| d.is_finite() && *d > 0.0), "{metrics:?}");
    assert!(metrics.iter().flatten().any(|d| *d != 25.0), "the metrics moved: {metrics:?}");
}

const ORDER: FitOrder = FitOrder::Shuffled { seed: 1, stream: 0 };

fn fit_rfwr(params: RfwrParams) -> RfwrModel {
    let (x, y) = cross_data();
    params.epochs(20).order(ORDER).fit(&Dataset::new(x.as_ref(), &y).unwrap()).unwrap()
}

/// RMSE of RFWR and LWPR, both with `init_d` and otherwise their defaults, 20 epochs.
fn both(init_d: f64) -> (f64, f64, RfwrModel) {
    let (x, y) = cross_data();
    let data = Dataset::new(x.as_ref(), &y).unwrap();
    let lwpr = LwprParams::default().init_d(init_d).epochs(20).order(ORDER).fit(&data).unwrap();
    let rfwr = fit_rfwr(RfwrParams::default().init_d(init_d));
    let (e_lwpr, e_rfwr) =
        (cross_rmse(|a, b| lwpr.predict(&[a, b])), cross_rmse(|a, b| rfwr.predict(&[a, b])));
    eprintln!(
        "cross, init_d {init_d}: RMSE LWPR {e_lwpr:.4} ({} fields), RFWR {e_rfwr:.4} ({} fields)",
        lwpr.n_receptive_fields(),
        rfwr.n_receptive_fields()
    );
    (e_lwpr, e_rfwr, rfwr)
}

/// On the cross (grid standard deviation 0.377, noise 0.1) RFWR with its adapted metric is
/// within 1.2× LWPR's RMSE at the default `init_d` = 25 (measured 0.127 vs 0.112; 0.146
/// with the fixed metric) and within 1.1× at `init_d` = 100 (measured 0.087 vs 0.090).
#[test]
fn cross_rmse_comparable_with_lwpr() {
    let (l25, r25, rfwr) = both(25.0);
    assert!(r25 < 1.2 * l25, "init_d 25: RFWR {r25} vs LWPR {l25}");
    assert!((10..=100).contains(&rfwr.n_receptive_fields()));
    assert!(rfwr.evaluate(&[0.3, -0.7]).supported);
    assert!(!rfwr.evaluate(&[5.0, 5.0]).supported);
    let (l100, r100, _) = both(100.0);
    assert!(r100 < 1.1 * l100, "init_d 100: RFWR {r100} vs LWPR {l100}");
    assert!(r100 < 0.7 * r25, "narrower fields resolve the ridge: {r100} vs {r25}");
}

#[test]
fn fit_is_deterministic_and_equals_incremental_updates() {
    let a = fit_rfwr(RfwrParams::default());
    let b = fit_rfwr(RfwrParams::default());
    let (x, y) = cross_data();
    let mut c = RfwrModel::new(&RfwrParams::default().check().unwrap(), 2).unwrap();
    for i in 0..x.nrows() {
        c.update(&[x[(i, 0)], x[(i, 1)]], y[i]).unwrap();
    }
    let d = RfwrParams::default()
        .epochs(1)
        .order(FitOrder::File)
        .fit(&Dataset::new(x.as_ref(), &y).unwrap())
        .unwrap();
    for q in [[0.1, 0.2], [-0.8, 0.5], [0.0, 0.0]] {
        assert_eq!(a.predict(&q).to_bits(), b.predict(&q).to_bits());
        assert_eq!(c.predict(&q).to_bits(), d.predict(&q).to_bits());
    }
    assert_eq!(a.n_updates(), 500 * 20);
}

#[test]
fn stored_models_round_trip_and_corrupt_ones_are_refused() {
    let model = fit_rfwr(RfwrParams::default());
    let bytes = postcard::to_allocvec(&model).unwrap();
    let back: RfwrModel = postcard::from_bytes(&bytes).unwrap();
    for q in [[0.1, 0.2], [-0.8, 0.5]] {
        assert_eq!(model.predict(&q).to_bits(), back.predict(&q).to_bits());
        assert_eq!(model.predict_with_confidence(&q), back.predict_with_confidence(&q));
    }
    let json = serde_json::to_value(&model).unwrap();
    assert_eq!(json[0], serde_json::json!(b"RFWR"));
    assert_eq!(json[1], serde_json::json!(forcegen_regress::RFWR_FORMAT_VERSION));
    let mut j = json.clone();
    j[2]["rfs"][0]["d"][1] = serde_json::json!(-1.0);
    let e = serde_json::from_value::<RfwrModel>(j).unwrap_err().to_string();
    assert!(e.contains("receptive field 0") && e.contains("d[1]"), "{e}");
    let mut j = json.clone();
    j[2]["rfs"][2]["p"][1] = serde_json::json!(123.0);
    let e = serde_json::from_value::<RfwrModel>(j).unwrap_err().to_string();
    assert!(e.contains("receptive field 2") && e.contains("symmetric"), "{e}");
    let mut j = json.clone();
    j[2]["rfs"][1]["beta"] = serde_json::json!([1.0]);
    let e = serde_json::from_value::<RfwrModel>(j).unwrap_err().to_string();
    assert!(e.contains("beta") && e.contains("3 expected"), "{e}");
    let mut j = json.clone();
    j[2]["params"]["w_gen"] = serde_json::json!(1.5);
    let e = serde_json::from_value::<RfwrModel>(j).unwrap_err().to_string();
    assert!(e.contains("w_gen"), "{e}");
    let mut j = json.clone();
    j[2]["n_in"] = serde_json::json!(3);
    assert!(serde_json::from_value::<RfwrModel>(j).is_err());
    let mut j = json.clone();
    j[2]["rfs"][0]["m"][0] = serde_json::json!(0.0);
    let e = serde_json::from_value::<RfwrModel>(j).unwrap_err().to_string();
    assert!(e.contains("receptive field 0") && e.contains("m[0]"), "{e}");
    let mut j = json.clone();
    j[2]["rfs"][1]["trace_r"][1] = serde_json::json!(7.0);
    let e = serde_json::from_value::<RfwrModel>(j).unwrap_err().to_string();
    assert!(e.contains("trace_r") && e.contains("symmetric"), "{e}");
}

/// A model stored in format version 1 (no tag: the fixed-metric layout) or with another
/// version is refused, saying which version this build reads.
#[test]
fn models_of_another_format_version_are_refused() {
    let model = fit_rfwr(RfwrParams::default());
    let bytes = postcard::to_allocvec(&model).unwrap();
    // Version 1 began with the parameters (init_d = 25.0 as eight bytes), no tag.
    let mut v1 = 25.0f64.to_le_bytes().to_vec();
    v1.extend_from_slice(&bytes[6..]);
    forcegen_regress::take_refusal();
    assert!(postcard::from_bytes::<RfwrModel>(&v1).is_err());
    let reason = forcegen_regress::take_refusal().expect("a reason");
    assert!(reason.contains("format version 2") && reason.contains("before version 2"), "{reason}");
    // Tag "RFWR", version 3 (a varint byte).
    let mut v3 = bytes.clone();
    assert_eq!((&v3[..4], v3[4]), (&b"RFWR"[..], 2));
    v3[4] = 3;
    assert!(postcard::from_bytes::<RfwrModel>(&v3).is_err());
    let reason = forcegen_regress::take_refusal().expect("a reason");
    assert!(reason.contains("format version 3") && reason.contains("reads version 2"), "{reason}");
    // A version-1 JSON model (an object) names the format too.
    let json = serde_json::to_value(&model).unwrap();
    let e = serde_json::from_value::<RfwrModel>(json[2].clone()).unwrap_err().to_string();
    assert!(e.contains("format version 2"), "{e}");
}

#[test]
fn parameters_are_checked_and_weights_refused() {
    for p in [
        RfwrParams::default().init_d(0.0),
        RfwrParams::default().w_gen(1.0),
        RfwrParams::default().w_prune(0.05),
        RfwrParams::default().init_p(f64::NAN),
        RfwrParams::default().init_lambda(0.0),
        RfwrParams::default().tau_lambda(1.0),
        RfwrParams::default().cutoff(1.0),
        RfwrParams::default().max_fields(0),
        RfwrParams::default().epochs(0),
        RfwrParams::default().norm_in(vec![0.0]),
    ] {
        assert!(matches!(p.check(), Err(Error::InvalidParameter { .. })));
    }
    let mut p = RfwrParams::default();
    assert!(p.set("init_d", "50").is_ok());
    assert_eq!(p.clone().check().unwrap().init_d(), 50.0);
    assert!(p.set("alpha", "1").is_err());
    assert!(p.set("init_p", "x").is_err());
    let (x, y) = cross_data();
    let w = vec![1.0; y.len()];
    let data = Dataset::new(x.as_ref(), &y).unwrap().with_weights(&w).unwrap();
    assert!(matches!(RfwrParams::default().fit(&data), Err(Error::UnusedWeights { .. })));
    let bad = RfwrParams::default().norm_in(vec![1.0, 1.0, 1.0]);
    assert!(matches!(
        bad.fit(&Dataset::new(x.as_ref(), &y).unwrap()),
        Err(Error::DimensionMismatch { .. })
    ));
}

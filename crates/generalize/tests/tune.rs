//! Leave-one-demonstration-out validation picks a known best bandwidth.

use forcegen_generalize::{
    Coupling, LeaveOneOut, Limits, LwrOptions, Method, MethodParams, PolicyParams, TuneGrid, tune,
};
use motion::{Demonstration, Trajectory};

/// A plunge to depth `scale`·8 mm and a stroke, with a force that depends on the depth
/// through a sine with about three periods over the demonstrated depths: a model needs a
/// kernel narrow enough to follow it (a global line cannot) and wide enough to carry over
/// from the demonstrations it saw to the slightly faster or slower one held out.
fn demo(scale: f64) -> Demonstration {
    let n = 900;
    let dt = 1e-3;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let tt = n as f64 * dt;
    let xn: Vec<f64> = t
        .iter()
        .map(|&t| scale * 8e-3 * 0.5 * (1.0 - (std::f64::consts::PI * t / tt).cos()))
        .collect();
    let xp: Vec<f64> = t.iter().map(|&t| 0.05 * (t / tt).powi(2)).collect();
    let zeros = vec![0.0; n];
    let f = vec![
        xn.iter()
            .map(|x| 5.0 * (2.0 * std::f64::consts::PI * x / 3e-3).sin() + 400.0 * x)
            .collect(),
        xp.iter()
            .zip(&xn)
            .map(|(p, x)| 100.0 * p + 2.0 * (2.0 * std::f64::consts::PI * x / 3e-3).cos())
            .collect(),
    ];
    let traj = Trajectory::new(
        vec!["n".into(), "p".into()],
        t,
        vec![xn, xp],
        vec![zeros.clone(), zeros.clone()],
        vec![zeros.clone(), zeros],
    )
    .unwrap();
    Demonstration::new(traj, f).unwrap()
}

#[test]
fn the_grid_picks_the_bandwidth_that_fits_and_reports_the_one_that_cannot_fit() {
    let demos = [demo(0.97), demo(1.0), demo(1.03), demo(1.06)];
    let params = PolicyParams::new(MethodParams::Lwr(LwrOptions::default().fields(40)))
        .coupling(Coupling::None)
        .check()
        .unwrap();
    let grid = TuneGrid {
        fields: Vec::new(),
        bandwidth: vec![0.005, 0.02, 0.3, 30.0],
        ridge: Vec::new(),
        epochs: Vec::new(),
        cutoff: Vec::new(),
        init_d: Vec::new(),
    };
    let report = tune(&params, &demos, &grid, Limits::default()).unwrap();
    assert_eq!(report.demonstrations, 4);
    assert_eq!(report.candidates.len(), 4);
    // σ = 0.005: no receptive field sees enough samples to fit its local model. The
    // candidate is reported, not scored, and the others are still compared.
    let narrowest = &report.candidates[0];
    let why = narrowest.failure.as_deref().expect("σ = 0.005 cannot be fitted");
    assert!(why.contains("receptive field"), "{why}");
    assert!(narrowest.score.is_infinite() && narrowest.rmse.is_empty());
    assert_eq!(
        report.chosen().method,
        MethodParams::Lwr(LwrOptions { fields: 40, bandwidth: 0.3, ridge: 1e-6 })
    );
    // Clearly, not by a hair: measured 0.996, 0.787 and 2.28 N for σ = 0.02, 0.3, 30.
    let s: Vec<f64> = report.candidates.iter().map(|c| c.score).collect();
    assert!(s[2] * 1.15 < s[1] && s[2] * 1.15 < s[3], "{s:?}");
    // The same inputs give the same report.
    assert_eq!(tune(&params, &demos, &grid, Limits::default()).unwrap(), report);
}

#[test]
fn too_few_demonstrations_is_an_error() {
    let params = PolicyParams::new(Method::Lwr).check().unwrap();
    let e = tune(
        &params,
        &[demo(1.0), demo(1.1)],
        &TuneGrid::default_for(Method::Lwr),
        Limits::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains('3'), "{e}");
}

/// Folds prepared once give LWR and DLWR the same reports as tuning each from the raw
/// demonstrations; parameters that would prepare other folds are refused by name.
#[test]
fn shared_folds_tune_as_tune_does_and_refuse_other_preparations() {
    let demos = [demo(0.97), demo(1.0), demo(1.03)];
    let grid = TuneGrid { bandwidth: vec![0.3, 3.0], ..TuneGrid::default_for(Method::Gwdl) };
    let params = |method: MethodParams, coupling: Coupling| {
        PolicyParams::new(method).coupling(coupling).check().unwrap()
    };
    let lwr = params(MethodParams::Lwr(LwrOptions::default().fields(20)), Coupling::None);
    let folds = LeaveOneOut::new(&lwr, &demos).unwrap();
    assert_eq!(folds.folds(), 3);
    for method in [
        MethodParams::Lwr(LwrOptions::default().fields(20)),
        MethodParams::Dlwr(LwrOptions::default().fields(20)),
    ] {
        let p = params(method, Coupling::None);
        assert_eq!(
            folds.tune(&p, &grid, Limits::default()).unwrap(),
            tune(&p, &demos, &grid, Limits::default()).unwrap()
        );
    }
    let full = params(MethodParams::Lwr(LwrOptions::default().fields(20)), Coupling::Full);
    let e = folds.tune(&full, &grid, Limits::default()).unwrap_err().to_string();
    assert!(e.contains("coupling differs from the one the folds were prepared with"), "{e}");
}

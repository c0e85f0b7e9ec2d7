//! Leave-one-demonstration-out validation picks a known best bandwidth; fits and folds
//! that share their work give what each would give alone.

use forcegen_generalize::{
    CheckedPolicyParams, Coupling, LeaveOneOut, Limits, LwrOptions, Method, MethodParams,
    NearestMetric, PolicyParams, TrainingSet, TuneGrid, tune,
};
use motion::{Demonstration, SavitzkyGolay, Trajectory};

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

/// The grid of the shared-fold tests: σ ∈ {0.3, 3}, the rest at the base values.
fn two_bandwidths() -> TuneGrid {
    TuneGrid { bandwidth: vec![0.3, 3.0], ..TuneGrid::default_for(Method::Gwdl) }
}

/// Checked parameters of `method` with `coupling`, the rest at the defaults.
fn params(method: MethodParams, coupling: Coupling) -> CheckedPolicyParams {
    PolicyParams::new(method).coupling(coupling).check().unwrap()
}

/// Folds prepared once give LWR and DLWR the same reports as tuning each from the raw
/// demonstrations; parameters that would prepare other folds are refused by name.
#[test]
fn shared_folds_tune_as_tune_does_and_refuse_other_preparations() {
    let demos = [demo(0.97), demo(1.0), demo(1.03)];
    let grid = two_bandwidths();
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

/// Fits made together share π (LWR and DLWR with equal options) and the average paths
/// (equal metrics), and each is still byte for byte the fit made alone, failures included.
#[test]
fn fits_made_together_are_the_fits_made_alone() {
    let sg = SavitzkyGolay::default();
    let demos = [demo(0.97), demo(1.0), demo(1.03)]
        .map(|d| d.with_derivatives(motion::DerivativeMode::Recompute, &sg).unwrap());
    let set = TrainingSet::new(&demos, &Coupling::None).unwrap();
    let o = LwrOptions::default().fields(20).bandwidth(0.3);
    let params: Vec<CheckedPolicyParams> = [
        (MethodParams::Lwr(o), NearestMetric::Raw),
        (MethodParams::Dlwr(o), NearestMetric::Raw),
        (MethodParams::Dlwr(o), NearestMetric::Standardized),
        (MethodParams::Dlwr(o.bandwidth(3.0)), NearestMetric::Raw),
        // This data's acceleration is constant along x_p: LR, and so GWDL, cannot fit it.
        (MethodParams::Gwdl, NearestMetric::Standardized),
        // No receptive field sees enough samples: both ways fail, with one message.
        (MethodParams::Lwr(o.fields(40).bandwidth(0.005)), NearestMetric::Raw),
        (MethodParams::Dlwr(o.fields(40).bandwidth(0.005)), NearestMetric::Raw),
    ]
    .into_iter()
    .map(|(m, nearest)| {
        PolicyParams::new(m).coupling(Coupling::None).nearest(nearest).check().unwrap()
    })
    .collect();
    let together = CheckedPolicyParams::fit_set_each(&params, &set);
    assert_eq!(together.len(), params.len());
    for (p, t) in params.iter().zip(&together) {
        match (p.fit_set(&set), t) {
            (Ok(alone), Ok(t)) => assert_eq!(t.to_bytes(), alone.to_bytes()),
            (Err(alone), Err(t)) => assert_eq!(t.to_string(), alone.to_string()),
            (alone, t) => panic!("{:?}: alone {alone:?}, together {t:?}", p.training().method),
        }
    }
    assert!(together[..4].iter().all(Result::is_ok));
    assert!(together[4..].iter().all(Result::is_err));
    assert!(together[5].as_ref().unwrap_err().to_string().contains("receptive field"));
}

/// Tuning LWR and DLWR in one pass gives each the report of tuning it alone, and each
/// score is that of a policy fitted on the other demonstrations and run along the held-out
/// one; a request prepared otherwise fails alone.
#[test]
fn tuning_together_is_tuning_each_and_each_score_is_a_held_out_fit() {
    let demos = [demo(0.97), demo(1.0), demo(1.03)];
    let grid = two_bandwidths();
    let o = LwrOptions::default().fields(20);
    let lwr = params(MethodParams::Lwr(o), Coupling::None);
    let dlwr = params(MethodParams::Dlwr(o), Coupling::None);
    let full = params(MethodParams::Lwr(o), Coupling::Full);
    let folds = LeaveOneOut::new(&lwr, &demos).unwrap();
    let requests =
        [(lwr.clone(), grid.clone()), (dlwr.clone(), grid.clone()), (full.clone(), grid.clone())];
    let reports = folds.tune_each(&requests, Limits::default());
    assert_eq!(reports.len(), 3);
    for (r, (p, g)) in reports.iter().zip(&requests).take(2) {
        assert_eq!(r.as_ref().unwrap(), &folds.tune(p, g, Limits::default()).unwrap());
    }
    assert!(reports[2].as_ref().unwrap_err().to_string().contains("coupling differs"));

    // DLWR with σ = 0.3 on fold 1, from its definition.
    let sg = SavitzkyGolay::default();
    let held = demos[1].clone().with_derivatives(dlwr.training().derivatives, &sg).unwrap();
    let rest = [demos[0].clone(), demos[2].clone()];
    let policy =
        params(MethodParams::Dlwr(o.bandwidth(0.3)), Coupling::None).fit(&rest).unwrap().policy;
    let profile = policy.force_profile(held.trajectory()).unwrap();
    let rmse: Vec<f64> = (0..2)
        .map(|axis| {
            let f = &profile.force[axis];
            let s: f64 = f.iter().zip(held.force(axis)).map(|(a, b)| (a - b) * (a - b)).sum();
            (s / f.len() as f64).sqrt()
        })
        .collect();
    let dlwr_report = reports[1].as_ref().unwrap();
    assert_eq!(dlwr_report.candidates[0].method, MethodParams::Dlwr(o.bandwidth(0.3)));
    assert_eq!(dlwr_report.candidates[0].rmse[1], rmse);
}

/// Folds cut from the full alignment onto a reference index are the folds aligned one by
/// one; an alignment of other demonstrations or onto another reference is refused.
#[test]
fn folds_from_the_full_alignment_are_the_folds_aligned_anew() {
    let demos = [demo(0.97), demo(1.0), demo(1.03), demo(1.06)];
    let grid = TuneGrid { bandwidth: vec![0.3], ..TuneGrid::default_for(Method::Gwdl) };
    let dlwr = MethodParams::Dlwr(LwrOptions::default().fields(20));
    let params = |reference: usize| {
        PolicyParams::new(dlwr.clone())
            .coupling(Coupling::None)
            .reference(align::Reference::Index(reference))
            .check()
            .unwrap()
    };
    let p = params(1);
    let full = p.fit(&demos).unwrap().aligned.unwrap();
    let cut = LeaveOneOut::with_alignment(&p, &demos, &full).unwrap();
    let anew = LeaveOneOut::new(&p, &demos).unwrap();
    assert_eq!(
        cut.tune(&p, &grid, Limits::default()).unwrap(),
        anew.tune(&p, &grid, Limits::default()).unwrap()
    );
    let e = LeaveOneOut::with_alignment(&params(2), &demos, &full).unwrap_err().to_string();
    assert!(e.contains("reference is not demonstration 2"), "{e}");
    let e = LeaveOneOut::with_alignment(&p, &demos[..3], &full).unwrap_err().to_string();
    assert!(e.contains("not an alignment of these 3 demonstrations"), "{e}");
}

/// A tune split into tasks (each fold's alignment, then each candidate on the folds rebuilt
/// from those alignments) merges to `tune`'s report, byte for byte, the candidate that
/// cannot be fitted included; folds of the wrong count or size are refused.
#[test]
fn a_tune_split_into_tasks_merges_to_the_tune() {
    let demos = [demo(0.97), demo(1.0), demo(1.03), demo(1.06)];
    let p = params(MethodParams::Dlwr(LwrOptions::default().fields(20)), Coupling::None);
    let grid = TuneGrid { bandwidth: vec![0.005, 0.3, 3.0], ..TuneGrid::default_for(Method::Gwdl) };
    let whole = tune(&p, &demos, &grid, Limits::default()).unwrap();

    let aligned: Vec<Vec<Demonstration>> =
        (0..demos.len()).map(|k| LeaveOneOut::align_fold(&p, &demos, k).unwrap()).collect();
    let folds = LeaveOneOut::from_aligned_folds(&p, &demos, &aligned).unwrap();
    let scores: Vec<_> = grid
        .candidates(&p.training().method)
        .iter()
        .rev() // tasks finish in any order; each is a pure function of its candidate
        .map(|m| folds.score_candidate(&p, m, Limits::default()).unwrap())
        .collect();
    let split = folds.report(scores.into_iter().rev().collect()).unwrap();
    assert!(split.candidates[0].failure.is_some());
    assert_eq!(serde_json::to_string(&split).unwrap(), serde_json::to_string(&whole).unwrap());

    let e = LeaveOneOut::align_fold(&p, &demos, 4).unwrap_err().to_string();
    assert!(e.contains("there are 4 folds"), "{e}");
    let e = LeaveOneOut::from_aligned_folds(&p, &demos, &aligned[..3]).unwrap_err().to_string();
    assert!(e.contains("4 demonstrations make 4 folds"), "{e}");
    let mut short = aligned.clone();
    short[2].pop();
    let e = LeaveOneOut::from_aligned_folds(&p, &demos, &short).unwrap_err().to_string();
    assert!(e.contains("fold 2 of 2 demonstrations"), "{e}");
    let full = params(MethodParams::Lwr(LwrOptions::default().fields(20)), Coupling::Full);
    let m = full.training().method.clone();
    let e = folds.score_candidate(&full, &m, Limits::default()).unwrap_err().to_string();
    assert!(e.contains("coupling differs"), "{e}");
}

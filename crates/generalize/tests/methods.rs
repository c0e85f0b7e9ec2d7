//! The methods against cases with known answers.

mod common;

use forcegen_generalize::{
    AxisModel, Cursor, ForceLimit, Limits, Method, NearestMetric, PolicyParams, Status, TrainingSet,
};
use motion::{Demonstration, Trajectory};
use regress::Predict;

/// f_i = w_iᵀ [s_i, 1] with distinct weights per axis.
fn linear(axis: usize, s: &[f64]) -> f64 {
    let w: [[f64; 6]; 2] = [[2.0, -1.5, 0.5, 3.0, 0.25, 1.0], [-1.0, 0.75, 2.5, -0.5, 1.25, -2.0]];
    let w = &w[axis];
    s.iter().zip(w).map(|(s, w)| s * w).sum::<f64>() + w[5]
}

#[test]
fn every_method_reproduces_an_exactly_linear_policy() {
    let demos = common::rich_demos(3, 160, 1, linear);
    // New inputs: another rich trajectory, not in the training data.
    let query = common::rich_demos(1, 40, 99, linear);
    for method in [Method::Lr, Method::Gwdl, Method::Lwr, Method::Dlwr] {
        let mut opts = PolicyParams::new(method);
        if matches!(method, Method::Lwr | Method::Dlwr) {
            opts.set("ridge", "0").unwrap();
            opts.set("fields", "10").unwrap();
        }
        let policy = opts.clone().check().unwrap().fit_aligned(&demos).unwrap();
        for i in 0..2 {
            let ax = policy.axis(i).unwrap();
            let layout = policy.layout();
            let s = layout.inputs(i, query[0].trajectory()).unwrap();
            let mut cursor = Cursor::default();
            for r in 0..s.rows {
                let want = linear(i, s.row(r));
                let got = ax.predict_unchecked(s.row(r));
                assert!((got - want).abs() < 1e-8, "{method} axis {i} row {r}: {got} vs {want}");
                assert_eq!(ax.predict_tracked_unchecked(s.row(r), &mut cursor), got);
            }
        }
        if method == Method::Gwdl {
            // Δw = w when the policy is linear.
            if let AxisModel::Gwdl { w, dw } = policy.axis(0).unwrap().model() {
                for (a, b) in w.slopes().iter().zip(dw.slopes()) {
                    assert!((a - b).abs() < 1e-9, "{a} vs {b}");
                }
            }
        }
    }
}

#[test]
fn at_points_of_s_av_gwdl_is_w_and_dlwr_is_pi() {
    let demos = common::rich_demos(3, 120, 5, |i, s| (s[0] * 3.0).sin() + s[1] * s[3] + i as f64);
    let set = TrainingSet::new(&demos, &Default::default()).unwrap();
    for method in [Method::Gwdl, Method::Dlwr] {
        let policy = PolicyParams::new(method).check().unwrap().fit_aligned(&demos).unwrap();
        for i in 0..2 {
            let ax = policy.axis(i).unwrap();
            let s_av = &set.axes[i].s_av;
            for r in (0..s_av.rows).step_by(11) {
                let q = s_av.row(r);
                let f = ax.predict_unchecked(q);
                match ax.model() {
                    AxisModel::Gwdl { w, .. } => assert_eq!(f, w.predict(q)),
                    AxisModel::Dlwr { pi, dpi } => {
                        assert_eq!(dpi.predict(&vec![0.0; q.len()]), 0.0);
                        assert_eq!(f, pi.predict(q));
                    }
                    _ => unreachable!(),
                }
            }
        }
    }
}

#[test]
fn tracked_equals_exhaustive_along_random_trajectories() {
    let demos = common::rich_demos(3, 300, 7, linear);
    for nearest in [NearestMetric::Raw, NearestMetric::Standardized] {
        let mut opts = PolicyParams::new(Method::Gwdl);
        opts = opts.nearest(nearest);
        let policy = opts.clone().check().unwrap().fit_aligned(&demos).unwrap();
        for seed in 0..5 {
            let q = common::rich_demos(1, 200, 1000 + seed, linear);
            for i in 0..2 {
                let ax = policy.axis(i).unwrap();
                let s = policy.layout().inputs(i, q[0].trajectory()).unwrap();
                let mut cursor = Cursor::default();
                for r in 0..s.rows {
                    let row = s.row(r);
                    let path = ax.average_path();
                    let want = path.nearest_exhaustive(row);
                    assert_eq!(path.nearest_tracked(row, &mut cursor), want);
                    assert_eq!(path.nearest(row), want);
                }
            }
        }
    }
}

/// GWDL by hand on one axis (inputs x, v, a; no coupling), three demonstrations of five
/// points. The data are built so that the columns of s_d are zero-sum with disjoint
/// supports (x only at i = 0, 1; v at i = 2, 3; a at i = 4), so LR's slopes are
/// `Σ s_c f / Σ s_c²` and its intercept is the mean force; the same holds on D.
#[test]
fn gwdl_by_hand_on_a_toy_set() {
    //            i:   0    1    2    3    4
    let x = [[2.0, 0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 0.0, 0.0, 0.0], [0.0, -2.0, 0.0, 0.0, 0.0]];
    let v = [[0.0, 0.0, 2.0, -1.0, 0.0], [0.0, 0.0, 1.0, -1.0, 0.0], [0.0, 0.0, 0.0, -1.0, 0.0]];
    let a = [[0.0, 0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0, -2.0]];
    let f = [[3.0, 5.0, 2.0, 1.0, 4.0], [1.0, 0.0, 0.0, 2.0, 3.0], [0.0, 1.0, 1.0, 0.0, 0.0]];
    let t: Vec<f64> = (0..5).map(|k| k as f64 * 1e-3).collect();
    let demos: Vec<Demonstration> = (0..3)
        .map(|k| {
            let tr = Trajectory::new(
                vec!["n".into()],
                t.clone(),
                vec![x[k].to_vec()],
                vec![v[k].to_vec()],
                vec![a[k].to_vec()],
            )
            .unwrap();
            Demonstration::new(tr, vec![f[k].to_vec()]).unwrap()
        })
        .collect();
    // w on s_d (15 rows):
    //   x: Σx² = 4+1+0 + 0+1+4 = 10;  Σxf = (6+1+0) + (0+0−2) = 5        → w_x = 0.5
    //   v: Σv² = 4+1+0 + 1+1+1 = 8;   Σvf = (4+0+0) + (−1−2−0) = 1       → w_v = 0.125
    //   a: Σa² = 1+1+4 = 6;           Σaf = 4+3+0 = 7                     → w_a = 7/6
    //   intercept = mean f = (4 + 6 + 3 + 3 + 7)/15 = 23/15.
    // Δw on D (each unordered pair counted twice, which cancels), pairs (1,2), (1,3), (2,3):
    //   x, i=0: Δx = 1, 2, 1; Δf = 2, 3, 1   → ΣΔxΔf = 2+6+1 = 9,   ΣΔx² = 6
    //   x, i=1: Δx = 1, 2, 1; Δf = 5, 4, −1  → ΣΔxΔf = 5+8−1 = 12,  ΣΔx² = 6 → Δw_x = 21/12
    //   v, i=2: Δv = 1, 2, 1; Δf = 2, 1, −1  → 2+2−1 = 3, ΣΔv² = 6; i=3: Δv = 0 → Δw_v = 0.5
    //   a, i=4: Δa = 0, 3, 3; Δf = 1, 4, 3   → 0+12+9 = 21, ΣΔa² = 18 → Δw_a = 7/6
    // s_av: (1,0,0), (−1,0,0), (0,1,0), (0,−1,0), (0,0,0).
    // Query s' = (0.2, 0.9, 0.5): squared distances 1.7, 2.5, 0.30, 3.9, 1.1 → s_min = (0,1,0).
    // Eq. 10: f' = w_v·1 + intercept + Δw_x·0.2 + Δw_v·(0.9 − 1) + Δw_a·0.5.
    let want = 0.125 + 23.0 / 15.0 + 21.0 / 12.0 * 0.2 + 0.5 * (0.9 - 1.0) + 7.0 / 6.0 * 0.5;
    let policy = PolicyParams::new(Method::Gwdl).check().unwrap().fit_aligned(&demos).unwrap();
    let AxisModel::Gwdl { w, dw } = policy.axis(0).unwrap().model() else { panic!("not GWDL") };
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(
        close(w.slopes()[0], 0.5) && close(w.slopes()[1], 0.125) && close(w.slopes()[2], 7.0 / 6.0),
        "{w:?}"
    );
    assert!(close(w.intercept(), 23.0 / 15.0));
    assert!(
        close(dw.slopes()[0], 1.75)
            && close(dw.slopes()[1], 0.5)
            && close(dw.slopes()[2], 7.0 / 6.0),
        "{dw:?}"
    );
    assert_eq!(policy.axis(0).unwrap().average_path().nearest(&[0.2, 0.9, 0.5]), 2);
    let got = policy.axis(0).unwrap().predict(&[0.2, 0.9, 0.5]).unwrap();
    assert!(close(got.force, want), "{got:?} vs {want}");
    assert_eq!(got.nearest, 2);
    assert!(got.supported);
}

#[test]
fn force_profile_clamps_flags_and_checks_the_desired_trajectory() {
    let demos = common::rich_demos(3, 150, 3, linear);
    let mut policy = PolicyParams::new(Method::Gwdl).check().unwrap().fit_aligned(&demos).unwrap();
    let d = demos[1].trajectory().clone();
    let prof = policy.force_profile(&d).unwrap();
    assert_eq!(prof.force.len(), 2);
    assert_eq!(prof.force[0].len(), d.len());
    assert!(prof.count(Status::FAR).iter().all(|&c| c < d.len()));
    // The default limit: a quarter of the demonstrated span beyond it, per axis.
    for i in 0..2 {
        let (lo, hi) = policy.force_ranges()[i];
        let want = (lo - 0.25 * (hi - lo), hi + 0.25 * (hi - lo));
        assert_eq!(policy.force_bounds(i).unwrap(), want);
    }
    policy.set_limits(Limits::default().force(ForceLimit::Absolute(0.5))).unwrap();
    let prof = policy.force_profile(&d).unwrap();
    assert!(prof.force.iter().flatten().all(|f| f.abs() <= 0.5));
    assert!(prof.count(Status::CLAMPED)[0] > 0);
    assert!(policy.set_limits(Limits::default().force(ForceLimit::Absolute(-1.0))).is_err());
    assert!(policy.set_limits(Limits::default().distance_threshold(f64::NAN)).is_err());
    // A far-away trajectory is flagged as extrapolation.
    let (axes, t, x, v, a) = d.clone().into_parts();
    let far = Trajectory::new(
        axes.clone(),
        t.clone(),
        x.iter().map(|c| c.iter().map(|x| x * 20.0 + 30.0).collect()).collect(),
        v.clone(),
        a.clone(),
    )
    .unwrap();
    let prof = policy.force_profile(&far).unwrap();
    assert_eq!(prof.count(Status::FAR), vec![d.len(), d.len()]);
    assert_eq!(prof.count(Status::OUT_OF_RANGE), vec![d.len(), d.len()]);
    // Missing axis, other Δt.
    let only_n = Trajectory::new(
        vec!["n".into()],
        t.clone(),
        vec![x[0].clone()],
        vec![v[0].clone()],
        vec![a[0].clone()],
    )
    .unwrap();
    let e = policy.force_profile(&only_n).unwrap_err();
    assert!(
        matches!(e, forcegen_generalize::Error::MissingAxis { ref axis, .. } if axis == "p"),
        "{e}"
    );
    let slow = Trajectory::new(axes, t.iter().map(|t| t * 2.0).collect(), x, v, a).unwrap();
    assert!(matches!(
        policy.force_profile(&slow),
        Err(forcegen_generalize::Error::DtMismatch { .. })
    ));
    // The control-loop step refuses a NaN and agrees with the profile.
    let mut state = policy.step_state();
    let e = policy.step(&[f64::NAN, 0.0], &[0.0; 2], &[0.0; 2], &mut state);
    assert!(
        matches!(e, Err(forcegen_generalize::Error::NonFiniteState { channel: "x", .. })),
        "{e:?}"
    );
    let prof = policy.force_profile(&d).unwrap();
    for k in [0, 50, 149] {
        let s = |ch: fn(&Trajectory, usize) -> &[f64]| [ch(&d, 0)[k], ch(&d, 1)[k]];
        let out = policy
            .step(
                &s(Trajectory::position),
                &s(Trajectory::velocity),
                &s(Trajectory::acceleration),
                &mut state,
            )
            .unwrap();
        assert_eq!(out[0].force, prof.force[0][k]);
        assert_eq!(out[1].distance, prof.distance[1][k]);
        assert_eq!(out[1].status, prof.status[1][k]);
    }
}

/// The LWPR cutoff acts on predictions only: a policy fitted with one cutoff and read with
/// another is, byte for byte, the policy fitted with the other; other methods refuse it.
#[test]
fn an_lwpr_policy_read_with_another_cutoff_is_the_one_fitted_with_it() {
    let demos = common::rich_demos(3, 160, 1, |axis, s| linear(axis, s).sin());
    let fit = |cutoff: &str| {
        let mut opts = PolicyParams::new(Method::Lwpr);
        opts.set("cutoff", cutoff).unwrap();
        opts.set("epochs", "3").unwrap();
        opts.check().unwrap().fit_aligned(&demos).unwrap()
    };
    let mut read = fit("0");
    read.set_lwpr_cutoff(0.001).unwrap();
    assert_eq!(read.to_bytes(), fit("0.001").to_bytes());

    let e = read.set_lwpr_cutoff(1.0).unwrap_err().to_string();
    assert!(e.contains("cutoff"), "{e}");
    assert_eq!(read.to_bytes(), fit("0.001").to_bytes(), "a refused cutoff changed the policy");
    let mut gwdl = PolicyParams::new(Method::Gwdl).check().unwrap().fit_aligned(&demos).unwrap();
    let e = gwdl.set_lwpr_cutoff(0.001).unwrap_err().to_string();
    assert!(e.contains("only lwpr"), "{e}");
}

//! Closed-loop execution: feedforward plus PD feedback on the measured state
//! (docs/plant.md#closed-loop-execution).

use forcegen_plant::{
    AXIS_N, AXIS_P, ActuatorForces, ExecOptions, FeedbackReference, PdGains, Plant, PlantParams,
    Recording,
};
use motion::{SavitzkyGolay, Trajectory};

fn plant() -> Plant {
    Plant::new(PlantParams::default()).unwrap()
}

fn ideal() -> ExecOptions {
    ExecOptions { ideal_sensors: true, ..Default::default() }
}

/// Demonstration 3's measured positions, x_n × 0.8, smoothed (the bench's test case 1).
fn test_case_1() -> Trajectory {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/demo3.csv");
    let demo = motion::read_demonstration(&path, &Default::default()).unwrap();
    let sg = SavitzkyGolay::default();
    let dt = demo.dt();
    let raw = [
        demo.trajectory().position(0).iter().map(|x| 0.8 * x).collect::<Vec<_>>(),
        demo.trajectory().position(1).to_vec(),
    ];
    let d = |k| raw.iter().map(|r| sg.derivative(r, dt, k).unwrap()).collect::<Vec<_>>();
    Trajectory::new(vec!["n".into(), "p".into()], demo.t().to_vec(), d(0), d(1), d(2)).unwrap()
}

fn eq16(desired: &Trajectory, run: &Recording, axis: usize) -> f64 {
    desired.position(axis).iter().zip(&run.measured.x[axis]).map(|(d, m)| (d - m) * (d - m)).sum()
}

fn bits(rec: &Recording) -> Vec<u64> {
    let m = &rec.measured;
    let t = &rec.truth;
    [&m.x, &m.v, &m.f_a, &t.x, &t.v, &t.f_a, &t.f_env]
        .iter()
        .flat_map(|c| c.iter().flatten().map(|v| v.to_bits()))
        .chain(rec.t.iter().map(|v| v.to_bits()))
        .collect()
}

fn standard(p: &Plant) -> PdGains {
    PdGains::standard(&p.params().device).unwrap()
}

#[test]
fn zero_gains_are_open_loop_bit_for_bit() {
    let p = plant();
    let desired = test_case_1();
    let oracle = p.oracle_discrete(&desired).unwrap();
    // A profile that does not track, so that a non-zero gain would act.
    let ff =
        ActuatorForces::new(1e-3, oracle.f.clone().map(|f| f.iter().map(|v| 1.03 * v).collect()))
            .unwrap();
    let reference = p.feedback_reference(&desired).unwrap();
    for opts in [ideal(), ExecOptions::default(), ExecOptions { seed: 30003, ..Default::default() }]
    {
        let open = p.execute(&ff, &opts).unwrap();
        let closed = p.execute_closed_loop(&ff, &reference, &PdGains::ZERO, &opts).unwrap();
        assert_eq!(bits(&closed.recording), bits(&open), "{opts:?}");
        assert!(closed.feedback.iter().flatten().all(|&f| f == 0.0));
        // And the standard gains do change the run.
        let fed = p.execute_closed_loop(&ff, &reference, &standard(&p), &opts).unwrap();
        assert_ne!(bits(&fed.recording), bits(&open), "{opts:?}");
    }
}

#[test]
fn oracle_with_pd_needs_feedback_only_at_rounding_level_with_ideal_sensors() {
    let p = plant();
    let desired = test_case_1();
    let oracle = p.oracle_discrete(&desired).unwrap();
    let reference = p.feedback_reference(&desired).unwrap();
    let run = p.execute_closed_loop(&oracle, &reference, &standard(&p), &ideal()).unwrap();
    let peak = run.feedback.iter().flatten().fold(0.0f64, |m, f| m.max(f.abs()));
    let peak_ff = oracle.f.iter().flatten().fold(0.0f64, |m, f| m.max(f.abs()));
    // Rounding of positions near 0.07 m is ~1e-17 m; times K_p, K_d/Δt that is ~1e-10 N.
    assert!(peak < 1e-8, "peak feedback {peak} N");
    assert!(peak_ff > 10.0, "the feedforward does the work: {peak_ff} N");
    for axis in [AXIS_N, AXIS_P] {
        let x0 = desired.position(axis)[0];
        assert!(eq16(&desired, &run.recording, axis) <= x0 * x0 + 1e-12, "axis {axis}");
    }
}

#[test]
fn pd_alone_tracks_worse_than_oracle_with_pd() {
    let p = plant();
    let desired = test_case_1();
    let oracle = p.oracle_discrete(&desired).unwrap();
    let zero =
        ActuatorForces::new(1e-3, [vec![0.0; desired.len()], vec![0.0; desired.len()]]).unwrap();
    let reference = p.feedback_reference(&desired).unwrap();
    let g = standard(&p);
    for opts in [ideal(), ExecOptions::default()] {
        let with_ff = p.execute_closed_loop(&oracle, &reference, &g, &opts).unwrap();
        let alone = p.execute_closed_loop(&zero, &reference, &g, &opts).unwrap();
        for axis in [AXIS_N, AXIS_P] {
            let (a, b) =
                (eq16(&desired, &alone.recording, axis), eq16(&desired, &with_ff.recording, axis));
            assert!(a > 10.0 * b, "axis {axis}, {opts:?}: PD alone {a}, ORACLE + PD {b}");
        }
        // PD alone makes the whole force by feedback.
        let rms = |f: &[f64]| (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt();
        assert!(rms(&alone.feedback[AXIS_P]) > 10.0 * rms(&with_ff.feedback[AXIS_P]), "{opts:?}");
    }
}

#[test]
fn feedback_corrects_the_noisy_sensors_drift() {
    // Open loop, the JR3_net bias and noise in the device loop move the oracle's stroke;
    // the feedback on the encoders pulls it back.
    let p = plant();
    let desired = test_case_1();
    let oracle = p.oracle_discrete(&desired).unwrap();
    let reference = p.feedback_reference(&desired).unwrap();
    let opts = ExecOptions::default();
    let open = p.execute(&oracle, &opts).unwrap();
    let closed = p.execute_closed_loop(&oracle, &reference, &standard(&p), &opts).unwrap();
    let (eo, ec) = (eq16(&desired, &open, AXIS_P), eq16(&desired, &closed.recording, AXIS_P));
    assert!(ec < eo, "open {eo}, closed {ec}");
}

#[test]
fn the_total_force_saturates_as_the_plant_does() {
    let p = plant();
    let desired = test_case_1();
    let zero =
        ActuatorForces::new(1e-3, [vec![0.0; desired.len()], vec![0.0; desired.len()]]).unwrap();
    // A reference 50 mm away from the start: K_p · 0.05 m is far above the limit.
    let n = desired.len();
    let reference =
        FeedbackReference::new([vec![0.05; n], vec![0.05; n]], [vec![0.0; n], vec![0.0; n]])
            .unwrap();
    let run = p.execute_closed_loop(&zero, &reference, &standard(&p), &ideal()).unwrap();
    let limit = p.params().device.force_limit;
    let peak_fb = run.feedback.iter().flatten().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(peak_fb > limit, "{peak_fb}");
    assert!(run.recording.truth.f_a.iter().flatten().all(|f| f.abs() <= limit));
    assert!(run.recording.truth.f_a.iter().flatten().any(|f| f.abs() == limit));
}

#[test]
fn mismatched_or_bad_inputs_are_errors() {
    let p = plant();
    let desired = test_case_1();
    let reference = p.feedback_reference(&desired).unwrap();
    let short = ActuatorForces::new(1e-3, [vec![0.0; 10], vec![0.0; 10]]).unwrap();
    let e = p.execute_closed_loop(&short, &reference, &standard(&p), &ideal()).unwrap_err();
    assert!(e.to_string().contains("feedback reference"), "{e}");
    let ff =
        ActuatorForces::new(1e-3, [vec![0.0; desired.len()], vec![0.0; desired.len()]]).unwrap();
    let bad = PdGains { kp: [f64::INFINITY, 0.0], kd: [0.0; 2] };
    let e = p.execute_closed_loop(&ff, &reference, &bad, &ideal()).unwrap_err();
    assert!(e.to_string().contains("kp_n"), "{e}");
    let mut r = reference.clone();
    r.v[1][5] = f64::NAN;
    assert!(p.execute_closed_loop(&ff, &r, &standard(&p), &ideal()).is_err());
    let _ = FeedbackReference::new(reference.x.clone(), reference.v.clone()).unwrap();
}

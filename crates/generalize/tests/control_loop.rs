//! The control-loop contract: a step never gives a non-finite force as success; every
//! query says whether it was inside the data, far from it, clamped or unsupported; bad
//! states, lengths and indices are typed errors.

mod common;

use forcegen_generalize::{
    Error, ForceLimit, Limits, Method, OutsideData, PolicyParams, Status, TaskPolicy,
};

fn force(axis: usize, s: &[f64]) -> f64 {
    (s[0] * 2.0).sin() + 0.5 * s[1] - s[2] * s[3] + axis as f64 * s[4]
}

fn policy(method: Method) -> TaskPolicy {
    let demos = common::rich_demos(3, 120, 31, force);
    PolicyParams::new(method).check().unwrap().fit_aligned(&demos).unwrap()
}

/// A state of the training data: demonstration 0's first sample.
fn inside_state() -> ([f64; 2], [f64; 2], [f64; 2]) {
    let d = common::rich_demos(3, 120, 31, force).remove(0);
    let t = d.trajectory();
    let at = |c: fn(&motion::Trajectory, usize) -> &[f64]| [c(t, 0)[10], c(t, 1)[10]];
    (
        at(motion::Trajectory::position),
        at(motion::Trajectory::velocity),
        at(motion::Trajectory::acceleration),
    )
}

#[test]
fn non_finite_and_overflowing_states_are_errors_for_every_method() {
    for method in Method::ALL {
        let p = policy(method);
        let mut state = p.step_state();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = p.step(&[0.0, bad], &[0.0; 2], &[0.0; 2], &mut state).unwrap_err();
            assert!(
                matches!(e, Error::NonFiniteState { channel: "x", ref axis, .. } if axis == "p"),
                "{method}: {e}"
            );
            let e = p.step(&[0.0; 2], &[0.0; 2], &[bad, 0.0], &mut state).unwrap_err();
            assert!(matches!(e, Error::NonFiniteState { channel: "a", .. }), "{method}: {e}");
        }
        // A finite state so large that the model's arithmetic overflows: an error or a
        // finite, flagged force, never a non-finite force as success.
        for big in [f64::MAX, -f64::MAX, 1e300] {
            match p.step(&[big; 2], &[big; 2], &[big; 2], &mut state) {
                Ok(out) => {
                    for o in out {
                        assert!(o.force.is_finite(), "{method}: {o:?}");
                        assert!(!o.status.is_inside(), "{method}: {o:?}");
                    }
                }
                Err(e) => assert!(
                    matches!(e, Error::NonFiniteForce { .. }),
                    "{method}: unexpected error {e}"
                ),
            }
        }
    }
}

#[test]
fn far_states_are_flagged_and_clamped_to_the_demonstrated_range() {
    for method in Method::ALL {
        let mut p = policy(method);
        let mut state = p.step_state();
        let (x, v, a) = inside_state();
        let out = p.step(&x, &v, &a, &mut state).unwrap().to_vec();
        for o in &out {
            assert!(!o.status.contains(Status::FAR), "{method}: a training state is far: {o:?}");
        }
        // 1000 m away.
        let out = p.step(&[1000.0; 2], &[0.0; 2], &[0.0; 2], &mut state).unwrap().to_vec();
        for (i, o) in out.iter().enumerate() {
            assert!(o.status.contains(Status::FAR | Status::OUT_OF_RANGE), "{method}: {o:?}");
            let (lo, hi) = p.force_bounds(i).unwrap();
            let (flo, fhi) = p.force_ranges()[i];
            assert!(lo < flo && hi > fhi && hi - lo < 2.0 * (fhi - flo), "{method}: bounds");
            assert!(o.force >= lo && o.force <= hi, "{method}: {o:?} outside [{lo}, {hi}]");
            assert_eq!(o.status.contains(Status::CLAMPED), o.force != o.model_force);
        }
        // With the strict behaviour, the same query is an error instead.
        p.set_limits(Limits::default().outside_data(OutsideData::Error)).unwrap();
        let e = p.step(&[1000.0; 2], &[0.0; 2], &[0.0; 2], &mut state).unwrap_err();
        assert!(matches!(e, Error::OutsideData { .. }), "{method}: {e}");
        assert!(p.step(&x, &v, &a, &mut state).is_ok(), "{method}: inside is still answered");
    }
}

#[test]
fn lwr_and_lwpr_report_no_support_far_from_their_fields() {
    for method in [Method::Lwr, Method::Lwpr, Method::Dlwr] {
        let mut p = policy(method);
        p.set_limits(Limits::default().force(ForceLimit::Absolute(1e6))).unwrap();
        let mut state = p.step_state();
        let out = p.step(&[50.0; 2], &[50.0; 2], &[50.0; 2], &mut state).unwrap();
        for o in out {
            assert!(o.status.contains(Status::NO_SUPPORT), "{method}: {o:?}");
            assert!(o.status.is_outside_data());
        }
        let (x, v, a) = inside_state();
        let out = p.step(&x, &v, &a, &mut state).unwrap();
        assert!(out.iter().all(|o| !o.status.contains(Status::NO_SUPPORT)), "{method}: {out:?}");
    }
}

#[test]
fn wrong_lengths_and_indices_are_errors_not_panics() {
    let p = policy(Method::Gwdl);
    let mut state = p.step_state();
    let e = p.step(&[0.0; 3], &[0.0; 2], &[0.0; 2], &mut state).unwrap_err();
    assert!(matches!(e, Error::DimensionMismatch { expected: 2, found: 3, .. }), "{e}");
    let e = p.axis(7).unwrap_err();
    assert!(matches!(e, Error::NoSuchAxis { index: 7, count: 2 }), "{e}");
    assert!(e.to_string().contains("2 axes"), "{e}");
    let ax = p.axis(0).unwrap();
    let e = ax.predict(&[0.0; 4]).unwrap_err();
    assert!(matches!(e, Error::DimensionMismatch { expected: 5, found: 4, .. }), "{e}");
    let e = ax.predict(&[0.0, 0.0, f64::NAN, 0.0, 0.0]).unwrap_err();
    assert!(matches!(e, Error::NonFiniteInput { index: 2, .. }), "{e}");
    assert!(e.to_string().contains("position 2"), "{e}");
}

#[test]
fn a_policy_round_trips_through_serde_and_a_crafted_one_is_refused() {
    let p = policy(Method::Dlwr);
    let bytes = postcard::to_allocvec(&p).unwrap();
    let q: TaskPolicy = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(q.to_bytes(), p.to_bytes());
    // The same payload with the force ranges of an axis swapped (min > max) is refused.
    let mut json = serde_json::to_value(&p).unwrap();
    let r = &mut json["force_ranges"][0];
    let (lo, hi) = (r[0].clone(), r[1].clone());
    r[0] = hi;
    r[1] = lo;
    let e = serde_json::from_value::<TaskPolicy>(json).unwrap_err();
    assert!(e.to_string().contains("range"), "{e}");
}

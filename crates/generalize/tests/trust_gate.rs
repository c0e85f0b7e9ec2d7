//! The trust gate on the plant's demonstrations: along a motion deeper and longer than
//! every demonstration, `Status::trusted` is false wherever the motion leaves what was
//! demonstrated, the calibrated distance threshold flags the extrapolated part, and an
//! out-of-range input flags every axis whose Eq. 14 inputs hold it.

use align::Reference;
use forcegen_generalize::{Coupling, Limits, Method, PolicyParams, Status, TaskPolicy};
use motion::{Demonstration, ReadOptions, SavitzkyGolay, Trajectory, read_demonstration};

fn fixtures() -> Vec<Demonstration> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    (1..=3)
        .map(|k| {
            read_demonstration(&dir.join(format!("demo{k}.csv")), &ReadOptions::default()).unwrap()
        })
        .collect()
}

/// Demonstration 3 (the deepest and longest) 30 % deeper and 20 % longer in time, its
/// derivatives recomputed: `x_n(t) = 1.3 · x_n³(t / 1.2)`, `x_p(t) = x_p³(t / 1.2)`.
fn extrapolated(demos: &[Demonstration]) -> Trajectory {
    let d = demos[2].trajectory();
    let dt = d.dt();
    let n = (d.len() as f64 * 1.2) as usize;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let at = |x: &[f64], tk: f64| {
        let u = (tk / 1.2) / dt;
        let j = (u.floor() as usize).min(x.len() - 2);
        let w = (u - j as f64).clamp(0.0, 1.0);
        x[j] + w * (x[j + 1] - x[j])
    };
    let xn: Vec<f64> = t.iter().map(|&tk| 1.3 * at(d.position(0), tk)).collect();
    let xp: Vec<f64> = t.iter().map(|&tk| at(d.position(1), tk)).collect();
    Trajectory::from_positions(d.axes().to_vec(), t, vec![xn, xp], &SavitzkyGolay::default())
        .unwrap()
}

fn fit(demos: &[Demonstration], coupling: Coupling) -> TaskPolicy {
    PolicyParams::new(Method::Gwdl)
        .reference(Reference::Index(2))
        .coupling(coupling)
        .check()
        .unwrap()
        .fit(demos)
        .unwrap()
        .policy
}

/// Per axis: steps flagged far, steps not trusted, steps out of range, along `traj`.
fn counts(policy: &TaskPolicy, traj: &Trajectory) -> Vec<(usize, usize, usize)> {
    let mut state = policy.step_state();
    let mut c = vec![(0, 0, 0); 2];
    for k in 0..traj.len() {
        let x = [traj.position(0)[k], traj.position(1)[k]];
        let v = [traj.velocity(0)[k], traj.velocity(1)[k]];
        let a = [traj.acceleration(0)[k], traj.acceleration(1)[k]];
        for (i, o) in policy.step(&x, &v, &a, &mut state).unwrap().iter().enumerate() {
            c[i].0 += usize::from(o.status.contains(Status::FAR));
            c[i].1 += usize::from(!o.status.trusted());
            c[i].2 += usize::from(o.status.contains(Status::OUT_OF_RANGE));
        }
    }
    c
}

#[test]
fn the_gate_flags_the_extrapolated_part_of_a_deeper_longer_motion() {
    let demos = fixtures();
    let mut policy = fit(&demos, Coupling::Full);
    let thresholds = policy.calibrated_distance_thresholds().to_vec();
    let motion = extrapolated(&demos);
    let deepest = demos
        .iter()
        .flat_map(|d| d.trajectory().position(0).iter().copied())
        .fold(f64::NEG_INFINITY, f64::max);
    let deeper: Vec<usize> =
        (0..motion.len()).filter(|&k| motion.position(0)[k] > deepest).collect();
    let after = counts(&policy, &motion);
    // Every step deeper than any demonstration went is untrusted on both axes (their
    // Eq. 14 inputs hold x_n): out of range, and far where the distance says so.
    let profile = policy.force_profile(&motion).unwrap();
    for i in 0..2 {
        assert!(deeper.iter().all(|&k| !profile.status[i][k].trusted()), "axis {i}");
        let far_deep =
            deeper.iter().filter(|&&k| profile.status[i][k].contains(Status::FAR)).count();
        println!(
            "axis {i}: threshold {:.3} z; {} steps, {} deeper than every demonstration, {far_deep} \
             of them far; far {}, untrusted {}, out of range {}",
            thresholds[i],
            motion.len(),
            deeper.len(),
            after[i].0,
            after[i].1,
            after[i].2
        );
    }
    // The fixed 3 z-units of before, for the record (printed with --nocapture).
    policy.set_limits(Limits::default().distance_threshold(3.0)).unwrap();
    let before = counts(&policy, &motion);
    println!("with 3 z-units: far {:?}", before.iter().map(|c| c.0).collect::<Vec<_>>());
    assert!(
        before.iter().zip(&after).all(|(b, a)| b.1 == a.1 || a.0 >= b.0),
        "{before:?} {after:?}"
    );
    // Along the demonstrations themselves no step is far by the calibrated threshold.
    policy.set_limits(Limits::default()).unwrap();
    for (k, d) in demos.iter().enumerate() {
        let prof = policy.force_profile(d.trajectory()).unwrap();
        let far = prof.count(Status::FAR);
        let trusted = prof.trusted();
        println!("demo{}: {} steps, far {far:?}, trusted {trusted:?}", k + 1, d.len());
        assert_eq!(far, [0, 0], "demo{}", k + 1);
    }
}

#[test]
fn an_input_out_of_range_flags_every_axis_whose_inputs_hold_it() {
    let demos = fixtures();
    // Coupling x, v, a: axis n's Eq. 14 inputs include a_p.
    let policy = fit(
        &demos,
        Coupling::Custom(vec![
            forcegen_generalize::Channel::Position,
            forcegen_generalize::Channel::Velocity,
            forcegen_generalize::Channel::Acceleration,
        ]),
    );
    assert!(policy.layout().input_names(0).contains(&"a_p".to_string()));
    let d = demos[1].trajectory();
    let k = d.len() / 2;
    let x = [d.position(0)[k], d.position(1)[k]];
    let v = [d.velocity(0)[k], d.velocity(1)[k]];
    let mut state = policy.step_state();
    let inside = policy.step(&x, &v, &[d.acceleration(0)[k], d.acceleration(1)[k]], &mut state);
    assert!(inside.unwrap().iter().all(|o| o.status.trusted()), "a demonstrated state is trusted");
    let out = policy.step(&x, &v, &[d.acceleration(0)[k], 1e300], &mut state).unwrap();
    for (i, o) in out.iter().enumerate() {
        assert!(o.force.is_finite(), "{o:?}");
        assert!(o.status.contains(Status::OUT_OF_RANGE) && !o.status.trusted(), "axis {i}: {o:?}");
    }
}

#[test]
fn trusted_is_false_for_every_flag() {
    for f in [Status::FAR, Status::CLAMPED, Status::NO_SUPPORT, Status::OUT_OF_RANGE] {
        assert!(!f.trusted(), "{f}");
        assert!(!(Status::INSIDE | f).trusted());
    }
    assert!(Status::INSIDE.trusted());
    // The narrower test passes an out-of-range or clamped query: not the gate.
    assert!(!Status::OUT_OF_RANGE.is_outside_data() && !Status::CLAMPED.is_outside_data());
}

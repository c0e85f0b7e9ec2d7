//! Integration tests of the plant against its specification, docs/plant.md.

use forcegen_plant::{
    AXIS_N, AXIS_P, ActuatorForces, DeviceParams, Error, ExecOptions, Medium, Plant, PlantParams,
    Recording, acceptance, demo_seed, standard_demonstrations,
};
use motion::{SavitzkyGolay, Trajectory};

fn plant() -> Plant {
    Plant::new(PlantParams::default()).unwrap()
}

fn ideal() -> ExecOptions {
    ExecOptions { ideal_sensors: true, ..Default::default() }
}

/// Test case 1 of the bench: demonstration 3's measured positions, x_n × 0.8, smoothed
/// by Savitzky–Golay; velocities and accelerations its derivatives.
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

/// (x_r, v_r, a_r) per axis.
type Reference = ([f64; 2], [f64; 2], [f64; 2]);

/// The plan of a demonstration as a desired trajectory (x_d[0] = 0 exactly).
fn plan_trajectory(index: usize, samples: Option<usize>) -> Trajectory {
    let spec = &standard_demonstrations()[index];
    let n = samples.unwrap_or(spec.samples(1e-3));
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
    let r: Vec<_> = t.iter().map(|&t| spec.reference(t)).collect();
    let ch = |f: &dyn Fn(&Reference) -> [f64; 2]| {
        (0..2).map(|i| r.iter().map(|s| f(s)[i]).collect()).collect::<Vec<Vec<f64>>>()
    };
    Trajectory::new(vec!["n".into(), "p".into()], t, ch(&|s| s.0), ch(&|s| s.1), ch(&|s| s.2))
        .unwrap()
}

#[test]
fn discrete_oracle_reproduces_the_desired_positions() {
    let p = plant();
    let desired = plan_trajectory(2, None);
    let f = p.oracle_discrete(&desired).unwrap();
    let run = p.execute(&f, &ideal()).unwrap();
    for i in [AXIS_N, AXIS_P] {
        let err = run.measured.x[i]
            .iter()
            .zip(desired.position(i))
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 1e-9, "axis {i}: max error {err} m");
    }
}

#[test]
fn discrete_oracle_starts_from_rest_when_the_desired_trajectory_does_not() {
    // Desired trajectories built from measured positions start a micrometre or so off
    // zero; from sample 1 on the oracle must still reproduce them.
    let p = plant();
    let plan = plan_trajectory(2, None);
    let (axes, t, x, v, a) = plan.into_parts();
    let shifted: Vec<Vec<f64>> =
        x.iter().map(|xi| xi.iter().map(|x| x - 1.5e-6).collect()).collect();
    let desired = Trajectory::new(axes, t, shifted, v, a).unwrap();
    let run = p.execute(&p.oracle_discrete(&desired).unwrap(), &ideal()).unwrap();
    for i in [AXIS_N, AXIS_P] {
        assert_eq!(run.measured.x[i][0], 0.0);
        let err = run.measured.x[i][1..]
            .iter()
            .zip(&desired.position(i)[1..])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 1e-9, "axis {i}: max error {err} m after the first sample");
    }
}

#[test]
fn continuous_oracle_is_close_to_the_discrete_one_on_a_smooth_plan() {
    let p = plant();
    let desired = plan_trajectory(0, None);
    let fd = p.oracle_discrete(&desired).unwrap();
    let fc = p.oracle_continuous(&desired).unwrap();
    let (a, b) = desired.t().iter().enumerate().fold((0.0f64, 0usize), |m, (k, _)| {
        let e = (fd.f[AXIS_P][k] - fc.f[AXIS_P][k]).abs();
        if e > m.0 { (e, k) } else { m }
    });
    // They differ by the half-step velocity lag only: a small fraction of the ~20 N force.
    assert!(a < 1.0, "max |f_discrete - f_continuous| = {a} N at sample {b}");
}

/// The continuous plant, integrated by RK4 with `n` substeps per sample, force held.
fn rk4(p: &Plant, f: &ActuatorForces, n: usize) -> [Vec<f64>; 2] {
    let dev = &p.params().device;
    let h = dev.dt / n as f64;
    let m = p.medium();
    let deriv = |x: [f64; 2], v: [f64; 2], fa: [f64; 2]| {
        let fe = m.force(x, v);
        let a =
            [0, 1].map(|i| (fa[i] - fe[i] - dev.damping * v[i] - dev.stiffness * x[i]) / dev.mass);
        (v, a)
    };
    let add = |x: [f64; 2], d: [f64; 2], s: f64| [x[0] + s * d[0], x[1] + s * d[1]];
    let (mut x, mut v) = ([0.0; 2], [0.0; 2]);
    let mut out = [Vec::with_capacity(f.len()), Vec::with_capacity(f.len())];
    for k in 0..f.len() {
        out[0].push(x[0]);
        out[1].push(x[1]);
        let fa = [f.f[0][k], f.f[1][k]];
        for _ in 0..n {
            let (k1x, k1v) = deriv(x, v, fa);
            let (k2x, k2v) = deriv(add(x, k1x, h / 2.0), add(v, k1v, h / 2.0), fa);
            let (k3x, k3v) = deriv(add(x, k2x, h / 2.0), add(v, k2v, h / 2.0), fa);
            let (k4x, k4v) = deriv(add(x, k3x, h), add(v, k3v, h), fa);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1x[i] + 2.0 * k2x[i] + 2.0 * k3x[i] + k4x[i]);
                v[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
    }
    out
}

#[test]
fn semi_implicit_euler_is_close_to_rk4_and_first_order() {
    let p = plant();
    let f = p.oracle_discrete(&test_case_1()).unwrap();
    let reference = rk4(&p, &f, 20);
    let gap = |substeps| {
        let run = p.execute(&f, &ExecOptions { substeps, ..ideal() }).unwrap();
        [AXIS_N, AXIS_P].map(|i| {
            run.truth.x[i].iter().zip(&reference[i]).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        })
    };
    let g1 = gap(1);
    let g2 = gap(2);
    eprintln!("RK4 gap, 1 substep: {g1:?} m; 2 substeps: {g2:?} m");
    assert!(g1[AXIS_P] < 0.2e-3 && g1[AXIS_N] < 0.03e-3, "1 substep: {g1:?} m");
    for i in [AXIS_N, AXIS_P] {
        let ratio = g2[i] / g1[i];
        assert!((ratio - 0.5).abs() < 0.15, "axis {i}: gap ratio {ratio} ({g1:?} → {g2:?})");
    }
}

#[test]
fn same_seed_same_recording_other_seed_other_noise() {
    let p = plant();
    let spec = &standard_demonstrations()[0];
    let a = p.demonstrate(spec, demo_seed(1, 0)).unwrap();
    let b = p.demonstrate(spec, demo_seed(1, 0)).unwrap();
    assert_eq!(
        a.to_csv_table().to_csv_string().unwrap(),
        b.to_csv_table().to_csv_string().unwrap()
    );
    let c = p.demonstrate(spec, demo_seed(1, 1)).unwrap();
    assert_ne!(a.measured.f_a[AXIS_P], c.measured.f_a[AXIS_P]);
    assert_ne!(a.truth.x[AXIS_N], c.truth.x[AXIS_N]);

    let f = p.oracle_discrete(&plan_trajectory(0, Some(2000))).unwrap();
    let e1 = p.execute(&f, &ExecOptions { seed: 30000, ..Default::default() }).unwrap();
    let e2 = p.execute(&f, &ExecOptions { seed: 30000, ..Default::default() }).unwrap();
    let e3 = p.execute(&f, &ExecOptions { seed: 30001, ..Default::default() }).unwrap();
    assert_eq!(e1, e2);
    assert_ne!(e1.measured.f_a, e3.measured.f_a);
    // Open loop, the truth is the same: only the sensors differ, and JR3_net is in the loop.
    assert_eq!(e1.truth.f_a, e3.truth.f_a);
    assert_ne!(e1.truth.x, e3.truth.x);
}

#[test]
fn ideal_sensors_measure_the_truth() {
    let p = plant();
    let f = p.oracle_discrete(&plan_trajectory(1, Some(3000))).unwrap();
    let r = p.execute(&f, &ideal()).unwrap();
    assert_eq!(r.measured.x, r.truth.x);
    assert_eq!(r.measured.v, r.truth.v);
    assert_eq!(r.measured.f_a, r.truth.f_a);
    let noisy = p.execute(&f, &ExecOptions::default()).unwrap();
    let q = p.params().sensors.position_quantum;
    assert!(noisy.measured.x[AXIS_N].iter().all(|x| ((x / q).round() * q - x).abs() < 1e-15));
}

#[test]
fn demonstrations_pass_acceptance() {
    let p = plant();
    let specs = standard_demonstrations();
    let recs: Vec<Recording> =
        specs.iter().map(|s| p.demonstrate(s, demo_seed(s.index, 0)).unwrap()).collect();
    let recs: [Recording; 3] = recs.try_into().unwrap();
    let report = acceptance(&recs, &specs);
    assert!(report.passed(), "{report}");
    for (r, s) in recs.iter().zip(&specs) {
        assert_eq!(r.len(), s.samples(1e-3));
        let d = r.to_demonstration().unwrap();
        assert_eq!(d.axes(), ["n", "p"]);
        assert_eq!(d.force(1), &r.measured.f_a[AXIS_P][..]);
    }
}

#[test]
fn unstable_parameters_are_an_error_naming_them() {
    let params = PlantParams {
        device: DeviceParams { mass: 12.0, ..Default::default() },
        ..Default::default()
    };
    let e = Plant::new(params).unwrap_err();
    assert!(matches!(e, Error::Unstable { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("device.mass = 12") && msg.contains("spectral radius"), "{msg}");
    let bad = PlantParams {
        device: DeviceParams { dt: -1.0, ..Default::default() },
        ..Default::default()
    };
    assert!(Plant::new(bad).unwrap_err().to_string().contains("device.dt"));
}

#[test]
fn bad_inputs_are_typed_errors() {
    let p = plant();
    assert!(matches!(
        ActuatorForces::new(1e-3, [vec![0.0, 1.0], vec![0.0]]),
        Err(Error::LengthMismatch { .. })
    ));
    let e = ActuatorForces::new(1e-3, [vec![0.0, f64::NAN], vec![0.0; 2]]).unwrap_err();
    assert!(e.to_string().contains("f_n") && e.to_string().contains("sample 1"), "{e}");
    let f = ActuatorForces::new(2e-3, [vec![0.0; 10], vec![0.0; 10]]).unwrap();
    assert!(p.execute(&f, &ExecOptions::default()).unwrap_err().to_string().contains("resample"));
    let f = ActuatorForces::new(1e-3, [vec![0.0; 10], vec![0.0; 10]]).unwrap();
    let opts = ExecOptions { substeps: 0, ..Default::default() };
    assert!(p.execute(&f, &opts).unwrap_err().to_string().contains("substeps"));
}

#[test]
fn medium_is_quiet_above_the_surface_for_the_plant() {
    let m = plant();
    for k in 0..50 {
        let x = [-1e-3 - k as f64 * 1e-4, k as f64 * 1e-3];
        let f = m.medium().force(x, [20e-3 - k as f64 * 1e-3, 30e-3]);
        assert!(f[0].abs() < 1e-6 && f[1].abs() < 1e-6, "{x:?}: {f:?}");
    }
}

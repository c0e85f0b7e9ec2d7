//! `cargo xtask conditioning`: how force errors become motion errors (docs/plant.md#measured-on-our-code, "How hard the task is").
//!
//! Test case 1's desired trajectory (demonstration 3's measured positions from
//! `fixtures/demo3.csv`, x_n × 0.8, smoothed by Savitzky–Golay), the discrete oracle
//! along it, one axis's force perturbed, executed with ideal sensors; prints the final
//! depth and stroke errors in mm as a Markdown table.

use motion::{SavitzkyGolay, Trajectory};
use plant::{AXIS_N, AXIS_P, ActuatorForces, ExecOptions, Plant, PlantParams};

use crate::{TaskResult, root};

/// Test case 1: x_d = SG-smoothed (0.8·x̃_n, x̃_p); v_d, a_d its SG derivatives.
pub fn test_case_1() -> Result<Trajectory, Box<dyn std::error::Error>> {
    let demo = motion::read_demonstration(&root().join("fixtures/demo3.csv"), &Default::default())?;
    let sg = SavitzkyGolay::default();
    let dt = demo.dt();
    let raw = [
        demo.trajectory().position(AXIS_N).iter().map(|x| 0.8 * x).collect::<Vec<_>>(),
        demo.trajectory().position(AXIS_P).to_vec(),
    ];
    let deriv = |k| raw.iter().map(|r| sg.derivative(r, dt, k)).collect::<motion::Result<Vec<_>>>();
    let axes = vec!["n".to_string(), "p".to_string()];
    Ok(Trajectory::new(axes, demo.t().to_vec(), deriv(0)?, deriv(1)?, deriv(2)?)?)
}

/// Prints the conditioning table.
pub fn run() -> TaskResult {
    let plant = Plant::new(PlantParams::default())?;
    let desired = test_case_1()?;
    let oracle = plant.oracle_discrete(&desired)?;
    let opts = ExecOptions { ideal_sensors: true, ..Default::default() };
    let last = desired.len() - 1;
    let final_errors = |profile: &ActuatorForces| -> Result<[f64; 2], Box<dyn std::error::Error>> {
        let run = plant.execute(profile, &opts)?;
        Ok([AXIS_N, AXIS_P].map(|i| 1e3 * (run.measured.x[i][last] - desired.position(i)[last])))
    };
    type Perturb = fn(f64) -> f64;
    let cases: [(&str, usize, Perturb); 7] = [
        ("none (oracle)", AXIS_N, |f| f),
        ("f_p × 1.01", AXIS_P, |f| 1.01 * f),
        ("f_p × 1.05", AXIS_P, |f| 1.05 * f),
        ("f_p + 0.1 N", AXIS_P, |f| f + 0.1),
        ("f_n × 1.01", AXIS_N, |f| 1.01 * f),
        ("f_n × 1.05", AXIS_N, |f| 1.05 * f),
        ("f_n + 0.1 N", AXIS_N, |f| f + 0.1),
    ];
    println!("| oracle force | final depth error (mm) | final stroke error (mm) |");
    println!("|---|---|---|");
    for (name, axis, perturb) in cases {
        let mut f = oracle.f.clone();
        f[axis].iter_mut().for_each(|v| *v = perturb(*v));
        let e = final_errors(&ActuatorForces::new(oracle.dt, f)?)?;
        // Rounded before printing so that −0.001 shows as +0.00, not −0.00.
        let r = |v: f64| (v * 100.0).round() / 100.0 + 0.0;
        println!("| {name} | {:+.2} | {:+.2} |", r(e[0]), r(e[1]));
    }
    Ok(())
}

//! Writes three long synthetic demonstrations (100 000 samples each, 1 kHz, axes n and
//! p with forces) for measuring the alignment of long recordings (`docs/methods.md`,
//! "Alignment resources"): smooth strokes whose phase is warped differently in each.
//!
//! `cargo run --release -p forcegen-align --example long_demos -- DIR [SAMPLES]`

use motion::{Demonstration, SavitzkyGolay, Trajectory, WriteOptions};

fn demonstration(k: usize, samples: usize) -> Result<Demonstration, motion::Error> {
    let dt = 1e-3;
    let t: Vec<f64> = (0..samples).map(|i| i as f64 * dt).collect();
    let span = samples as f64 * dt;
    // A monotone phase: the same strokes, early or late by up to about a second.
    let warp = [0.6, -0.8, 0.3][k % 3];
    let phase: Vec<f64> =
        t.iter().map(|&t| t + warp * (2.0 * std::f64::consts::PI * t / span).sin() / 1.5).collect();
    let tau = std::f64::consts::TAU;
    let xn: Vec<f64> = phase.iter().map(|&u| -0.002 * (1.0 - (tau * u / 9.0).cos())).collect();
    let xp: Vec<f64> = phase
        .iter()
        .map(|&u| 0.05 * (tau * u / 17.0).sin() + 0.01 * (tau * u / 5.0).sin())
        .collect();
    let sg = SavitzkyGolay::default();
    let tr = Trajectory::from_positions(vec!["n".into(), "p".into()], t, vec![xn, xp], &sg)?;
    let fn_: Vec<f64> = (0..samples).map(|i| -2000.0 * tr.position(0)[i] - 1.0).collect();
    let fp: Vec<f64> = (0..samples).map(|i| 40.0 * tr.velocity(1)[i] + 0.5).collect();
    Demonstration::new(tr, vec![fn_, fp])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().ok_or("usage: long_demos DIR [SAMPLES]")?);
    let samples: usize = args.next().map_or(Ok(100_000), |s| s.parse())?;
    std::fs::create_dir_all(&dir)?;
    for k in 0..3 {
        let path = dir.join(format!("long{}.csv", k + 1));
        let opts = WriteOptions { velocities: true, accelerations: false };
        motion::write_demonstration(&path, &demonstration(k, samples)?, &opts)?;
        println!("{}", path.display());
    }
    Ok(())
}

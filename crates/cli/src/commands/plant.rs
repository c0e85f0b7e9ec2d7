//! `forcegen plant`: demonstrate, execute a force profile (open loop or with PD feedback),
//! evaluate the medium, oracle.

use std::path::{Path, PathBuf};

use clap::{Subcommand, ValueEnum};
use plant::{AXIS_N, AXIS_P, ActuatorForces, ExecOptions, Medium, PdGains, Plant, PlantParams};

use super::{CmdResult, emit_table, refuse_overwriting_inputs};

/// Arguments of `forcegen plant`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: PlantCommand,
}

#[derive(Subcommand)]
enum PlantCommand {
    /// Simulate the standard demonstrations and write them as `demo<K>.csv`.
    Demonstrate {
        /// Which demonstration: 1, 2, 3 or all.
        #[arg(long, default_value = "all")]
        demo: String,
        /// Ideal sensors (no quantization, filter, bias or noise).
        #[arg(long)]
        ideal_sensors: bool,
        /// Output directory.
        #[arg(long, default_value = ".")]
        out_dir: PathBuf,
    },
    /// Apply a force profile (columns t,f_n,f_p) from rest, open loop or as the
    /// feedforward of a PD loop on the measured state (`--feedback pd --desired D.csv`);
    /// write what the sensors measured (t,x_n,x_p,v_n,v_p,f_n,f_p, and with feedback the
    /// PD force fb_n,fb_p), one row per force sample.
    Execute {
        /// Force profile CSV (the feedforward with `--feedback pd`).
        #[arg(long)]
        forces: PathBuf,
        /// The desired trajectory the feedback follows (demonstration schema, forces not
        /// needed; as many samples as the force profile).
        #[arg(long)]
        desired: Option<PathBuf>,
        /// none: open loop; pd: f = f_ff + K_p (x_d − x̃) + K_d (ẋ_d − ṽ) on the encoders.
        #[arg(long, value_enum, default_value_t = Feedback::None)]
        feedback: Feedback,
        /// K_p in N/m, one value for both axes or `n,p` (default: the 2 Hz, ζ = 1 rule of
        /// docs/plant.md, 6306.5).
        #[arg(long, value_name = "KP|KP_N,KP_P", value_delimiter = ',', num_args = 1..=2)]
        kp: Option<Vec<f64>>,
        /// K_d in N·s/m, one value for both axes or `n,p` (default: the same rule, 975.3).
        #[arg(long, value_name = "KD|KD_N,KD_P", value_delimiter = ',', num_args = 1..=2)]
        kd: Option<Vec<f64>>,
        /// Seed of the sensor noise.
        #[arg(long, default_value_t = plant::EXECUTION_SEED_BASE, allow_negative_numbers = true)]
        seed: u64,
        /// Ideal sensors.
        #[arg(long)]
        ideal_sensors: bool,
        /// Output CSV (stdout when absent).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The medium force f_n,f_p for states with columns x_n,v_n,x_p,v_p (SI units).
    Force {
        /// States CSV.
        #[arg(long)]
        states: PathBuf,
        /// Output CSV (stdout when absent).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The oracle force profile t,f_n,f_p along a desired trajectory (demonstration schema,
    /// forces not needed).
    Oracle {
        /// Desired trajectory CSV.
        #[arg(long)]
        desired: PathBuf,
        /// discrete: exact inverse of the sampled device (positions only); continuous:
        /// M·a + D·v + K·x + f_env along the Savitzky–Golay derivatives.
        #[arg(long, value_enum, default_value_t = OracleKind::Discrete)]
        kind: OracleKind,
        /// Output CSV (stdout when absent).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Feedback {
    None,
    Pd,
}

#[derive(Clone, Copy, ValueEnum)]
enum OracleKind {
    Discrete,
    Continuous,
}

/// Runs `forcegen plant`.
pub fn run(args: Args) -> CmdResult {
    let plant = Plant::new(PlantParams::default())?;
    match args.command {
        PlantCommand::Demonstrate { demo, ideal_sensors, out_dir } => {
            demonstrate(&plant, &demo, ideal_sensors, &out_dir)
        }
        PlantCommand::Execute { forces, desired, feedback, kp, kd, seed, ideal_sensors, out } => {
            if let Some(o) = &out {
                let inputs = std::iter::once(forces.as_path()).chain(desired.as_deref());
                refuse_overwriting_inputs("--out", o, inputs)?;
            }
            let opts = ExecOptions { seed, ideal_sensors, substeps: 1 };
            if feedback == Feedback::None {
                if desired.is_some() || kp.is_some() || kd.is_some() {
                    return Err("--desired, --kp and --kd need --feedback pd".into());
                }
                let profile = read_forces(&forces, plant.params().device.dt)?;
                let rec = plant.execute(&profile, &opts)?;
                return emit_table(out.as_deref(), &rec.to_csv_table());
            }
            let desired = desired.ok_or("--feedback pd needs --desired D.csv")?;
            let gains = gains(&plant, kp.as_deref(), kd.as_deref())?;
            let profile = read_forces(&forces, plant.params().device.dt)?;
            let traj = motion::read_trajectory(&desired, &Default::default())?;
            if traj.len() != profile.len() {
                return Err(format!(
                    "{}: {} samples, the force profile {} has {}",
                    desired.display(),
                    traj.len(),
                    forces.display(),
                    profile.len()
                )
                .into());
            }
            let reference = plant
                .feedback_reference(&traj)
                .map_err(|e| format!("{}: {e}", desired.display()))?;
            let run = plant.execute_closed_loop(&profile, &reference, &gains, &opts)?;
            emit_table(out.as_deref(), &run.to_csv_table())
        }
        PlantCommand::Force { states, out } => {
            if let Some(o) = &out {
                refuse_overwriting_inputs("--out", o, [states.as_path()])?;
            }
            let table = motion::Table::read(&states, true)?;
            let col = |name| table.column(name);
            let (xn, vn, xp, vp) = (col("x_n")?, col("v_n")?, col("x_p")?, col("v_p")?);
            let mut f = [Vec::with_capacity(xn.len()), Vec::with_capacity(xn.len())];
            for k in 0..xn.len() {
                let fe = plant.medium().force([xn[k], xp[k]], [vn[k], vp[k]]);
                f[AXIS_N].push(fe[AXIS_N]);
                f[AXIS_P].push(fe[AXIS_P]);
            }
            let [f_n, f_p] = f;
            let t = motion::Table::new(vec!["f_n".into(), "f_p".into()], vec![f_n, f_p])?;
            emit_table(out.as_deref(), &t)
        }
        PlantCommand::Oracle { desired, kind, out } => {
            if let Some(o) = &out {
                refuse_overwriting_inputs("--out", o, [desired.as_path()])?;
            }
            let traj = motion::read_trajectory(&desired, &Default::default())?;
            let profile = match kind {
                OracleKind::Discrete => plant.oracle_discrete(&traj)?,
                OracleKind::Continuous => plant.oracle_continuous(&traj)?,
            };
            let [f_n, f_p] = profile.f;
            let t = motion::Table::new(
                vec!["t".into(), "f_n".into(), "f_p".into()],
                vec![traj.t().to_vec(), f_n, f_p],
            )?;
            emit_table(out.as_deref(), &t)
        }
    }
}

fn demonstrate(plant: &Plant, which: &str, ideal: bool, out_dir: &Path) -> CmdResult {
    let specs = plant::standard_demonstrations();
    let chosen: Vec<&plant::DemoSpec> = match which {
        "all" => specs.iter().collect(),
        "1" | "2" | "3" => specs.iter().filter(|s| s.index.to_string() == which).collect(),
        other => return Err(format!("--demo must be 1, 2, 3 or all, not `{other}`").into()),
    };
    std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("{}: cannot create the directory: {e}", out_dir.display()))?;
    for spec in chosen {
        let seed = plant::demo_seed(spec.index, 0);
        let rec =
            plant.demonstrate_with(spec, &plant::DemonstratorParams::default(), seed, ideal)?;
        let path = out_dir.join(format!("demo{}.csv", spec.index));
        rec.to_csv_table().write(&path)?;
    }
    Ok(())
}

/// The PD gains: the standard rule, with `--kp`/`--kd` (one value, or n and p) in its
/// place where given.
fn gains(
    plant: &Plant,
    kp: Option<&[f64]>,
    kd: Option<&[f64]>,
) -> Result<PdGains, Box<dyn std::error::Error + Send + Sync>> {
    let mut g = PdGains::standard(&plant.params().device)?;
    let pair = |flag: &str, v: &[f64]| -> Result<[f64; 2], String> {
        match v {
            [a] => Ok([*a, *a]),
            [a, b] => Ok([*a, *b]),
            _ => Err(format!("{flag}: one value or two (n,p), got {}", v.len())),
        }
    };
    if let Some(v) = kp {
        g.kp = pair("--kp", v)?;
    }
    if let Some(v) = kd {
        g.kd = pair("--kd", v)?;
    }
    g.check().map_err(|e| format!("--kp/--kd: {e}"))?;
    Ok(g)
}

/// Reads a force profile (columns `t`, `f_n`, `f_p`; others ignored) sampled at `dt`.
fn read_forces(
    path: &Path,
    dt: f64,
) -> Result<ActuatorForces, Box<dyn std::error::Error + Send + Sync>> {
    let table = motion::Table::read(path, true)?;
    let t = table.column("t")?;
    if t.len() >= 2 {
        let step = motion::check_uniform_time(t)
            .map_err(|e| format!("{}: column `t`: {e}", path.display()))?;
        if (step / dt - 1.0).abs() > 1e-6 {
            return Err(format!(
                "{}: the forces are sampled every {step} s, the plant runs at {dt} s",
                path.display()
            )
            .into());
        }
    }
    let f = [table.column("f_n")?.to_vec(), table.column("f_p")?.to_vec()];
    Ok(ActuatorForces::new(dt, f).map_err(|e| format!("{}: {e}", path.display()))?)
}

//! `forcegen plant`: demonstrate, execute a force profile, evaluate the medium, oracle.

use std::path::{Path, PathBuf};

use clap::{Subcommand, ValueEnum};
use plant::{AXIS_N, AXIS_P, ExecOptions, ForceProfile, Medium, Plant, PlantParams};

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
    /// Apply a force profile (columns t,f_n,f_p) open loop from rest; write what the
    /// sensors measured (t,x_n,x_p,v_n,v_p,f_n,f_p), one row per force sample.
    Execute {
        /// Force profile CSV.
        #[arg(long)]
        forces: PathBuf,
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
        PlantCommand::Execute { forces, seed, ideal_sensors, out } => {
            if let Some(o) = &out {
                refuse_overwriting_inputs("--out", o, [forces.as_path()])?;
            }
            let profile = read_forces(&forces, plant.params().device.dt)?;
            let opts = ExecOptions { seed, ideal_sensors, substeps: 1 };
            let rec = plant.execute(&profile, &opts)?;
            emit_table(out.as_deref(), &rec.to_csv_table())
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

/// Reads a force profile (columns `t`, `f_n`, `f_p`; others ignored) sampled at `dt`.
fn read_forces(
    path: &Path,
    dt: f64,
) -> Result<ForceProfile, Box<dyn std::error::Error + Send + Sync>> {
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
    Ok(ForceProfile::new(dt, f).map_err(|e| format!("{}: {e}", path.display()))?)
}

//! `forcegen resample`: a demonstration or trajectory CSV onto a uniform grid at a rate.

use std::path::PathBuf;

use motion::{DerivativeMode, WriteOptions};

use super::CmdResult;

/// Arguments of `forcegen resample`.
///
/// Reads IN (any rate, jittered stamps included; the column mappings and units of the
/// flags below apply), interpolates positions, forces and logged derivatives linearly
/// onto the grid `t₀ + k / HZ`, recomputes velocities and accelerations on it
/// (Savitzky–Golay) unless `--derivatives logged`, and writes it in forcegen's schema
/// (`t, x_…, v_…, a_…[, f_…]`, SI units). Forces are written when every axis has its
/// `f_` column. Prints what was done, with the largest gap between samples.
#[derive(clap::Args)]
pub struct Args {
    /// The CSV to resample.
    #[arg(value_name = "IN.csv")]
    input: PathBuf,
    /// The rate of the output grid (Hz).
    #[arg(long, value_name = "HZ")]
    rate: f64,
    /// Where velocities and accelerations come from: recompute (Savitzky–Golay
    /// derivatives of the resampled positions) or logged (the file's `v_`/`a_` columns,
    /// interpolated).
    #[arg(long, value_name = "recompute|logged", default_value = "recompute")]
    derivatives: DerivativeMode,
    /// The axes to read, comma-separated, in this order (default: every `x_<axis>`
    /// column); every other column is ignored, whatever its name.
    #[arg(long, value_name = "n,p", value_delimiter = ',')]
    axes: Option<Vec<String>>,
    /// Read a column of the file as a column of the schema, `ROLE=COLUMN` (repeatable).
    #[arg(long = "column", value_name = "ROLE=COLUMN")]
    columns: Vec<motion::ColumnMap>,
    /// The unit a role was logged in, `ROLE=UNIT` (repeatable or comma-separated); see
    /// `forcegen fit --help`.
    #[arg(long = "unit", value_name = "ROLE=UNIT", value_delimiter = ',')]
    units: Vec<String>,
    /// The longest gap between samples that is bridged, in median steps.
    #[arg(long, value_name = "STEPS", default_value_t = motion::DEFAULT_MAX_GAP_STEPS)]
    max_gap: f64,
    /// The output CSV (replaced atomically; never the input).
    #[arg(long, value_name = "OUT.csv")]
    out: PathBuf,
}

/// Runs `forcegen resample`.
pub fn run(args: Args) -> CmdResult {
    super::refuse_overwriting_inputs("--out", &args.out, [args.input.as_path()])?;
    let read = super::read_args::ReadArgs {
        axes: args.axes.clone(),
        columns: args.columns.clone(),
        units: args.units.clone(),
        rate: Some(args.rate),
        max_gap: args.max_gap,
    };
    let opts = read.options(args.derivatives)?;
    let table = opts.schema.apply(&motion::Table::read(&args.input, true)?)?;
    let axes = match &opts.axes {
        Some(a) => a.clone(),
        None => motion::axes_of(&table)?,
    };
    let forces = axes.iter().all(|a| table.get(&format!("f_{a}")).is_some());
    // The schema is applied once, here; the readers below get the converted table.
    let opts = motion::ReadOptions { schema: Default::default(), ..opts };
    let (out, report) = if forces {
        let (demo, report) = motion::demonstration_from_table_with_report(&table, &opts)?;
        (motion::demonstration_table(&demo, &WriteOptions::default()), report)
    } else {
        let (traj, report) = motion::trajectory_from_table_with_report(&table, &opts)?;
        (motion::trajectory_table(&traj, &WriteOptions::default()), report)
    };
    out.write(&args.out)?;
    super::read_args::warn_gap(&args.input, report.as_ref());
    let report = report.map_or(String::new(), |r| r.to_string());
    super::print_stdout(&format!(
        "{} -> {}: {report}{}\n",
        args.input.display(),
        args.out.display(),
        if forces { "" } else { " (no force columns: a trajectory)" }
    ))
}

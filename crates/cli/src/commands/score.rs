//! `forcegen score`: Eq. 16 tracking errors, final errors and force RMSE of a run.

use std::path::PathBuf;

use motion::Table;

use super::{CmdResult, emit};

/// Arguments of `forcegen score`.
#[derive(clap::Args)]
pub struct Args {
    /// The desired trajectory (columns `t`, `x_<axis>`…; other columns ignored).
    #[arg(long)]
    desired: PathBuf,
    /// What was measured (columns `x_<axis>`… and, for the force RMSE, `f_<axis>`…).
    #[arg(long)]
    measured: PathBuf,
    /// Reference forces (columns `f_<axis>`…), e.g. from `forcegen plant oracle`.
    #[arg(long)]
    oracle: Option<PathBuf>,
    /// Output CSV (default: stdout).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `forcegen score`: one output row per axis with `E` (Eq. 16, in the square of the
/// position unit), the final position error (×1000, i.e. mm for positions in m) and,
/// with `--oracle`, the RMS of the measured applied force minus the reference force.
pub fn run(args: Args) -> CmdResult {
    if let Some(out) = &args.out {
        let inputs = [Some(args.desired.as_path()), Some(&args.measured), args.oracle.as_deref()];
        super::refuse_overwriting_inputs("--out", out, inputs.into_iter().flatten())?;
    }
    let desired = Table::read(&args.desired, true)?;
    let measured = Table::read(&args.measured, true)?;
    let oracle = args.oracle.as_deref().map(|p| Table::read(p, true)).transpose()?;
    if let Some(t) = desired.get("t") {
        // Eq. 16 compares sample with sample along the motion: a time that stands still or
        // runs back is not a trajectory (a file sorted wrongly, a column of zeros).
        if let Some(k) =
            t.windows(2).position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(format!(
                "{}: data row {}: t = {} s does not come after t = {} s of the row before: a \
                 desired trajectory's time must increase at every row",
                args.desired.display(),
                k + 2,
                t[k + 1],
                t[k]
            )
            .into());
        }
    }
    let axes = motion::axes_of(&desired)?;
    let mut out = String::from("axis,E,final_error_mm,force_rmse\n");
    // Every number goes through one check, as the CSV writer of `motion` does for tables.
    let finite = |column: &str, row: usize, v: f64| -> Result<f64, String> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(motion::Error::NonFiniteOutput {
                file: args.out.clone().unwrap_or_else(|| "<stdout>".into()),
                column: column.into(),
                row,
                value: v,
            }
            .to_string())
        }
    };
    for (row, axis) in axes.iter().enumerate().map(|(k, a)| (k + 1, a)) {
        let col = format!("x_{axis}");
        let d = desired.column(&col)?;
        let m = measured.column(&col)?;
        if d.len() != m.len() {
            return Err(format!(
                "{} has {} rows but {} has {}: score needs one measured sample per desired sample",
                args.measured.display(),
                m.len(),
                args.desired.display(),
                d.len()
            )
            .into());
        }
        let e = finite("E", row, bench_suite::score::tracking_error(d, m)?)?;
        let final_error = finite("final_error_mm", row, 1e3 * (m[m.len() - 1] - d[d.len() - 1]))?;
        let rmse = match &oracle {
            Some(o) => {
                let f = format!("f_{axis}");
                let reference = o.column(&f)?;
                let applied = measured.column(&f)?;
                if applied.len() != reference.len() {
                    return Err(format!(
                        "{} has {} force rows but {} has {}",
                        args.measured.display(),
                        applied.len(),
                        o.source().display(),
                        reference.len()
                    )
                    .into());
                }
                finite("force_rmse", row, bench_suite::score::rmse(applied, reference)?)?
                    .to_string()
            }
            None => String::new(),
        };
        out.push_str(&format!("{axis},{e},{final_error},{rmse}\n"));
    }
    emit(args.out.as_deref(), &out)
}

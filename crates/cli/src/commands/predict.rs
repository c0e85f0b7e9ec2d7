//! `forcegen predict`: a force profile along a desired trajectory from a saved policy.

use std::path::PathBuf;

use generalize::{ForceLimit, OutsideData, Status, TaskPolicy};
use motion::{DerivativeMode, Resampling, Table};

use super::{CmdResult, emit_table};

/// Arguments of `forcegen predict`.
///
/// Reads the policy and the desired trajectory (the demonstration schema without force
/// columns: `t, x_<axis>…, [v_<axis>…, a_<axis>…]`), checks it against the policy (every
/// axis present, the same Δt), and writes `t, f_<axis>…, dist_<axis>…`: the clamped
/// force of each axis and the distance of each query to the demonstrated data in
/// z-units, then `status_<axis>…`: per query the flags of `generalize::Status` as a
/// number (0 inside the data; bit 0 far beyond the distance threshold, bit 1 clamped,
/// bit 2 no active receptive field, bit 3 an input outside its demonstrated range), then
/// `trusted_<axis>…`: 1 where no flag is raised (`Status::trusted`, the gate to use),
/// 0 otherwise. Counts of flagged queries also go to stderr.
#[derive(clap::Args)]
pub struct Args {
    /// The model file written by `forcegen fit`.
    #[arg(long, value_name = "policy.fgp")]
    policy: PathBuf,
    /// The desired trajectory CSV.
    #[arg(long, value_name = "D.csv")]
    desired: PathBuf,
    /// Where the desired velocities and accelerations come from (default: as the policy
    /// was fitted).
    #[arg(long, value_name = "recompute|logged")]
    derivatives: Option<DerivativeMode>,
    #[command(flatten)]
    read: super::read_args::ReadArgs,
    /// A desired trajectory at another rate than the policy's, or with jittered stamps:
    /// resample it onto the policy's rate (linear interpolation of the positions,
    /// derivatives recomputed), predict there, and write the forces and distances
    /// interpolated back onto the desired trajectory's own times, one row per desired
    /// sample.
    #[arg(long, conflicts_with = "rate")]
    resample: bool,
    /// Clamp every force to ±N newtons (default: the policy's limit, a quarter of each
    /// axis's demonstrated force span beyond that span).
    #[arg(long, value_name = "N", conflicts_with = "force_margin", allow_hyphen_values = true)]
    clamp: Option<f64>,
    /// Clamp every force to its axis's demonstrated range widened by this fraction of
    /// the range on either side.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    force_margin: Option<f64>,
    /// Distance in z-units beyond which a query is flagged far (default: each axis's
    /// threshold calibrated on the demonstrations when the policy was fitted, the largest
    /// distance of a demonstration left out from the average of the others).
    #[arg(long, value_name = "Z", allow_hyphen_values = true)]
    distance_threshold: Option<f64>,
    /// Stop with an error at the first query far from the data or without support,
    /// instead of writing the clamped extrapolation with its status.
    #[arg(long)]
    strict: bool,
    /// Output CSV (default: stdout).
    #[arg(long, value_name = "forces.csv")]
    out: Option<PathBuf>,
}

/// Runs `forcegen predict`.
pub fn run(args: Args) -> CmdResult {
    if let Some(out) = &args.out {
        super::refuse_overwriting_inputs("--out", out, [args.policy.as_path(), &args.desired])?;
    }
    let mut policy = TaskPolicy::load(&args.policy)?;
    let mut limits = *policy.limits();
    if let Some(c) = args.clamp {
        limits.force = ForceLimit::Absolute(c);
    }
    if let Some(m) = args.force_margin {
        limits.force = ForceLimit::Margin(m);
    }
    if let Some(z) = args.distance_threshold {
        limits.distance_threshold = Some(z);
    }
    if args.strict {
        limits.outside_data = OutsideData::Error;
    }
    policy.set_limits(limits)?;
    let mode = args.derivatives.unwrap_or(policy.derivatives());
    let mut opts = args.read.options(mode)?;
    let policy_rate = 1.0 / policy.dt();
    let policy_hz = hz(policy_rate);
    // With --resample, the desired times (in the schema's units) onto which the forces
    // are interpolated back.
    let mut own_times = None;
    if args.resample {
        let table = opts.schema.apply(&motion::Table::read(&args.desired, true)?)?;
        own_times = Some(table.column("t")?.to_vec());
        opts.resample = Some(Resampling { rate: policy_rate, max_gap_steps: args.read.max_gap });
    }
    let (desired, report) =
        motion::read_trajectory_with_report(&args.desired, &opts).map_err(|e| match e {
            motion::Error::Csv { ref message, .. } if message.contains("time is not uniform") => {
                format!(
                    "{e}; or add --resample to resample it onto the policy's rate ({policy_hz} Hz)"
                )
            }
            other => other.to_string(),
        })?;
    super::read_args::warn_gap(&args.desired, report.as_ref());
    let profile = policy.force_profile(&desired).map_err(|e| match e {
        generalize::Error::DtMismatch { index: None, expected, found } => format!(
            "{}: sampled every {found} s ({} Hz), the policy every {expected} s ({policy_hz} Hz): \
             add --resample to resample it onto the policy's rate (the forces are then written \
             at the desired trajectory's own times), or resample it first with `forcegen \
             resample {} --rate {policy_hz} --out OUT.csv`",
            args.desired.display(),
            hz(1.0 / found),
            args.desired.display()
        ),
        e => format!("{}: {e}", args.desired.display()),
    })?;
    refuse_non_finite(&profile, &args.desired)?;
    let table = profile.table();
    let table = match &own_times {
        None => table,
        Some(times) => onto_times(&table, times)?,
    };
    emit_table(args.out.as_deref(), &table)?;
    let n = profile.t.len();
    let [far, clamped, unsupported, out_of_range] =
        [Status::FAR, Status::CLAMPED, Status::NO_SUPPORT, Status::OUT_OF_RANGE]
            .map(|s| profile.count(s));
    let trusted = profile.trusted();
    for (i, axis) in profile.axes.iter().enumerate() {
        if trusted[i] < n {
            let (lo, hi) = policy.force_bounds(i)?;
            super::print_stderr(&format!(
                "forcegen: axis {axis}: of {n} queries, {} not trusted (trusted_{axis} 0): {} \
                 farther than {} z-units from the demonstrations (extrapolation), {} with an \
                 input outside its demonstrated range, {} without an active receptive field, \
                 {} forces clamped to [{lo}, {hi}] N (see the status_{axis} column)",
                n - trusted[i],
                far[i],
                policy.distance_threshold(i)?,
                out_of_range[i],
                unsupported[i],
                clamped[i],
            ));
        }
    }
    Ok(())
}

/// A rate for a message: a whole number of Hz when it is one to 1e-6 relative (a mean
/// step of 0.0010000000000000002 s is 1000 Hz), otherwise as it is.
fn hz(rate: f64) -> f64 {
    if (rate - rate.round()).abs() <= 1e-6 * rate { rate.round() } else { rate }
}

/// The profile `table` (at the policy's rate, first column `t`) at the desired
/// trajectory's own `times`, one row per time: forces and distances linearly
/// interpolated, a status the union of the flags of the two grid samples around the time
/// (its own flags at a grid time), `trusted` only where both are. The grid (from the
/// desired trajectory's first time, at the policy's step) ends at most one step before
/// the desired trajectory's last time; the times after its last sample take that
/// sample's values, held, with its status.
fn onto_times(table: &Table, times: &[f64]) -> Result<Table, motion::Error> {
    let grid = table.column("t")?;
    let mut columns: Vec<Vec<f64>> = vec![times.to_vec()];
    for (h, c) in table.headers().iter().zip(table.columns()).skip(1) {
        let status = h.starts_with("status_");
        let trusted = h.starts_with("trusted_");
        let mut out = Vec::with_capacity(times.len());
        let mut seg = 0;
        for &t in times {
            if grid.len() < 2 {
                out.push(c[0]);
                continue;
            }
            while seg + 2 < grid.len() && grid[seg + 1] <= t {
                seg += 1;
            }
            let u = ((t - grid[seg]) / (grid[seg + 1] - grid[seg])).clamp(0.0, 1.0);
            let (a, b) = (c[seg], c[seg + 1]);
            let one = if u <= 1e-9 {
                Some(a)
            } else if u >= 1.0 - 1e-9 {
                Some(b)
            } else {
                None
            };
            out.push(match one {
                Some(v) if status || trusted => v,
                // Flags are small integers stored as f64: the union of both neighbours.
                None if status => f64::from(a as u32 | b as u32),
                None if trusted => a.min(b),
                _ => a + u * (b - a),
            });
        }
        columns.push(out);
    }
    Table::new(table.headers().to_vec(), columns)
}

/// A force or distance that is not finite comes from a desired trajectory with values far
/// outside anything a policy can answer (a cell at 1e300): an error at the first such
/// row, naming the desired file, instead of an output no reader accepts.
fn refuse_non_finite(profile: &generalize::ForceProfile, desired: &std::path::Path) -> CmdResult {
    let columns =
        profile.axes.iter().zip(&profile.force).map(|(a, c)| (format!("f_{a}"), c)).chain(
            profile.axes.iter().zip(&profile.distance).map(|(a, c)| (format!("dist_{a}"), c)),
        );
    let first = columns
        .filter_map(|(name, c)| c.iter().position(|v| !v.is_finite()).map(|k| (k, name, c[k])))
        .min_by_key(|(k, _, _)| *k);
    match first {
        None => Ok(()),
        Some((k, name, value)) => Err(format!(
            "{}: data row {} (t = {} s): the policy's `{name}` is {value}, not a finite number: \
             the desired trajectory near this row is far outside any usable range (its \
             positions, or the velocities and accelerations derived from them); nothing was \
             written",
            desired.display(),
            k + 1,
            profile.t[k]
        )
        .into()),
    }
}

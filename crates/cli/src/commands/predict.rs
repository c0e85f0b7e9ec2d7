//! `forcegen predict`: a force profile along a desired trajectory from a saved policy.

use std::path::PathBuf;

use generalize::{ForceLimit, OutsideData, Status, TaskPolicy};
use motion::{DerivativeMode, ReadOptions};

use super::{CmdResult, emit_table};

/// Arguments of `forcegen predict`.
///
/// Reads the policy and the desired trajectory (the demonstration schema without force
/// columns: `t, x_<axis>…, [v_<axis>…, a_<axis>…]`), checks it against the policy (every
/// axis present, the same Δt), and writes `t, f_<axis>…, dist_<axis>…`: the clamped
/// force of each axis and the distance of each query to the demonstrated data in
/// z-units, then `status_<axis>…`: per query the flags of `generalize::Status` as a
/// number (0 inside the data; bit 0 far beyond the distance threshold, bit 1 clamped,
/// bit 2 no active receptive field, bit 3 an input outside its demonstrated range).
/// Counts of flagged queries also go to stderr.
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
    /// The axes to read from the desired trajectory, comma-separated (default: every
    /// `x_<axis>` column; the policy takes its own axes by name and ignores the rest).
    #[arg(long, value_name = "n,p", value_delimiter = ',')]
    axes: Option<Vec<String>>,
    /// Clamp every force to ±N newtons (default: the policy's limit, a quarter of each
    /// axis's demonstrated force span beyond that span).
    #[arg(long, value_name = "N", conflicts_with = "force_margin", allow_negative_numbers = true)]
    clamp: Option<f64>,
    /// Clamp every force to its axis's demonstrated range widened by this fraction of
    /// the range on either side.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    force_margin: Option<f64>,
    /// Distance in z-units beyond which a query is flagged (default: the policy's, 3).
    #[arg(long, value_name = "Z", allow_negative_numbers = true)]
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
        limits.distance_threshold = z;
    }
    if args.strict {
        limits.outside_data = OutsideData::Error;
    }
    policy.set_limits(limits)?;
    let mode = args.derivatives.unwrap_or(policy.derivatives());
    let desired = motion::read_trajectory(
        &args.desired,
        &ReadOptions { derivatives: mode, axes: args.axes.clone(), ..Default::default() },
    )?;
    let profile =
        policy.force_profile(&desired).map_err(|e| format!("{}: {e}", args.desired.display()))?;
    refuse_non_finite(&profile, &args.desired)?;
    emit_table(args.out.as_deref(), &profile.table())?;
    let n = profile.t.len();
    let [far, clamped, unsupported] =
        [Status::FAR, Status::CLAMPED, Status::NO_SUPPORT].map(|s| profile.count(s));
    for (i, axis) in profile.axes.iter().enumerate() {
        if far[i] > 0 || clamped[i] > 0 || unsupported[i] > 0 {
            let (lo, hi) = policy.force_bounds(i)?;
            super::print_stderr(&format!(
                "forcegen: axis {axis}: of {n} queries, {} farther than {} z-units from the \
                 demonstrations (extrapolation), {} without an active receptive field, {} \
                 forces clamped to [{lo}, {hi}] N (see the status_{axis} column)",
                far[i],
                policy.limits().distance_threshold,
                unsupported[i],
                clamped[i],
            ));
        }
    }
    Ok(())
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

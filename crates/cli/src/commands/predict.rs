//! `forcegen predict`: a force profile along a desired trajectory from a saved policy.

use std::path::PathBuf;

use generalize::{ForceLimit, OutsideData, Status, TaskPolicy};
use motion::{DerivativeMode, ReadOptions};

use super::{CmdResult, emit};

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
        &ReadOptions { derivatives: mode, ..Default::default() },
    )?;
    let profile =
        policy.force_profile(&desired).map_err(|e| format!("{}: {e}", args.desired.display()))?;
    emit(args.out.as_deref(), &profile.table().to_csv_string())?;
    let n = profile.t.len();
    let [far, clamped, unsupported] =
        [Status::FAR, Status::CLAMPED, Status::NO_SUPPORT].map(|s| profile.count(s));
    for (i, axis) in profile.axes.iter().enumerate() {
        if far[i] > 0 || clamped[i] > 0 || unsupported[i] > 0 {
            let (lo, hi) = policy.force_bounds(i)?;
            eprintln!(
                "forcegen: axis {axis}: of {n} queries, {} farther than {} z-units from the \
                 demonstrations (extrapolation), {} without an active receptive field, {} \
                 forces clamped to [{lo}, {hi}] N (see the status_{axis} column)",
                far[i],
                policy.limits().distance_threshold,
                unsupported[i],
                clamped[i],
            );
        }
    }
    Ok(())
}

//! `forcegen predict`: a force profile along a desired trajectory from a saved policy.

use std::path::PathBuf;

use generalize::TaskPolicy;
use motion::{DerivativeMode, ReadOptions};

use super::{CmdResult, emit_table};

/// Arguments of `forcegen predict`.
///
/// Reads the policy and the desired trajectory (the demonstration schema without force
/// columns: `t, x_<axis>…, [v_<axis>…, a_<axis>…]`), checks it against the policy (every
/// axis present, the same Δt), and writes `t, f_<axis>…, dist_<axis>…`: the clamped
/// force of each axis and the distance of each query to the demonstrated data in
/// z-units. Counts of queries beyond the distance threshold (extrapolation) and of
/// clamped forces go to stderr.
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
    /// Output force limit in N (default: the policy's, 100 N unless fitted otherwise).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    clamp: Option<f64>,
    /// Distance in z-units beyond which a query is flagged (default: the policy's, 3).
    #[arg(long, value_name = "Z", allow_negative_numbers = true)]
    distance_threshold: Option<f64>,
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
    if let Some(c) = args.clamp {
        policy.set_clamp(c)?;
    }
    if let Some(z) = args.distance_threshold {
        policy.set_distance_threshold(z)?;
    }
    let mode = args.derivatives.unwrap_or(policy.derivatives());
    let desired = motion::read_trajectory(
        &args.desired,
        &ReadOptions { derivatives: mode, ..Default::default() },
    )?;
    let profile = policy.force_profile(&desired)?;
    refuse_non_finite(&profile, &args.desired)?;
    emit_table(args.out.as_deref(), &profile.table())?;
    let n = profile.t.len();
    for (i, axis) in profile.axes.iter().enumerate() {
        if profile.flagged[i] > 0 || profile.clamped[i] > 0 {
            super::print_stderr(&format!(
                "forcegen: axis {axis}: {} of {n} queries farther than {} z-units from the \
                 demonstrations (extrapolation), {} forces clamped to ±{} N",
                profile.flagged[i],
                policy.options().distance_threshold,
                profile.clamped[i],
                policy.options().clamp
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

//! `forcegen relevance`: the Pearson coefficients of Eq. 15, or the mutual information of
//! the same pairs.

use std::path::PathBuf;

use motion::DerivativeMode;

use super::{CmdResult, emit};

/// The relevance measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Measure {
    /// The Pearson coefficient of Eq. 15.
    Pearson,
    /// Mutual information in nats (KSG estimator, k nearest neighbours).
    Mi,
}

/// Arguments of `forcegen relevance`.
///
/// Prints, for every axis i and every other axis j, the Pearson coefficient (the
/// paper's Eq. 15) of the coupling inputs `x_j` and `v_j` with the force `f_i` over all
/// samples of the given demonstrations, as CSV `input,force,pearson` (or JSON); with
/// `--measure mi` their mutual information in nats instead, as `input,force,mi`.
#[derive(clap::Args)]
pub struct Args {
    /// The measure: Eq. 15's Pearson coefficient, or mutual information (KSG).
    #[arg(long, value_enum, default_value = "pearson")]
    measure: Measure,
    /// Neighbour order of the mutual-information estimator (`--measure mi` only; default 3).
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    k: Option<usize>,
    /// Where velocities come from: recompute (Savitzky–Golay) or logged.
    #[arg(long, value_name = "recompute|logged", default_value = "recompute")]
    derivatives: DerivativeMode,
    #[command(flatten)]
    read: super::read_args::ReadArgs,
    /// Print JSON instead of CSV.
    #[arg(long)]
    json: bool,
    /// The demonstrations.
    #[arg(value_name = "demo.csv", required = true)]
    demos: Vec<PathBuf>,
}

/// Runs `forcegen relevance`.
pub fn run(args: Args) -> CmdResult {
    if args.measure == Measure::Pearson && args.k.is_some() {
        return Err("--k is only used by --measure mi".into());
    }
    let demos = super::read_args::read_demonstrations(&args.demos, args.derivatives, &args.read)?;
    let name_file = |e: generalize::Error| match e.demonstration().and_then(|k| args.demos.get(k)) {
        Some(path) => format!("{}: {e}", path.display()),
        None => e.to_string(),
    };
    if args.measure == Measure::Mi {
        let table = generalize::mi_relevance(&demos, args.k.unwrap_or(3)).map_err(name_file)?;
        let text = if args.json {
            let mut s = serde_json::to_string_pretty(&table)?;
            s.push('\n');
            s
        } else {
            table.to_string()
        };
        return emit(None, &text);
    }
    let table = generalize::relevance(&demos).map_err(name_file)?;
    // No output holds a number no reader takes back: an undefined coefficient is an error.
    if let Some((k, r)) = table.rows.iter().enumerate().find(|(_, r)| !r.pearson.is_finite()) {
        return Err(format!(
            "data row {} (`{}` with `{}`), column `pearson`: the coefficient is undefined \
             ({}) because one of the two is constant over every demonstration",
            k + 1,
            r.input,
            r.force,
            r.pearson
        )
        .into());
    }
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&table)?;
        s.push('\n');
        s
    } else {
        table.to_string()
    };
    emit(None, &text)
}

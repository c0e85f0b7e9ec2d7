//! `forcegen mi`: the mutual information of two single-column CSV series.

use std::path::{Path, PathBuf};

use motion::{Table, push_number};

use super::CmdResult;

/// Arguments of `forcegen mi`.
///
/// Each file is a numeric CSV with one column and one row per sample; the two need the same
/// number of rows (row i of one is paired with row i of the other). Prints the estimate of
/// `I(X; Y)` in nats by the Kraskov–Stögbauer–Grassberger estimator (algorithm 1, max-norm,
/// both series standardized, ties broken by a seeded 1e-10 jitter).
#[derive(clap::Args)]
pub struct Args {
    /// The first series.
    #[arg(long, value_name = "X.csv")]
    x: PathBuf,
    /// The second series.
    #[arg(long, value_name = "Y.csv")]
    y: PathBuf,
    /// Neighbour order k (1 to 64, below the number of samples).
    #[arg(long, value_name = "K", default_value_t = 3, allow_negative_numbers = true)]
    k: usize,
    /// The files have no header row.
    #[arg(long)]
    no_header: bool,
    /// Print a JSON object {"mi", "k", "n"}.
    #[arg(long)]
    json: bool,
}

fn read_column(path: &Path, header: bool) -> Result<Vec<f64>, String> {
    let table = Table::read(path, header).map_err(|e| e.to_string())?;
    match table.columns() {
        [] => Err(format!("{}: no columns", path.display())),
        [col] if col.is_empty() => Err(format!("{}: no data rows", path.display())),
        [col] => Ok(col.clone()),
        cols => Err(format!(
            "{}: {} columns; `forcegen mi` takes one column per file",
            path.display(),
            cols.len()
        )),
    }
}

/// Runs `forcegen mi`.
pub fn run(args: Args) -> CmdResult {
    let x = read_column(&args.x, !args.no_header)?;
    let y = read_column(&args.y, !args.no_header)?;
    if x.len() != y.len() {
        return Err(format!(
            "{} has {} data rows but {} has {}: the series are paired row by row",
            args.x.display(),
            x.len(),
            args.y.display(),
            y.len()
        )
        .into());
    }
    let mi = regress::MiParams::default()
        .k(args.k)
        .estimate(&x, &y)
        .map_err(|e| format!("--k {}, {} samples: {e}", args.k, x.len()))?;
    let mut out = String::new();
    if args.json {
        out = serde_json::to_string(&serde_json::json!({ "mi": mi, "k": args.k, "n": x.len() }))?;
    } else {
        push_number(&mut out, mi);
    }
    out.push('\n');
    super::print_stdout(&out)
}

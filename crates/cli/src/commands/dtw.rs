//! `forcegen dtw`: the DTW distance between two numeric CSV series.

use std::fmt::Write as _;
use std::path::PathBuf;

use align::{DtwOptions, Normalization};
use motion::{Table, push_number};

use super::CmdResult;

/// Arguments of `forcegen dtw`.
///
/// Each file is a numeric CSV, one row per time step and one column per channel (all
/// columns are used; both files need the same number of columns). Prints the distance
/// `sqrt(D(n−1, m−1))` of dependent multidimensional DTW with squared Euclidean local cost
/// and the symmetric1 step pattern (dtaidistance's and tslearn's convention). With
/// `--path` (and no `--json`) the warping path follows as CSV lines `i,j` under a header.
#[derive(clap::Args)]
pub struct Args {
    /// First series (n rows).
    #[arg(value_name = "A.csv")]
    a: PathBuf,
    /// Second series (m rows).
    #[arg(value_name = "B.csv")]
    b: PathBuf,
    /// Sakoe–Chiba band half-width W (widened by |n − m| on the longer side).
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    band: Option<usize>,
    /// Channel normalization before the cost: none (raw DTW), series (z-score each
    /// series), pooled (z-score with statistics of both series together).
    #[arg(long, value_name = "none|series|pooled", default_value = "none")]
    normalize: Normalization,
    #[command(flatten)]
    limits: super::LimitArgs,
    /// Also compute and print the warping path.
    #[arg(long)]
    path: bool,
    /// Threads for the dynamic program: the same result on any number, faster on long
    /// series where the machine's cores are real (docs/methods.md, DTW).
    #[arg(long, value_name = "N", default_value_t = 1, allow_negative_numbers = true)]
    threads: usize,
    /// The files have no header row.
    #[arg(long)]
    no_header: bool,
    /// Print a JSON object {"distance", "cost", "n", "m"[, "path"]}.
    #[arg(long)]
    json: bool,
}

/// A CSV as a row-major n × c series.
fn read_series(path: &std::path::Path, header: bool) -> Result<(Vec<f64>, usize, usize), String> {
    let table = Table::read(path, header).map_err(|e| e.to_string())?;
    let (n, c) = (table.rows(), table.columns().len());
    if n == 0 || c == 0 {
        return Err(format!("{}: no data rows (an empty series)", path.display()));
    }
    let mut data = Vec::with_capacity(n * c);
    for k in 0..n {
        data.extend(table.columns().iter().map(|col| col[k]));
    }
    Ok((data, n, c))
}

/// Runs `forcegen dtw`.
pub fn run(args: Args) -> CmdResult {
    let (a, n, ca) = read_series(&args.a, !args.no_header)?;
    let (b, m, cb) = read_series(&args.b, !args.no_header)?;
    if ca != cb {
        return Err(align::Error::ChannelMismatch {
            a_name: args.a.display().to_string(),
            a: ca,
            b_name: args.b.display().to_string(),
            b: cb,
        }
        .into());
    }
    let opts = DtwOptions {
        band: args.band,
        normalization: args.normalize,
        limits: args.limits.limits(),
        ..Default::default()
    };
    let explain = |e: align::Error| super::explain_align_error(&e);
    let (distance, cost, path) = if args.path {
        let al = align::dtw_parallel(&a, &b, ca, &opts, args.threads).map_err(explain)?;
        (al.distance, al.cost, Some(al.path))
    } else {
        let d = align::dtw_distance_parallel(&a, &b, ca, &opts, args.threads)
            .map_err(explain)?
            .ok_or("DTW was abandoned")?;
        (d, d * d, None)
    };
    let mut out = String::new();
    if args.json {
        let mut obj = serde_json::json!({ "distance": distance, "cost": cost, "n": n, "m": m });
        if let Some(p) = &path {
            obj["path"] = serde_json::json!(p.iter().map(|&(i, j)| [i, j]).collect::<Vec<_>>());
        }
        out = serde_json::to_string(&obj)?;
        out.push('\n');
    } else {
        push_number(&mut out, distance);
        out.push('\n');
        if let Some(p) = &path {
            out.push_str("i,j\n");
            for (i, j) in p {
                let _ = writeln!(out, "{i},{j}");
            }
        }
    }
    super::print_stdout(&out)
}

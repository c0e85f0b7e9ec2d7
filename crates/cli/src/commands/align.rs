//! `forcegen align`: demonstrations onto one timeline, written as demonstration CSVs.

use std::path::{Path, PathBuf};

use align::{AlignOptions, Normalization, Reference};
use motion::{DerivativeMode, WriteOptions};

use super::CmdResult;

/// Arguments of `forcegen align`.
///
/// Reads each demonstration CSV (`t, x_<axis>…, v_<axis>…, [a_<axis>…,] f_<axis>…`),
/// computes velocities and accelerations on its own time base (Savitzky–Golay, 0.051 s,
/// order 3) unless `--derivatives logged`, aligns them with multidimensional DTW over x, v
/// and f of every axis (z-scored per series), and writes each one, warped onto the
/// reference's timeline, to DIR under its own file name (`a_` columns included). Prints
/// one line per demonstration: input, output and DTW distance to the reference.
#[derive(clap::Args)]
pub struct Args {
    /// The reference: a 1-based position in the file list, `medoid` (least total DTW
    /// distance to the others), or `dba` (DTW barycenter average started at the medoid).
    #[arg(long, value_name = "K|medoid|dba", default_value = "medoid")]
    reference: String,
    /// DBA refinement steps (with `--reference dba`).
    #[arg(long, value_name = "N", default_value_t = 10, allow_negative_numbers = true)]
    dba_iterations: usize,
    /// Where velocities and accelerations come from: recompute (Savitzky–Golay
    /// derivatives of the positions) or logged (the file's `v_`/`a_` columns).
    #[arg(long, value_name = "recompute|logged", default_value = "recompute")]
    derivatives: DerivativeMode,
    #[command(flatten)]
    read: super::read_args::ReadArgs,
    /// Sakoe–Chiba band half-width (default: no band).
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    band: Option<usize>,
    /// Channel normalization before the cost: none, series or pooled.
    #[arg(long, value_name = "none|series|pooled", default_value = "series")]
    normalize: Normalization,
    #[command(flatten)]
    limits: super::LimitArgs,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    out_dir: PathBuf,
    /// The demonstrations.
    #[arg(value_name = "demo.csv", required = true)]
    demos: Vec<PathBuf>,
}

fn reference(spec: &str, count: usize, iterations: usize) -> Result<Reference, String> {
    Reference::parse(spec, count, 1, Some(iterations))
        .map_err(|e| format!("--reference {spec}: {e}"))
}

/// Runs `forcegen align`.
pub fn run(args: Args) -> CmdResult {
    let reference = reference(&args.reference, args.demos.len(), args.dba_iterations)?;
    let mut outputs: Vec<PathBuf> = Vec::with_capacity(args.demos.len());
    for path in &args.demos {
        let name = path.file_name().ok_or_else(|| format!("{}: not a file", path.display()))?;
        let out = args.out_dir.join(name);
        if let Some(k) = outputs.iter().position(|o| *o == out) {
            return Err(format!(
                "{} and {} would both be written to {}",
                args.demos[k].display(),
                path.display(),
                out.display()
            )
            .into());
        }
        outputs.push(out);
    }
    for out in &outputs {
        super::refuse_overwriting_inputs(
            "--out-dir",
            out,
            args.demos.iter().map(PathBuf::as_path),
        )?;
    }
    let demos = super::read_args::read_demonstrations(&args.demos, args.derivatives, &args.read)?;
    super::warn_suspicious_read(&demos, &args.demos, &args.read, args.derivatives);
    let mut opts = AlignOptions::default();
    opts.dtw.band = args.band;
    opts.dtw.normalization = args.normalize;
    opts.dtw.limits = args.limits.limits();
    let bar = super::progress_bar("aligning");
    let report_progress = |p: align::AlignmentProgress| {
        if let Some(bar) = &bar {
            bar.set_length(p.cells_total);
            bar.set_position(p.cells_done);
        }
    };
    let aligned =
        align::align_demonstrations_with_progress(&demos, reference, &opts, &report_progress)
            .map_err(|e| {
                super::in_file(super::explain_align_error(&e), e.demonstration(), &args.demos)
            })?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    std::fs::create_dir_all(&args.out_dir)
        .map_err(|e| format!("{}: {e}", args.out_dir.display()))?;
    let mut report = String::new();
    let reference_name = match aligned.reference {
        align::AlignedReference::DbaAverage => "DBA average".to_string(),
        align::AlignedReference::Demonstration(k) => args.demos[k].display().to_string(),
    };
    report.push_str(&format!(
        "reference: {reference_name} ({} samples)\n",
        aligned.reference_timeline.len()
    ));
    // Every output is staged before any is renamed: a failure on one replaces none.
    let texts = aligned
        .demonstrations
        .iter()
        .zip(&outputs)
        .map(|(demo, out)| {
            motion::demonstration_table(demo, &WriteOptions::default()).to_csv_string_for(out)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let files: Vec<(&Path, &[u8])> =
        outputs.iter().map(PathBuf::as_path).zip(texts.iter().map(String::as_bytes)).collect();
    motion::write_all_atomic(&files)?;
    for (out, (input, d)) in outputs.iter().zip(args.demos.iter().zip(&aligned.distances)) {
        let mut dist = String::new();
        motion::push_number(&mut dist, *d);
        report.push_str(&format!(
            "{} -> {} (DTW distance {dist})\n",
            input.display(),
            out.display()
        ));
    }
    super::print_stdout(&report)
}

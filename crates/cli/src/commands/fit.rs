//! `forcegen fit`: learn a task policy from demonstrations and save it as a model file.

use std::path::PathBuf;

use align::Reference;
use generalize::{FitOptions, Method};
use motion::DerivativeMode;

use super::CmdResult;

/// Arguments of `forcegen fit`.
///
/// Reads each demonstration CSV (`t, x_<axis>…, v_<axis>…, [a_<axis>…,] f_<axis>…`),
/// computes velocities and accelerations on its own time base (Savitzky–Golay, 0.051 s,
/// order 3) unless `--derivatives logged`, aligns the demonstrations onto the
/// reference's timeline with multidimensional DTW (unless `--aligned`), fits one policy
/// per axis on the Eq. 14 inputs and writes the model file.
#[derive(clap::Args)]
pub struct Args {
    /// The method: gwdl, dlwr, lwr, lwpr or lr.
    #[arg(long, value_name = "gwdl|dlwr|lwr|lwpr|lr")]
    method: Method,
    /// The model file to write (replaced atomically).
    #[arg(long, value_name = "policy.fgp")]
    out: PathBuf,
    /// The alignment reference: a 1-based position in the file list, or `medoid`.
    #[arg(long, value_name = "K|medoid", default_value = "medoid")]
    reference: String,
    /// The files are already on one timeline (equal lengths): do not align.
    #[arg(long)]
    aligned: bool,
    /// Where velocities and accelerations come from: recompute (Savitzky–Golay
    /// derivatives of the positions) or logged (the file's `v_`/`a_` columns as written).
    #[arg(long, value_name = "recompute|logged", default_value = "recompute")]
    derivatives: DerivativeMode,
    /// A fit option, `key=value` (repeatable): coupling=full|none|x,v…, fields=30,
    /// bandwidth=1.0, ridge=1e-6, nearest=raw|standardized, clamp=100,
    /// distance_threshold=3.
    #[arg(long = "set", value_name = "key=value")]
    set: Vec<String>,
    /// The demonstrations (at least two).
    #[arg(value_name = "demo.csv", required = true, num_args = 2..)]
    demos: Vec<PathBuf>,
}

fn reference(spec: &str, count: usize) -> Result<Reference, String> {
    match spec {
        "medoid" => Ok(Reference::Medoid),
        k => match k.parse::<usize>() {
            Ok(k) if (1..=count).contains(&k) => Ok(Reference::Index(k - 1)),
            _ => Err(format!(
                "--reference {k}: expected a position 1..={count} in the file list or medoid"
            )),
        },
    }
}

/// Runs `forcegen fit`.
pub fn run(args: Args) -> CmdResult {
    super::refuse_overwriting_inputs("--out", &args.out, args.demos.iter().map(PathBuf::as_path))?;
    let mut opts = FitOptions::new(args.method);
    opts.derivatives = args.derivatives;
    for kv in &args.set {
        let (k, v) = kv.split_once('=').ok_or_else(|| format!("--set {kv}: expected key=value"))?;
        if k.trim() == "derivatives" {
            return Err("use --derivatives, not --set derivatives=…".into());
        }
        opts.set(k.trim(), v.trim())?;
    }
    let demos = super::read_demonstrations(&args.demos, args.derivatives)?;
    let warnings = super::warn_suspicious(&demos, &args.demos);
    let copies = warnings.iter().filter(|w| matches!(w, motion::DataWarning::Identical { .. }));
    if matches!(opts.method, Method::Gwdl | Method::Dlwr) && copies.count() + 1 == demos.len() {
        return Err(format!(
            "all {} demonstrations are the same recording: {} learns from the differences \
             between demonstrations, and every difference is zero; record demonstrations that \
             differ (another depth, speed or path), or use --method lwr",
            demos.len(),
            opts.method
        )
        .into());
    }
    let fitted = if args.aligned {
        generalize::fit(&demos, &opts)
    } else {
        // `fit_raw` applies the derivative mode again (recomputing is idempotent) before
        // aligning, so library and command line follow one path.
        generalize::fit_raw(&demos, reference(&args.reference, demos.len())?, &opts).map(|f| f.0)
    };
    let policy = fitted.map_err(|e| {
        let hint = match e {
            generalize::Error::UnequalLengths { .. } if args.aligned => {
                "; without --aligned, fit aligns them"
            }
            _ => "",
        };
        super::name_files(&format!("{e}{hint}"), &args.demos)
    })?;
    policy.save(&args.out)?;
    let (k, n) = policy.training_size();
    super::print_stdout(&format!(
        "{}: {} on axes [{}], {k} demonstrations × {n} aligned points, Δt = {} s, derivatives {}\n",
        args.out.display(),
        policy.method(),
        policy.axes().join(", "),
        policy.dt(),
        policy.derivatives()
    ))
}

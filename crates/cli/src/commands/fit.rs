//! `forcegen fit`: learn a task policy from demonstrations and save it as a model file.

use std::path::PathBuf;

use align::Reference;
use generalize::{Method, PolicyParams};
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
    #[command(flatten)]
    read: super::read_args::ReadArgs,
    /// Sakoe–Chiba band half-width of the alignment, in samples (default: full DTW).
    #[arg(long, value_name = "W")]
    band: Option<usize>,
    /// A fit option, `key=value` (repeatable): for every method coupling=full|none|x,v…
    /// and nearest=raw|standardized; for lwr and dlwr fields=30, bandwidth=1.0,
    /// ridge=1e-6; for lwpr epochs=10, cutoff=0, init_d=25. A key the method does not use
    /// is an error.
    #[arg(long = "set", value_name = "key=value")]
    set: Vec<String>,
    /// Fit options written by `forcegen tune --write-options`, applied before any `--set`.
    #[arg(long, value_name = "opts.json")]
    options: Option<PathBuf>,
    /// Fit even when a demonstration has outliers (values far outside the rest of their
    /// channel, each warned about with its file, line and column): by default `fit`
    /// refuses them, as one wild sample moves every range the policy records.
    #[arg(long)]
    allow_outliers: bool,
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

/// What to do about input `column` of `axis`'s policy being constant over every
/// demonstration: its name, and when it is a channel of an axis that never moves (a planar
/// task logged with a third axis), the `--axes` that leaves that axis out.
fn constant_input_hint(
    demos: &[motion::Demonstration],
    training: &generalize::TrainingParams,
    axis: &str,
    column: usize,
    value: f64,
    read: &super::read_args::ReadArgs,
) -> String {
    let Some(first) = demos.first() else { return String::new() };
    let Ok(layout) = generalize::InputLayout::new(first.axes(), &training.coupling) else {
        return String::new();
    };
    let Some(i) = layout.axes().iter().position(|a| a == axis) else { return String::new() };
    let (Some(name), Some(slot)) =
        (layout.input_names(i).get(column).cloned(), layout.slots(i).get(column).copied())
    else {
        return String::new();
    };
    let still = &layout.axes()[slot.axis];
    let moving = |k: usize| {
        demos.iter().any(|d| {
            let x = d.trajectory().position(k);
            x.iter().any(|v| *v != x[0])
        })
    };
    let mut text = format!(
        " (input {} of axis `{axis}` is `{name}`, {value} in every demonstration",
        column + 1
    );
    if !moving(slot.axis) {
        let keep: Vec<&str> =
            layout.axes().iter().filter(|a| *a != still).map(String::as_str).collect();
        text.push_str(&format!(
            "; axis `{still}` does not move in any demonstration: leave it out with --axes {}{}",
            keep.join(","),
            if read.axes.is_some() { " (in place of the --axes given)" } else { "" }
        ));
    }
    text.push(')');
    text
}

/// The largest `--options` file read: 1 MiB (a file `forcegen tune` writes is a few
/// hundred bytes).
const MAX_OPTIONS_BYTES: u64 = 1 << 20;

/// Runs `forcegen fit`.
pub fn run(args: Args) -> CmdResult {
    super::refuse_overwriting_inputs("--out", &args.out, args.demos.iter().map(PathBuf::as_path))?;
    let mut params = PolicyParams::new(args.method).derivatives(args.derivatives).band(args.band);
    if let Some(path) = &args.options {
        let bytes =
            motion::read_limited(path, MAX_OPTIONS_BYTES, "an options file", motion::Expect::Text)?;
        let text = String::from_utf8(bytes)
            .map_err(|e| format!("{}: not UTF-8 text ({e})", path.display()))?;
        let file: super::tune::OptionsFile =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if file.method != args.method.name() {
            return Err(format!(
                "{}: the options are for {}, not for --method {}",
                path.display(),
                file.method,
                args.method
            )
            .into());
        }
        for (k, v) in &file.set {
            params.set(k, v).map_err(|e| format!("{}: {e}", path.display()))?;
        }
    }
    for kv in &args.set {
        let (k, v) = kv.split_once('=').ok_or_else(|| format!("--set {kv}: expected key=value"))?;
        match k.trim() {
            "derivatives" => return Err("use --derivatives, not --set derivatives=…".into()),
            "method" => return Err("use --method, not --set method=…".into()),
            key => params.set(key, v.trim())?,
        }
    }
    if args.aligned && args.band.is_some() {
        return Err("--band sets the alignment; with --aligned nothing is aligned".into());
    }
    let demos = super::read_args::read_demonstrations(&args.demos, args.derivatives, &args.read)?;
    let warnings = super::warn_suspicious_read(&demos, &args.demos, &args.read, args.derivatives);
    let outliers =
        warnings.iter().filter(|w| matches!(w, motion::DataWarning::Outlier { .. })).count();
    if outliers > 0 && !args.allow_outliers {
        return Err(format!(
            "{outliers} channel(s) of the demonstrations have outliers (warned about above): \
             correct or drop those rows, or pass --allow-outliers to fit on them anyway (the \
             default force clamp then leaves them out)"
        )
        .into());
    }
    let copies = warnings.iter().filter(|w| matches!(w, motion::DataWarning::Identical { .. }));
    if matches!(args.method, Method::Gwdl | Method::Dlwr) && copies.count() + 1 == demos.len() {
        return Err(format!(
            "all {} demonstrations are the same recording: {} learns from the differences \
             between demonstrations, and every difference is zero; record demonstrations that \
             differ (another depth, speed or path), or use --method lwr",
            demos.len(),
            args.method
        )
        .into());
    }
    let params = params.reference(reference(&args.reference, demos.len())?).check()?;
    let fitted = if args.aligned {
        params.fit_aligned(&demos)
    } else {
        // `fit` applies the derivative mode again (recomputing is idempotent) before
        // aligning, so library and command line follow one path.
        params.fit(&demos).map(|f| f.policy)
    };
    let constant_hint = |e: &generalize::Error| -> String {
        let generalize::Error::Regress {
            axis,
            source: regress::Error::ConstantColumn { column, value, .. },
            ..
        } = e
        else {
            return String::new();
        };
        constant_input_hint(&demos, params.training(), axis, *column, *value, &args.read)
    };
    let policy = fitted.map_err(|e| {
        let constant = constant_hint(&e);
        let hint = match e {
            generalize::Error::UnequalLengths { .. } if args.aligned => {
                "; without --aligned, fit aligns them"
            }
            _ => constant.as_str(),
        };
        // Errors that compare a demonstration with the first one name both files.
        let first = match e {
            generalize::Error::UnequalLengths { .. }
            | generalize::Error::AxesMismatch { .. }
            | generalize::Error::DtMismatch { index: Some(_), .. } => args.demos.first(),
            _ => None,
        };
        let first =
            first.map_or(String::new(), |p| format!(" (demonstration 1 is {})", p.display()));
        match e.demonstration().and_then(|k| args.demos.get(k)) {
            Some(path) => format!("{}: {e}{hint}{first}", path.display()),
            None => format!("{e}{hint}{first}"),
        }
    })?;
    policy.save(&args.out)?;
    // `save` decoded the bytes before writing them; reading the file back checks what
    // reached the disk. A device or FIFO cannot be read back.
    if std::fs::metadata(&args.out).is_ok_and(|m| m.is_file()) {
        let loaded = generalize::TaskPolicy::load(&args.out)?;
        if loaded.to_bytes() != policy.to_bytes() {
            return Err(format!(
                "{}: the saved policy reads back different from the one fitted",
                args.out.display()
            )
            .into());
        }
    }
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

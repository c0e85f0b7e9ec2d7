//! The flags `forcegen fit` and `forcegen tune` share (one `#[command(flatten)]` group)
//! and their translation into the fitting recipe's parameters.

use std::path::PathBuf;

use generalize::{AlignmentChoice, CheckedPolicyParams, Method, PolicyParams, Screening};
use motion::DerivativeMode;

/// The flags of the fitting recipe: what `fit` fits with and `tune` validates with.
#[derive(clap::Args)]
pub struct RecipeArgs {
    /// The method: gwdl, dlwr, lwr, lwpr or lr (`tune`: lwr, dlwr or lwpr; gwdl and lr
    /// have no hyperparameters).
    #[arg(long, value_name = "gwdl|dlwr|lwr|lwpr|lr")]
    pub method: Method,
    /// The alignment reference: a 1-based position in the file list, or `medoid`.
    #[arg(long, value_name = "K|medoid", default_value = "medoid")]
    pub reference: String,
    /// The files are already on one timeline (equal lengths): do not align.
    #[arg(long)]
    pub aligned: bool,
    /// Where velocities and accelerations come from: recompute (Savitzky–Golay
    /// derivatives of the positions) or logged (the file's `v_`/`a_` columns as written).
    #[arg(long, value_name = "recompute|logged", default_value = "recompute")]
    pub derivatives: DerivativeMode,
    #[command(flatten)]
    pub read: super::read_args::ReadArgs,
    /// Sakoe–Chiba band half-width of the alignment, in samples (default: full DTW).
    #[arg(long, value_name = "W")]
    pub band: Option<usize>,
    /// A fit option, `key=value` (repeatable): for every method coupling=full|none|x,v…
    /// and nearest=raw|standardized; for lwr and dlwr fields=30, bandwidth=1.0,
    /// ridge=1e-6; for lwpr epochs=10, cutoff=0, init_d=25. A key the method does not use
    /// is an error. (`tune`: a key fixed here is taken off the grid.)
    #[arg(long = "set", value_name = "key=value")]
    pub set: Vec<String>,
    /// Fit options written by `forcegen tune --write-options`, applied before any `--set`.
    #[arg(long, value_name = "opts.json")]
    pub options: Option<PathBuf>,
    /// Fit even when a demonstration has outliers (values far outside the rest of their
    /// channel, each warned about with its file, line and column): by default `fit` (and
    /// `tune`) refuse them, as one wild sample moves every range the policy records.
    #[arg(long)]
    pub allow_outliers: bool,
}

/// The largest `--options` file read: 1 MiB (a file `forcegen tune` writes is a few
/// hundred bytes).
const MAX_OPTIONS_BYTES: u64 = 1 << 20;

/// One `--set key=value`, split and trimmed: the one reader of `--set`.
pub fn split_set(kv: &str) -> Result<(&str, &str), String> {
    let (k, v) = kv.split_once('=').ok_or_else(|| format!("--set {kv}: expected key=value"))?;
    Ok((k.trim(), v.trim()))
}

impl RecipeArgs {
    /// The `--options` file's options (none without one).
    fn file_options(&self) -> Result<Vec<(String, String)>, String> {
        let mut all = Vec::new();
        if let Some(path) = &self.options {
            let bytes = motion::read_limited(
                path,
                MAX_OPTIONS_BYTES,
                "an options file",
                motion::Expect::Text,
            )
            .map_err(|e| e.to_string())?;
            let text = String::from_utf8(bytes)
                .map_err(|e| format!("{}: not UTF-8 text ({e})", path.display()))?;
            let file: super::tune::OptionsFile =
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
            if file.method != self.method.name() {
                return Err(format!(
                    "{}: the options are for {}, not for --method {}",
                    path.display(),
                    file.method,
                    self.method
                ));
            }
            all.extend(file.set);
        }
        Ok(all)
    }

    /// The keys the options fix, in the order given: the `--options` file's, then
    /// `--set`'s (with the `--set` each came from, `None` for the file's).
    pub fn fixed_keys(&self) -> Result<Vec<(String, Option<&str>)>, String> {
        let mut keys: Vec<(String, Option<&str>)> =
            self.file_options()?.into_iter().map(|(k, _)| (k, None)).collect();
        for kv in &self.set {
            keys.push((split_set(kv)?.0.to_string(), Some(kv.as_str())));
        }
        Ok(keys)
    }

    /// The parameters of these flags for `count` demonstrations: method, derivatives, the
    /// options (the `--options` file's, whose errors name it, then `--set`'s), the reference
    /// and the alignment, checked.
    pub fn params(&self, count: usize) -> Result<CheckedPolicyParams, String> {
        let mut params = PolicyParams::new(self.method).derivatives(self.derivatives);
        if let Some(path) = &self.options {
            // The file's options first, each error naming the file.
            for (k, v) in &self.file_options()? {
                params.set(k, v).map_err(|e| format!("{}: {e}", path.display()))?;
            }
        }
        for kv in &self.set {
            match split_set(kv)? {
                ("derivatives", _) => {
                    return Err("use --derivatives, not --set derivatives=…".into());
                }
                ("method", _) => return Err("use --method, not --set method=…".into()),
                (key, v) => params.set(key, v).map_err(|e| e.to_string())?,
            }
        }
        let reference = align::Reference::parse(&self.reference, count, 1, None)
            .map_err(|e| format!("--reference {}: {e}", self.reference))?;
        let alignment = AlignmentChoice::from_flags(self.aligned, reference, self.band)
            .map_err(|_| "--band sets the alignment; with --aligned nothing is aligned")?;
        params.alignment(alignment).check().map_err(|e| e.to_string())
    }

    /// The demonstrations at `paths`, read as these flags say.
    pub fn read(&self, paths: &[PathBuf]) -> Result<Vec<motion::Demonstration>, String> {
        super::read_args::read_demonstrations(paths, self.derivatives, &self.read)
    }

    /// What the recipe refuses: outliers unless `--allow-outliers`, and copies of one
    /// recording for the methods that learn from differences.
    pub fn screening(&self) -> Screening {
        Screening::strict(self.allow_outliers)
    }

    /// Prints the warnings about the demonstrations read from `paths`.
    pub fn warn(&self, warnings: &[motion::DataWarning], paths: &[PathBuf]) {
        super::print_warnings(warnings, paths, &self.read);
    }

    /// The command line's message for a refusal of [`RecipeArgs::screening`], `None` for
    /// other errors.
    pub fn refusal(&self, e: &generalize::Error) -> Option<String> {
        match e {
            generalize::Error::Outliers { channels } => Some(format!(
                "{channels} channel(s) of the demonstrations have outliers (warned about above): \
                 correct or drop those rows, or pass --allow-outliers to fit on them anyway (the \
                 default force clamp then leaves them out)"
            )),
            generalize::Error::IdenticalDemonstrations { count, method } => Some(format!(
                "all {count} demonstrations are the same recording: {method} learns from the \
                 differences between demonstrations, and every difference is zero; record \
                 demonstrations that differ (another depth, speed or path), or use --method lwr"
            )),
            _ => None,
        }
    }
}

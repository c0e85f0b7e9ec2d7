//! `forcegen regress`: fit a regression on a training CSV and predict a query CSV.
//!
//! One function per method (`run_lr`, `run_wls`, `run_lwr`, `run_incremental` for lwpr and rfwr); each reads its
//! `--set` keys with [`Settings`] and returns the output table's columns.

use std::path::{Path, PathBuf};

use motion::Table;
use regress::faer::Mat;
use regress::{Centres, Dataset, Fit, LrParams, LwrParams, Predict, WlsParams};

use super::{CmdResult, emit_table};

/// The regression methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Linear least squares with intercept (Eqs. 2–4).
    Lr,
    /// Weighted least squares (Eq. 5), weights from `--weights`, `--set ridge=λ`.
    Wls,
    /// Locally weighted regression (Eq. 6): `--set fields=M bandwidth=σ ridge=r seed=S`.
    Lwr,
    /// Locally weighted projection regression: `--epochs`, `--order`, `--seed`.
    Lwpr,
    /// Receptive field weighted regression: the flags of lwpr.
    Rfwr,
}

/// Arguments of `forcegen regress`.
#[derive(clap::Args)]
pub struct Args {
    /// The method.
    #[arg(long, value_enum)]
    method: Method,
    /// Training CSV with a header row: feature columns, the target, optionally weights.
    #[arg(long, value_name = "T.csv")]
    train: PathBuf,
    /// Query CSV with a header row holding every feature column by name (any order; other
    /// columns are ignored).
    #[arg(long, value_name = "Q.csv")]
    query: PathBuf,
    /// Target column of the training CSV (default: its last column).
    #[arg(long, value_name = "NAME")]
    target: Option<String>,
    /// Weight column of the training CSV (wls only; not a feature; default: all weights 1).
    #[arg(long, value_name = "NAME")]
    weights: Option<String>,
    /// A method parameter, `key=value` (repeatable): wls `ridge`; lwr its parameters and
    /// `seed`; lwpr and rfwr their parameter names (`--help` lists them).
    #[arg(long = "set", value_name = "KEY=VALUE", long_help = set_help())]
    set: Vec<String>,
    /// Output CSV (default: stdout); written only when everything succeeded.
    #[arg(long, value_name = "P.csv")]
    out: Option<PathBuf>,
    /// Training epochs (lwpr and rfwr only).
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    epochs: Option<usize>,
    /// Presentation order of the training rows, `file` or `shuffle` (lwpr and rfwr only).
    #[arg(long, value_name = "file|shuffle")]
    order: Option<String>,
    /// Seed of the shuffled order (lwpr and rfwr only; lwr takes `--set seed=S`).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    seed: Option<u64>,
}

/// The long help of `--set`: every method's keys from its parameter table.
fn set_help() -> String {
    format!(
        "A method parameter, `key=value` (repeatable).\n\nwls:\n  ridge\n\nlwr (and `seed`, \
         the k-means++ seed of the centres):\n{}\nlwpr:\n{}\nrfwr:\n{}",
        LwrParams::help(),
        regress::LwprParams::help(),
        regress::RfwrParams::help()
    )
}

/// Training data: features (n × p), target, optional weights, feature names.
struct Train {
    names: Vec<String>,
    x: Mat<f64>,
    y: Vec<f64>,
    w: Option<Vec<f64>>,
}

/// `--set key=value` pairs of one method, checked against its valid keys.
struct Settings {
    method: &'static str,
    valid: &'static [&'static str],
    pairs: Vec<(String, String)>,
}

impl Settings {
    fn parse(
        method: &'static str,
        valid: &'static [&'static str],
        raw: &[String],
    ) -> Result<Self, String> {
        let mut pairs = Vec::new();
        for item in raw {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| format!("--set `{item}`: expected key=value"))?;
            let (k, v) = (k.trim(), v.trim());
            if !valid.contains(&k) {
                return Err(if valid.is_empty() {
                    format!("--set `{k}`: --method {method} takes no parameters")
                } else {
                    format!(
                        "--set `{k}`: unknown parameter for --method {method} (valid: {})",
                        valid.join(", ")
                    )
                });
            }
            pairs.push((k.to_string(), v.to_string()));
        }
        Ok(Self { method, valid, pairs })
    }

    /// The last value given for `key`, parsed.
    fn get<T: std::str::FromStr>(&self, key: &str) -> Result<Option<T>, String> {
        debug_assert!(self.valid.contains(&key));
        match self.pairs.iter().rev().find(|(k, _)| k == key) {
            None => Ok(None),
            Some((_, v)) => v.parse().map(Some).map_err(|_| {
                format!(
                    "--set {key}={v}: not a valid value for `{key}` of --method {}",
                    self.method
                )
            }),
        }
    }
}

/// Runs `forcegen regress`.
pub fn run(args: Args) -> CmdResult {
    if let Some(out) = &args.out {
        super::refuse_overwriting_inputs("--out", out, [args.train.as_path(), &args.query])?;
    }
    reject_unused(&args)?;
    let train = read_train(&args)?;
    let query_table = Table::read(&args.query, true)?;
    let query = query_matrix(&query_table, &args.query, &train.names)?;
    let (headers, columns) = match args.method {
        Method::Lr => run_lr(&args, &train, &query)?,
        Method::Wls => run_wls(&args, &train, &query)?,
        Method::Lwr => run_lwr(&args, &train, &query)?,
        Method::Lwpr => run_incremental::<regress::LwprParams>(&args, &train, &query)?,
        Method::Rfwr => run_incremental::<regress::RfwrParams>(&args, &train, &query)?,
    };
    if matches!(args.method, Method::Lwpr | Method::Rfwr) {
        return super::emit(args.out.as_deref(), &csv_with_blanks(&headers, &columns));
    }
    let table = Table::new(headers.into_iter().map(String::from).collect(), columns)?;
    emit_table(args.out.as_deref(), &table)
}

/// The columns as CSV with a NaN cell written empty: the `confidence` of a query row that
/// no receptive field supports (see [`super::regress_incremental::COLUMNS`]).
fn csv_with_blanks(headers: &[&str], columns: &[Vec<f64>]) -> String {
    let rows = columns.first().map_or(0, Vec::len);
    let mut s = headers.join(",");
    s.push('\n');
    for k in 0..rows {
        for (j, c) in columns.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            if !c[k].is_nan() {
                motion::push_number(&mut s, c[k]);
            }
        }
        s.push('\n');
    }
    s
}

type Output = (Vec<&'static str>, Vec<Vec<f64>>);

fn run_lr(
    args: &Args,
    train: &Train,
    query: &Mat<f64>,
) -> Result<Output, Box<dyn std::error::Error + Send + Sync>> {
    Settings::parse("lr", &[], &args.set)?;
    let model = LrParams::default().fit(&Dataset::new(train.x.as_ref(), &train.y)?)?;
    Ok((vec!["y_pred"], vec![model.predict_batch(query.as_ref())?]))
}

fn run_wls(
    args: &Args,
    train: &Train,
    query: &Mat<f64>,
) -> Result<Output, Box<dyn std::error::Error + Send + Sync>> {
    let set = Settings::parse("wls", WlsParams::KEYS, &args.set)?;
    let mut params = WlsParams::default();
    if let Some(r) = set.get(WlsParams::RIDGE)? {
        params = params.ridge(r);
    }
    let ones;
    let w = match &train.w {
        Some(w) => w.as_slice(),
        None => {
            ones = vec![1.0; train.y.len()];
            &ones
        }
    };
    let model = params.fit(&Dataset::new(train.x.as_ref(), &train.y)?.with_weights(w)?)?;
    Ok((vec!["y_pred"], vec![model.predict_batch(query.as_ref())?]))
}

fn run_lwr(
    args: &Args,
    train: &Train,
    query: &Mat<f64>,
) -> Result<Output, Box<dyn std::error::Error + Send + Sync>> {
    // `seed` is the k-means++ seed of the centres; every other key is LWR's own.
    const SEED: &str = regress::SEED_PARAM;
    let mut params = LwrParams::default();
    for item in &args.set {
        let (k, v) =
            item.split_once('=').ok_or_else(|| format!("--set `{item}`: expected key=value"))?;
        let (k, v) = (k.trim(), v.trim());
        if k == SEED {
            let seed = v.parse().map_err(|_| {
                format!("--set {k}={v}: not a valid value for `{k}` of --method lwr")
            })?;
            params = params.centres(Centres::KMeansPlusPlus { seed });
        } else if LwrParams::KEYS.contains(&k) {
            params.set(k, v).map_err(|e| format!("--set `{item}`: {e}"))?;
        } else {
            return Err(format!(
                "--set `{k}`: unknown parameter for --method lwr (valid: {}, {SEED})",
                LwrParams::KEYS.join(", ")
            )
            .into());
        }
    }
    let model = params.fit(&Dataset::new(train.x.as_ref(), &train.y)?)?;
    if !model.skipped_fields().is_empty() {
        super::print_stderr(&format!(
            "forcegen: note: {} receptive field(s) left out (too few effective points or a \
             singular local fit); {} used",
            model.skipped_fields().len(),
            model.n_receptive_fields()
        ));
    }
    Ok((vec!["y_pred"], vec![model.predict_batch(query.as_ref())?]))
}

/// The lwpr and rfwr methods (see [`super::regress_incremental`]).
fn run_incremental<P: super::regress_incremental::Incremental>(
    args: &Args,
    train: &Train,
    query: &Mat<f64>,
) -> Result<Output, Box<dyn std::error::Error + Send + Sync>> {
    let columns = super::regress_incremental::fit_predict::<P>(
        train.x.as_ref(),
        &train.y,
        query.as_ref(),
        &args.set,
        args.epochs,
        args.order.as_deref(),
        args.seed,
    )?;
    Ok((super::regress_incremental::COLUMNS.to_vec(), columns))
}

/// `--epochs`, `--order` and `--seed` belong to lwpr and rfwr; `--weights` to wls.
fn reject_unused(args: &Args) -> Result<(), String> {
    let name = |m: Method| match m {
        Method::Lr => "lr",
        Method::Wls => "wls",
        Method::Lwr => "lwr",
        Method::Lwpr => "lwpr",
        Method::Rfwr => "rfwr",
    };
    let m = name(args.method);
    if !matches!(args.method, Method::Lwpr | Method::Rfwr) {
        for (flag, given) in [
            ("--epochs", args.epochs.is_some()),
            ("--order", args.order.is_some()),
            ("--seed", args.seed.is_some()),
        ] {
            if given {
                let hint = if args.method == Method::Lwr && flag == "--seed" {
                    " (lwr takes `--set seed=S`)"
                } else {
                    ""
                };
                return Err(format!(
                    "{flag} is only used by --method lwpr and rfwr, not {m}{hint}"
                ));
            }
        }
    }
    if args.weights.is_some() && args.method != Method::Wls {
        return Err(format!("--weights is only used by --method wls, not {m}"));
    }
    Ok(())
}

fn read_train(args: &Args) -> Result<Train, Box<dyn std::error::Error + Send + Sync>> {
    let t = Table::read(&args.train, true)?;
    let path = args.train.display();
    let headers = t.headers();
    let target = match &args.target {
        Some(name) => name.clone(),
        None => headers.last().cloned().ok_or_else(|| format!("{path}: no columns"))?,
    };
    let y = t.column(&target)?.to_vec();
    let w = match &args.weights {
        Some(name) if *name == target => {
            return Err(format!("--weights `{name}` is also the target column").into());
        }
        Some(name) => Some(t.column(name)?.to_vec()),
        None => None,
    };
    let names: Vec<String> = headers
        .iter()
        .filter(|h| **h != target && Some(*h) != args.weights.as_ref())
        .cloned()
        .collect();
    if names.is_empty() {
        return Err(format!("{path}: no feature columns besides the target `{target}`").into());
    }
    if t.rows() == 0 {
        return Err(format!("{path}: no data rows").into());
    }
    let cols: Vec<&[f64]> = names.iter().map(|n| t.get(n).unwrap_or_default()).collect();
    let x = Mat::from_fn(t.rows(), names.len(), |i, j| cols[j][i]);
    Ok(Train { names, x, y, w })
}

/// The query's feature columns in training order; an error names every missing one.
fn query_matrix(q: &Table, path: &Path, names: &[String]) -> Result<Mat<f64>, String> {
    let missing: Vec<&str> =
        names.iter().filter(|n| q.get(n).is_none()).map(String::as_str).collect();
    if !missing.is_empty() {
        return Err(format!(
            "{}: missing feature column(s) {} (the training features are: {})",
            path.display(),
            missing.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", "),
            names.join(", ")
        ));
    }
    let cols: Vec<&[f64]> = names.iter().map(|n| q.get(n).unwrap_or_default()).collect();
    Ok(Mat::from_fn(q.rows(), names.len(), |i, j| cols[j][i]))
}

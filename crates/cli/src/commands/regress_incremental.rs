//! The `lwpr` and `rfwr` methods of `forcegen regress`: an incremental learner (LWPR, or
//! RFWR, its predecessor) trained for a number of epochs over the training rows, then a
//! prediction, its confidence bound and whether a receptive field supports it, per query
//! row. One path for both: [`Incremental`] is what differs.

use regress::faer::MatRef;
use regress::{Dataset, Fit, FitOrder, LwprParams, RfwrParams};

/// An incremental learner's parameters as the `regress` command uses them.
pub trait Incremental: Default + Sized {
    /// The trained model.
    type Model;
    /// Sets one parameter from `--set key=value` (keys as the parameters' `KEYS`).
    fn set(&mut self, key: &str, value: &str) -> regress::Result<()>;
    /// Trains for `epochs` passes over `data` in `order`.
    fn fit(
        self,
        epochs: usize,
        order: FitOrder,
        data: &Dataset<'_>,
    ) -> regress::Result<Self::Model>;
    /// The model's prediction and confidence bound at `x` (infinite without support).
    fn predict_with_confidence(model: &Self::Model, x: &[f64]) -> (f64, f64);
}

/// [`Incremental`] for a learner whose parameters and model have the same methods.
macro_rules! incremental {
    ($params:ty, $model:ty) => {
        impl Incremental for $params {
            type Model = $model;
            fn set(&mut self, key: &str, value: &str) -> regress::Result<()> {
                <$params>::set(self, key, value)
            }
            fn fit(
                self,
                epochs: usize,
                order: FitOrder,
                data: &Dataset<'_>,
            ) -> regress::Result<$model> {
                Fit::fit(&self.epochs(epochs).order(order), data)
            }
            fn predict_with_confidence(model: &$model, x: &[f64]) -> (f64, f64) {
                model.predict_with_confidence(x)
            }
        }
    };
}

incremental!(LwprParams, regress::LwprModel);
incremental!(RfwrParams, regress::RfwrModel);

/// Epochs over the training rows unless `--epochs` says otherwise.
pub const DEFAULT_EPOCHS: usize = 20;

/// The output columns of the lwpr and rfwr methods. A query row that no receptive field
/// supports is written too: `y_pred` is the model's answer there (0, the library's
/// prediction without an active field), `confidence` is empty (the bound is infinite) and
/// `supported` is 0; every other row has `supported` 1.
pub const COLUMNS: [&str; 3] = ["y_pred", "confidence", "supported"];

/// The columns [`COLUMNS`] from the predictions and confidence bounds of every query row:
/// an infinite bound (no active receptive field) becomes NaN in `confidence`, written as an
/// empty cell, and 0 in `supported`.
pub fn with_support(pred: Vec<f64>, conf: Vec<f64>) -> Vec<Vec<f64>> {
    let supported = conf.iter().map(|c| f64::from(u8::from(c.is_finite()))).collect();
    let conf = conf.into_iter().map(|c| if c.is_finite() { c } else { f64::NAN }).collect();
    vec![pred, conf, supported]
}

/// Builds the parameters from `--set` items (`name=value`, names as [`LwprParams::KEYS`] or
/// [`RfwrParams::KEYS`]; booleans `true`/`false`; `norm_in` one number for every input or a
/// comma-separated list).
pub fn params_from_sets<P: Incremental>(sets: &[String]) -> Result<P, String> {
    let mut params = P::default();
    for item in sets {
        let (key, value) =
            item.split_once('=').ok_or_else(|| format!("--set `{item}`: expected key=value"))?;
        params.set(key.trim(), value.trim()).map_err(|e| format!("--set `{item}`: {e}"))?;
    }
    Ok(params)
}

/// The training order from `--order` (`file`, the default, or `shuffle`) and `--seed`
/// (default 0; the ChaCha8 stream is 0).
pub fn fit_order(order: Option<&str>, seed: Option<u64>) -> Result<FitOrder, String> {
    match order.unwrap_or("file") {
        "file" => match seed {
            Some(_) => Err("--seed only applies with --order shuffle".into()),
            None => Ok(FitOrder::File),
        },
        "shuffle" => Ok(FitOrder::Shuffled { seed: seed.unwrap_or(0), stream: 0 }),
        other => Err(format!("--order `{other}`: expected `file` or `shuffle`")),
    }
}

/// Trains the learner `P` on `x` (n × p) and `y` (n) with the `--set` items, `epochs`
/// (default [`DEFAULT_EPOCHS`]) and the given order, then returns the columns [`COLUMNS`]
/// for every row of `query` (m × p), see [`with_support`]: infinite confidence where no
/// receptive field is active.
pub fn fit_predict<P: Incremental>(
    x: MatRef<'_, f64>,
    y: &[f64],
    query: MatRef<'_, f64>,
    sets: &[String],
    epochs: Option<usize>,
    order: Option<&str>,
    seed: Option<u64>,
) -> Result<Vec<Vec<f64>>, Box<dyn std::error::Error + Send + Sync>> {
    let params = params_from_sets::<P>(sets)?;
    let order = fit_order(order, seed)?;
    let epochs = epochs.unwrap_or(DEFAULT_EPOCHS);
    if epochs == 0 {
        return Err("--epochs must be at least 1".into());
    }
    let model = params.fit(epochs, order, &Dataset::new(x, y)?)?;
    if query.ncols() != x.ncols() {
        return Err(format!(
            "query has {} feature columns, training has {}",
            query.ncols(),
            x.ncols()
        )
        .into());
    }
    regress::check_matrix("inputs", query)?;
    let mut row = vec![0.0; query.ncols()];
    let (mut pred, mut conf) = (Vec::with_capacity(query.nrows()), Vec::new());
    for i in 0..query.nrows() {
        for (j, r) in row.iter_mut().enumerate() {
            *r = query[(i, j)];
        }
        let (p, c) = P::predict_with_confidence(&model, &row);
        pred.push(p);
        conf.push(c);
    }
    Ok(with_support(pred, conf))
}

//! The `rfwr` method of `forcegen regress`: incremental RFWR (fixed metric) trained for a
//! number of epochs over the training rows, with the flags of the `lwpr` method, then a
//! prediction and its confidence bound per query row.

use regress::faer::MatRef;
use regress::{Dataset, Fit, RfwrParams};

/// Builds the parameters from `--set` items (`name=value`, names as [`RfwrParams::KEYS`];
/// `norm_in` one number for every input or a comma-separated list).
pub fn params_from_sets(sets: &[String]) -> Result<RfwrParams, String> {
    let mut params = RfwrParams::default();
    for item in sets {
        let (key, value) =
            item.split_once('=').ok_or_else(|| format!("--set `{item}`: expected key=value"))?;
        params.set(key.trim(), value.trim()).map_err(|e| format!("--set `{item}`: {e}"))?;
    }
    Ok(params)
}

/// Trains RFWR on `x` (n × p) and `y` (n) with the `--set` items, `epochs` (default
/// [`super::regress_lwpr::DEFAULT_EPOCHS`], as lwpr) and the order of `--order`/`--seed`
/// (as lwpr), then returns the columns [`super::regress_lwpr::COLUMNS`] for every row of
/// `query` (m × p): the prediction and its confidence bound (infinite where no receptive
/// field is active, which the CSV writer then refuses, naming the row).
pub fn fit_predict(
    x: MatRef<'_, f64>,
    y: &[f64],
    query: MatRef<'_, f64>,
    sets: &[String],
    epochs: Option<usize>,
    order: Option<&str>,
    seed: Option<u64>,
) -> Result<Vec<Vec<f64>>, Box<dyn std::error::Error + Send + Sync>> {
    let params = params_from_sets(sets)?;
    let order = super::regress_lwpr::fit_order(order, seed)?;
    let epochs = epochs.unwrap_or(super::regress_lwpr::DEFAULT_EPOCHS);
    if epochs == 0 {
        return Err("--epochs must be at least 1".into());
    }
    let model = params.epochs(epochs).order(order).fit(&Dataset::new(x, y)?)?;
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
        let (p, c) = model.predict_with_confidence(&row);
        pred.push(p);
        conf.push(c);
    }
    Ok(super::regress_lwpr::with_support(pred, conf))
}

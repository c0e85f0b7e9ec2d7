//! Linear regression with an intercept (the paper's Eqs. 2–4) and weighted least squares
//! (Eq. 5), both solved by Householder QR with column pivoting on faer.

use faer::linalg::solvers::SolveLstsq;
use faer::{Col, Mat};
use serde::{Deserialize, Serialize};

use crate::data::Dataset;
use crate::error::{Error, Result, bad_model, invalid};
use crate::params::{Fit, param_guard};
use crate::predict::Predict;
use crate::standardize::Standardizer;

/// A fitted affine model `f(x) = slopesᵀ x + intercept`, in the raw units of the training data.
///
/// A loaded model is checked: at least one slope, every coefficient finite.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "LinearModelRepr")]
pub struct LinearModel {
    slopes: Vec<f64>,
    intercept: f64,
}

crate::checked_deserialize!(LinearModel, LinearModelRepr);

/// The serialized form of [`LinearModel`].
#[derive(Clone, Serialize, Deserialize)]
struct LinearModelRepr {
    slopes: Vec<f64>,
    intercept: f64,
}

impl From<LinearModel> for LinearModelRepr {
    fn from(m: LinearModel) -> Self {
        Self { slopes: m.slopes, intercept: m.intercept }
    }
}

impl TryFrom<LinearModelRepr> for LinearModel {
    type Error = Error;
    fn try_from(r: LinearModelRepr) -> Result<Self> {
        Self::new(r.slopes, r.intercept)
    }
}

impl LinearModel {
    /// The model with these coefficients: at least one slope, every coefficient finite
    /// ([`Error::InvalidModel`] otherwise).
    pub fn new(slopes: Vec<f64>, intercept: f64) -> Result<Self> {
        if slopes.is_empty() {
            return Err(bad_model("linear", "slopes", "a model needs at least one input"));
        }
        if let Some(j) = slopes.iter().position(|v| !v.is_finite()) {
            return Err(bad_model(
                "linear",
                format!("slope {j}"),
                format!("{} is not finite", slopes[j]),
            ));
        }
        if !intercept.is_finite() {
            return Err(bad_model("linear", "intercept", format!("{intercept} is not finite")));
        }
        Ok(Self { slopes, intercept })
    }

    /// One slope per input (output units per input unit).
    pub fn slopes(&self) -> &[f64] {
        &self.slopes
    }

    /// The output at `x = 0`.
    pub fn intercept(&self) -> f64 {
        self.intercept
    }
}

impl Predict for LinearModel {
    fn n_inputs(&self) -> usize {
        self.slopes.len()
    }

    /// `slopesᵀ x + intercept`. Unchecked: a wrong length panics, a NaN gives NaN.
    #[inline]
    fn predict(&self, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.slopes.len(), "query length differs from the model's inputs");
        self.slopes.iter().zip(x).fold(self.intercept, |acc, (b, x)| acc + b * x)
    }
}

/// Checked parameters of ordinary least squares; LR has no hyperparameters. Built by
/// [`LrParams::check`](crate::ParamGuard::check).
#[derive(Clone, Debug, PartialEq)]
pub struct LrValidParams {
    _checked: (),
}

impl LrValidParams {
    fn check_all(&self) -> Result<()> {
        Ok(())
    }
}

/// Ordinary least squares with an intercept, `w = argmin Σ_i (f_i − wᵀ[s_i, 1])²`
/// (the paper's Eqs. 2–4), solved by column-pivoted Householder QR of the centred,
/// column-scaled inputs (never the normal equations `H = Σ φφᵀ` of Eq. 4, which square the
/// condition number). No hyperparameters; `LrParams::default()` is the method.
#[derive(Clone, Debug, PartialEq)]
pub struct LrParams(LrValidParams);

impl Default for LrParams {
    fn default() -> Self {
        Self(LrValidParams { _checked: () })
    }
}

param_guard!(LrParams, LrValidParams);

impl Fit for LrValidParams {
    type Model = LinearModel;

    /// Fits the dataset (n × p, raw units, no weights: [`Error::UnusedWeights`]). Needs
    /// n ≥ p + 1 rows and inputs that are not collinear (a constant column is collinear with
    /// the intercept): otherwise [`Error::TooFewRows`], [`Error::ConstantColumn`] or
    /// [`Error::CollinearColumn`] naming the column.
    fn fit(&self, data: &Dataset<'_>) -> Result<LinearModel> {
        if data.weights().is_some() {
            return Err(Error::UnusedWeights { method: "LR" });
        }
        solve(data, 0.0)
    }
}

/// Checked parameters of [`WlsParams`].
#[derive(Clone, Debug, PartialEq)]
pub struct WlsValidParams {
    ridge: f64,
}

impl WlsValidParams {
    /// Ridge λ on the slopes.
    pub fn ridge(&self) -> f64 {
        self.ridge
    }

    fn check_all(&self) -> Result<()> {
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return Err(invalid(WlsParams::RIDGE, self.ridge, "must be finite and >= 0"));
        }
        Ok(())
    }
}

/// Weighted least squares (the paper's Eq. 5): per-row weights `w_i ≥ 0` from the dataset
/// (it must carry them: [`Error::MissingWeights`]), optional ridge on the slopes. Solved by QR
/// of the √w-scaled, centred inputs (plus √λ rows for the ridge); no n × n weight matrix is
/// formed. Rows of weight 0 do not enter the solve at all, so they cannot change the result.
/// Without ridge, at least p + 1 rows need a positive weight.
#[derive(Clone, Debug, PartialEq)]
pub struct WlsParams(WlsValidParams);

impl Default for WlsParams {
    /// Ridge 0: plain weighted least squares.
    fn default() -> Self {
        Self(WlsValidParams { ridge: 0.0 })
    }
}

impl WlsParams {
    /// The name of the ridge parameter, as errors and the CLI's `--set` spell it.
    pub const RIDGE: &'static str = "ridge";
    /// The parameter names the CLI's `--set` takes for WLS.
    pub const KEYS: &'static [&'static str] = &[Self::RIDGE];

    /// Ridge λ ≥ 0 on the slopes (never the intercept): the fit minimizes
    /// `Σ_i w_i (y_i − slopesᵀx_i − intercept)² + λ ‖slopes‖²`, slopes in raw units.
    /// Default 0.
    pub fn ridge(mut self, ridge: f64) -> Self {
        self.0.ridge = ridge;
        self
    }
}

param_guard!(WlsParams, WlsValidParams);

impl Fit for WlsValidParams {
    type Model = LinearModel;

    fn fit(&self, data: &Dataset<'_>) -> Result<LinearModel> {
        if data.weights().is_none() {
            return Err(Error::MissingWeights { method: "WLS" });
        }
        solve(data, self.ridge)
    }
}

/// Relative size of a QR pivot below which its column counts as a combination of the others
/// (the columns are scaled to unit weighted spread first, so this is a condition bound).
const RANK_TOL: f64 = 1e-10;

/// Weighted, ridge-regularized least squares with an unpenalized intercept on checked data.
///
/// Centring on the weighted means removes the intercept from the solve exactly, so the ridge
/// cannot touch it; scaling columns to unit weighted spread makes the pivot test scale-free.
fn solve(data: &Dataset<'_>, ridge: f64) -> Result<LinearModel> {
    let (x, y, w) = (data.x(), data.y(), data.weights());
    let p = x.ncols();
    let weight = |i: usize| w.map_or(1.0, |w| w[i]);
    let rows: Vec<usize> = (0..x.nrows()).filter(|&i| weight(i) > 0.0).collect();
    if ridge == 0.0 && rows.len() < p + 1 {
        return Err(Error::TooFewRows {
            what: if w.is_some() {
                "rows with positive weight for the slopes and an intercept without ridge"
            } else {
                "rows for the slopes and an intercept"
            },
            found: rows.len(),
            required: p + 1,
        });
    }
    let wsum: f64 = rows.iter().map(|&i| weight(i)).sum();
    let ymean = rows.iter().map(|&i| weight(i) * y[i]).sum::<f64>() / wsum;
    let (standardizer, constant) = Standardizer::fit_weighted(x, w)?;
    if let (Some(&column), 0.0) = (constant.first(), ridge) {
        return Err(Error::ConstantColumn {
            column,
            value: standardizer.mean()[column],
            weighted: w.is_some(),
        });
    }
    let (xmean, xscale) = (standardizer.mean(), standardizer.scale());
    let extra = if ridge > 0.0 { p } else { 0 };
    let m_rows = rows.len() + extra;
    let mut a = Mat::<f64>::zeros(m_rows, p);
    let mut b = Col::<f64>::zeros(m_rows);
    for (r, &i) in rows.iter().enumerate() {
        let sw = weight(i).sqrt();
        for j in 0..p {
            a[(r, j)] = sw * (x[(i, j)] - xmean[j]) / xscale[j];
        }
        b[r] = sw * (y[i] - ymean);
    }
    if ridge > 0.0 {
        // Penalty λ β_j² on the raw slope β_j = b_j / s_j of the scaled unknown b_j.
        for j in 0..p {
            a[(rows.len() + j, j)] = ridge.sqrt() / xscale[j];
        }
    }
    let qr = a.col_piv_qr();
    let r = qr.R();
    let r00 = r[(0, 0)].abs();
    for k in 1..p {
        if r[(k, k)].abs() <= RANK_TOL * r00 {
            return Err(Error::CollinearColumn {
                column: qr.P().arrays().0[k],
                relative_pivot: r[(k, k)].abs() / r00,
                limit: RANK_TOL,
            });
        }
    }
    let sol = qr.solve_lstsq(&b);
    let slopes: Vec<f64> = (0..p).map(|j| sol[j] / xscale[j]).collect();
    let intercept = ymean - slopes.iter().zip(xmean).map(|(b, m)| b * m).sum::<f64>();
    if slopes.iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFiniteSolution { what: "slopes" });
    }
    if !intercept.is_finite() {
        return Err(Error::NonFiniteSolution { what: "intercept" });
    }
    Ok(LinearModel { slopes, intercept })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ParamGuard;

    #[test]
    fn line_through_two_points() {
        let x = Mat::from_fn(2, 1, |i, _| [1.0, 3.0][i]);
        let m = LrParams::default().fit(&Dataset::new(x.as_ref(), &[2.0, 6.0]).unwrap()).unwrap();
        assert!((m.slopes()[0] - 2.0).abs() < 1e-14 && m.intercept().abs() < 1e-14, "{m:?}");
    }

    #[test]
    fn collinear_column_is_named() {
        let x = Mat::from_fn(6, 3, |i, j| match j {
            0 => i as f64,
            1 => (i * i) as f64,
            _ => 2.0 * i as f64 + 1.0,
        });
        let data = Dataset::new(x.as_ref(), &[1.0; 6]).unwrap();
        let e = LrParams::default().fit(&data).unwrap_err();
        assert!(matches!(e, Error::CollinearColumn { .. }), "{e}");
        assert!(e.to_string().contains("column"), "{e}");
    }

    #[test]
    fn ridge_shrinks_slopes_but_not_intercept_of_centred_data() {
        let x = Mat::from_fn(4, 1, |i, _| [-1.5, -0.5, 0.5, 1.5][i]);
        let y = [2.0 - 3.0, 2.0 - 1.0, 2.0 + 1.0, 2.0 + 3.0];
        let w = [1.0; 4];
        let data = Dataset::new(x.as_ref(), &y).unwrap().with_weights(&w).unwrap();
        let plain = WlsParams::default().fit(&data).unwrap();
        let ridged = WlsParams::default().ridge(5.0).fit(&data).unwrap();
        // Σ x² = 5, so the ridge halves the slope; the centred design keeps the intercept.
        assert!((plain.slopes()[0] - 2.0).abs() < 1e-14);
        assert!((ridged.slopes()[0] - 1.0).abs() < 1e-14, "{ridged:?}");
        assert!((ridged.intercept() - 2.0).abs() < 1e-14);
    }

    #[test]
    fn weights_go_to_wls_only() {
        let x = Mat::from_fn(4, 1, |i, _| i as f64);
        let y = [0.0, 1.0, 2.0, 3.0];
        let plain = Dataset::new(x.as_ref(), &y).unwrap();
        let weighted = plain.with_weights(&[1.0; 4]).unwrap();
        assert_eq!(
            LrParams::default().fit(&weighted).unwrap_err(),
            Error::UnusedWeights { method: "LR" }
        );
        assert_eq!(
            WlsParams::default().fit(&plain).unwrap_err(),
            Error::MissingWeights { method: "WLS" }
        );
    }

    #[test]
    fn bad_ridge_is_named() {
        let e = WlsParams::default().ridge(-1.0).check().unwrap_err();
        assert!(e.to_string().contains("`ridge` = -1"), "{e}");
    }

    #[test]
    fn loaded_models_are_checked() {
        assert!(LinearModel::new(vec![1.0], 0.0).is_ok());
        assert!(LinearModel::new(vec![], 0.0).is_err());
        assert!(LinearModel::new(vec![f64::NAN], 0.0).is_err());
        assert!(LinearModel::new(vec![1.0], f64::INFINITY).is_err());
    }
}

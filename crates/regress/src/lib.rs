//! Regression on [faer]: linear least squares (LR), weighted least squares (WLS),
//! locally weighted regression (LWR), locally weighted projection regression (LWPR) and its
//! predecessor receptive field weighted regression (RFWR), with input
//! standardization and a k-nearest-neighbour mutual-information estimator (KSG). The crate
//! knows nothing of where its data come from.
//!
//! Every method has the same shape, as in linfa: unchecked parameters (`LrParams`,
//! `WlsParams`, `LwrParams`, `LwprParams`) with documented defaults and builder setters →
//! [`ParamGuard::check`] → checked parameters (`*ValidParams`, the only way to build one) →
//! [`Fit::fit`] on a [`Dataset`] (checked once when built) → a model that implements
//! [`Predict`] and serde, and checks its payload when it is loaded.
//!
//! ```
//! use forcegen_regress::faer::Mat;
//! use forcegen_regress::{Dataset, Fit, LrParams, LwrParams, ParamGuard, Predict};
//!
//! // 200 samples of f(a, b) = sin(a) + 0.5 b on a 20 × 10 grid.
//! let x = Mat::from_fn(200, 2, |i, j| if j == 0 { (i % 20) as f64 * 0.3 } else { (i / 20) as f64 });
//! let y: Vec<f64> = (0..200).map(|i| x[(i, 0)].sin() + 0.5 * x[(i, 1)]).collect();
//! let data = Dataset::new(x.as_ref(), &y)?;
//!
//! let lr = LrParams::default().fit(&data)?;
//! let lwr = LwrParams::default().fields(20).bandwidth(0.5).check()?.fit(&data)?;
//! let q = [1.5, 4.0];
//! let truth = 1.5f64.sin() + 2.0;
//! assert!((lwr.predict(&q) - truth).abs() < (lr.predict(&q) - truth).abs());
//! // Far from every receptive field the LWR model says it has no support.
//! assert!(lwr.evaluate(&q).supported && !lwr.evaluate(&[100.0, 100.0]).supported);
//! # Ok::<(), forcegen_regress::Error>(())
//! ```

mod activations;
mod centres;
mod checked;
mod choices;
mod cholesky;
mod data;
mod error;
mod incremental;
mod linear;
mod lwpr;
mod lwr;
mod mi;
mod params;
mod rfwr;
mod standardize;

/// The faer version this crate's signatures use, re-exported so callers build matching
/// `Mat`/`MatRef` values without naming faer themselves.
pub use faer;

pub use checked::{deserialize_checked, take_refusal};
pub use data::{Dataset, check_matrix, check_query};
pub use error::{Error, Result};
pub use linear::{LinearModel, LrParams, LrValidParams, WlsParams, WlsValidParams};
pub use lwpr::{
    FitOrder, LWPR_MAX_EPOCHS, LWPR_MAX_FIELDS, LWPR_MAX_INPUTS, LwprKey, LwprModel, LwprParams,
    LwprValidParams,
};
pub use lwr::{
    Centres, LWR_MAX_FIELDS, LWR_MAX_INPUTS, LWR_MIN_WEIGHT, LwrKey, LwrModel, LwrParams,
    LwrValidParams, SkipReason, SkippedField,
};
pub use mi::{MI_DEFAULT_JITTER, MI_MAX_K, MiParams, digamma, mutual_information};
pub use params::{Fit, ParamGuard, ParamSpec, ParamTable, ParamValue};
pub use rfwr::{
    RFWR_FORMAT_VERSION, RFWR_MAX_EPOCHS, RFWR_MAX_FIELDS, RFWR_MAX_INPUTS, RfwrKey, RfwrModel,
    RfwrParams, RfwrValidParams,
};
pub use standardize::{CONSTANT_REL, Standardizer};

use faer::MatRef;
use rayon::prelude::*;

/// One prediction and whether the model has support for it at the query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// The model's output (for an unsupported query, the method's documented fallback).
    pub value: f64,
    /// Whether the model has data behind the query: always for LR and WLS; for LWR and LWPR,
    /// whether some receptive field is active there (see `LwrModel` and `LwprModel`'s
    /// `evaluate`).
    pub supported: bool,
}

/// Rows above which [`Predict::predict_batch`] runs in parallel.
pub const PARALLEL_BATCH_THRESHOLD: usize = 4096;

/// A fitted single-output regression model.
pub trait Predict: Sync {
    /// Number of inputs the model expects.
    fn n_inputs(&self) -> usize;

    /// The prediction at `x` (`x.len() == n_inputs()`). Never allocates. Unchecked: a wrong
    /// length panics and a NaN gives NaN; check untrusted input with [`check_query`] or use
    /// [`Predict::predict_checked`].
    fn predict(&self, x: &[f64]) -> f64;

    /// The prediction at `x` and whether the model has support there. The default says
    /// supported (LR, WLS); LWR and LWPR report no support where no receptive field is
    /// active. Unchecked like [`Predict::predict`]; never allocates.
    fn evaluate(&self, x: &[f64]) -> Prediction {
        Prediction { value: self.predict(x), supported: true }
    }

    /// [`Predict::predict`] after checking the length and finiteness of `x`.
    fn predict_checked(&self, x: &[f64]) -> Result<f64> {
        check_query(x, self.n_inputs())?;
        Ok(self.predict(x))
    }

    /// Predictions for every row of `x` (n × p), in parallel above
    /// [`PARALLEL_BATCH_THRESHOLD`] rows.
    fn predict_batch(&self, x: MatRef<'_, f64>) -> Result<Vec<f64>> {
        let p = self.n_inputs();
        if x.ncols() != p {
            return Err(Error::DimensionMismatch {
                what: "query columns (number of inputs)",
                expected: p,
                found: x.ncols(),
            });
        }
        check_matrix("inputs", x)?;
        let row = |i: usize| {
            let mut buf = [0.0; 32];
            if p <= buf.len() {
                for (j, b) in buf.iter_mut().enumerate().take(p) {
                    *b = x[(i, j)];
                }
                self.predict(&buf[..p])
            } else {
                let v: Vec<f64> = (0..p).map(|j| x[(i, j)]).collect();
                self.predict(&v)
            }
        };
        Ok(if x.nrows() >= PARALLEL_BATCH_THRESHOLD {
            (0..x.nrows()).into_par_iter().map(row).collect()
        } else {
            (0..x.nrows()).map(row).collect()
        })
    }
}

//! Regression on [faer]: linear least squares (LR), weighted least squares (WLS),
//! locally weighted regression (LWR) and locally weighted projection regression (LWPR),
//! with input standardization. The crate knows nothing of where its data come from.
//!
//! Every method has a params type with `Default`, checked by `fit`, which returns a
//! fitted model type that implements [`Predict`] and serde.
//!
//! ```
//! use faer::Mat;
//! use forcegen_regress::{LinearRegression, Lwr, LwrParams, Predict};
//!
//! // 200 samples of f(a, b) = sin(a) + 0.5 b on a 20 × 10 grid.
//! let x = Mat::from_fn(200, 2, |i, j| if j == 0 { (i % 20) as f64 * 0.3 } else { (i / 20) as f64 });
//! let y: Vec<f64> = (0..200).map(|i| x[(i, 0)].sin() + 0.5 * x[(i, 1)]).collect();
//!
//! let lr = LinearRegression.fit(x.as_ref(), &y)?;
//! let lwr = Lwr::new(LwrParams::default().fields(20).bandwidth(0.5)).fit(x.as_ref(), &y)?;
//! let q = [1.5, 4.0];
//! let truth = 1.5f64.sin() + 2.0;
//! assert!((lwr.predict(&q) - truth).abs() < (lr.predict(&q) - truth).abs());
//! # Ok::<(), forcegen_regress::Error>(())
//! ```

mod centres;
mod data;
mod error;
mod linear;
mod lwpr;
mod lwr;
mod standardize;

/// The faer version this crate's signatures use, re-exported so callers build matching
/// `Mat`/`MatRef` values without naming faer themselves.
pub use faer;

pub use data::{check_matrix, check_query, check_vector, check_xy};
pub use error::{Error, Result};
pub use linear::{LinearModel, LinearRegression, WeightedLeastSquares, WlsParams};
pub use lwpr::{BASELINE_EPOCHS, FitOrder, Lwpr, LwprModel, LwprParams, fit_lwpr_baseline};
pub use lwr::{
    Centres, LWR_MAX_INPUTS, LWR_MIN_WEIGHT, Lwr, LwrModel, LwrParams, SkipReason, SkippedField,
};
pub use standardize::Standardizer;

use faer::MatRef;
use rayon::prelude::*;

/// Rows above which [`Predict::predict_batch`] runs in parallel.
pub const PARALLEL_BATCH_THRESHOLD: usize = 4096;

/// A fitted single-output regression model.
pub trait Predict: Sync {
    /// Number of inputs the model expects.
    fn n_inputs(&self) -> usize;

    /// The prediction at `x` (`x.len() == n_inputs()`). Never allocates. The input is not
    /// checked here (a wrong length panics, a NaN gives NaN): check untrusted input with
    /// [`check_query`] or use [`Predict::predict_checked`].
    fn predict(&self, x: &[f64]) -> f64;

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
                what: "query columns (number of inputs)".into(),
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

//! What every fitted model answers: [`Predict`], one query or a batch, and its
//! [`Prediction`] with the support it has there.

use faer::MatRef;
use rayon::prelude::*;

use crate::data::{check_matrix, check_query};
use crate::error::{Error, Result};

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

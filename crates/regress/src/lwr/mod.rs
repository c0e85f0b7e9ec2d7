//! Locally weighted regression (the paper's Eq. 6): a normalized, Gaussian-weighted sum of
//! local affine models in standardized input units.
//!
//! ```text
//! π(s) = Σ_m w_m(z) b_mᵀ[z − c_m, 1] / Σ_m w_m(z),   w_m(z) = exp(−‖z − c_m‖² / 2σ²),
//! b_m  = (S̃ᵀ W_m S̃ + Γ_m)⁻¹ S̃ᵀ W_m f,               Γ_m = γ_m on the slope entries,
//! γ_m  = ridge · tr(S̃ᵀ W_m S̃) / p,
//! ```
//! with `z` the z-scores of the input `s` (standardizer fitted on the training inputs),
//! `S̃` the n × (p + 1) matrix of rows `[z_i − c_m, 1]` and `W_m = diag(w_m(z_i))`.
//!
//! The parameters are in `params.rs`, the grouped SIMD pass that accumulates every field's
//! weighted sums in `kernel.rs`, the fit (placement, local solves, skipped fields) in
//! `fit.rs` and the fitted model with its grouped prediction in `model.rs`; the local
//! systems are solved by [`crate::cholesky`].

mod fit;
mod kernel;
mod model;
mod params;

pub use self::fit::{SkipReason, SkippedField};
pub use self::model::LwrModel;
pub use self::params::{Centres, LwrKey, LwrParams, LwrValidParams};

/// The most inputs an [`LwrModel`] takes: its `predict` standardizes into a stack buffer of
/// this size so that it never allocates.
pub const LWR_MAX_INPUTS: usize = 32;

/// The most receptive fields an LWR model places (`fields`, or the rows of explicit
/// centres; with `odd`, the positive half). Every query evaluates every receptive field and
/// a fit solves one local system per receptive field over all rows, so query time, fit time
/// and model size grow linearly with it; the bound is far above the tens of receptive fields
/// the paper's tasks need.
pub const LWR_MAX_FIELDS: usize = 10_000;

/// A query where every receptive field's kernel weight is below this has no support: the
/// normalized sum of Eq. 6 would divide rounding noise by rounding noise, so the local model
/// of the nearest centre answers instead and [`Prediction::supported`](crate::Prediction::supported)
/// is false.
pub const LWR_MIN_WEIGHT: f64 = 1e-12;

#[cfg(test)]
mod testing {
    use super::*;
    use crate::error::Result;
    use crate::{Dataset, Fit};
    use faer::Mat;

    pub(super) fn fit(params: LwrParams, x: &Mat<f64>, y: &[f64]) -> Result<LwrModel> {
        params.fit(&Dataset::new(x.as_ref(), y).unwrap())
    }

    pub(super) fn grid(n: usize) -> Mat<f64> {
        Mat::from_fn(n * n, 2, |i, j| if j == 0 { (i % n) as f64 } else { (i / n) as f64 * 0.5 })
    }
}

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
//! use forcegen::regress::faer::Mat;
//! use forcegen::regress::{Dataset, Fit, LrParams, LwrParams, ParamGuard, Predict};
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
//! # Ok::<(), forcegen::regress::Error>(())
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
mod predict;
mod rfwr;
mod standardize;
mod sums;

/// The faer version this crate's signatures use, re-exported so callers build matching
/// `Mat`/`MatRef` values without naming faer themselves.
pub use faer;

pub use checked::{deserialize_checked, take_refusal};
pub use choices::SEED_PARAM;
pub use data::{Dataset, check_matrix, check_query};
pub use error::{Error, Result};
pub use incremental::EPOCHS_PARAM;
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
pub use predict::{PARALLEL_BATCH_THRESHOLD, Predict, Prediction};
pub use rfwr::{
    RFWR_FORMAT_VERSION, RFWR_MAX_EPOCHS, RFWR_MAX_FIELDS, RFWR_MAX_INPUTS, RfwrKey, RfwrModel,
    RfwrParams, RfwrValidParams,
};
pub use standardize::{CONSTANT_REL, Standardizer};

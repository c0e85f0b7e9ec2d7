//! Receptive field weighted regression (RFWR): Schaal & Atkeson, "Constructive incremental
//! learning from only local information" (Neural Computation 10, 1998), the predecessor of
//! LWPR, on the population of receptive fields it shares with LWPR (`incremental/`).
//!
//! A sample that activates no field above `w_gen` creates one at itself (while fewer than
//! `max_fields` exist); when two fields are both activated above `w_prune`, the wider is
//! removed. Receptive field k has a centre `c_k`, a diagonal distance metric
//! `D_k = M_kᵀ M_k`, starting at `init_d · I` (in `norm_in` units), the activation
//! `w_k = exp(−½ (x − c_k)ᵀ D_k (x − c_k))` and a **full** local linear regression
//! `y_k = β_kᵀ [x − c_k, 1]` learned by recursive weighted least squares with a forgetting
//! factor λ (annealed like LWPR's), where LWPR learns partial-least-squares projections.
//! With `update_d` (the default) each trusted field moves `M_k` by gradient descent on its
//! penalized leave-one-out cost, from memory traces of its RLS statistics (`field.rs`;
//! docs/methods.md, RFWR; decision 0080). The prediction is the activation-weighted mean of
//! the trusted active fields' local models. The parameters are here, the model in
//! `model.rs`.
//!
//! ```
//! use forcegen::regress::{Dataset, Fit, FitOrder, RfwrParams, Predict};
//!
//! // y = sin(2x) on [-2, 2], 200 samples, 10 shuffled epochs.
//! let xs: Vec<f64> = (0..200).map(|i| -2.0 + 4.0 * i as f64 / 199.0).collect();
//! let ys: Vec<f64> = xs.iter().map(|x| (2.0 * x).sin()).collect();
//! let x = forcegen::regress::faer::Mat::from_fn(xs.len(), 1, |i, _| xs[i]);
//! let params = RfwrParams::default().epochs(10).order(FitOrder::Shuffled { seed: 0, stream: 0 });
//! let model = params.fit(&Dataset::new(x.as_ref(), &ys)?)?;
//! assert!((model.predict(&[0.5]) - 1.0f64.sin()).abs() < 0.05);
//! assert!(!model.evaluate(&[100.0]).supported); // no receptive field out there
//! # Ok::<(), forcegen::regress::Error>(())
//! ```

mod field;
mod model;
mod params;

pub use self::model::{RFWR_FORMAT_VERSION, RfwrModel};
pub use self::params::{
    RFWR_MAX_EPOCHS, RFWR_MAX_FIELDS, RFWR_MAX_INPUTS, RfwrKey, RfwrParams, RfwrValidParams,
};

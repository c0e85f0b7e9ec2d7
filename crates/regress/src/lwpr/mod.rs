//! Locally weighted projection regression (LWPR): Vijayakumar & Schaal (ICML 2000), the full
//! incremental algorithm of Vijayakumar, D'Souza & Schaal (Neural Computation 17, 2005), with
//! the defaults and safety heuristics of the reference library (Klanke, Vijayakumar & Schaal,
//! JMLR 9, 2008).
//!
//! A model is a growing set of receptive fields. Receptive field k has a centre `c_k`, a
//! distance metric `D_k = M_kᵀ M_k` (learned through its upper-triangular Cholesky factor
//! `M_k`, or only its diagonal), the Gaussian activation `w_k = exp(−½ (x − c_k)ᵀ D_k (x − c_k))`
//! and a local partial-least-squares (PLS) regression with `R_k` projections that grows while
//! a further projection halves the leave-one-out error. The prediction is the
//! activation-weighted mean of the trusted local predictions (2005 paper, Eq. 2.1). The
//! receptive-field math is in `field.rs`.
//!
//! ```
//! use forcegen::regress::{Dataset, Fit, FitOrder, LwprParams, Predict};
//!
//! // y = sin(2x) on [-2, 2], 200 samples, 10 shuffled epochs.
//! let xs: Vec<f64> = (0..200).map(|i| -2.0 + 4.0 * i as f64 / 199.0).collect();
//! let ys: Vec<f64> = xs.iter().map(|x| (2.0 * x).sin()).collect();
//! let x = forcegen::regress::faer::Mat::from_fn(xs.len(), 1, |i, _| xs[i]);
//! let params = LwprParams::default().epochs(10).order(FitOrder::Shuffled { seed: 0, stream: 0 });
//! let model = params.fit(&Dataset::new(x.as_ref(), &ys)?)?;
//! assert!((model.predict(&[0.5]) - 1.0f64.sin()).abs() < 0.05);
//! let (_, confidence) = model.predict_with_confidence(&[0.5]);
//! assert!(confidence > 0.0 && confidence < 0.5);
//! assert!(!model.evaluate(&[100.0]).supported); // no receptive field out there
//! # Ok::<(), forcegen::regress::Error>(())
//! ```

mod field;
mod model;
mod params;

pub use self::model::LwprModel;
pub use self::params::{
    FitOrder, LWPR_MAX_EPOCHS, LWPR_MAX_FIELDS, LWPR_MAX_INPUTS, LwprKey, LwprParams,
    LwprValidParams,
};

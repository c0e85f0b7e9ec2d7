//! Generalization of force-control policies from demonstrations (Koropouli, Hirche &
//! Lee 2015, Section 4): the policy inputs of Eq. 14, the difference set D of Eq. 8,
//! GWDL (Section 4.1) and DLWR (Section 4.2), the direct baselines LR, LWR and LWPR,
//! task policies with allocation-free prediction, Pearson relevance (Eq. 15) and model
//! files.
//!
//! ```
//! use generalize::{FitOptions, Method, TaskPolicy, fit};
//! use motion::{Demonstration, Trajectory};
//! // Three demonstrations on one timeline whose force is a linear function of the state.
//! let demo = |scale: f64| -> Demonstration {
//!     let n = 200;
//!     let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
//!     let x: Vec<Vec<f64>> = vec![t.iter().map(|t| scale * t).collect(), t.iter().map(|t| (scale * t * 9.0).sin()).collect()];
//!     let v: Vec<Vec<f64>> = vec![t.iter().map(|t| (t * 5.0 * scale).cos()).collect(), t.iter().map(|t| scale * t * t).collect()];
//!     let a: Vec<Vec<f64>> = vec![t.iter().map(|t| (t * 7.0 * scale).sin()).collect(), vec![scale; n]];
//!     let f = (0..2).map(|i: usize| (0..n).map(|k| {
//!         2.0 * x[i][k] - v[i][k] + 0.5 * a[i][k] + 3.0 * x[1 - i][k] + 0.25 * v[1 - i][k] + 1.0
//!     }).collect()).collect();
//!     Demonstration::new(Trajectory::new(vec!["n".into(), "p".into()], t, x, v, a).unwrap(), f).unwrap()
//! };
//! let demos = [demo(1.0), demo(1.1), demo(0.9)];
//! let policy = fit(&demos, &FitOptions::new(Method::Gwdl))?;
//! let s = [0.05, 0.9, 0.1, 0.3, 0.002];
//! let want = 2.0 * 0.05 - 0.9 + 0.5 * 0.1 + 3.0 * 0.3 + 0.25 * 0.002 + 1.0;
//! assert!((policy.axis(0).predict(&s) - want).abs() < 1e-8);
//! let back = TaskPolicy::from_bytes(&policy.to_bytes())?;
//! assert_eq!(back.axis(0).predict(&s), policy.axis(0).predict(&s));
//! # Ok::<(), generalize::Error>(())
//! ```

mod eq12;
mod error;
mod inputs;
mod lwpr_cutoff;
mod methods;
mod nearest;
mod policy;
mod relevance;
mod training;

pub use eq12::{Eq12Weights, force_profile_eq12};
pub use error::{Error, ModelFileError, Result};
pub use inputs::{Channel, Coupling, InputLayout, InputMatrix, MAX_INPUTS, Slot, desired_inputs};
pub use lwpr_cutoff::{LWPR_C_CUTOFF, LWPR_INTERFACE_CUTOFF, LwprCutoffFit, fit_lwpr_with_cutoff};
pub use methods::{
    AxisModel, DlwrFit, FitAxis, FitOptions, GwdlFit, LrFit, LwprFit, LwrFit, Method,
};
pub use nearest::{AveragePath, Cursor, NearestMetric, column_stats};
pub use policy::{
    AxisPolicy, FORMAT_VERSION, ForceProfile, MAGIC, Query, TaskPolicy, fit, fit_raw, fit_set,
};
pub use relevance::{Relevance, RelevanceRow, pearson, relevance};
pub use training::{AxisData, DT_TOLERANCE, TrainingSet, check_aligned};

/// The README's Rust example, compiled as a doctest so it cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeExample;

//! Generalization of force-control policies from demonstrations (Koropouli, Hirche &
//! Lee 2015, Section 4): the policy inputs of Eq. 14, the difference set D of Eq. 8,
//! GWDL (Section 4.1) and DLWR (Section 4.2), the direct baselines LR, LWR and LWPR,
//! task policies with allocation-free prediction, Pearson relevance (Eq. 15) and model
//! files.
//!
//! ```
//! use forcegen::generalize::{Method, PolicyParams, TaskPolicy};
//! use forcegen::motion::{Demonstration, Trajectory};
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
//! // The demonstrations already share one timeline: the second fitting path.
//! let policy = PolicyParams::new(Method::Gwdl).check()?.fit_aligned(&demos)?;
//! let s = [0.05, 0.9, 0.1, 0.3, 0.002];
//! let want = 2.0 * 0.05 - 0.9 + 0.5 * 0.1 + 3.0 * 0.3 + 0.25 * 0.002 + 1.0;
//! let q = policy.axis(0)?.predict(&s)?;
//! assert!((q.force - want).abs() < 1e-8);
//! let back = TaskPolicy::from_bytes(&policy.to_bytes())?;
//! assert_eq!(back.axis(0)?.predict(&s)?, q);
//! # Ok::<(), forcegen::generalize::Error>(())
//! ```

mod calibrate;
mod eq12;
mod error;
mod fit;
mod inputs;
mod limits;
mod lwpr_baseline;
mod method;
mod methods;
mod model_file;
mod nearest;
mod option_key;
mod params;
mod policy;
mod recipe;
mod relevance;
mod training;
mod tune;

pub use eq12::{Eq12Weights, force_profile_eq12, force_profiles_eq12};
pub use error::{Error, ModelFileError, Result};
pub use fit::Fitted;
pub use inputs::{Channel, Coupling, InputLayout, InputMatrix, MAX_INPUTS, Slot, desired_inputs};
pub use limits::{DEFAULT_FORCE_MARGIN, ForceLimit, Limits, OutsideData, Status};
pub use lwpr_baseline::{
    BASELINE_EPOCHS, BaselineLearner, LWPR_C_CUTOFF, LWPR_INIT_D, LWPR_INTERFACE_CUTOFF,
    fit_baseline,
};
pub use method::Method;
pub use methods::AxisModel;
pub use model_file::{FORMAT_VERSION, MAGIC, MAX_POLICY_BYTES};
pub use nearest::{AveragePath, Cursor, NearestMetric};
pub use option_key::OptionKey;
pub use params::{
    CheckedPolicyParams, LwprOptions, LwrOptions, MAX_EPOCHS, MAX_FIELDS, MethodParams,
    PolicyParams, TrainingParams,
};
pub use policy::{AxisOutput, AxisPolicy, ForceProfile, Query, StepState, TaskPolicy};
pub use recipe::{AlignmentChoice, Screening, fit_policy, inspect};
pub use relevance::{
    MiRelevance, MiRelevanceRow, Relevance, RelevanceRow, mi_relevance, pearson, relevance,
};
pub use training::{AxisData, DT_TOLERANCE, TrainingSet, check_aligned};
pub use tune::{
    CandidateScore, LWPR_CUTOFF_GRID, LWPR_EPOCHS_GRID, LWPR_INIT_D_GRID, LWR_BANDWIDTH_GRID,
    LWR_FIELDS_GRID, LWR_RIDGE_GRID, LeaveOneOut, TuneGrid, TuneReport, method_options, tune,
};

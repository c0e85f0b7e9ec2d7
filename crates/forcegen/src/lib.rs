//! forcegen learns feedforward force-control policies from a few demonstrations of a
//! constrained motion task and generalizes them to new motions (Koropouli, Hirche & Lee,
//! *Generalization of Force Control Policies from Demonstrations for Constrained Robotic
//! Motion Tasks*, 2015).
//!
//! This crate is the one dependency a downstream crate needs: it re-exports the
//! `forcegen-*` packages as modules, and [`prelude`] holds what a typical program uses.
//!
//! | module | package | what it holds |
//! |---|---|---|
//! | [`motion`] | `forcegen-motion` | trajectories, demonstrations, derivatives, CSV |
//! | [`regress`] | `forcegen-regress` | LR, WLS, LWR, LWPR, standardization |
//! | [`align`] | `forcegen-align` | multidimensional DTW, aligning demonstrations |
//! | [`generalize`] | `forcegen-generalize` | GWDL, DLWR and the direct baselines, task policies, model files |
//! | [`plant`] | `forcegen-plant` | the simulated admittance device in plasticine, demonstrator, oracle |
//!
//! The README (also this package's crates.io page) walks from CSV demonstrations to a
//! fitted, saved policy. Inside a control loop, load it once and step it every period:
//!
//! ```no_run
//! use forcegen::prelude::*;
//! let policy = TaskPolicy::load("gwdl.fgp".as_ref())?;
//! let n = policy.axes().len();
//! let mut state = policy.step_state(); // allocates once, before the loop
//! // The state of every axis, in the policy's axis order.
//! let (x, v, a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
//! for out in policy.step(&x, &v, &a, &mut state)? {
//!     if !out.status.trusted() {
//!         // far from the demonstrations, clamped, unsupported or out of range: decide here
//!     }
//! }
//! # Ok::<(), forcegen::generalize::Error>(())
//! ```

#[doc(inline)]
pub use align;
#[doc(inline)]
pub use generalize;
#[doc(inline)]
pub use motion;
#[doc(inline)]
pub use plant;
#[doc(inline)]
pub use regress;

/// What the README's library example and a control loop need, in one `use`.
///
/// Grouped by the step of the workflow each item belongs to, so a new entry point goes
/// beside the ones it is used with.
pub mod prelude {
    // Reading demonstrations and desired motions.
    pub use crate::motion::{
        Demonstration, ReadOptions, Trajectory, read_demonstration, read_trajectory,
    };

    // Aligning demonstrations onto one timeline.
    pub use crate::align::Reference;

    // Fitting a policy, saving and loading it.
    pub use crate::generalize::{
        AlignmentChoice, LwprOptions, LwrOptions, Method, MethodParams, PolicyParams, fit_policy,
    };

    // Running it in a loop, with its limits and the status of every force.
    pub use crate::generalize::{
        AxisOutput, ForceLimit, Limits, OutsideData, Status, StepState, TaskPolicy,
    };
    pub use crate::motion::{CausalDerivatives, SavitzkyGolay};
}

/// The README's Rust example, compiled as a doctest so it cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExample;

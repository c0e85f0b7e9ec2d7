//! Motion data for force-control learning: [`Trajectory`] and [`Demonstration`] of A
//! named axes on a uniform time grid, validated on construction; [`resample`] for
//! irregular data; [`SavitzkyGolay`] smoothing and derivatives; CSV input and output.
//!
//! ```
//! use forcegen_motion::{SavitzkyGolay, Trajectory};
//! let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).collect();
//! let x = vec![t.iter().map(|t| 0.5 * t * t).collect()];
//! let traj = Trajectory::from_positions(vec!["n".into()], t, x, &SavitzkyGolay::default())?;
//! assert!((traj.acceleration(0)[50] - 1.0).abs() < 1e-6);
//! # Ok::<(), forcegen_motion::Error>(())
//! ```

mod causal;
mod csvio;
mod error;
mod inspect;
mod savgol;
mod trajectory;

pub use causal::CausalDerivatives;
pub use csvio::{
    ReadOptions, Table, WriteOptions, axes_of, demonstration_from_table, demonstration_table,
    push_number, read_demonstration, read_trajectory, trajectory_from_table, trajectory_table,
    write_atomic, write_demonstration,
};
pub use error::{Error, Result};
pub use inspect::{DataWarning, MOTIONLESS_FRACTION, inspect_demonstrations};
pub use savgol::SavitzkyGolay;
pub use trajectory::{
    Demonstration, DerivativeMode, MAX_MAGNITUDE, TIME_UNIFORMITY_TOLERANCE, Trajectory,
    TrajectoryParts, check_uniform_time, resample,
};

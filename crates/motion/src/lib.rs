//! Motion data for force-control learning: [`Trajectory`] and [`Demonstration`] of A
//! named axes on a uniform time grid, validated on construction; [`resample`] for
//! irregular data; [`SavitzkyGolay`] smoothing and derivatives; CSV input and output.
//!
//! ```
//! use forcegen::motion::{SavitzkyGolay, Trajectory};
//! let t: Vec<f64> = (0..100).map(|k| k as f64 * 1e-3).collect();
//! let x = vec![t.iter().map(|t| 0.5 * t * t).collect()];
//! let traj = Trajectory::from_positions(vec!["n".into()], t, x, &SavitzkyGolay::default())?;
//! assert!((traj.acceleration(0)[50] - 1.0).abs() < 1e-6);
//! # Ok::<(), forcegen::motion::Error>(())
//! ```

#[cfg(feature = "mcap")]
mod bag;
mod causal;
mod csvio;
mod error;
mod inspect;
mod limits;
mod output;
mod resampling;
mod savgol;
mod schema;
mod table;
mod trajectory;

#[cfg(feature = "mcap")]
pub use bag::{
    BagImport, BagOptions, MessageKind, StampedVector, TopicInfo, TopicReport, decode_stamped,
    import_bag, import_bag_bytes, list_bag_topics, list_bag_topics_bytes,
};
pub use causal::CausalDerivatives;
pub use csvio::{
    ReadOptions, WriteOptions, axes_of, demonstration_from_table,
    demonstration_from_table_with_report, demonstration_table, read_demonstration,
    read_demonstration_with_report, read_trajectory, read_trajectory_with_report,
    trajectory_from_table, trajectory_from_table_with_report, trajectory_table,
    write_demonstration,
};
pub use error::{Error, Result};
pub use inspect::{
    DataWarning, MOTIONLESS_FRACTION, OUTLIER_FENCE_SPANS, OUTLIER_QUANTILE, find_outliers,
    inspect_demonstrations, outlier_fence,
};
pub use limits::{Expect, MAX_BAG_BYTES, MAX_CSV_BYTES, read_limited, read_limited_from};
pub use output::{TEMP_MARK, remove_pending_temporaries, write_all_atomic, write_atomic};
pub use resampling::{
    DEFAULT_MAX_GAP_STEPS, GAP_WARNING_STEPS, MAX_RESAMPLED_SAMPLES, ResampleReport, Resampling,
    resample_table, resample_uniform,
};
pub use savgol::{MAX_FILTER_WORK, SavitzkyGolay};
pub use schema::{ColumnMap, Quantity, Schema, UNITS, Units, quantity_of};
pub use table::{Table, push_number};
pub use trajectory::{
    Demonstration, DerivativeMode, MAX_MAGNITUDE, TIME_UNIFORMITY_TOLERANCE, Trajectory,
    TrajectoryParts, check_uniform_time, resample,
};

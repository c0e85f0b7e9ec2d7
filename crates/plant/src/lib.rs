//! A simulated 2-DOF ThrustTube admittance holding a sculpting tool in a plasticine block:
//! the device (sampled-data admittance, semi-implicit Euler at 1 kHz), the power-law
//! viscoplastic [`Medium`], encoders and JR3 sensors, a human demonstrator, open-loop
//! execution of force profiles, and the oracle inverse dynamics. The specification is
//! `docs/plant.md`. This crate knows no learning method.
//!
//! Axes: index [`AXIS_N`] = depth (positive into the block), [`AXIS_P`] = along the
//! groove. Units are SI throughout.
//!
//! ```
//! use forcegen::plant::{ExecOptions, Medium, Plant, PlantParams, standard_demonstrations, demo_seed};
//! let plant = Plant::new(PlantParams::default())?;
//! // The medium at 10 mm depth, plunging at 10 mm/s.
//! let f = plant.medium().force([10e-3, 0.0], [10e-3, 0.0]);
//! assert!((f[0] - 12.4205).abs() < 1e-3);
//! // A demonstration, then the discrete-exact oracle along its measured positions.
//! let spec = &standard_demonstrations()[0];
//! let demo = plant.demonstrate(spec, demo_seed(spec.index, 0))?;
//! let desired = demo.to_demonstration()?.trajectory().clone();
//! let forces = plant.oracle_discrete(&desired)?;
//! let opts = ExecOptions { ideal_sensors: true, ..Default::default() };
//! let run = plant.execute(&forces, &opts)?;
//! let last = run.len() - 1;
//! assert!((run.measured.x[1][last] - desired.position(1)[last]).abs() < 1e-6);
//! # Ok::<(), forcegen::plant::Error>(())
//! ```

mod acceptance;
mod closed_loop;
mod config;
mod demonstrator;
mod device;
mod error;
mod fixtures;
mod medium;
mod plant;
mod sensors;
mod streams;

/// Index of the depth axis n.
pub const AXIS_N: usize = 0;
/// Index of the groove axis p.
pub const AXIS_P: usize = 1;

pub use acceptance::{AcceptanceReport, Check, DemoSummary, acceptance};
pub use closed_loop::{
    ClosedLoopRecording, FEEDBACK_BANDWIDTH_HZ, FEEDBACK_DAMPING_RATIO, FeedbackReference, PdGains,
};
pub use config::{PRESETS, PlantConfig};
pub use demonstrator::{DemoSpec, DemonstratorParams, demo_seed, standard_demonstrations};
pub use device::{
    DeviceParams, LoopDiagnostics, LoopPoint, STABILITY_DEPTH_STEP, STABILITY_MAX_DEPTH,
};
pub use error::{Error, Result};
pub use fixtures::fixture_files;
pub use medium::{
    DEPTH_GAIN_MAX, DEPTH_GAIN_MIN, DepthCoupling, Medium, Plasticine, PlasticineParams,
    RATE_EXPONENT_MAX, RATE_EXPONENT_MIN, RateLaw,
};
pub use plant::{
    ActuatorForces, Channels, ExecOptions, Plant, PlantParams, Recording, TruthChannels,
};
pub use sensors::SensorParams;
pub use streams::{
    EXECUTION_SEED_BASE, STREAM_INTERNAL_MODEL, STREAM_MOTOR_NOISE, STREAM_SENSOR_BIAS,
    STREAM_SENSOR_NOISE,
};

//! The error type of this crate.

/// Everything that can go wrong when building or running the plant.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter is out of its domain.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, with its struct (`device.mass`, `medium.n_s`, …).
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The linearized sampled loop of the device is unstable for these parameters.
    #[error(
        "unstable sampled loop: spectral radius {spectral_radius:.4} >= 1 on axis {axis} at depth \
         {depth_mm} mm ({sensors}); parameters device.mass = {mass}, device.damping = {damping}, \
         device.stiffness = {stiffness}, device.dt = {dt} (raise device.mass or lower device.dt)"
    )]
    Unstable {
        /// `n` or `p`.
        axis: &'static str,
        /// Depth of the linearization, in mm.
        depth_mm: f64,
        /// Spectral radius found.
        spectral_radius: f64,
        /// Which loop: with the JR3_net filter or with ideal sensors.
        sensors: &'static str,
        /// Virtual mass (kg).
        mass: f64,
        /// Virtual damping (N·s/m).
        damping: f64,
        /// Virtual stiffness (N/m).
        stiffness: f64,
        /// Sample time (s).
        dt: f64,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value {value} in `{what}` at sample {index}")]
    NonFinite {
        /// What holds it (`f_n`, `x_d_p`, …).
        what: String,
        /// 0-based sample index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Sizes that must agree do not.
    #[error("length mismatch: `{what}` has {found} samples, expected {expected}")]
    LengthMismatch {
        /// What was measured.
        what: String,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// An input is not usable for another reason (wrong axes, wrong time step, too short).
    #[error("{0}")]
    Input(String),
    /// An error from the motion data layer.
    #[error(transparent)]
    Motion(#[from] motion::Error),
}

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

pub(crate) fn invalid(name: &'static str, value: f64, reason: &str) -> Error {
    Error::InvalidParameter { name, value: value.to_string(), reason: reason.to_string() }
}

/// `Ok` when `value` is finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "must be finite and > 0"))
    }
}

/// `Ok` when `value` is finite and >= 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "must be finite and >= 0"))
    }
}

/// `Ok` when `value` is finite and within [`lo`, `hi`].
pub(crate) fn within(name: &'static str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(invalid(name, value, &format!("must be finite and within [{lo}, {hi}]")))
    }
}

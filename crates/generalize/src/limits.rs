//! What a policy does at run time apart from what it learned: the force limit, the
//! distance beyond which a query counts as far from the demonstrations, what to do there,
//! and the per-query [`Status`] that tells a control loop whether to trust a force.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The default margin of [`ForceLimit::Margin`]: a quarter of each axis's demonstrated
/// force span on either side of it.
pub const DEFAULT_FORCE_MARGIN: f64 = 0.25;
/// The default distance threshold, in z-units of the training inputs.
pub const DEFAULT_DISTANCE_THRESHOLD: f64 = 3.0;

/// The interval every output force is clamped to, per axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ForceLimit {
    /// `[f_min − m·(f_max − f_min), f_max + m·(f_max − f_min)]` with `[f_min, f_max]` the
    /// axis's force range over the demonstrations (recorded in the model) and `m` this
    /// margin (≥ 0). The default, with `m` = [`DEFAULT_FORCE_MARGIN`]: a policy never
    /// commands much more than was demonstrated.
    Margin(f64),
    /// `[−limit, limit]` N on every axis (> 0), for example an actuator's saturation.
    Absolute(f64),
}

impl Default for ForceLimit {
    fn default() -> Self {
        Self::Margin(DEFAULT_FORCE_MARGIN)
    }
}

impl ForceLimit {
    /// The clamp interval of an axis whose demonstrated forces span `[lo, hi]`.
    pub fn bounds(&self, (lo, hi): (f64, f64)) -> (f64, f64) {
        match *self {
            Self::Margin(m) => {
                let pad = m * (hi - lo);
                (lo - pad, hi + pad)
            }
            Self::Absolute(limit) => (-limit, limit),
        }
    }
}

/// What a policy outputs for a query far from the demonstrations (distance over the
/// threshold) or where its model has no support.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum OutsideData {
    /// The model's own answer, clamped, with the query's [`Status`] saying why it is not
    /// to be trusted (the default: the loop decides).
    #[default]
    Extrapolate,
    /// An error ([`Error::OutsideData`]) instead of a force.
    Error,
}

/// The run-time limits of a policy, kept apart from what it learned: changing them never
/// touches the fitted model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// The clamp of every output force (default: a margin over the demonstrated range).
    pub force: ForceLimit,
    /// Queries farther than this from `s_min`, in z-units of the training inputs, are far
    /// from the data (default 3; `f64::INFINITY` disables the check).
    pub distance_threshold: f64,
    /// What a far or unsupported query gives (default: the clamped extrapolation).
    pub outside_data: OutsideData,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            force: ForceLimit::default(),
            distance_threshold: DEFAULT_DISTANCE_THRESHOLD,
            outside_data: OutsideData::default(),
        }
    }
}

impl Limits {
    /// Sets the force limit.
    pub fn force(mut self, force: ForceLimit) -> Self {
        self.force = force;
        self
    }
    /// Sets the distance threshold (z-units).
    pub fn distance_threshold(mut self, threshold: f64) -> Self {
        self.distance_threshold = threshold;
        self
    }
    /// Sets what a far or unsupported query gives.
    pub fn outside_data(mut self, outside_data: OutsideData) -> Self {
        self.outside_data = outside_data;
        self
    }

    /// Checks every limit's domain.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &str, value: f64, reason: &str| {
            Err(Error::InvalidParameter {
                name: name.into(),
                value: value.to_string(),
                reason: reason.into(),
            })
        };
        match self.force {
            ForceLimit::Margin(m) if !(m.is_finite() && m >= 0.0) => {
                bad("force margin", m, "a finite fraction ≥ 0 of the demonstrated force span")
            }
            ForceLimit::Absolute(f) if !(f.is_finite() && f > 0.0) => {
                bad("clamp", f, "a positive, finite force in N")
            }
            _ if self.distance_threshold.is_nan() || self.distance_threshold < 0.0 => {
                bad("distance_threshold", self.distance_threshold, "a distance ≥ 0 in z-units")
            }
            _ => Ok(()),
        }
    }
}

/// Whether one query's force can be trusted, as a set of flags; [`Status::is_inside`]
/// when none is raised. Gate a control loop on it: a far or unsupported query is an
/// extrapolation, a clamped one is not what the model asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Status(u8);

impl Status {
    /// No flag: inside the demonstrated data, model supported, force not clamped.
    pub const INSIDE: Self = Self(0);
    /// The query is farther than the distance threshold from `s_min` (Eq. 9).
    pub const FAR: Self = Self(1);
    /// The force was clamped to the policy's [`ForceLimit`].
    pub const CLAMPED: Self = Self(2);
    /// The model has no active receptive field at the query (LWR, LWPR, DLWR's Δπ): its
    /// output there is a fallback, not a local estimate.
    pub const NO_SUPPORT: Self = Self(4);
    /// Some input lies outside its range over the training inputs.
    pub const OUT_OF_RANGE: Self = Self(8);

    /// No flag raised.
    pub fn is_inside(self) -> bool {
        self.0 == 0
    }
    /// Whether every flag of `other` is raised here.
    pub fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }
    /// This status with the flags of `other` lowered.
    pub fn without(self, other: Self) -> Self {
        Self(self.0 & !other.0)
    }
    /// Whether the force is an extrapolation: far, or without support.
    pub fn is_outside_data(self) -> bool {
        self.0 & (Self::FAR.0 | Self::NO_SUPPORT.0) != 0
    }
    /// The flags as a number (bit 0 far, 1 clamped, 2 no support, 3 out of range), as
    /// written in the `status_<axis>` columns of a force profile.
    pub fn bits(self) -> u8 {
        self.0
    }
    /// The status with these bits (unknown bits dropped).
    pub fn from_bits(bits: u8) -> Self {
        Self(bits & 0b1111)
    }
    /// The names of the raised flags (`far`, `clamped`, `no-support`, `out-of-range`).
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        [
            (Self::FAR, "far"),
            (Self::CLAMPED, "clamped"),
            (Self::NO_SUPPORT, "no-support"),
            (Self::OUT_OF_RANGE, "out-of-range"),
        ]
        .into_iter()
        .filter(move |(f, _)| self.contains(*f))
        .map(|(_, n)| n)
    }
}

impl std::ops::BitOr for Status {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        Self(self.0 | rhs.0)
    }
}

impl std::ops::BitOrAssign for Status {
    fn bitor_assign(&mut self, rhs: Self) {
        self.0 |= rhs.0;
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_inside() {
            return f.write_str("inside");
        }
        for (k, name) in self.names().enumerate() {
            if k > 0 {
                f.write_str("+")?;
            }
            f.write_str(name)?;
        }
        Ok(())
    }
}

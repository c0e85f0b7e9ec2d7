//! What a policy does at run time apart from what it learned: the force limit, the
//! distance beyond which a query counts as far from the demonstrations, what to do there,
//! and the per-query [`Status`] that tells a control loop whether to trust a force.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The default margin of [`ForceLimit::Margin`]: a quarter of each axis's demonstrated
/// force span on either side of it.
pub const DEFAULT_FORCE_MARGIN: f64 = 0.25;

/// The interval every output force is clamped to, per axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ForceLimit {
    /// `[f_min − m·(f_max − f_min), f_max + m·(f_max − f_min)]` with `[f_min, f_max]` the
    /// axis's force range over the demonstrations without their outliers (the forces
    /// inside `motion::outlier_fence`, set by the 0.1 % and 99.9 % quantiles; recorded in
    /// the model) and `m` this margin (≥ 0). The default, with `m` =
    /// [`DEFAULT_FORCE_MARGIN`]: a policy never commands much more than was demonstrated,
    /// and one wild sample does not widen that.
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// The clamp of every output force (default: a margin over the demonstrated range).
    pub force: ForceLimit,
    /// Queries farther than this from `s_min`, in z-units of the training inputs, are far
    /// from the data. `None` (the default): each axis's threshold calibrated on its
    /// demonstrations when the policy was fitted, the largest distance of a demonstration
    /// left out from the average of the others
    /// ([`TaskPolicy::calibrated_distance_thresholds`](crate::TaskPolicy::calibrated_distance_thresholds)).
    /// `Some(z)`: `z` on every axis (`f64::INFINITY` disables the check).
    pub distance_threshold: Option<f64>,
    /// What a far or unsupported query gives (default: the clamped extrapolation).
    pub outside_data: OutsideData,
}

impl Limits {
    /// Sets the force limit.
    pub fn force(mut self, force: ForceLimit) -> Self {
        self.force = force;
        self
    }
    /// Sets the distance threshold of every axis (z-units), in place of the calibrated one.
    pub fn distance_threshold(mut self, threshold: f64) -> Self {
        self.distance_threshold = Some(threshold);
        self
    }
    /// Goes back to each axis's calibrated distance threshold (the default).
    pub fn calibrated_distance_threshold(mut self) -> Self {
        self.distance_threshold = None;
        self
    }
    /// Sets what a far or unsupported query gives.
    pub fn outside_data(mut self, outside_data: OutsideData) -> Self {
        self.outside_data = outside_data;
        self
    }

    /// Checks every limit's domain.
    pub fn check(&self) -> Result<()> {
        let bad = |name: &'static str, value: f64, reason: &str| {
            Err(Error::InvalidParameter { name, value: value.to_string(), reason: reason.into() })
        };
        match self.force {
            ForceLimit::Margin(m) if !(m.is_finite() && m >= 0.0) => {
                bad("force margin", m, "a finite fraction ≥ 0 of the demonstrated force span")
            }
            ForceLimit::Absolute(f) if !(f.is_finite() && f > 0.0) => {
                bad("clamp", f, "a positive, finite force in N")
            }
            _ => match self.distance_threshold {
                Some(z) if z.is_nan() || z < 0.0 => {
                    bad("distance_threshold", z, "a distance ≥ 0 in z-units")
                }
                _ => Ok(()),
            },
        }
    }
}

/// Whether one query's force can be trusted, as a set of flags. Gate a control loop on
/// [`Status::trusted`], true only when none is raised: a far or unsupported query is an
/// extrapolation, a clamped one is not what the model asked for, and an input outside its
/// demonstrated range is a state the demonstrations never showed.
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

    /// The trust gate: no flag raised (not far, not clamped, supported, every input in its
    /// demonstrated range). Any flag means the force is not the model's answer inside the
    /// data: hold, scale down or hand over to feedback. Written as the `trusted_<axis>`
    /// column (1 or 0) of `forcegen predict`.
    pub fn trusted(self) -> bool {
        self.0 == 0
    }
    /// No flag raised: the same as [`Status::trusted`].
    pub fn is_inside(self) -> bool {
        self.trusted()
    }
    /// Whether every flag of `other` is raised here.
    pub fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }
    /// This status with the flags of `other` lowered.
    pub fn without(self, other: Self) -> Self {
        Self(self.0 & !other.0)
    }
    /// Whether the force is an extrapolation by distance or support alone: far, or
    /// without support (what [`OutsideData::Error`] refuses). Narrower than the gate: an
    /// out-of-range or clamped query passes it, so gate on [`Status::trusted`] instead.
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

//! The error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong while building inputs, fitting, predicting or
/// reading and writing model files.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Invalid motion data (from the `motion` crate).
    #[error(transparent)]
    Motion(#[from] motion::Error),
    /// A regression failed (from the `regress` crate).
    #[error("regression on axis `{axis}` ({what}): {source}")]
    Regress {
        /// The axis whose policy was being fitted.
        axis: String,
        /// Which fit (`w`, `Δw`, `π`, `Δπ`, …).
        what: &'static str,
        /// The underlying error.
        #[source]
        source: regress::Error,
    },
    /// Alignment failed (from the `align` crate).
    #[error("alignment: {0}")]
    Align(#[from] align::Error),
    /// Preparing demonstration `index` (0-based; messages count from 1) failed.
    #[error("demonstration {}: {source}", index + 1)]
    Demonstration {
        /// 0-based index of the demonstration in the list given.
        index: usize,
        /// What went wrong.
        #[source]
        source: motion::Error,
    },
    /// Demonstrations with outliers, refused by [`crate::Screening`].
    #[error(
        "{channels} channel(s) of the demonstrations have outliers: correct or drop those \
         rows, or allow outliers to fit on them anyway"
    )]
    Outliers {
        /// How many channels have outliers.
        channels: usize,
    },
    /// Every demonstration is a copy of one recording, refused by [`crate::Screening`]
    /// for the methods that learn from differences.
    #[error(
        "all {count} demonstrations are the same recording: {method} learns from the \
         differences between demonstrations, and every difference is zero; record \
         demonstrations that differ (another depth, speed or path), or use lwr"
    )]
    IdenticalDemonstrations {
        /// How many demonstrations.
        count: usize,
        /// The method that learns from their differences.
        method: crate::Method,
    },
    /// Fewer demonstrations than a method needs.
    #[error("too few demonstrations: {found} given, at least {required} needed")]
    TooFewDemonstrations {
        /// Demonstrations given.
        found: usize,
        /// Demonstrations needed.
        required: usize,
    },
    /// Demonstrations that must share one timeline have different lengths.
    #[error(
        "demonstration {} has {found} samples, demonstration 1 has {expected}: \
         aligned demonstrations must have equal lengths (align them first)",
        index + 1
    )]
    UnequalLengths {
        /// 0-based index of the offending demonstration (messages count from 1).
        index: usize,
        /// Length of the first demonstration.
        expected: usize,
        /// Its length.
        found: usize,
    },
    /// A demonstration does not have the axes of the first one.
    #[error("axes differ: demonstration {} has axes [{found}], expected [{expected}]", index + 1)]
    AxesMismatch {
        /// 0-based index of the offending demonstration (messages count from 1).
        index: usize,
        /// Axes expected, comma-separated.
        expected: String,
        /// Axes found, comma-separated.
        found: String,
    },
    /// A desired trajectory lacks an axis the policy needs.
    #[error("the desired trajectory has no axis `{axis}` (the policy needs axes [{needed}])")]
    MissingAxis {
        /// The missing axis.
        axis: String,
        /// All axes the policy needs, comma-separated.
        needed: String,
    },
    /// Sample steps differ.
    #[error(
        "{} has a sample step of {found} s, expected {expected} s (relative tolerance 1e-3)",
        index.map_or("the desired trajectory".to_string(), |k| format!("demonstration {}", k + 1))
    )]
    DtMismatch {
        /// 0-based index of the offending demonstration; `None` for a desired trajectory.
        index: Option<usize>,
        /// Expected step (s).
        expected: f64,
        /// Step found (s).
        found: f64,
    },
    /// A state given to [`crate::TaskPolicy::step`] or a desired trajectory's sample is NaN
    /// or infinite.
    #[error("non-finite state `{channel}_{axis}` = {value}")]
    NonFiniteState {
        /// The axis.
        axis: String,
        /// The channel (`x`, `v`, `a`).
        channel: &'static str,
        /// The value.
        value: f64,
    },
    /// An input given to [`crate::AxisPolicy::predict`] is NaN or infinite.
    #[error("non-finite policy input {value} at position {index} (counted from 0)")]
    NonFiniteInput {
        /// Position in the input vector.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The model's answer is not finite (a finite state so large that the arithmetic
    /// overflows): no force is given rather than a made-up one.
    #[error(
        "axis `{axis}`: the model's force at this state is {value} (the state is too far from \
         anything the policy can evaluate)"
    )]
    NonFiniteForce {
        /// The axis.
        axis: String,
        /// The value.
        value: f64,
    },
    /// A query is far from the demonstrations or unsupported and the policy's limits say
    /// to stop ([`crate::OutsideData::Error`]).
    #[error(
        "axis `{axis}`: query outside the demonstrated data ({status}; distance {distance} \
         z-units, threshold {threshold})"
    )]
    OutsideData {
        /// The axis.
        axis: String,
        /// Why the query is outside.
        status: crate::Status,
        /// Distance to `s_min` (z-units).
        distance: f64,
        /// The policy's distance threshold.
        threshold: f64,
    },
    /// An axis index past the policy's axes.
    #[error("axis index {index} out of range: the policy has {count} axes")]
    NoSuchAxis {
        /// The index asked for.
        index: usize,
        /// The number of axes.
        count: usize,
    },
    /// A query has the wrong number of inputs.
    #[error("{what}: expected {expected} values, found {found}")]
    DimensionMismatch {
        /// What was measured.
        what: String,
        /// Expected count.
        expected: usize,
        /// Count found.
        found: usize,
    },
    /// The average trajectory `s_av` of an axis cannot be searched for Eq. 9 (values so
    /// large that they overflow in z-units, too many points).
    #[error(
        "axis `{axis}`: the average trajectory of the demonstrations cannot be searched for \
         the nearest point (Eq. 9): {reason}; check the demonstrations' values and units"
    )]
    AveragePath {
        /// The axis.
        axis: String,
        /// What is wrong.
        reason: String,
    },
    /// A parameter is out of its domain, unknown, or not used by the method.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, as in [`crate::PolicyParams::set`] and `--set` (`key` for an
        /// unknown key, which is then the value).
        name: &'static str,
        /// Its value.
        value: String,
        /// What it must satisfy.
        reason: String,
    },
    /// A model file is not a valid policy file.
    #[error("{}: {reason}", path.as_ref().map_or("<bytes>".to_string(), |p| p.display().to_string()))]
    ModelFile {
        /// The file, when read from one.
        path: Option<PathBuf>,
        /// What is wrong with it.
        reason: ModelFileError,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// The 0-based index of the demonstration this error is about, if it is about one: a
    /// caller that read the demonstrations from files names the file with it.
    pub fn demonstration(&self) -> Option<usize> {
        match self {
            Self::Demonstration { index, .. }
            | Self::UnequalLengths { index, .. }
            | Self::AxesMismatch { index, .. } => Some(*index),
            Self::DtMismatch { index, .. } => *index,
            Self::Align(e) => e.demonstration(),
            _ => None,
        }
    }
}

/// Why a byte string is not a valid policy file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelFileError {
    /// The file does not start with the policy magic bytes.
    #[error("not a forcegen policy file (bad magic bytes)")]
    BadMagic,
    /// The file is shorter than its header or its declared payload.
    #[error("truncated: {found} bytes, at least {needed} needed")]
    Truncated {
        /// Bytes needed.
        needed: usize,
        /// Bytes present.
        found: usize,
    },
    /// The format version is not the one this build reads.
    #[error("format version {found} is not supported (this build reads version {supported})")]
    UnsupportedVersion {
        /// Version in the file.
        found: u16,
        /// Version this build reads.
        supported: u16,
    },
    /// The method tag is unknown or disagrees with the payload.
    #[error("method tag {0} is unknown or disagrees with the payload")]
    BadMethod(u8),
    /// The payload checksum does not match: the file is corrupted.
    #[error("checksum mismatch: the file is corrupted")]
    Checksum,
    /// Bytes after the declared payload.
    #[error("{0} unexpected bytes after the payload")]
    TrailingBytes(usize),
    /// The payload does not decode.
    #[error("payload does not decode: {0}")]
    Decode(String),
    /// The payload decodes but its parts are inconsistent.
    #[error("inconsistent payload: {0}")]
    Inconsistent(String),
    /// A policy about to be saved would not load again: a fault of the fitter, reported
    /// instead of writing a file that cannot be used.
    #[error("the fitted policy would not load again, so it was not saved: {0}")]
    Unloadable(String),
}

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

//! The error type of this crate.

/// Everything that can be wrong with the inputs of a DTW or an alignment.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `channels` is zero.
    #[error("a series needs at least one channel (channels = 0)")]
    NoChannels,
    /// A series has no samples.
    #[error("series `{which}` is empty (0 samples × {channels} channels)")]
    EmptySeries {
        /// Which series (`a`, `b`, `demonstration 2`, …).
        which: String,
        /// Its channel count.
        channels: usize,
    },
    /// A row-major slice whose length is not a multiple of the channel count.
    #[error(
        "series `{which}` has {len} values, not a multiple of {channels} channels \
         (a row-major n × c slice is expected)"
    )]
    Ragged {
        /// Which series.
        which: String,
        /// Slice length.
        len: usize,
        /// Channel count.
        channels: usize,
    },
    /// Two series have different channel counts.
    #[error("series `{a_name}` has {a} channels but `{b_name}` has {b}")]
    ChannelMismatch {
        /// Name of the first series.
        a_name: String,
        /// Its channel count.
        a: usize,
        /// Name of the second series.
        b_name: String,
        /// Its channel count.
        b: usize,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value {value} in series `{which}` at row {row}, channel {channel}")]
    NonFinite {
        /// Which series.
        which: String,
        /// 0-based row (time step).
        row: usize,
        /// 0-based channel.
        channel: usize,
        /// The value.
        value: f64,
    },
    /// `weights` has the wrong length.
    #[error("{found} channel weights given for {channels} channels")]
    WeightsLength {
        /// Weights given.
        found: usize,
        /// Channels of the series.
        channels: usize,
    },
    /// A weight is negative or not finite.
    #[error("channel weight {index} is {value}; weights must be finite and ≥ 0")]
    InvalidWeight {
        /// 0-based channel.
        index: usize,
        /// The weight.
        value: f64,
    },
    /// LB_Keogh is only a lower bound of DTW for series of equal length.
    #[error(
        "lb_keogh needs series of equal length (a has {n} samples, b has {m}); \
         it is not a lower bound of DTW for unequal lengths"
    )]
    UnequalLengths {
        /// Length of `a`.
        n: usize,
        /// Length of `b`.
        m: usize,
    },
    /// A parameter is out of its domain.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The accumulated cost overflowed to infinity (values too large to square).
    #[error("the accumulated DTW cost of a {n} × {m} problem overflowed to infinity")]
    Overflow {
        /// Length of `a`.
        n: usize,
        /// Length of `b`.
        m: usize,
    },
    /// The estimated work is above a limit of [`crate::ResourceLimits`]; nothing was computed.
    #[error(
        "this needs {needed} {what}, above the limit of {limit} (`limits.{limit_name}`): \
         narrow the Sakoe-Chiba band, shorten or downsample the series, or raise the limit"
    )]
    TooLarge {
        /// What was counted.
        what: &'static str,
        /// The estimate.
        needed: u64,
        /// The limit.
        limit: u64,
        /// The field of [`crate::ResourceLimits`] that holds it.
        limit_name: &'static str,
    },
    /// A reference that is neither a position in the list of demonstrations nor a
    /// named reference ([`crate::Reference::parse`]).
    #[error(
        "expected a position {} in the list of demonstrations{}",
        positions(*first, *count),
        if *dba { ", medoid or dba" } else { " or medoid" }
    )]
    InvalidReference {
        /// The reference as given.
        spec: String,
        /// How many demonstrations there are.
        count: usize,
        /// The position of the first demonstration (1 on the command line, 0 in Python).
        first: usize,
        /// Whether `dba` was accepted.
        dba: bool,
    },
    /// An empty list of demonstrations was given.
    #[error("no demonstrations to align")]
    NoDemonstrations,
    /// A demonstration does not have the axes of the first one.
    #[error(
        "demonstration {} has axes [{}], demonstration 1 has [{}]",
        index + 1,
        found.join(", "),
        expected.join(", ")
    )]
    AxesMismatch {
        /// 0-based index of the offending demonstration (messages count from 1).
        index: usize,
        /// The first demonstration's axes.
        expected: Vec<String>,
        /// This demonstration's axes.
        found: Vec<String>,
    },
    /// The values of demonstration `index` (0-based; messages count from 1) cannot be
    /// aligned (empty, non-finite).
    #[error("demonstration {}: {source}", index + 1)]
    Demonstration {
        /// 0-based index of the demonstration in the list given.
        index: usize,
        /// What is wrong with it.
        #[source]
        source: Box<Error>,
    },
    /// Building an aligned demonstration failed.
    #[error(transparent)]
    Motion(#[from] motion::Error),
}

impl Error {
    /// The 0-based index of the demonstration this error is about, if it is about one: a
    /// caller that read the demonstrations from files names the file with it.
    pub fn demonstration(&self) -> Option<usize> {
        match self {
            Self::AxesMismatch { index, .. } | Self::Demonstration { index, .. } => Some(*index),
            _ => None,
        }
    }
}

/// `first..=last` for `count` positions from `first`; `none` for none.
fn positions(first: usize, count: usize) -> String {
    match count {
        0 => "(there are none)".to_string(),
        n => format!("{first}..={}", first + n - 1),
    }
}

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

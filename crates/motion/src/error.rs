//! The error type of this crate.

use std::path::PathBuf;

/// Everything that can be wrong with motion data, with where it was found.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value is NaN or infinite.
    #[error("non-finite value {value} in channel `{channel}` at sample {index}")]
    NonFinite {
        /// Channel name (`t`, `x_n`, …).
        channel: String,
        /// 0-based sample index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A value is finite but beyond [`crate::MAX_MAGNITUDE`].
    #[error(
        "value {value} in channel `{channel}` at sample {index} is beyond ±{max:e}: check the \
         units and the recording",
        max = crate::MAX_MAGNITUDE
    )]
    TooLarge {
        /// Channel name (`t`, `x_n`, …).
        channel: String,
        /// 0-based sample index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Sample times do not strictly increase.
    #[error("time does not strictly increase at sample {index} (t[{prev}] = {t_prev}, t[{index}] = {t})", prev = index - 1)]
    TimeNotIncreasing {
        /// 0-based index of the first sample that is not later than its predecessor.
        index: usize,
        /// Time of the previous sample.
        t_prev: f64,
        /// Time of this sample.
        t: f64,
    },
    /// Sample times are not uniform to 1e-3 relative.
    #[error(
        "time is not uniform: step {index} is {step} s against a mean step of {mean_step} s \
         (relative deviation {deviation:.3e} > 1e-3); resample onto a uniform grid first \
         (`--rate HZ` on the command line, `ReadOptions::resample` in the library)"
    )]
    NonUniformTime {
        /// 0-based index of the step (between samples index and index + 1).
        index: usize,
        /// That step, in seconds.
        step: f64,
        /// Mean step over the series, in seconds.
        mean_step: f64,
        /// |step / mean_step − 1|.
        deviation: f64,
    },
    /// Two things that must have the same length do not.
    #[error("length mismatch: `{what}` has {found} samples, expected {expected}")]
    LengthMismatch {
        /// What was measured.
        what: String,
        /// Expected length.
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// A count of channels or columns is wrong (not a length in samples).
    #[error("{found} {what} given, {expected} expected")]
    CountMismatch {
        /// What was counted, plural (`force channels f_<axis> (one per axis)`, …).
        what: String,
        /// Expected count.
        expected: usize,
        /// Count found.
        found: usize,
    },
    /// The Savitzky–Golay window, a length in seconds, holds too few samples at the
    /// series' step: most often the time column is not in seconds.
    #[error(
        "the Savitzky-Golay window of {window} s holds {samples} sample(s) at Δt = {dt} s, and \
         needs more than the polynomial order {order}: time must be in seconds (a `t` \
         column logged in ms gives Δt = 1)"
    )]
    WindowTooShort {
        /// Window (s).
        window: f64,
        /// The step (s).
        dt: f64,
        /// Samples the window holds.
        samples: usize,
        /// Polynomial order.
        order: usize,
    },
    /// A series is shorter than the Savitzky–Golay window its derivatives need.
    #[error(
        "too few samples for derivatives: {found} samples, and the Savitzky-Golay window of \
         {window} s is {required} samples at Δt = {dt} s; record a longer demonstration, or \
         use the logged velocities and accelerations (`--derivatives logged`)"
    )]
    SeriesShorterThanWindow {
        /// Samples given.
        found: usize,
        /// Window samples.
        required: usize,
        /// Window (s).
        window: f64,
        /// The step (s).
        dt: f64,
    },
    /// A Savitzky–Golay filter would take more work than
    /// [`crate::MAX_FILTER_WORK`]: the window, a length in seconds, holds very
    /// many samples at a high rate, and every output sample costs one multiply-add per
    /// window sample.
    #[error(
        "the Savitzky-Golay window of {window} s is {samples} samples at {rate} Hz (Δt = {dt} \
         s): filtering {series} samples with it takes {work:.3e} multiply-adds per channel, \
         above the limit of {limit:.0e}; resample at a lower rate (`--rate HZ`), or shorten \
         the window (`SavitzkyGolay::window` in the library)"
    )]
    FilterTooCostly {
        /// Window (s).
        window: f64,
        /// The rate 1/Δt (Hz).
        rate: f64,
        /// The step (s).
        dt: f64,
        /// Window samples.
        samples: usize,
        /// Samples of the series.
        series: usize,
        /// Multiply-adds: (samples + (order + 1) × window samples) × window samples.
        work: f64,
        /// The limit on that product.
        limit: f64,
    },
    /// An input is larger than forcegen reads for its kind, or is not what its kind is.
    #[error("{}: {message}", path.display())]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the limit when it is one.
        message: String,
    },
    /// Not enough samples.
    #[error("too few samples: {found} given, at least {required} needed ({what})")]
    TooFewSamples {
        /// What needed them.
        what: String,
        /// Samples given.
        found: usize,
        /// Samples needed.
        required: usize,
    },
    /// A column mapping or a unit cannot be used.
    #[error("schema: {0}")]
    Schema(String),
    /// Resampling would bridge a gap between samples longer than its limit.
    #[error(
        "no sample for {gap} s after t = {start} s ({steps:.1} median steps of {median} s, above \
         the limit of {limit} steps): linear interpolation would invent the motion in between; \
         record without dropouts, cut the file, or raise the limit (`--max-gap STEPS`, \
         `Resampling::max_gap_steps`)"
    )]
    GapTooLong {
        /// The gap (s).
        gap: f64,
        /// Time of the sample before it (s).
        start: f64,
        /// The gap in median steps.
        steps: f64,
        /// The median step (s).
        median: f64,
        /// The limit in median steps.
        limit: f64,
    },
    /// A ROS 2 bag cannot be read or turned into a demonstration.
    #[error(
        "{}: {}{}{message}",
        file.display(),
        topic.as_ref().map(|t| format!("topic `{t}`: ")).unwrap_or_default(),
        time.map(|t| format!("at t = {t} s: ")).unwrap_or_default()
    )]
    Bag {
        /// The bag file.
        file: PathBuf,
        /// The topic, when the problem is in one.
        topic: Option<String>,
        /// Seconds after the bag's first header stamp of the topics read, when the
        /// problem is at one time.
        time: Option<f64>,
        /// What is wrong.
        message: String,
    },
    /// The axis list is empty, repeated, or does not match.
    #[error("axes: {0}")]
    Axes(String),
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
    /// A CSV file is malformed; `line` is the 1-based line of the file (the header is line 1).
    #[error("{}: {}{}{message}", file.display(), line.map(|l| format!("line {l}: ")).unwrap_or_default(), column.as_ref().map(|c| format!("column `{c}`: ")).unwrap_or_default())]
    Csv {
        /// The file (or `<stdin>`/`<memory>`).
        file: PathBuf,
        /// 1-based line number, when the problem is in one line.
        line: Option<u64>,
        /// Column name, when the problem is in one column.
        column: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A table cell to be written is NaN or infinite; `row` counts data rows from 1 (the
    /// header is line 1 of the file, so the row is on line `row + 1`).
    #[error(
        "{}: cannot write the non-finite value {value} in column `{column}`, data row {row} \
         (no CSV output holds a number that cannot be read back)",
        file.display()
    )]
    NonFiniteOutput {
        /// The file being written (`<memory>` or `<stdout>` when there is none).
        file: PathBuf,
        /// Column name.
        column: String,
        /// 1-based data row.
        row: usize,
        /// The value.
        value: f64,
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

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

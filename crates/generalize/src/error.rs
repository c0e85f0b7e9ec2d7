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
    Align(String),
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
    /// Demonstrations (or a desired trajectory) do not have the axes expected.
    #[error("axes differ: {what} has axes [{found}], expected [{expected}]")]
    AxesMismatch {
        /// What was checked.
        what: String,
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
        "{what} has a sample step of {found} s, expected {expected} s (relative tolerance 1e-3)"
    )]
    DtMismatch {
        /// What was checked.
        what: String,
        /// Expected step (s).
        expected: f64,
        /// Step found (s).
        found: f64,
    },
    /// A policy input is NaN or infinite.
    #[error("non-finite policy input {value} for axis `{axis}`, input `{input}`")]
    NonFiniteInput {
        /// Axis whose input it is.
        axis: String,
        /// Input name (`x_n`, `v_p`, …).
        input: String,
        /// The value.
        value: f64,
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
    /// An option is out of its domain or unknown.
    #[error("invalid option `{name}` = `{value}`: {reason}")]
    InvalidOption {
        /// Option name, as in `FitOptions` and `--set`.
        name: String,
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
}

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

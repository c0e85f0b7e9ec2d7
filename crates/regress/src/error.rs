//! The error type of this crate.

/// What can be wrong with hyperparameters, data or a stored model given to a regression.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A hyperparameter is outside its domain.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, as the setter of the params type and the CLI's `--set` spell it.
        name: &'static str,
        /// The value given.
        value: String,
        /// What the parameter must satisfy, and why.
        reason: String,
    },
    /// A data value is NaN or infinite.
    #[error("non-finite value {value} in {what} at row {row}, column {column}")]
    NonFinite {
        /// `inputs`, `targets`, `weights` or `query`.
        what: &'static str,
        /// 0-based row.
        row: usize,
        /// 0-based column (0 for vectors).
        column: usize,
        /// The value.
        value: f64,
    },
    /// Two sizes that must agree do not.
    #[error("dimension mismatch: {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was compared.
        what: &'static str,
        /// The expected size.
        expected: usize,
        /// The size found.
        found: usize,
    },
    /// More inputs than a method supports.
    #[error("{method} takes at most {max} inputs, {found} given")]
    TooManyInputs {
        /// `LWR` or `LWPR`.
        method: &'static str,
        /// The inputs given.
        found: usize,
        /// The most the method takes.
        max: usize,
    },
    /// Not enough data to determine the model.
    #[error("too few rows: {found} given, {required} needed ({what})")]
    TooFewRows {
        /// Why they are needed.
        what: &'static str,
        /// Rows given.
        found: usize,
        /// Rows needed.
        required: usize,
    },
    /// A weight is negative.
    #[error("negative weight {value} at row {row}")]
    NegativeWeight {
        /// 0-based row.
        row: usize,
        /// The weight.
        value: f64,
    },
    /// All weights are zero.
    #[error("the weights sum to zero: no row carries information")]
    ZeroTotalWeight,
    /// A method that needs per-row weights got a dataset without them.
    #[error("{method} needs per-row weights: build the dataset with `Dataset::with_weights`")]
    MissingWeights {
        /// The method (`WLS`).
        method: &'static str,
    },
    /// A method that does not use per-row weights got a dataset with them: it would
    /// otherwise fit as if every row weighed the same.
    #[error("{method} does not use per-row weights; fit WLS, or build the dataset without them")]
    UnusedWeights {
        /// The method (`LR`, `LWR`, `LWPR`).
        method: &'static str,
    },
    /// The mean or spread of an input column is not a finite number although every value
    /// is: the values are so large (around 1e154 or more) that their squares overflow.
    #[error(
        "input column {column} cannot be standardized: its {statistic} overflows (largest \
         magnitude {max_abs:e}); rescale the column"
    )]
    StatisticOverflow {
        /// 0-based input column.
        column: usize,
        /// `mean` or `standard deviation`.
        statistic: &'static str,
        /// The largest magnitude in the column.
        max_abs: f64,
    },
    /// An input column is constant (see [`crate::Standardizer`] for the rule), so its slope
    /// and the intercept are not separately determined.
    #[error(
        "singular system: input column {column} is constant{} (value {value}): its slope and \
         the intercept are not separately determined; drop the column or set a ridge",
        if *.weighted { " over the rows with positive weight" } else { "" }
    )]
    ConstantColumn {
        /// 0-based input column.
        column: usize,
        /// Its (weighted) mean.
        value: f64,
        /// Whether only the rows with positive weight were considered.
        weighted: bool,
    },
    /// An input column is (nearly) a linear combination of the others.
    #[error(
        "singular system: input column {column} is (nearly) a linear combination of the other \
         columns (relative QR pivot {relative_pivot:.3e}, limit {limit:e}); drop it or set a ridge"
    )]
    CollinearColumn {
        /// 0-based input column.
        column: usize,
        /// Its QR pivot relative to the largest one.
        relative_pivot: f64,
        /// The relative pivot at or below which a column counts as a combination.
        limit: f64,
    },
    /// A least-squares solve gave a non-finite coefficient (the data's magnitudes overflow).
    #[error("the least-squares solution is not finite ({what}); rescale the data")]
    NonFiniteSolution {
        /// `slopes` or `intercept`.
        what: &'static str,
    },
    /// Every receptive field of a locally weighted model was left out (see
    /// `LwrModel::skipped_fields`): the kernels are too narrow for the data.
    #[error(
        "no usable receptive field: all {fields} receptive fields have an effective sample \
         size below {required} (largest {max_n_eff:.3}) or a singular local system; widen \
         `bandwidth`, use fewer `fields`, or give more data"
    )]
    NoUsableFields {
        /// Receptive fields placed.
        fields: usize,
        /// The largest effective sample size `(Σw)² / Σw²` among them.
        max_n_eff: f64,
        /// The effective sample size a receptive field needs (inputs + 1).
        required: usize,
    },
    /// A stored model's payload is inconsistent: it was not written by this crate, or it was
    /// corrupted. Loading refuses it instead of building a model that could panic or answer
    /// garbage.
    #[error("invalid stored {model} model: {part}: {reason}")]
    InvalidModel {
        /// `linear`, `LWR`, `LWPR` or `standardizer`.
        model: &'static str,
        /// The part of the payload that is wrong (`slopes`, `receptive field 3: d`, …).
        part: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// An [`Error::InvalidParameter`].
pub(crate) fn invalid(
    name: &'static str,
    value: impl ToString,
    reason: impl Into<String>,
) -> Error {
    Error::InvalidParameter { name, value: value.to_string(), reason: reason.into() }
}

/// An [`Error::InvalidModel`].
pub(crate) fn bad_model(
    model: &'static str,
    part: impl Into<String>,
    reason: impl Into<String>,
) -> Error {
    Error::InvalidModel { model, part: part.into(), reason: reason.into() }
}

//! The error type of this crate.

use std::path::PathBuf;

use crate::rows::Row;

/// What can go wrong when running the benchmark.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Motion data (fixtures, trajectories) are invalid.
    #[error(transparent)]
    Motion(#[from] motion::Error),
    /// A policy could not be fitted or evaluated.
    #[error(transparent)]
    Generalize(#[from] generalize::Error),
    /// The plant refused a parameter set or a force profile.
    #[error(transparent)]
    Plant(#[from] plant::Error),
    /// A fixture file could not be read.
    #[error("{}: {source} (regenerate the fixtures with `cargo xtask fixtures`)", path.display())]
    Fixture {
        /// The file.
        path: PathBuf,
        /// Why it could not be read.
        #[source]
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error("{figure}: drawing failed: {message}")]
    Drawing {
        /// The figure's file name.
        figure: String,
        /// What the drawing backend reported.
        message: String,
    },
    /// The benchmark learns from exactly three demonstrations (the paper's).
    #[error("three demonstrations expected, got {found}")]
    DemonstrationCount {
        /// How many were given.
        found: usize,
    },
    /// The test cases move two axes (n, p).
    #[error("the test cases need exactly two axes (n, p); the reference has {found}")]
    AxisCount {
        /// How many axes the reference demonstration has.
        found: usize,
    },
    /// A series to score is not as long as the desired trajectory.
    #[error("{what} has {found} samples, the desired trajectory {expected}")]
    Length {
        /// The series.
        what: &'static str,
        /// The desired trajectory's samples.
        expected: usize,
        /// The series' samples.
        found: usize,
    },
    /// The Eq. 9 answers given for a difference span do not fit its queries.
    #[error(
        "axis {axis}: {found} Eq. 9 answers for {expected} queries, or one past the end of the \
         average path"
    )]
    NearestAnswers {
        /// The axis.
        axis: usize,
        /// The queries (samples of the desired trajectory).
        expected: usize,
        /// The answers given.
        found: usize,
    },
    /// A series to score has no samples.
    #[error("empty {what}")]
    Empty {
        /// The series.
        what: &'static str,
    },
    /// The phases of a motion need two position series of equal length ≥ 2.
    #[error("phases need two position series of equal length ≥ 2 (got {n} and {p})")]
    PhaseSeries {
        /// Samples of the n axis.
        n: usize,
        /// Samples of the p axis.
        p: usize,
    },
    /// The phases of a motion need it to move on both axes.
    #[error("phases need a desired motion on both axes (plunge and stroke)")]
    NoMotion,
    /// Phase errors were asked for series of other lengths than the phases'.
    #[error(
        "phase errors: {desired} desired and {measured} measured samples for phases of {phases}"
    )]
    PhaseLengths {
        /// Desired samples.
        desired: usize,
        /// Measured samples.
        measured: usize,
        /// Samples the phases were detected on.
        phases: usize,
    },
    /// A row to run has no training parameters in [`crate::SuiteConfig::fits`].
    #[error("no fit options for row {}", row.name())]
    NoFit {
        /// The row whose fit is missing.
        row: Row,
        /// The row that needs it (the same row, or a sensitivity row reading its column's).
        needed_by: Row,
    },
    /// A table built on an open-loop set needs a row the set did not run.
    #[error("row {} is missing from the open-loop table", row.name())]
    RowNotRun {
        /// The row.
        row: Row,
    },
    /// A figure needs a test case the set did not run.
    #[error("case {case} was not run")]
    CaseNotRun {
        /// The case's name.
        case: &'static str,
    },
    /// No closed-loop case has this index.
    #[error("no closed-loop case with index {index} (the table has {cases})")]
    NoClosedLoopCase {
        /// The index asked for.
        index: usize,
        /// How many cases the table has.
        cases: usize,
    },
    /// The ORACLE-until-stroke executions splice the ORACLE row's force.
    #[error("the ORACLE-until-stroke executions need the ORACLE row to be run")]
    OracleUntilStrokeWithoutOracle,
    /// The REPLAY row replays the reference demonstration sample for sample.
    #[error(
        "REPLAY needs the reference demonstration ({demonstration} samples) to be as long as \
         the desired trajectory ({desired})"
    )]
    ReplayLength {
        /// Samples of the reference demonstration.
        demonstration: usize,
        /// Samples of the desired trajectory.
        desired: usize,
    },
    /// The alignment choice left the demonstrations unaligned (the benchmark aligns them
    /// with DTW onto demonstration 3).
    #[error("the demonstrations were not aligned")]
    NotAligned,
    /// The tuned runs do not cover the cases of the set they are put beside.
    #[error("the tuned runs cover {found} executions, the set's cases need {expected}")]
    TunedRunCount {
        /// Executions the set's cases need.
        expected: usize,
        /// Executions the runs hold.
        found: usize,
    },
    /// A configuration of a claims map is invalid.
    #[error("configuration `{name}`: {source}")]
    Configuration {
        /// The configuration's name.
        name: String,
        /// What is wrong with it.
        #[source]
        source: plant::Error,
    },
    /// Two configurations of a claims map have one name (or one is named `paper-nearest`
    /// beside a search, whose result has that name).
    #[error("two configurations are named `{name}`")]
    DuplicateConfiguration {
        /// The name.
        name: String,
    },
    /// A claims map needs at least one demonstration set.
    #[error("a map needs at least one demonstration set")]
    NoSets,
    /// A claims map was given another number of task results than it has tasks.
    #[error("the {what} has {expected} tasks, {found} results were given")]
    TaskCount {
        /// `search` or `map`.
        what: &'static str,
        /// Its tasks.
        expected: usize,
        /// The results given.
        found: usize,
    },
    /// No point of the paper-nearest search could be scored.
    #[error("no point of the search could be scored")]
    NoScoredPoint,
    /// The default plant, which the paper-nearest search is compared with, could not be
    /// scored (the message of the error its task returned).
    #[error("{0}")]
    DefaultNotScored(String),
    /// Bytes given as a map task's result are not one of this version.
    #[error("{what}: not a forcegen map task result of this version")]
    NotATaskResult {
        /// The kind of result expected.
        what: &'static str,
    },
    /// A map task's result could not be decoded.
    #[error("{what}: {source}")]
    TaskResult {
        /// The kind of result expected.
        what: &'static str,
        /// The decoder's error.
        #[source]
        source: postcard::Error,
    },
}

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

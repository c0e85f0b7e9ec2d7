//! The fitting recipe every front end follows (the command line's `fit` and `tune`, the
//! Python package, the benchmark suite): look at the demonstrations ([`inspect`]), refuse
//! what [`Screening`] refuses, put them on one timeline as the [`AlignmentChoice`] says,
//! and fit ([`fit_policy`]).

use align::{AlignOptions, Aligned, Reference};
use motion::{DataWarning, Demonstration, DerivativeMode, Quantity, SavitzkyGolay};

use crate::error::{Error, Result};
use crate::fit::Fitted;
use crate::method::Method;
use crate::params::CheckedPolicyParams;

/// How demonstrations reach one timeline before fitting. A band belongs to DTW, so a
/// band on demonstrations given as aligned cannot be written.
#[derive(Clone, Debug, PartialEq)]
pub enum AlignmentChoice {
    /// Multidimensional DTW onto a reference (the paper's Section 5.2.1).
    Dtw {
        /// The timeline every demonstration is warped onto (default
        /// [`Reference::Medoid`]).
        reference: Reference,
        /// DTW options: normalization, band, channels (default: z-scored per series, no
        /// band, x, v and f of every axis).
        options: AlignOptions,
    },
    /// The demonstrations already share one timeline (equal lengths, as `forcegen align`
    /// writes them): nothing is aligned, their velocities and accelerations are used as
    /// they are.
    Given,
}

impl Default for AlignmentChoice {
    /// DTW onto the medoid with the default options.
    fn default() -> Self {
        Self::Dtw { reference: Reference::Medoid, options: AlignOptions::default() }
    }
}

impl AlignmentChoice {
    /// DTW onto `reference` within a Sakoe–Chiba band of half-width `band` samples
    /// (`None`: full DTW), the other options at their defaults.
    pub fn dtw(reference: Reference, band: Option<usize>) -> Self {
        let mut options = AlignOptions::default();
        options.dtw.band = band;
        Self::Dtw { reference, options }
    }

    /// The choice of a front end's flags: `given` (the command line's `--aligned`,
    /// Python's `aligned=True`) or DTW onto `reference` within `band`. A band with
    /// `given` is [`Error::InvalidParameter`]: with aligned demonstrations nothing is
    /// aligned.
    pub fn from_flags(given: bool, reference: Reference, band: Option<usize>) -> Result<Self> {
        match (given, band) {
            (false, band) => Ok(Self::dtw(reference, band)),
            (true, None) => Ok(Self::Given),
            (true, Some(w)) => Err(Error::InvalidParameter {
                name: "band",
                value: w.to_string(),
                reason: "the band sets the alignment; with aligned demonstrations nothing is \
                         aligned"
                    .into(),
            }),
        }
    }

    /// The demonstrations on one timeline: for DTW, each given its velocities and
    /// accelerations per `derivatives` on its own time base and then aligned (`Some`, with
    /// the warping paths); for [`AlignmentChoice::Given`], `None` (use them as they are).
    pub fn align(
        &self,
        demos: &[Demonstration],
        derivatives: DerivativeMode,
    ) -> Result<Option<Aligned>> {
        let Self::Dtw { reference, options } = self else { return Ok(None) };
        if demos.len() < 2 {
            return Err(Error::TooFewDemonstrations { found: demos.len(), required: 2 });
        }
        // Axes are compared before alignment so that the error names the demonstration.
        crate::training::check_same_axes(demos)?;
        let prepared = with_derivatives(demos, derivatives)?;
        Ok(Some(align::align_demonstrations(&prepared, reference.clone(), options)?))
    }
}

/// Copies of `demos` with derivatives as `mode` gives them (the recipe's Savitzky–Golay
/// filter for recomputed ones); an error names the demonstration.
pub(crate) fn with_derivatives(
    demos: &[Demonstration],
    mode: DerivativeMode,
) -> Result<Vec<Demonstration>> {
    let sg = SavitzkyGolay::default();
    demos
        .iter()
        .enumerate()
        .map(|(index, d)| {
            d.clone()
                .with_derivatives(mode, &sg)
                .map_err(|source| Error::Demonstration { index, source })
        })
        .collect()
}

/// What [`fit_policy`] refuses before fitting (by default nothing: every warning is
/// returned either way).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Screening {
    /// Refuse demonstrations with outliers ([`DataWarning::Outlier`]): one wild sample
    /// moves every range the policy records.
    pub refuse_outliers: bool,
    /// Refuse GWDL and DLWR on demonstrations that are all copies of one recording: they
    /// learn from the differences, and every difference is zero.
    pub refuse_copies: bool,
}

impl Screening {
    /// Refuses outliers and copies (the command line's `fit` and `tune` without
    /// `--allow-outliers` refuse both; with it, copies only).
    pub fn strict(allow_outliers: bool) -> Self {
        Self { refuse_outliers: !allow_outliers, refuse_copies: true }
    }

    /// The first thing these settings refuse in `warnings` for a `method` fit of `count`
    /// demonstrations.
    pub fn check(&self, method: Method, count: usize, warnings: &[DataWarning]) -> Result<()> {
        let outliers = warnings.iter().filter(|w| matches!(w, DataWarning::Outlier { .. })).count();
        if self.refuse_outliers && outliers > 0 {
            return Err(Error::Outliers { channels: outliers });
        }
        let copies = warnings.iter().filter(|w| matches!(w, DataWarning::Identical { .. }));
        if self.refuse_copies
            && matches!(method, Method::Gwdl | Method::Dlwr)
            && copies.count() + 1 == count
        {
            return Err(Error::IdenticalDemonstrations { count, method });
        }
        Ok(())
    }
}

/// What is suspicious in `demos` ([`motion::inspect_demonstrations`]) and, when their
/// velocities and accelerations are the logged ones (`derivatives` logged), the outliers
/// of those too, in demonstration order.
pub fn inspect(demos: &[Demonstration], derivatives: DerivativeMode) -> Vec<DataWarning> {
    let mut warnings = motion::inspect_demonstrations(demos);
    if derivatives == DerivativeMode::Logged {
        let mut more = motion::find_outliers(demos, &[Quantity::Velocity, Quantity::Acceleration]);
        // In demonstration order, beside the positions' and forces'.
        warnings.append(&mut more);
        warnings.sort_by_key(|w| match w {
            DataWarning::Outlier { demonstration, .. } => (1, *demonstration),
            _ => (0, 0),
        });
    }
    warnings
}

/// The recipe from demonstrations to a fitted policy: `warn` sees the [`inspect`]
/// warnings first, `screening` refuses what it refuses, the demonstrations are aligned as
/// `params` says ([`AlignmentChoice::align`]) and the policy is fitted
/// ([`CheckedPolicyParams::fit_aligned`]).
pub fn fit_policy(
    params: &CheckedPolicyParams,
    demos: &[Demonstration],
    screening: Screening,
    warn: impl FnOnce(&[DataWarning]),
) -> Result<Fitted> {
    let warnings = inspect(demos, params.training().derivatives);
    warn(&warnings);
    screening.check(params.method(), demos.len(), &warnings)?;
    params.fit(demos)
}

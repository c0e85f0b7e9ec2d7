//! Hyperparameters of a task policy, in regress's shape: [`PolicyParams`] with documented
//! defaults and builder setters → [`PolicyParams::check`] → [`CheckedPolicyParams`], the
//! only type that fits. Each method carries only the options it uses ([`MethodParams`]), so
//! an option a method ignores cannot be given to it.

use align::Reference;
use motion::DerivativeMode;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::inputs::Coupling;
use crate::method::Method;
use crate::nearest::NearestMetric;
use crate::option_key::OptionKey;
use crate::recipe::AlignmentChoice;
use regress::{LwprKey, LwprParams, LwrKey, LwrParams};

/// Most receptive fields an LWR-based policy accepts: each field is a p × p weighted
/// least-squares solve per fit and a kernel evaluation per query, so 1000 fields already
/// cost about 50 µs per query; more is a typing error, not a model.
pub const MAX_FIELDS: usize = 1000;
/// Most LWPR training epochs accepted (each is one pass over the N·K training samples).
pub const MAX_EPOCHS: usize = 1000;

/// LWR hyperparameters, shared by the LWR baseline (π only) and DLWR (π and Δπ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LwrOptions {
    /// Receptive fields M (default 30) at equal arc-length spacing along `s_av`; DLWR's
    /// Δπ has M/2 centres plus their mirror images. 2 ≤ M ≤ [`MAX_FIELDS`].
    pub fields: usize,
    /// Kernel bandwidth σ in z-units (default 1.0); DLWR's σ_Δ is the same.
    pub bandwidth: f64,
    /// Relative ridge of every local solve (default 1e-6).
    pub ridge: f64,
}

impl Default for LwrOptions {
    fn default() -> Self {
        Self { fields: 30, bandwidth: 1.0, ridge: 1e-6 }
    }
}

impl LwrOptions {
    /// Sets the receptive fields M.
    pub fn fields(mut self, fields: usize) -> Self {
        self.fields = fields;
        self
    }
    /// Sets the bandwidth σ (z-units).
    pub fn bandwidth(mut self, bandwidth: f64) -> Self {
        self.bandwidth = bandwidth;
        self
    }
    /// Sets the relative ridge.
    pub fn ridge(mut self, ridge: f64) -> Self {
        self.ridge = ridge;
        self
    }

    fn check(&self) -> Result<()> {
        if !(2..=MAX_FIELDS).contains(&self.fields) {
            return Err(invalid(
                OptionKey::Fields.name(),
                self.fields,
                format!("between 2 and {MAX_FIELDS} receptive fields"),
            ));
        }
        let lwr = LwrParams::default().bandwidth(self.bandwidth).ridge(self.ridge);
        for key in [LwrKey::bandwidth, LwrKey::ridge] {
            lwr.check_key(key).map_err(from_regress)?;
        }
        Ok(())
    }
}

/// The LWPR baseline's options; everything else is the reference library's defaults with
/// `norm_in` = the inputs' standard deviations (docs/methods.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LwprOptions {
    /// Training epochs over the shuffled training set (default 10), 1 ≤ epochs ≤
    /// [`MAX_EPOCHS`].
    pub epochs: usize,
    /// Prediction cutoff: receptive fields activated at or below it are left out of a
    /// prediction, and a query with none left has no support (default
    /// [`crate::LWPR_INTERFACE_CUTOFF`], 0; the C library's is
    /// [`crate::LWPR_C_CUTOFF`], 0.001). In [0, 1).
    pub cutoff: f64,
    /// Initial distance metric of a new receptive field, `D = init_d · I`, in units of
    /// `1 / norm_in²` (default [`crate::LWPR_INIT_D`], 25, the library's: a new field is
    /// `1/√25 = 0.2` standard deviations wide). Finite and > 0.
    pub init_d: f64,
}

impl Default for LwprOptions {
    fn default() -> Self {
        Self {
            epochs: crate::lwpr_baseline::BASELINE_EPOCHS,
            cutoff: crate::lwpr_baseline::LWPR_INTERFACE_CUTOFF,
            init_d: crate::lwpr_baseline::LWPR_INIT_D,
        }
    }
}

impl LwprOptions {
    /// Sets the training epochs.
    pub fn epochs(mut self, epochs: usize) -> Self {
        self.epochs = epochs;
        self
    }
    /// Sets the prediction cutoff.
    pub fn cutoff(mut self, cutoff: f64) -> Self {
        self.cutoff = cutoff;
        self
    }
    /// Sets the initial distance metric of a new receptive field.
    pub fn init_d(mut self, init_d: f64) -> Self {
        self.init_d = init_d;
        self
    }

    /// The cutoff's domain: LWPR's own check of it.
    pub(crate) fn check_cutoff(&self) -> Result<()> {
        LwprParams::default().cutoff(self.cutoff).check_key(LwprKey::cutoff).map_err(from_regress)
    }

    fn check(&self) -> Result<()> {
        if !(1..=MAX_EPOCHS).contains(&self.epochs) {
            return Err(invalid(
                OptionKey::Epochs.name(),
                self.epochs,
                format!("between 1 and {MAX_EPOCHS}"),
            ));
        }
        self.check_cutoff()?;
        LwprParams::default().init_d(self.init_d).check_key(LwprKey::init_d).map_err(from_regress)
    }
}

/// A method with the options it uses, and only those.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MethodParams {
    /// Linear regression on `{s_d, f_d}` (Eqs. 2–4); no options.
    Lr,
    /// LWR on `{s_d, f_d}` (Eq. 6).
    Lwr(LwrOptions),
    /// LWPR on `{s_d, f_d}`.
    Lwpr(LwprOptions),
    /// GWDL (Section 4.1, Eqs. 7–10); no options.
    Gwdl,
    /// DLWR (Section 4.2, Eqs. 11–13): π and Δπ share the LWR options.
    Dlwr(LwrOptions),
}

impl MethodParams {
    /// The method with its documented defaults.
    pub fn defaults(method: Method) -> Self {
        match method {
            Method::Lr => Self::Lr,
            Method::Lwr => Self::Lwr(LwrOptions::default()),
            Method::Lwpr => Self::Lwpr(LwprOptions::default()),
            Method::Gwdl => Self::Gwdl,
            Method::Dlwr => Self::Dlwr(LwrOptions::default()),
        }
    }

    /// Which method these are the options of.
    pub fn method(&self) -> Method {
        match self {
            Self::Lr => Method::Lr,
            Self::Lwr(_) => Method::Lwr,
            Self::Lwpr(_) => Method::Lwpr,
            Self::Gwdl => Method::Gwdl,
            Self::Dlwr(_) => Method::Dlwr,
        }
    }

    /// The keys [`PolicyParams::set`] accepts for this method, besides the common ones
    /// (`coupling`, `nearest`): the method's hyperparameters, which `tune` varies.
    pub fn keys(&self) -> &'static [OptionKey] {
        match self {
            Self::Lr | Self::Gwdl => &[],
            Self::Lwr(_) | Self::Dlwr(_) => {
                &[OptionKey::Fields, OptionKey::Bandwidth, OptionKey::Ridge]
            }
            Self::Lwpr(_) => &[OptionKey::Epochs, OptionKey::Cutoff, OptionKey::InitD],
        }
    }

    pub(crate) fn check(&self) -> Result<()> {
        match self {
            Self::Lr | Self::Gwdl => Ok(()),
            Self::Lwr(o) | Self::Dlwr(o) => o.check(),
            Self::Lwpr(o) => o.check(),
        }
    }
}

impl From<Method> for MethodParams {
    fn from(method: Method) -> Self {
        Self::defaults(method)
    }
}

/// What a task policy learns with, besides its method: recorded in the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingParams {
    /// The method and its options.
    pub method: MethodParams,
    /// The coupling states of Eq. 14 (default [`Coupling::Full`]: `x_j, ẋ_j`).
    pub coupling: Coupling,
    /// Units of Eq. 9's distance (default raw, as the paper).
    pub nearest: NearestMetric,
    /// Where velocities and accelerations come from (default recompute), for the
    /// demonstrations and for every desired trajectory read for this policy.
    pub derivatives: DerivativeMode,
}

/// Everything that determines a fitted task policy, unchecked. [`PolicyParams::new`] gives
/// the documented defaults (docs/methods.md), fixed before any evaluation; the setters
/// change one thing; [`PolicyParams::check`] validates once and gives the parameters that
/// fit.
///
/// ```
/// use forcegen::generalize::{LwrOptions, MethodParams, PolicyParams};
/// let params = PolicyParams::new(MethodParams::Dlwr(LwrOptions::default().fields(40))).band(Some(500));
/// let checked = params.check()?;
/// assert_eq!(checked.training().method, MethodParams::Dlwr(LwrOptions { fields: 40, ..Default::default() }));
/// assert!(PolicyParams::new(MethodParams::Dlwr(LwrOptions::default().fields(1))).check().is_err());
/// # Ok::<(), forcegen::generalize::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PolicyParams(CheckedPolicyParams);

/// Parameters that passed [`PolicyParams::check`]: only these fit.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckedPolicyParams {
    training: TrainingParams,
    alignment: AlignmentChoice,
}

impl PolicyParams {
    /// The documented defaults for `method` (a [`Method`] or [`MethodParams`]).
    pub fn new(method: impl Into<MethodParams>) -> Self {
        Self(CheckedPolicyParams {
            training: TrainingParams {
                method: method.into(),
                coupling: Coupling::Full,
                nearest: NearestMetric::Raw,
                derivatives: DerivativeMode::Recompute,
            },
            alignment: AlignmentChoice::default(),
        })
    }

    /// Sets the method and its options.
    pub fn method(mut self, method: impl Into<MethodParams>) -> Self {
        self.0.training.method = method.into();
        self
    }
    /// Sets the coupling states of Eq. 14.
    pub fn coupling(mut self, coupling: Coupling) -> Self {
        self.0.training.coupling = coupling;
        self
    }
    /// Sets the units of Eq. 9's distance.
    pub fn nearest(mut self, nearest: NearestMetric) -> Self {
        self.0.training.nearest = nearest;
        self
    }
    /// Sets where velocities and accelerations come from.
    pub fn derivatives(mut self, derivatives: DerivativeMode) -> Self {
        self.0.training.derivatives = derivatives;
        self
    }
    /// Sets the DTW alignment's reference (demonstrations given as aligned are aligned
    /// by DTW from now on).
    pub fn reference(mut self, reference: Reference) -> Self {
        match &mut self.0.alignment {
            AlignmentChoice::Dtw { reference: r, .. } => *r = reference,
            given => *given = AlignmentChoice::dtw(reference, None),
        }
        self
    }
    /// Sets the Sakoe–Chiba band half-width of the DTW alignment (samples; `None`: full
    /// DTW; demonstrations given as aligned are aligned by DTW from now on).
    pub fn band(mut self, band: Option<usize>) -> Self {
        match &mut self.0.alignment {
            AlignmentChoice::Dtw { options, .. } => options.dtw.band = band,
            given => *given = AlignmentChoice::dtw(Reference::Medoid, band),
        }
        self
    }
    /// Sets how the demonstrations reach one timeline.
    pub fn alignment(mut self, alignment: AlignmentChoice) -> Self {
        self.0.alignment = alignment;
        self
    }

    /// The parameters as they stand (not yet checked).
    pub fn training(&self) -> &TrainingParams {
        &self.0.training
    }

    /// Sets one option from text, as the command line's `--set key=value`: `coupling`
    /// (`full`, `none`, or a list like `x,v`), `nearest` (`raw`, `standardized`), and the
    /// method's own keys ([`MethodParams::keys`]: `fields`, `bandwidth`, `ridge` for LWR
    /// and DLWR, `epochs`, `cutoff`, `init_d` for LWPR). A key the method does not use is an error that lists
    /// the keys it does use. The value is checked at once.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let unused = |m: &MethodParams| {
            let mut keys = vec![OptionKey::Coupling.name(), OptionKey::Nearest.name()];
            keys.extend(m.keys().iter().map(|k| k.name()));
            invalid(
                "key",
                key,
                format!("{} does not use this key (its keys: {})", m.method(), keys.join(", ")),
            )
        };
        let Some(parsed) = OptionKey::parse(key) else {
            return Err(unused(&self.0.training.method));
        };
        let bad = |reason: &str| invalid(parsed.name(), value, reason);
        let whole = || value.parse::<usize>().map_err(|_| bad("not a whole number"));
        let num = || value.parse::<f64>().map_err(|_| bad("not a number"));
        let t = &mut self.0.training;
        match (parsed, &mut t.method) {
            (OptionKey::Coupling, _) => t.coupling = value.parse()?,
            (OptionKey::Nearest, _) => {
                t.nearest = value.parse().map_err(|reason: String| bad(&reason))?
            }
            (OptionKey::Fields, MethodParams::Lwr(o) | MethodParams::Dlwr(o)) => {
                o.fields = whole()?
            }
            (OptionKey::Bandwidth, MethodParams::Lwr(o) | MethodParams::Dlwr(o)) => {
                o.bandwidth = num()?
            }
            (OptionKey::Ridge, MethodParams::Lwr(o) | MethodParams::Dlwr(o)) => o.ridge = num()?,
            (OptionKey::Epochs, MethodParams::Lwpr(o)) => o.epochs = whole()?,
            (OptionKey::Cutoff, MethodParams::Lwpr(o)) => o.cutoff = num()?,
            (OptionKey::InitD, MethodParams::Lwpr(o)) => o.init_d = num()?,
            (_, m) => return Err(unused(m)),
        }
        self.check_ref().map(|_| ())
    }

    /// Validates every option once.
    pub fn check_ref(&self) -> Result<&CheckedPolicyParams> {
        self.0.training.method.check()?;
        Ok(&self.0)
    }

    /// Validates every option once and gives the parameters that fit.
    pub fn check(self) -> Result<CheckedPolicyParams> {
        self.check_ref()?;
        Ok(self.0)
    }
}

impl From<TrainingParams> for PolicyParams {
    /// These training parameters with the default alignment.
    fn from(training: TrainingParams) -> Self {
        Self(CheckedPolicyParams { training, alignment: AlignmentChoice::default() })
    }
}

impl CheckedPolicyParams {
    /// What the policy learns with.
    pub fn training(&self) -> &TrainingParams {
        &self.training
    }
    /// How the demonstrations reach one timeline before fitting.
    pub fn alignment(&self) -> &AlignmentChoice {
        &self.alignment
    }
    /// The method.
    pub fn method(&self) -> Method {
        self.training.method.method()
    }
}

fn invalid(name: &'static str, value: impl std::fmt::Display, reason: impl Into<String>) -> Error {
    Error::InvalidParameter { name, value: value.to_string(), reason: reason.into() }
}

/// A learner's refusal of a parameter, as this crate's error of the same shape.
fn from_regress(e: regress::Error) -> Error {
    match e {
        regress::Error::InvalidParameter { name, value, reason } => {
            Error::InvalidParameter { name, value, reason }
        }
        other => invalid("parameter", "", other.to_string()),
    }
}

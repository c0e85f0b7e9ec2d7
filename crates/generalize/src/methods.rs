//! The methods: the direct baselines LR, LWR, LWPR and the paper's GWDL (Section 4.1)
//! and DLWR (Section 4.2), all fitted per axis through [`FitAxis`].

use regress::{
    Centres, Dataset, Fit, LinearModel, LrParams, LwprModel, LwrModel, LwrParams, Predict,
};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::inputs::Coupling;
use crate::nearest::NearestMetric;
use crate::training::TrainingSet;

/// A learning method for the task policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Linear regression on `{s_d, f_d}` (Eqs. 2–4); a reference row.
    Lr,
    /// Locally weighted regression on `{s_d, f_d}` (Eq. 6); the paper's LWR column.
    Lwr,
    /// Locally weighted projection regression on `{s_d, f_d}`; the paper's LWPR column.
    Lwpr,
    /// Generalization by weight differential learning (Section 4.1, Eqs. 7–10).
    Gwdl,
    /// Generalization by LWR of policy differences (Section 4.2, Eqs. 11–13).
    Dlwr,
}

impl Method {
    /// Every method, in the order of the CLI's list.
    pub const ALL: [Method; 5] =
        [Method::Gwdl, Method::Dlwr, Method::Lwr, Method::Lwpr, Method::Lr];

    /// The lower-case name (`gwdl`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Lr => "lr",
            Self::Lwr => "lwr",
            Self::Lwpr => "lwpr",
            Self::Gwdl => "gwdl",
            Self::Dlwr => "dlwr",
        }
    }

    /// Whether the method needs the nearest point `s_min` of Eq. 9 to predict.
    pub fn uses_nearest(self) -> bool {
        matches!(self, Self::Gwdl | Self::Dlwr)
    }

    /// The byte that identifies the method in a model file's header.
    pub(crate) fn tag(self) -> u8 {
        match self {
            Self::Lr => 1,
            Self::Lwr => 2,
            Self::Lwpr => 3,
            Self::Gwdl => 4,
            Self::Dlwr => 5,
        }
    }

    pub(crate) fn from_tag(t: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.tag() == t)
    }

    /// The fitter of this method with the hyperparameters of `opts`.
    pub fn fitter(self, opts: &FitOptions) -> Box<dyn FitAxis> {
        let lwr = LwrFit { fields: opts.fields, bandwidth: opts.bandwidth, ridge: opts.ridge };
        match self {
            Self::Lr => Box::new(LrFit),
            Self::Lwr => Box::new(lwr),
            Self::Lwpr => Box::new(LwprFit),
            Self::Gwdl => Box::new(GwdlFit),
            Self::Dlwr => Box::new(DlwrFit { lwr }),
        }
    }
}

impl std::str::FromStr for Method {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| Error::InvalidOption {
            name: "method".into(),
            value: s.into(),
            reason: "expected one of gwdl, dlwr, lwr, lwpr, lr".into(),
        })
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything that determines a fitted task policy. [`FitOptions::new`] gives the
/// documented defaults (`docs/methods.md`), fixed before any evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitOptions {
    /// The method.
    pub method: Method,
    /// The coupling states of Eq. 14 (default [`Coupling::Full`]: `x_j, ẋ_j`).
    pub coupling: Coupling,
    /// LWR receptive fields M (default 30); DLWR's Δπ has M/2 centres plus their mirror images.
    pub fields: usize,
    /// LWR bandwidth σ in z-units (default 1.0); DLWR's σ_Δ is the same.
    pub bandwidth: f64,
    /// LWR relative ridge (default 1e-6).
    pub ridge: f64,
    /// Units of Eq. 9's distance (default raw, as the paper).
    pub nearest: NearestMetric,
    /// Where velocities and accelerations come from (default recompute).
    pub derivatives: motion::DerivativeMode,
    /// Output clamp |f| ≤ clamp, in N (default 100).
    pub clamp: f64,
    /// Queries farther than this from `s_av`, in z-units, are flagged (default 3).
    pub distance_threshold: f64,
}

impl FitOptions {
    /// The documented defaults for `method`.
    pub fn new(method: Method) -> Self {
        Self {
            method,
            coupling: Coupling::Full,
            fields: 30,
            bandwidth: 1.0,
            ridge: 1e-6,
            nearest: NearestMetric::Raw,
            derivatives: motion::DerivativeMode::Recompute,
            clamp: 100.0,
            distance_threshold: 3.0,
        }
    }

    /// Sets one option from text, as `--set key=value`: `method`, `coupling`
    /// (`full`, `none`, or a list like `x,v`), `fields`, `bandwidth`, `ridge`, `nearest`
    /// (`raw`, `standardized`), `derivatives` (`recompute`, `logged`), `clamp`,
    /// `distance_threshold`.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let bad = |reason: &str| Error::InvalidOption {
            name: key.into(),
            value: value.into(),
            reason: reason.into(),
        };
        let num = || value.parse::<f64>().map_err(|_| bad("not a number"));
        match key {
            "method" => self.method = value.parse()?,
            "coupling" => self.coupling = value.parse()?,
            "fields" => self.fields = value.parse().map_err(|_| bad("not a whole number"))?,
            "bandwidth" => self.bandwidth = num()?,
            "ridge" => self.ridge = num()?,
            "nearest" => self.nearest = value.parse().map_err(|e: String| bad(&e))?,
            "derivatives" => self.derivatives = value.parse().map_err(|e: String| bad(&e))?,
            "clamp" => self.clamp = num()?,
            "distance_threshold" => self.distance_threshold = num()?,
            _ => {
                return Err(bad(
                    "unknown key (known: method, coupling, fields, bandwidth, ridge, nearest, \
                     derivatives, clamp, distance_threshold)",
                ));
            }
        }
        self.validate()
    }

    /// Checks every option's domain.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: String, reason: &str| {
            Err(Error::InvalidOption { name: name.into(), value, reason: reason.into() })
        };
        if self.fields < 2 {
            return bad("fields", self.fields.to_string(), "at least 2 receptive fields");
        }
        if !(self.bandwidth.is_finite() && self.bandwidth > 0.0) {
            return bad("bandwidth", self.bandwidth.to_string(), "must be positive");
        }
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return bad("ridge", self.ridge.to_string(), "must be ≥ 0");
        }
        if !(self.clamp.is_finite() && self.clamp > 0.0) {
            return bad("clamp", self.clamp.to_string(), "must be a positive force in N");
        }
        if self.distance_threshold.is_nan() || self.distance_threshold < 0.0 {
            return bad("distance_threshold", self.distance_threshold.to_string(), "must be ≥ 0");
        }
        Ok(())
    }
}

/// The fitted model of one axis.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum AxisModel {
    /// `f = wᵀ[s, 1]`.
    Lr(LinearModel),
    /// LWR on `{s_d, f_d}`.
    Lwr(LwrModel),
    /// LWPR on `{s_d, f_d}`.
    Lwpr(LwprModel),
    /// Eq. 10: `f' = wᵀ[s_min, 1] + Δwᵀ[s' − s_min, 0]`.
    Gwdl {
        /// LR on `{s_d, f_d}`.
        w: LinearModel,
        /// LR on D (its intercept drops out of Eq. 10).
        dw: LinearModel,
    },
    /// Eq. 13: `f' = π(s_min) + Δπ(s' − s_min)`.
    Dlwr {
        /// LWR on `{s_d, f_d}`.
        pi: LwrModel,
        /// Odd LWR on D.
        dpi: LwrModel,
    },
}

impl AxisModel {
    /// The method this model belongs to.
    pub fn method(&self) -> Method {
        match self {
            Self::Lr(_) => Method::Lr,
            Self::Lwr(_) => Method::Lwr,
            Self::Lwpr(_) => Method::Lwpr,
            Self::Gwdl { .. } => Method::Gwdl,
            Self::Dlwr { .. } => Method::Dlwr,
        }
    }

    /// Whether every part of the model takes `p` inputs.
    /// Number of inputs of the (first) fitted model.
    pub fn n_inputs(&self) -> usize {
        match self {
            Self::Lr(m) => m.n_inputs(),
            Self::Lwr(m) => m.n_inputs(),
            Self::Lwpr(m) => m.n_inputs(),
            Self::Gwdl { w, .. } => w.n_inputs(),
            Self::Dlwr { pi, .. } => pi.n_inputs(),
        }
    }

    pub(crate) fn has_inputs(&self, p: usize) -> bool {
        match self {
            Self::Lr(m) => m.n_inputs() == p,
            Self::Lwr(m) => m.n_inputs() == p,
            Self::Lwpr(m) => m.n_inputs() == p,
            Self::Gwdl { w, dw } => w.n_inputs() == p && dw.n_inputs() == p,
            Self::Dlwr { pi, dpi } => pi.n_inputs() == p && dpi.n_inputs() == p,
        }
    }
}

/// One method's fit of one axis: the trait every method implements.
pub trait FitAxis: Send + Sync {
    /// The method.
    fn method(&self) -> Method;
    /// Fits axis `axis` of `set`.
    fn fit_axis(&self, set: &TrainingSet, axis: usize) -> Result<AxisModel>;
}

fn regress_err(
    set: &TrainingSet,
    axis: usize,
    what: &'static str,
) -> impl Fn(regress::Error) -> Error {
    let name = set.layout.axes()[axis].clone();
    move |source| Error::Regress { axis: name.clone(), what, source }
}

/// LR on `{s_d, f_d}`.
#[derive(Clone, Copy, Debug, Default)]
pub struct LrFit;

impl FitAxis for LrFit {
    fn method(&self) -> Method {
        Method::Lr
    }
    fn fit_axis(&self, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
        let a = &set.axes[axis];
        let w = Dataset::new(a.s.as_mat(), &a.f)
            .and_then(|data| LrParams::default().fit(&data))
            .map_err(regress_err(set, axis, "w"))?;
        Ok(AxisModel::Lr(w))
    }
}

/// LWR on `{s_d, f_d}` with `fields` centres at equal arc-length spacing along `s_av`
/// in z-units.
#[derive(Clone, Copy, Debug)]
pub struct LwrFit {
    /// Receptive fields M.
    pub fields: usize,
    /// Bandwidth σ (z-units).
    pub bandwidth: f64,
    /// Relative ridge.
    pub ridge: f64,
}

impl LwrFit {
    fn fit_direct(&self, set: &TrainingSet, axis: usize) -> Result<LwrModel> {
        let a = &set.axes[axis];
        let params = LwrParams::default()
            .fields(self.fields)
            .bandwidth(self.bandwidth)
            .ridge(self.ridge)
            .centres(Centres::ArcLength { sequences: vec![set.average_sequence(axis)] });
        Dataset::new(a.s.as_mat(), &a.f)
            .and_then(|data| params.fit(&data))
            .map_err(regress_err(set, axis, "π"))
    }
}

impl FitAxis for LwrFit {
    fn method(&self) -> Method {
        Method::Lwr
    }
    fn fit_axis(&self, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
        Ok(AxisModel::Lwr(self.fit_direct(set, axis)?))
    }
}

/// LWPR on `{s_d, f_d}`: the library defaults with `norm_in` = the inputs' standard
/// deviations, 10 shuffled epochs (ChaCha8, seed 0, stream = axis index).
#[derive(Clone, Copy, Debug, Default)]
pub struct LwprFit;

impl FitAxis for LwprFit {
    fn method(&self) -> Method {
        Method::Lwpr
    }
    fn fit_axis(&self, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
        let a = &set.axes[axis];
        let m = crate::lwpr_baseline::fit_lwpr_baseline(a.s.as_mat(), &a.f, axis as u64)
            .map_err(regress_err(set, axis, "lwpr"))?;
        Ok(AxisModel::Lwpr(m))
    }
}

/// GWDL (Section 4.1): `w` = LR on `{s_d, f_d}`, `Δw` = LR on D (Eqs. 7–8).
#[derive(Clone, Copy, Debug, Default)]
pub struct GwdlFit;

impl FitAxis for GwdlFit {
    fn method(&self) -> Method {
        Method::Gwdl
    }
    fn fit_axis(&self, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
        let a = &set.axes[axis];
        let lr = |x, y| Dataset::new(x, y).and_then(|data| LrParams::default().fit(&data));
        let w = lr(a.s.as_mat(), &a.f).map_err(regress_err(set, axis, "w"))?;
        // An input that is the same in every demonstration has an all-zero column in D:
        // D carries no information on its slope, so it gets the minimum-norm value 0.
        let p = a.d_s.cols;
        let live: Vec<usize> =
            (0..p).filter(|&c| (0..a.d_s.rows).any(|r| a.d_s.row(r)[c] != 0.0)).collect();
        let dw = if live.len() == p {
            lr(a.d_s.as_mat(), &a.d_f).map_err(regress_err(set, axis, "Δw"))?
        } else {
            let sub = faer::Mat::from_fn(a.d_s.rows, live.len(), |r, j| a.d_s.row(r)[live[j]]);
            let mut slopes = vec![0.0; p];
            let mut intercept = 0.0;
            if !live.is_empty() {
                let m = lr(sub.as_ref(), &a.d_f).map_err(regress_err(set, axis, "Δw"))?;
                for (j, &c) in live.iter().enumerate() {
                    slopes[c] = m.slopes()[j];
                }
                intercept = m.intercept();
            }
            LinearModel::new(slopes, intercept).map_err(regress_err(set, axis, "Δw"))?
        };
        Ok(AxisModel::Gwdl { w, dw })
    }
}

/// DLWR (Section 4.2): π = [`LwrFit`] on `{s_d, f_d}`; Δπ = an odd LWR on D with its
/// own standardizer, the same σ and ridge, and M/2 centres at equal arc-length spacing
/// along the difference sequences `D^(k1,k2)`, k1 < k2, mirrored (so Δπ(0) = 0).
#[derive(Clone, Copy, Debug)]
pub struct DlwrFit {
    /// The parameters of π; Δπ takes `fields / 2` (at least 1) positive centres.
    pub lwr: LwrFit,
}

impl FitAxis for DlwrFit {
    fn method(&self) -> Method {
        Method::Dlwr
    }
    fn fit_axis(&self, set: &TrainingSet, axis: usize) -> Result<AxisModel> {
        let pi = self.lwr.fit_direct(set, axis)?;
        let a = &set.axes[axis];
        let params = LwrParams::default()
            .fields((self.lwr.fields / 2).max(1))
            .bandwidth(self.lwr.bandwidth)
            .ridge(self.lwr.ridge)
            .odd(true)
            .centres(Centres::ArcLength { sequences: set.difference_sequences(axis) });
        let dpi = Dataset::new(a.d_s.as_mat(), &a.d_f)
            .and_then(|data| params.fit(&data))
            .map_err(regress_err(set, axis, "Δπ"))?;
        Ok(AxisModel::Dlwr { pi, dpi })
    }
}

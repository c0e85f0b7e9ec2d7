//! Receptive field weighted regression (RFWR): Schaal & Atkeson, "Constructive incremental
//! learning from only local information" (Neural Computation 10, 1998), the predecessor of
//! LWPR, on the population of receptive fields it shares with LWPR (`incremental/`).
//!
//! A sample that activates no field above `w_gen` creates one at itself (while fewer than
//! `max_fields` exist); when two fields are both activated above `w_prune`, the wider is
//! removed. Receptive field k has a centre `c_k`, a diagonal distance metric
//! `D_k = M_kᵀ M_k`, starting at `init_d · I` (in `norm_in` units), the activation
//! `w_k = exp(−½ (x − c_k)ᵀ D_k (x − c_k))` and a **full** local linear regression
//! `y_k = β_kᵀ [x − c_k, 1]` learned by recursive weighted least squares with a forgetting
//! factor λ (annealed like LWPR's), where LWPR learns partial-least-squares projections.
//! With `update_d` (the default) each trusted field moves `M_k` by gradient descent on its
//! penalized leave-one-out cost, from memory traces of its RLS statistics (`field.rs`;
//! docs/methods.md, RFWR; decision 0080). The prediction is the activation-weighted mean of
//! the trusted active fields' local models. The parameters are here, the model in
//! `model.rs`.
//!
//! ```
//! use forcegen_regress::{Dataset, Fit, FitOrder, RfwrParams, Predict};
//!
//! // y = sin(2x) on [-2, 2], 200 samples, 10 shuffled epochs.
//! let xs: Vec<f64> = (0..200).map(|i| -2.0 + 4.0 * i as f64 / 199.0).collect();
//! let ys: Vec<f64> = xs.iter().map(|x| (2.0 * x).sin()).collect();
//! let x = forcegen_regress::faer::Mat::from_fn(xs.len(), 1, |i, _| xs[i]);
//! let params = RfwrParams::default().epochs(10).order(FitOrder::Shuffled { seed: 0, stream: 0 });
//! let model = params.fit(&Dataset::new(x.as_ref(), &ys)?)?;
//! assert!((model.predict(&[0.5]) - 1.0f64.sin()).abs() < 0.05);
//! assert!(!model.evaluate(&[100.0]).supported); // no receptive field out there
//! # Ok::<(), forcegen_regress::Error>(())
//! ```

mod field;
mod model;

use serde::{Deserialize, Serialize};

pub use self::model::{RFWR_FORMAT_VERSION, RfwrModel};
use crate::FitOrder;
use crate::error::{Error, Result, invalid};
use crate::incremental;
use crate::params::param_guard;

/// The most inputs an RFWR model takes: each receptive field holds (n + 1)² numbers, and
/// predictions work in stack buffers of this size plus one so that they never allocate.
pub const RFWR_MAX_INPUTS: usize = incremental::MAX_INPUTS;

/// The largest `epochs` (as LWPR's).
pub const RFWR_MAX_EPOCHS: usize = incremental::MAX_EPOCHS;

/// The largest `max_fields`, and its default (as LWPR's): every update and query visits
/// every receptive field.
pub const RFWR_MAX_FIELDS: usize = 10_000;

/// Checked parameters of RFWR, built by [`RfwrParams::check`](crate::ParamGuard::check);
/// see [`RfwrParams`] for their meaning and defaults. Stored in every [`RfwrModel`];
/// deserializing one checks it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "RfwrParamsRepr")]
pub struct RfwrValidParams {
    init_d: f64,
    update_d: bool,
    init_alpha: f64,
    penalty: f64,
    w_gen: f64,
    w_prune: f64,
    init_p: f64,
    init_lambda: f64,
    final_lambda: f64,
    tau_lambda: f64,
    norm_in: Vec<f64>,
    cutoff: f64,
    max_fields: usize,
    epochs: usize,
    order: FitOrder,
}

crate::checked_deserialize!(RfwrValidParams, RfwrParamsRepr);

/// The serialized form of [`RfwrValidParams`] (the same fields, checked on the way in).
#[derive(Clone, Serialize, Deserialize)]
struct RfwrParamsRepr {
    init_d: f64,
    update_d: bool,
    init_alpha: f64,
    penalty: f64,
    w_gen: f64,
    w_prune: f64,
    init_p: f64,
    init_lambda: f64,
    final_lambda: f64,
    tau_lambda: f64,
    norm_in: Vec<f64>,
    cutoff: f64,
    max_fields: usize,
    epochs: usize,
    order: FitOrder,
}

impl From<RfwrValidParams> for RfwrParamsRepr {
    fn from(p: RfwrValidParams) -> Self {
        let RfwrValidParams {
            init_d,
            update_d,
            init_alpha,
            penalty,
            w_gen,
            w_prune,
            init_p,
            init_lambda,
            final_lambda,
            tau_lambda,
            norm_in,
            cutoff,
            max_fields,
            epochs,
            order,
        } = p;
        Self {
            init_d,
            update_d,
            init_alpha,
            penalty,
            w_gen,
            w_prune,
            init_p,
            init_lambda,
            final_lambda,
            tau_lambda,
            norm_in,
            cutoff,
            max_fields,
            epochs,
            order,
        }
    }
}

impl TryFrom<RfwrParamsRepr> for RfwrValidParams {
    type Error = Error;
    fn try_from(r: RfwrParamsRepr) -> Result<Self> {
        let RfwrParamsRepr {
            init_d,
            update_d,
            init_alpha,
            penalty,
            w_gen,
            w_prune,
            init_p,
            init_lambda,
            final_lambda,
            tau_lambda,
            norm_in,
            cutoff,
            max_fields,
            epochs,
            order,
        } = r;
        let p = Self {
            init_d,
            update_d,
            init_alpha,
            penalty,
            w_gen,
            w_prune,
            init_p,
            init_lambda,
            final_lambda,
            tau_lambda,
            norm_in,
            cutoff,
            max_fields,
            epochs,
            order,
        };
        p.check_all()?;
        Ok(p)
    }
}

/// Hyperparameters of RFWR: unchecked, with LWPR's defaults where the two share a parameter,
/// and builder setters. [`ParamGuard::check`](crate::ParamGuard) gives [`RfwrValidParams`],
/// which fits from an empty model; [`RfwrModel::new`] and [`RfwrModel::update`] train
/// incrementally instead.
///
/// Units: every input is multiplied by the reciprocal of its `norm_in` entry before anything
/// else, so `init_d` is in units of `1 / norm_in²`; the output is used as given.
#[derive(Clone, Debug, PartialEq)]
pub struct RfwrParams(RfwrValidParams);

impl Default for RfwrParams {
    fn default() -> Self {
        Self(RfwrValidParams {
            init_d: 25.0,
            update_d: true,
            init_alpha: 50.0,
            penalty: 1e-6,
            w_gen: 0.1,
            w_prune: 1.0,
            init_p: 1e4,
            init_lambda: 0.999,
            final_lambda: 0.99999,
            tau_lambda: 0.9999,
            norm_in: Vec::new(),
            cutoff: 0.001,
            max_fields: RFWR_MAX_FIELDS,
            epochs: 10,
            order: FitOrder::Shuffled { seed: 0, stream: 0 },
        })
    }
}

macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident: $ty:ty;)*) => {
        impl RfwrParams {
            $(
                $(#[$doc])*
                pub fn $name(mut self, $name: $ty) -> Self {
                    self.0.$name = $name;
                    self
                }
            )*
        }
        impl RfwrValidParams {
            $(
                $(#[$doc])*
                pub fn $name(&self) -> $ty {
                    self.$name
                }
            )*
        }
    };
}

setters! {
    /// The distance metric of a new receptive field, `D = init_d · I` (> 0; default 25,
    /// LWPR's initial metric).
    init_d: f64;
    /// Whether each receptive field adapts its distance metric by gradient descent on the
    /// penalized leave-one-out cost (default true); false keeps `D = init_d · I`.
    update_d: bool;
    /// The learning rate of the metric's gradient descent, per entry of `M` (> 0; default
    /// 50, LWPR's).
    init_alpha: f64;
    /// The weight γ of the cost's penalty `(γ/n) Σ D_ij²` on large metrics (≥ 0; default
    /// 1e-6, LWPR's).
    penalty: f64;
    /// A new receptive field is created at a sample that activates none above this
    /// ((0, 1); default 0.1).
    w_gen: f64;
    /// When two receptive fields are both activated above this, the second most activated
    /// is removed (> `w_gen`; default 1.0, which never happens because activations are ≤ 1).
    w_prune: f64;
    /// Initial inverse covariance of a new field's regression, `P = init_p · I` (> 0;
    /// default 1e4): the prior ties the coefficients to their start (slopes 0, intercept
    /// the creating sample's target) with the weight of `1 / init_p` samples.
    init_p: f64;
    /// Initial forgetting factor λ of a receptive field's statistics ((0, 1]; default 0.999).
    init_lambda: f64;
    /// Final forgetting factor ((0, 1]; default 0.99999).
    final_lambda: f64;
    /// Annealing rate: `λ ← τ λ + (1 − τ) final_lambda` after each update ([0, 1); default
    /// 0.9999).
    tau_lambda: f64;
    /// A receptive field is active at `x` when it is trusted and its activation exceeds this;
    /// a query with none active is not supported ([0, 1); default 0.001).
    cutoff: f64;
    /// The most receptive fields the model grows (1 to [`RFWR_MAX_FIELDS`], the default).
    max_fields: usize;
    /// Passes over the training rows of a fit (1 to [`RFWR_MAX_EPOCHS`]; default 10).
    epochs: usize;
    /// The order of the rows in each epoch (default shuffled with seed 0, stream 0).
    order: FitOrder;
}

impl RfwrParams {
    /// Per-input divisors applied to every input (each finite and > 0). Empty (the default)
    /// means all 1; a single value applies to every input; otherwise one per input.
    pub fn norm_in(mut self, norm_in: Vec<f64>) -> Self {
        self.0.norm_in = norm_in;
        self
    }

    /// The parameter names accepted by [`RfwrParams::set`] (and the CLI's `--set`).
    pub const KEYS: &[&str] = &[
        "init_d",
        "update_d",
        "init_alpha",
        "penalty",
        "w_gen",
        "w_prune",
        "init_p",
        "init_lambda",
        "final_lambda",
        "tau_lambda",
        "norm_in",
        "cutoff",
        "max_fields",
    ];

    /// Sets one parameter from text (numbers as Rust parses them, booleans `true`/`false`,
    /// `norm_in` as one number or
    /// a comma-separated list). Only the text is checked here; the domains by `check`.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let name = Self::KEYS.iter().copied().find(|k| *k == key).ok_or_else(|| {
            invalid(
                "key",
                key,
                format!("unknown RFWR parameter; expected one of {}", Self::KEYS.join(", ")),
            )
        })?;
        let num = |v: &str| -> Result<f64> {
            v.trim().parse::<f64>().map_err(|_| invalid(name, v, "not a number"))
        };
        let p = &mut self.0;
        match name {
            "init_d" => p.init_d = num(value)?,
            "update_d" => {
                p.update_d = value
                    .trim()
                    .parse()
                    .map_err(|_| invalid(name, value, "expected true or false"))?
            }
            "init_alpha" => p.init_alpha = num(value)?,
            "penalty" => p.penalty = num(value)?,
            "w_gen" => p.w_gen = num(value)?,
            "w_prune" => p.w_prune = num(value)?,
            "init_p" => p.init_p = num(value)?,
            "init_lambda" => p.init_lambda = num(value)?,
            "final_lambda" => p.final_lambda = num(value)?,
            "tau_lambda" => p.tau_lambda = num(value)?,
            "norm_in" => p.norm_in = value.split(',').map(num).collect::<Result<_>>()?,
            "max_fields" => {
                p.max_fields = value
                    .trim()
                    .parse()
                    .map_err(|_| invalid(name, value, "not a non-negative integer"))?
            }
            _ => p.cutoff = num(value)?,
        }
        Ok(())
    }
}

param_guard!(RfwrParams, RfwrValidParams);

impl RfwrValidParams {
    /// Per-input divisors (see [`RfwrParams::norm_in`]).
    pub fn norm_in(&self) -> &[f64] {
        &self.norm_in
    }

    fn check_all(&self) -> Result<()> {
        let positive = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(name, v, "must be finite and > 0"))
            }
        };
        let unit = |name: &'static str, v: f64, lo_open: bool, hi_open: bool| {
            let lo_ok = if lo_open { v > 0.0 } else { v >= 0.0 };
            let hi_ok = if hi_open { v < 1.0 } else { v <= 1.0 };
            if lo_ok && hi_ok {
                Ok(())
            } else {
                let (l, h) = (if lo_open { "(0" } else { "[0" }, if hi_open { "1)" } else { "1]" });
                Err(invalid(name, v, format!("must lie in {l}, {h}")))
            }
        };
        positive("init_d", self.init_d)?;
        positive("init_alpha", self.init_alpha)?;
        if !(self.penalty.is_finite() && self.penalty >= 0.0) {
            return Err(invalid("penalty", self.penalty, "must be finite and ≥ 0"));
        }
        unit("w_gen", self.w_gen, true, true)?;
        if !(self.w_prune.is_finite() && self.w_prune > self.w_gen) {
            return Err(invalid(
                "w_prune",
                self.w_prune,
                format!("must be finite and > w_gen = {}", self.w_gen),
            ));
        }
        positive("init_p", self.init_p)?;
        unit("init_lambda", self.init_lambda, true, false)?;
        unit("final_lambda", self.final_lambda, true, false)?;
        unit("tau_lambda", self.tau_lambda, false, true)?;
        unit("cutoff", self.cutoff, false, true)?;
        if let Some(v) = self.norm_in.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(invalid("norm_in", v, "every entry must be finite and > 0"));
        }
        if !(1..=RFWR_MAX_FIELDS).contains(&self.max_fields) {
            return Err(invalid(
                "max_fields",
                self.max_fields,
                format!("must lie in 1 to {RFWR_MAX_FIELDS}"),
            ));
        }
        if !(1..=RFWR_MAX_EPOCHS).contains(&self.epochs) {
            return Err(invalid(
                "epochs",
                self.epochs,
                format!("must lie in 1 to {RFWR_MAX_EPOCHS}"),
            ));
        }
        Ok(())
    }
}

//! Locally weighted projection regression (LWPR): Vijayakumar & Schaal (ICML 2000), the full
//! incremental algorithm of Vijayakumar, D'Souza & Schaal (Neural Computation 17, 2005), with
//! the defaults and safety heuristics of the reference library (Klanke, Vijayakumar & Schaal,
//! JMLR 9, 2008).
//!
//! A model is a growing set of receptive fields. Receptive field k has a centre `c_k`, a
//! distance metric `D_k = M_kᵀ M_k` (learned through its upper-triangular Cholesky factor
//! `M_k`, or only its diagonal), the Gaussian activation `w_k = exp(−½ (x − c_k)ᵀ D_k (x − c_k))`
//! and a local partial-least-squares (PLS) regression with `R_k` projections that grows while
//! a further projection halves the leave-one-out error. The prediction is the
//! activation-weighted mean of the trusted local predictions (2005 paper, Eq. 2.1). The
//! receptive-field math is in `field.rs`.
//!
//! ```
//! use forcegen_regress::{Dataset, Fit, FitOrder, LwprParams, Predict};
//!
//! // y = sin(2x) on [-2, 2], 200 samples, 10 shuffled epochs.
//! let xs: Vec<f64> = (0..200).map(|i| -2.0 + 4.0 * i as f64 / 199.0).collect();
//! let ys: Vec<f64> = xs.iter().map(|x| (2.0 * x).sin()).collect();
//! let x = forcegen_regress::faer::Mat::from_fn(xs.len(), 1, |i, _| xs[i]);
//! let params = LwprParams::default().epochs(10).order(FitOrder::Shuffled { seed: 0, stream: 0 });
//! let model = params.fit(&Dataset::new(x.as_ref(), &ys)?)?;
//! assert!((model.predict(&[0.5]) - 1.0f64.sin()).abs() < 0.05);
//! let (_, confidence) = model.predict_with_confidence(&[0.5]);
//! assert!(confidence > 0.0 && confidence < 0.5);
//! assert!(!model.evaluate(&[100.0]).supported); // no receptive field out there
//! # Ok::<(), forcegen_regress::Error>(())
//! ```

mod field;
mod model;

use serde::{Deserialize, Serialize};

pub use self::model::LwprModel;
use crate::error::{Error, Result, invalid};
use crate::incremental::{self, W_UPDATE};
use crate::params::param_guard;

/// The most inputs an LWPR model takes. Every receptive field holds about 10 n² numbers for
/// n inputs, and predictions work in a stack buffer of this size so that they never allocate.
pub const LWPR_MAX_INPUTS: usize = incremental::MAX_INPUTS;

/// The largest `epochs`: fit time grows linearly with the number of passes over the data.
pub const LWPR_MAX_EPOCHS: usize = incremental::MAX_EPOCHS;

/// The largest `max_fields`, and its default: every update and every query visits every
/// receptive field, and each holds about 10 n² numbers for n inputs, so time and memory grow
/// linearly with their number.
pub const LWPR_MAX_FIELDS: usize = 10_000;

/// The order in which a fit presents the rows in each epoch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FitOrder {
    /// Rows 0, 1, …, n − 1 in every epoch.
    File,
    /// Every epoch a fresh uniformly random permutation, drawn from ChaCha8 seeded with
    /// `seed` on stream `stream` (one generator for the whole fit).
    Shuffled {
        /// The ChaCha8 seed (`seed_from_u64`).
        seed: u64,
        /// The ChaCha8 stream (`set_stream`), e.g. an axis index.
        stream: u64,
    },
}

/// Checked parameters of LWPR, built by [`LwprParams::check`](crate::ParamGuard::check); see
/// [`LwprParams`] for their meaning and defaults. Stored in every [`LwprModel`].
///
/// Deserializing one checks it, so a stored value is as valid as a checked one.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "LwprParamsRepr")]
pub struct LwprValidParams {
    init_d: f64,
    init_alpha: f64,
    w_gen: f64,
    w_prune: f64,
    penalty: f64,
    diag_only: bool,
    update_d: bool,
    meta: bool,
    meta_rate: f64,
    init_lambda: f64,
    final_lambda: f64,
    tau_lambda: f64,
    init_s2: f64,
    add_threshold: f64,
    norm_in: Vec<f64>,
    cutoff: f64,
    max_fields: usize,
    epochs: usize,
    order: FitOrder,
}

crate::checked_deserialize!(LwprValidParams, LwprParamsRepr);

/// The serialized form of [`LwprValidParams`].
#[derive(Clone, Serialize, Deserialize)]
struct LwprParamsRepr {
    init_d: f64,
    init_alpha: f64,
    w_gen: f64,
    w_prune: f64,
    penalty: f64,
    diag_only: bool,
    update_d: bool,
    meta: bool,
    meta_rate: f64,
    init_lambda: f64,
    final_lambda: f64,
    tau_lambda: f64,
    init_s2: f64,
    add_threshold: f64,
    norm_in: Vec<f64>,
    cutoff: f64,
    max_fields: usize,
    epochs: usize,
    order: FitOrder,
}

impl From<LwprValidParams> for LwprParamsRepr {
    fn from(p: LwprValidParams) -> Self {
        let LwprValidParams {
            init_d,
            init_alpha,
            w_gen,
            w_prune,
            penalty,
            diag_only,
            update_d,
            meta,
            meta_rate,
            init_lambda,
            final_lambda,
            tau_lambda,
            init_s2,
            add_threshold,
            norm_in,
            cutoff,
            max_fields,
            epochs,
            order,
        } = p;
        Self {
            init_d,
            init_alpha,
            w_gen,
            w_prune,
            penalty,
            diag_only,
            update_d,
            meta,
            meta_rate,
            init_lambda,
            final_lambda,
            tau_lambda,
            init_s2,
            add_threshold,
            norm_in,
            cutoff,
            max_fields,
            epochs,
            order,
        }
    }
}

impl TryFrom<LwprParamsRepr> for LwprValidParams {
    type Error = Error;
    fn try_from(r: LwprParamsRepr) -> Result<Self> {
        let LwprParamsRepr {
            init_d,
            init_alpha,
            w_gen,
            w_prune,
            penalty,
            diag_only,
            update_d,
            meta,
            meta_rate,
            init_lambda,
            final_lambda,
            tau_lambda,
            init_s2,
            add_threshold,
            norm_in,
            cutoff,
            max_fields,
            epochs,
            order,
        } = r;
        let p = Self {
            init_d,
            init_alpha,
            w_gen,
            w_prune,
            penalty,
            diag_only,
            update_d,
            meta,
            meta_rate,
            init_lambda,
            final_lambda,
            tau_lambda,
            init_s2,
            add_threshold,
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

/// Hyperparameters of LWPR: unchecked, with the reference library's defaults and builder
/// setters (one per parameter, documented there). [`ParamGuard::check`](crate::ParamGuard)
/// gives [`LwprValidParams`], which fits from an empty model; [`LwprModel::new`] and
/// [`LwprModel::update`] train incrementally instead.
///
/// Units: every input is multiplied by the reciprocal of its `norm_in` entry before anything
/// else, so `init_d` is in units of `1 / norm_in²`; the output is used as given.
#[derive(Clone, Debug, PartialEq)]
pub struct LwprParams(LwprValidParams);

impl Default for LwprParams {
    fn default() -> Self {
        Self(LwprValidParams {
            init_d: 25.0,
            init_alpha: 50.0,
            w_gen: 0.1,
            w_prune: 1.0,
            penalty: 1e-6,
            diag_only: true,
            update_d: true,
            meta: false,
            meta_rate: 250.0,
            init_lambda: 0.999,
            final_lambda: 0.99999,
            tau_lambda: 0.9999,
            init_s2: 1e-10,
            add_threshold: 0.5,
            norm_in: Vec::new(),
            cutoff: 0.001,
            max_fields: LWPR_MAX_FIELDS,
            epochs: 10,
            order: FitOrder::Shuffled { seed: 0, stream: 0 },
        })
    }
}

macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident: $ty:ty;)*) => {
        impl LwprParams {
            $(
                $(#[$doc])*
                pub fn $name(mut self, $name: $ty) -> Self {
                    self.0.$name = $name;
                    self
                }
            )*
        }
        impl LwprValidParams {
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
    /// Initial distance metric of a new receptive field, `D = init_d · I` (> 0; default 25).
    init_d: f64;
    /// Initial learning rate of every element of `M` (> 0; default 50).
    init_alpha: f64;
    /// A new receptive field is created at a sample that activates none above this
    /// ((0, 1); default 0.1).
    w_gen: f64;
    /// When two receptive fields are both activated above this, the wider one is pruned
    /// (> `w_gen`; default 1.0, which never happens because activations are ≤ 1).
    w_prune: f64;
    /// Weight γ of the penalty `γ/n Σ D_ij²` that keeps receptive fields from shrinking
    /// (≥ 0; default 1e-6).
    penalty: f64;
    /// Learn only the diagonal of `D` (default true).
    diag_only: bool;
    /// Learn `D` by gradient descent on the leave-one-out cost (default true).
    update_d: bool;
    /// Adapt the learning rates by incremental delta-bar-delta meta-learning (default false).
    meta: bool;
    /// Meta-learning rate (> 0; default 250).
    meta_rate: f64;
    /// Initial forgetting factor λ of a receptive field's statistics ((0, 1]; default 0.999).
    init_lambda: f64;
    /// Final forgetting factor ((0, 1]; default 0.99999).
    final_lambda: f64;
    /// Annealing rate: `λ ← τ λ + (1 − τ) final_lambda` after each update ([0, 1); default
    /// 0.9999).
    tau_lambda: f64;
    /// Initial weighted variance of a new projection (> 0; default 1e-10).
    init_s2: f64;
    /// A projection is added when the last one's error ratio falls below this (> 0; default
    /// 0.5).
    add_threshold: f64;
    /// A receptive field is active at `x` when it is trusted and its activation exceeds this;
    /// only active receptive fields enter a prediction, and a query with none is not
    /// supported ([0, 1); default 0.001).
    cutoff: f64;
    /// The most receptive fields the model grows (1 to [`LWPR_MAX_FIELDS`], the default):
    /// at the limit a sample that activates no receptive field above `w_gen` still updates
    /// the others but creates none.
    max_fields: usize;
    /// Passes over the training rows of a fit (1 to [`LWPR_MAX_EPOCHS`]; default 10, the
    /// paper's baseline).
    epochs: usize;
    /// The order of the rows in each epoch (default shuffled with seed 0, stream 0: an
    /// incremental learner fed sorted rows drifts towards the last ones).
    order: FitOrder;
}

impl LwprParams {
    /// Per-input divisors applied to every input (each finite and > 0). Empty (the default)
    /// means all 1; a single value applies to every input; otherwise one per input. The
    /// standard deviations of the training inputs (`Standardizer::fit(x)?.scale()`) put
    /// `init_d` in z-units, as the library's documentation advises.
    pub fn norm_in(mut self, norm_in: Vec<f64>) -> Self {
        self.0.norm_in = norm_in;
        self
    }

    /// The parameter names accepted by [`LwprParams::set`] (and the CLI's `--set`).
    pub const KEYS: &[&str] = &[
        "init_d",
        "init_alpha",
        "w_gen",
        "w_prune",
        "penalty",
        "diag_only",
        "update_d",
        "meta",
        "meta_rate",
        "init_lambda",
        "final_lambda",
        "tau_lambda",
        "init_s2",
        "add_threshold",
        "norm_in",
        "cutoff",
        "max_fields",
    ];

    /// Sets one parameter from text: numbers as Rust parses them, booleans as `true`/`false`,
    /// `norm_in` as one number or a comma-separated list. Only the text is checked here (an
    /// unknown key, a value that does not parse); the domains are checked by `check`.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        let name = Self::KEYS.iter().copied().find(|k| *k == key).ok_or_else(|| {
            invalid(
                "key",
                key,
                format!("unknown LWPR parameter; expected one of {}", Self::KEYS.join(", ")),
            )
        })?;
        let num = |v: &str| -> Result<f64> {
            v.trim().parse::<f64>().map_err(|_| invalid(name, v, "not a number"))
        };
        let flag = |v: &str| -> Result<bool> {
            match v.trim() {
                "true" => Ok(true),
                "false" => Ok(false),
                _ => Err(invalid(name, v, "expected `true` or `false`")),
            }
        };
        let p = &mut self.0;
        match name {
            "init_d" => p.init_d = num(value)?,
            "init_alpha" => p.init_alpha = num(value)?,
            "w_gen" => p.w_gen = num(value)?,
            "w_prune" => p.w_prune = num(value)?,
            "penalty" => p.penalty = num(value)?,
            "diag_only" => p.diag_only = flag(value)?,
            "update_d" => p.update_d = flag(value)?,
            "meta" => p.meta = flag(value)?,
            "meta_rate" => p.meta_rate = num(value)?,
            "init_lambda" => p.init_lambda = num(value)?,
            "final_lambda" => p.final_lambda = num(value)?,
            "tau_lambda" => p.tau_lambda = num(value)?,
            "init_s2" => p.init_s2 = num(value)?,
            "add_threshold" => p.add_threshold = num(value)?,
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

param_guard!(LwprParams, LwprValidParams);

impl LwprValidParams {
    /// Per-input divisors (see [`LwprParams::norm_in`]).
    pub fn norm_in(&self) -> &[f64] {
        &self.norm_in
    }

    /// The one check of every parameter against its domain (not the length of `norm_in`,
    /// which depends on the data).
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
        unit("w_gen", self.w_gen, true, true)?;
        if !(self.w_prune.is_finite() && self.w_prune > self.w_gen) {
            return Err(invalid(
                "w_prune",
                self.w_prune,
                format!("must be finite and > w_gen = {}", self.w_gen),
            ));
        }
        if !(self.penalty.is_finite() && self.penalty >= 0.0) {
            return Err(invalid("penalty", self.penalty, "must be finite and ≥ 0"));
        }
        positive("meta_rate", self.meta_rate)?;
        unit("init_lambda", self.init_lambda, true, false)?;
        unit("final_lambda", self.final_lambda, true, false)?;
        unit("tau_lambda", self.tau_lambda, false, true)?;
        positive("init_s2", self.init_s2)?;
        positive("add_threshold", self.add_threshold)?;
        unit("cutoff", self.cutoff, false, true)?;
        if let Some(v) = self.norm_in.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(invalid("norm_in", v, "every entry must be finite and > 0"));
        }
        if !(1..=LWPR_MAX_FIELDS).contains(&self.max_fields) {
            return Err(invalid(
                "max_fields",
                self.max_fields,
                format!(
                    "must lie in 1 to {LWPR_MAX_FIELDS}: every update and query visits every \
                     receptive field, so time and memory grow with their number"
                ),
            ));
        }
        if !(1..=LWPR_MAX_EPOCHS).contains(&self.epochs) {
            return Err(invalid(
                "epochs",
                self.epochs,
                format!(
                    "must lie in 1 to {LWPR_MAX_EPOCHS}: each epoch is a full pass of updates \
                     over the training rows"
                ),
            ));
        }
        Ok(())
    }

    /// The squared distance at and beyond which the activation is at or below the cutoff
    /// (with a relative margin, so that rounding cannot drop a receptive field the cutoff
    /// keeps). At cutoff 0 it is where the activation underflows to 0, which no cutoff
    /// keeps either.
    fn dist_bound(&self) -> f64 {
        incremental::dist_bound(self.cutoff)
    }

    /// The squared distance beyond which an update can leave a receptive field's activation
    /// uncomputed: it is then below `W_UPDATE` (no update of the field) and below
    /// `0.1 · w_gen` (not a template for a new field, and below `w_gen` and `w_prune`), so
    /// the field changes nothing. The relative margin keeps a field whose rounded
    /// activation could reach the smaller of the two.
    fn skip_bound(&self) -> f64 {
        -2.0 * W_UPDATE.min(0.1 * self.w_gen).ln() * (1.0 + 1e-9)
    }
}

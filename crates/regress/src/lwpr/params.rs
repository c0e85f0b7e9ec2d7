//! LWPR's parameters, declared once (see `crate::params::learner_params`), and what a model
//! derives from them.

pub use crate::choices::FitOrder;
use crate::incremental::{self, W_UPDATE};
use crate::params::{
    Above, Count, EachPositive, End, Free, NonNegative, Positive, ShowValue, Unit,
};

/// The most inputs an LWPR model takes. Every receptive field holds about 10 n² numbers for
/// n inputs, and predictions work in a stack buffer of this size so that they never allocate.
pub const LWPR_MAX_INPUTS: usize = incremental::MAX_INPUTS;

/// The largest `epochs`: fit time grows linearly with the number of passes over the data.
pub const LWPR_MAX_EPOCHS: usize = incremental::MAX_EPOCHS;

/// The largest `max_fields`, and its default: every update and every query visits every
/// receptive field, and each holds about 10 n² numbers for n inputs, so time and memory grow
/// linearly with their number.
pub const LWPR_MAX_FIELDS: usize = 10_000;

/// Why `epochs` is bounded.
pub(crate) const EPOCHS_WHY: &str = "each epoch is a full pass of updates over the training rows";

impl ShowValue for FitOrder {
    fn show(&self) -> String {
        format!("{self:?}")
    }
}

crate::params::learner_params! {
    method: "LWPR",
    /// Hyperparameters of LWPR: unchecked, with the reference library's defaults and builder
    /// setters (one per parameter, documented there). [`ParamGuard::check`](crate::ParamGuard)
    /// gives [`LwprValidParams`], which fits from an empty model; [`LwprModel::new`](crate::LwprModel::new)
    /// and [`LwprModel::update`](crate::LwprModel::update) train incrementally instead.
    ///
    /// Units: every input is multiplied by the reciprocal of its `norm_in` entry before
    /// anything else, so `init_d` is in units of `1 / norm_in²`; the output is used as given.
    unchecked: LwprParams,
    /// Checked parameters of LWPR, built by [`LwprParams::check`](crate::ParamGuard::check);
    /// see [`LwprParams`] for their meaning and defaults. Stored in every
    /// [`LwprModel`](crate::LwprModel).
    ///
    /// Deserializing one checks it, so a stored value is as valid as a checked one.
    checked: LwprValidParams,
    /// A key of [`LwprParams::set`], named as the parameter.
    keys: LwprKey,
    rows(p) {
        /// Initial distance metric of a new receptive field, `D = init_d · I`.
        init_d [key]: f64 = 25.0 => Positive;
        /// Initial learning rate of every element of `M`.
        init_alpha [key]: f64 = 50.0 => Positive;
        /// A new receptive field is created at a sample that activates none above this.
        w_gen [key]: f64 = 0.1 => Unit(End::Open, End::Open);
        /// When two receptive fields are both activated above this, the wider one is pruned.
        /// The default 1.0 never prunes: activations are ≤ 1.
        w_prune [key]: f64 = 1.0 => Above("w_gen", p.w_gen);
        /// Weight γ of the penalty `γ/n Σ D_ij²` that keeps receptive fields from shrinking.
        penalty [key]: f64 = 1e-6 => NonNegative;
        /// Learn only the diagonal of `D`.
        diag_only [key]: bool = true => Free;
        /// Learn `D` by gradient descent on the leave-one-out cost.
        update_d [key]: bool = true => Free;
        /// Adapt the learning rates by incremental delta-bar-delta meta-learning.
        meta [key]: bool = false => Free;
        /// Meta-learning rate.
        meta_rate [key]: f64 = 250.0 => Positive;
        /// Initial forgetting factor λ of a receptive field's statistics.
        init_lambda [key]: f64 = 0.999 => Unit(End::Open, End::Closed);
        /// Final forgetting factor.
        final_lambda [key]: f64 = 0.99999 => Unit(End::Open, End::Closed);
        /// Annealing rate `τ`: `λ ← τ λ + (1 − τ) final_lambda` after each update.
        tau_lambda [key]: f64 = 0.9999 => Unit(End::Closed, End::Open);
        /// Initial weighted variance of a new projection.
        init_s2 [key]: f64 = 1e-10 => Positive;
        /// A projection is added when the last one's error ratio falls below this.
        add_threshold [key]: f64 = 0.5 => Positive;
        /// Per-input divisors applied to every input. Empty (the
        /// default) means all 1; a single value applies to every input; otherwise one per
        /// input. The standard deviations of the training inputs
        /// (`Standardizer::fit(x)?.scale()`) put `init_d` in z-units, as the library's
        /// documentation advises.
        norm_in [key]: Vec<f64> as &[f64] = Vec::new() => EachPositive;
        /// A receptive field is active at `x` when it is trusted and its activation exceeds
        /// this; only active receptive fields enter a prediction, and a query with none is not
        /// supported.
        cutoff [key]: f64 = 0.001 => Unit(End::Closed, End::Open);
        /// The most receptive fields the model grows. At the limit a sample that activates no receptive field above `w_gen` still updates
        /// the others but creates none.
        max_fields [key]: usize = LWPR_MAX_FIELDS => Count(
            1,
            LWPR_MAX_FIELDS,
            "every update and query visits every receptive field, so time and memory grow \
             with their number",
        );
        /// Passes over the training rows of a fit; the default 10 is the paper's
        /// baseline.
        epochs: usize = 10 => Count(1, LWPR_MAX_EPOCHS, EPOCHS_WHY);
        /// The order of the rows in each epoch. Shuffled by default: an incremental learner
        /// fed sorted rows drifts towards the last ones.
        order: FitOrder = FitOrder::Shuffled { seed: 0, stream: 0 } => Free;
    }
}

impl LwprValidParams {
    /// The squared distance at and beyond which the activation is at or below the cutoff
    /// (with a relative margin, so that rounding cannot drop a receptive field the cutoff
    /// keeps). At cutoff 0 it is where the activation underflows to 0, which no cutoff
    /// keeps either.
    pub(crate) fn dist_bound(&self) -> f64 {
        incremental::dist_bound(self.cutoff)
    }

    pub(crate) fn skip_bound(&self) -> f64 {
        -2.0 * W_UPDATE.min(0.1 * self.w_gen).ln() * (1.0 + 1e-9)
    }
}

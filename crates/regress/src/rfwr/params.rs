//! RFWR's parameters, declared once (see `crate::params::learner_params`).

use crate::FitOrder;
use crate::params::{Above, Count, EachPositive, End, Free, NonNegative, Positive, Unit};

/// The most inputs an RFWR model takes: each receptive field holds (n + 1)² numbers, and
/// predictions work in stack buffers of this size plus one so that they never allocate.
pub const RFWR_MAX_INPUTS: usize = crate::incremental::MAX_INPUTS;

/// The largest `epochs` (as LWPR's).
pub const RFWR_MAX_EPOCHS: usize = crate::incremental::MAX_EPOCHS;

/// The largest `max_fields`, and its default (as LWPR's): every update and query visits
/// every receptive field.
pub const RFWR_MAX_FIELDS: usize = 10_000;

crate::params::learner_params! {
    method: "RFWR",
    /// Hyperparameters of RFWR: unchecked, with LWPR's defaults where the two share a
    /// parameter, and builder setters. [`ParamGuard::check`](crate::ParamGuard) gives
    /// [`RfwrValidParams`], which fits from an empty model; [`RfwrModel::new`](crate::RfwrModel::new)
    /// and [`RfwrModel::update`](crate::RfwrModel::update) train incrementally instead.
    ///
    /// Units: every input is multiplied by the reciprocal of its `norm_in` entry before
    /// anything else, so `init_d` is in units of `1 / norm_in²`; the output is used as given.
    unchecked: RfwrParams,
    /// Checked parameters of RFWR, built by [`RfwrParams::check`](crate::ParamGuard::check);
    /// see [`RfwrParams`] for their meaning and defaults. Stored in every
    /// [`RfwrModel`](crate::RfwrModel); deserializing one checks it.
    checked: RfwrValidParams,
    /// A key of [`RfwrParams::set`], named as the parameter.
    keys: RfwrKey,
    rows(p) {
        /// The distance metric of a new receptive field, `D = init_d · I`. The default is
        /// LWPR's initial metric.
        init_d [key]: f64 = 25.0 => Positive;
        /// Whether each receptive field adapts its distance metric by gradient descent on the
        /// penalized leave-one-out cost; false keeps `D = init_d · I`.
        update_d [key]: bool = true => Free;
        /// The learning rate of the metric's gradient descent, per entry of `M` (LWPR's).
        init_alpha [key]: f64 = 50.0 => Positive;
        /// The weight γ of the cost's penalty `(γ/n) Σ D_ij²` on large metrics (LWPR's).
        penalty [key]: f64 = 1e-6 => NonNegative;
        /// A new receptive field is created at a sample that activates none above this.
        w_gen [key]: f64 = 0.1 => Unit(End::Open, End::Open);
        /// When two receptive fields are both activated above this, the second most
        /// activated is removed. The default 1.0 never prunes: activations are ≤ 1.
        w_prune [key]: f64 = 1.0 => Above("w_gen", p.w_gen);
        /// Initial inverse covariance of a new field's regression, `P = init_p · I`. The prior ties the coefficients to their start (slopes 0, intercept the creating
        /// sample's target) with the weight of `1 / init_p` samples.
        init_p [key]: f64 = 1e4 => Positive;
        /// Initial forgetting factor λ of a receptive field's statistics.
        init_lambda [key]: f64 = 0.999 => Unit(End::Open, End::Closed);
        /// Final forgetting factor.
        final_lambda [key]: f64 = 0.99999 => Unit(End::Open, End::Closed);
        /// Annealing rate `τ`: `λ ← τ λ + (1 − τ) final_lambda` after each update.
        tau_lambda [key]: f64 = 0.9999 => Unit(End::Closed, End::Open);
        /// Per-input divisors applied to every input. Empty (the
        /// default) means all 1; a single value applies to every input; otherwise one per
        /// input.
        norm_in [key]: Vec<f64> as &[f64] = Vec::new() => EachPositive;
        /// A receptive field is active at `x` when it is trusted and its activation exceeds
        /// this; a query with none active is not supported.
        cutoff [key]: f64 = 0.001 => Unit(End::Closed, End::Open);
        /// The most receptive fields the model grows.
        max_fields [key]: usize = RFWR_MAX_FIELDS => Count(1, RFWR_MAX_FIELDS, "");
        /// Passes over the training rows of a fit.
        epochs: usize = 10 => Count(1, RFWR_MAX_EPOCHS, "");
        /// The order of the rows in each epoch.
        order: FitOrder = FitOrder::Shuffled { seed: 0, stream: 0 } => Free;
    }
}

//! The RFWR model: a [`Population`] of RFWR's receptive fields (`field.rs`), its versioned
//! stored form and its queries.

use serde::de::{SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::field::{Field, Rule};
use super::{RFWR_MAX_INPUTS, RfwrValidParams};
use crate::FitOrder;
use crate::activations::DistanceForm;
use crate::checked::refuse;
use crate::data::Dataset;
use crate::error::{Error, Result, bad_model};
use crate::incremental::{self, LocalModel, Population, Rules, W_UPDATE};

/// The first bytes of a stored RFWR model, before its format version.
const FORMAT_TAG: [u8; 4] = *b"RFWR";

/// The version of the stored RFWR model this build writes and reads: 2 adds the metric's
/// factor, learning rates and memory traces to every field and `update_d`, `init_alpha`
/// and `penalty` to the parameters. Version 1 (fixed metric) had no tag and no version.
pub const RFWR_FORMAT_VERSION: u16 = 2;

crate::incremental::population_model!(
    RfwrModel,
    RfwrValidParams,
    "RFWR",
    /// The activation-weighted mean of the active receptive fields' local models. A field
    /// is active at `x` when it is trusted (it has seen more than 2(n + 1) samples for n
    /// inputs: its regression has n + 1 unknowns) and its activation exceeds
    /// [`RfwrParams::cutoff`](crate::RfwrParams::cutoff). With none active the query is not
    /// supported and the value is 0. Unchecked like
    /// [`Predict::predict`](crate::Predict::predict); never allocates.
    evaluate
);

/// Scratch of one field update: `x̃` and `P x̃` (q each), and the update's rule.
#[derive(Clone, Debug)]
pub(super) struct Scratch {
    xt: Vec<f64>,
    px: Vec<f64>,
    rule: Rule,
}

/// A trained (or training) RFWR model with one output (see the module documentation and
/// `docs/methods.md`, RFWR).
///
/// Stored as the tag `RFWR`, the format version [`RFWR_FORMAT_VERSION`] and the model; a
/// file of another version is refused, saying so. A loaded model is checked: parameters in
/// their domains, 1 to [`RFWR_MAX_INPUTS`] inputs, `norm_in` that fits them, at most
/// `max_fields` receptive fields, each with arrays of the right lengths, finite values, a
/// positive metric and learning rates, symmetric P and R, non-negative counts and λ in
/// (0, 1].
#[derive(Clone, Debug)]
pub struct RfwrModel {
    params: RfwrValidParams,
    /// Squared distance beyond which the activation is at or below the cutoff.
    dist_bound: f64,
    pop: Population<Field>,
    scratch: Scratch,
}

/// What a stored model holds after its tag and version; the rest is derived on load.
#[derive(Clone, Serialize, Deserialize)]
struct RfwrModelRepr {
    params: RfwrValidParams,
    n_in: usize,
    rfs: Vec<Field>,
    n_updates: u64,
    n_pruned: u64,
}

impl Serialize for RfwrModel {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let repr = RfwrModelRepr {
            params: self.params.clone(),
            n_in: self.pop.n_in,
            rfs: self.pop.rfs.clone(),
            n_updates: self.pop.n_updates,
            n_pruned: self.pop.n_pruned,
        };
        (FORMAT_TAG, RFWR_FORMAT_VERSION, repr).serialize(s)
    }
}

impl<'de> Deserialize<'de> for RfwrModel {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Versioned;
        impl<'de> Visitor<'de> for Versioned {
            type Value = RfwrModel;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(
                    f,
                    "an RFWR model of format version {RFWR_FORMAT_VERSION} (the tag \"RFWR\", \
                     the version, the model); models stored before version 2 (fixed metric) \
                     are not read"
                )
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<RfwrModel, A::Error> {
                let missing = || refuse::<A::Error>("an RFWR model: data end early".into());
                let tag: [u8; 4] = seq.next_element()?.ok_or_else(missing)?;
                if tag != FORMAT_TAG {
                    return Err(refuse(format!(
                        "not an RFWR model of format version {RFWR_FORMAT_VERSION}: it does not \
                         start with the tag \"RFWR\" (models stored before version 2, with a \
                         fixed metric, have no tag and are not read; fit the model again)"
                    )));
                }
                let version: u16 = seq.next_element()?.ok_or_else(missing)?;
                if version != RFWR_FORMAT_VERSION {
                    return Err(refuse(format!(
                        "an RFWR model of format version {version}; this build reads version \
                         {RFWR_FORMAT_VERSION}"
                    )));
                }
                let repr: RfwrModelRepr = seq.next_element()?.ok_or_else(missing)?;
                RfwrModel::try_from(repr).map_err(|e| refuse(e.to_string()))
            }
        }
        d.deserialize_tuple(3, Versioned)
    }
}

impl TryFrom<RfwrModelRepr> for RfwrModel {
    type Error = Error;
    fn try_from(r: RfwrModelRepr) -> Result<Self> {
        let mut model = RfwrModel::new(&r.params, r.n_in)
            .map_err(|e| bad_model("RFWR", "n_in", e.to_string()))?;
        model.pop.load(r.rfs, r.n_updates, r.n_pruned, |rf| rf.check_loaded(r.n_in))?;
        Ok(model)
    }
}

impl RfwrModel {
    /// An empty model for `n_inputs` inputs (1 to [`RFWR_MAX_INPUTS`]). Errors when
    /// `norm_in` does not fit `n_inputs`.
    pub fn new(params: &RfwrValidParams, n_inputs: usize) -> Result<RfwrModel> {
        let rules = Rules {
            w_gen: params.w_gen,
            w_prune: params.w_prune,
            max_fields: params.max_fields,
            // A field activated at or below both W_UPDATE and w_gen (so below w_prune too)
            // is not updated and decides neither a new field (none is copied from another)
            // nor a pruning. The relative margin keeps a field whose rounded activation
            // could reach the bound.
            skip_bound: -2.0 * W_UPDATE.min(params.w_gen).ln() * (1.0 + 1e-9),
            // The queries read the grouped copy too: a fifth fewer instructions than each
            // field's own arrays for the queries of a map cell (docs/methods.md, RFWR).
            grouped_updates: true,
        };
        let q = n_inputs + 1;
        let rule = Rule {
            tau_lambda: params.tau_lambda,
            final_lambda: params.final_lambda,
            update_d: params.update_d,
            penalty: params.penalty,
        };
        Ok(RfwrModel {
            dist_bound: incremental::dist_bound(params.cutoff),
            pop: Population::new("RFWR", &params.norm_in, n_inputs, rules)?,
            scratch: Scratch { xt: vec![0.0; q], px: vec![0.0; q], rule },
            params: params.clone(),
        })
    }

    /// One incremental update with the sample `(x, y)`: every receptive field activated above
    /// 0.001 takes a recursive weighted least-squares step and (with `update_d`) a gradient
    /// step of its metric; then a field is added at `x` if none was activated above `w_gen`
    /// (and fewer than `max_fields` exist), or else the wider of two above `w_prune` is
    /// removed. Errors on a wrong length or a non-finite value, leaving the model unchanged.
    pub fn update(&mut self, x: &[f64], y: f64) -> Result<()> {
        self.pop.update(&self.params, &mut self.scratch, x, y)
    }

    /// `epochs` (1 to [`RFWR_MAX_EPOCHS`](super::RFWR_MAX_EPOCHS)) further passes of
    /// [`RfwrModel::update`] over the rows of `data` (no per-row weights), in file order or
    /// shuffled.
    pub fn train(&mut self, data: &Dataset<'_>, epochs: usize, order: FitOrder) -> Result<()> {
        self.pop.train(&self.params, &mut self.scratch, data, epochs, order)
    }

    /// The prediction and a confidence bound in the form of LWPR's (2005 paper, Section
    /// 3.4) with RFWR's statistics: `σ²_k = (Σ w e_cv² / Σ w)_k (1 + w_k x̃ᵀ P_k x̃)` for each
    /// active receptive field, `conf = √|Σ w_k σ²_k + Σ w_k y_k² − (Σ w_k) ŷ²| / Σ w_k`.
    /// None active: `(0, ∞)`. Unchecked like [`Predict::predict`](crate::Predict::predict); does not allocate.
    pub fn predict_with_confidence(&self, x: &[f64]) -> (f64, f64) {
        let n = self.pop.n_in;
        let mut tbuf = [0.0; RFWR_MAX_INPUTS + 1];
        self.pop.predict_with_confidence(x, self.params.cutoff, self.dist_bound, |rf, xn, w| {
            let yk = rf.local_prediction(xn);
            (yk, rf.sum_e_cv2 / rf.sum_w * (1.0 + w * rf.leverage(xn, &mut tbuf[..n + 1])))
        })
    }
}

impl LocalModel for Field {
    type Params = RfwrValidParams;
    type Scratch = Scratch;

    fn centre(&self) -> &[f64] {
        &self.c
    }

    fn metric_diagonal(&self) -> impl Iterator<Item = f64> + '_ {
        self.d.iter().copied()
    }

    fn trustworthy(&self) -> bool {
        self.trustworthy
    }

    fn dist(&self, xn: &[f64]) -> f64 {
        Field::dist(self, xn)
    }

    /// `Σ_j (d_j · v_j) · v_j`: the arithmetic of [`Field::dist`].
    const UPDATE_DISTANCE: DistanceForm = DistanceForm::ScaledTimesOffset;

    #[inline(always)]
    fn update<const N: usize>(
        &mut self,
        _: &RfwrValidParams,
        s: &mut Scratch,
        xn: &[f64],
        y: f64,
        w: f64,
    ) -> bool {
        Field::update::<N>(self, xn, y, w, &s.rule, &mut s.xt, &mut s.px)
    }

    /// Always `D = init_d · I`, slopes 0 and the sample's target as intercept.
    fn spawn(params: &RfwrValidParams, xn: &[f64], y: f64, _: Option<(&Self, f64)>) -> Self {
        let d = vec![params.init_d; xn.len()];
        Field::new(xn, d, params.init_alpha, y, params.init_p, params.init_lambda)
    }

    fn local_prediction(&self, xn: &[f64]) -> f64 {
        Field::local_prediction(self, xn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ParamGuard;
    use crate::Predict;
    use crate::RfwrParams;
    use crate::activations::{ACT_LANES, Activations};

    #[test]
    fn fields_are_created_far_apart_and_pruned_when_close() {
        let params = RfwrParams::default().check().unwrap();
        let mut model = RfwrModel::new(&params, 2).unwrap();
        model.update(&[0.0, 0.0], 1.0).unwrap();
        model.update(&[10.0, 0.0], 1.0).unwrap();
        assert_eq!(model.n_receptive_fields(), 2);
        // Untrusted fields do not predict.
        assert!(!model.evaluate(&[0.0, 0.0]).supported);
        // With w_prune below 1, two fields at (almost) the same place: one goes.
        let params = RfwrParams::default().w_gen(0.1).w_prune(0.5).check().unwrap();
        let mut model = RfwrModel::new(&params, 1).unwrap();
        model.update(&[0.0], 0.0).unwrap();
        model.update(&[0.5], 0.0).unwrap(); // w = exp(−½·25·0.25) ≈ 0.04 < w_gen: new field
        assert_eq!(model.n_receptive_fields(), 2);
        model.update(&[0.25], 0.0).unwrap(); // both at ≈ 0.46 < 0.5: kept
        assert_eq!(model.n_receptive_fields(), 2);
        let params = RfwrParams::default().w_gen(0.1).w_prune(0.4).check().unwrap();
        let mut model = RfwrModel::new(&params, 1).unwrap();
        model.update(&[0.0], 0.0).unwrap();
        model.update(&[0.5], 0.0).unwrap();
        model.update(&[0.25], 0.0).unwrap(); // both above 0.4: one pruned
        assert_eq!((model.n_receptive_fields(), model.n_pruned()), (1, 1));
    }

    /// Field creation, pruning (swap_remove across groups) and metric steps keep the grouped
    /// copy equal to the fields, in a trained model and in one loaded from its file, and its
    /// distances are each field's own, bit for bit.
    #[test]
    fn grouped_activations_follow_the_fields() {
        let params = RfwrParams::default().w_gen(0.2).w_prune(0.3).check().unwrap();
        let n = 3;
        let mut model = RfwrModel::new(&params, n).unwrap();
        let mut state = 11u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let check = |model: &RfwrModel, probe: &[f64]| {
            let fields: Vec<(&[f64], Vec<f64>)> =
                model.pop.rfs.iter().map(|rf| (&rf.c[..], rf.d.clone())).collect();
            model.pop.act.assert_mirrors(&fields, probe, Activations::distances_dv_v::<0>, |f| {
                model.pop.rfs[f].dist(probe)
            });
            fields.len()
        };
        let mut saw_partial_group = false;
        for i in 0..3000 {
            let x = [next(), next(), next()];
            model.update(&x, x[0] * x[1] - x[2]).unwrap();
            if i % 89 == 0 {
                let probe = [next(), next(), next()];
                saw_partial_group |= !check(&model, &probe).is_multiple_of(ACT_LANES);
            }
        }
        assert!(model.n_pruned() > 0 && saw_partial_group);
        let init = params.init_d();
        assert!(
            model.pop.rfs.iter().any(|rf| rf.d.iter().any(|d| *d != init)),
            "the metrics moved"
        );
        let loaded: RfwrModel =
            postcard::from_bytes(&postcard::to_stdvec(&model).unwrap()).unwrap();
        let probe = [0.1, -0.2, 0.3];
        check(&loaded, &probe);
        assert_eq!(loaded.predict(&probe).to_bits(), model.predict(&probe).to_bits());
    }

    #[test]
    fn bad_updates_leave_the_model_unchanged() {
        let mut model = RfwrModel::new(&RfwrParams::default().check().unwrap(), 2).unwrap();
        assert!(model.update(&[0.0], 1.0).is_err());
        assert!(model.update(&[0.0, f64::NAN], 1.0).is_err());
        assert!(model.update(&[0.0, 0.0], f64::INFINITY).is_err());
        assert_eq!((model.n_receptive_fields(), model.n_updates()), (0, 0));
        assert!(RfwrModel::new(&RfwrParams::default().check().unwrap(), 0).is_err());
        assert!(RfwrModel::new(&RfwrParams::default().check().unwrap(), 33).is_err());
    }

    #[test]
    fn predictions_that_pass_over_fields_are_the_full_sums() {
        let (samples, queries) = crate::incremental::sine_ridge_and_queries();
        let mut model = RfwrModel::new(&RfwrParams::default().check().unwrap(), 2).unwrap();
        for (x, y) in &samples {
            model.update(x, *y).unwrap();
        }
        assert!(model.n_receptive_fields() > 5, "{}", model.n_receptive_fields());
        model.pop.assert_evaluate_is_the_full_sum(&queries);
    }
}

//! Receptive field weighted regression (RFWR): Schaal & Atkeson, "Constructive incremental
//! learning from only local information" (Neural Computation 10, 1998), the predecessor of
//! LWPR, here in a **fixed-metric** variant.
//!
//! A model is a growing set of receptive fields, managed as in LWPR: a sample that activates
//! no field above `w_gen` creates one at itself (while fewer than `max_fields` exist); when
//! two fields are both activated above `w_prune`, one is removed. Receptive field k has a
//! centre `c_k`, a diagonal distance metric `D_k = init_d · I` (in `norm_in` units), the
//! activation `w_k = exp(−½ (x − c_k)ᵀ D_k (x − c_k))` and a **full** local linear regression
//! `y_k = β_kᵀ [x − c_k, 1]` learned by recursive weighted least squares with a forgetting
//! factor λ (annealed like LWPR's), where LWPR learns partial-least-squares projections.
//!
//! What this variant does not do: it does not adapt `D_k`. The 1998 paper moves `D_k` by
//! gradient descent on a penalized leave-one-out cost; here every field keeps its initial
//! metric, so `init_d` sets the resolution of the whole model (docs/methods.md, RFWR). The
//! prediction is the activation-weighted mean of the trusted active fields' local models.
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
mod params;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use self::field::Field;
pub use self::params::{
    RFWR_MAX_EPOCHS, RFWR_MAX_FIELDS, RFWR_MAX_INPUTS, RfwrKey, RfwrParams, RfwrValidParams,
};
use crate::activations::{ACT_LANES, Activations};
use crate::data::{Dataset, check_query};
use crate::error::{Error, Result, bad_model, invalid};
use crate::params::Fit;
use crate::{FitOrder, Predict, Prediction};

/// A receptive field is updated by a sample only when its activation exceeds this (as in
/// LWPR).
const W_UPDATE: f64 = 0.001;

impl Fit for RfwrValidParams {
    type Model = RfwrModel;

    /// Trains an empty model for `epochs` passes over the rows in `order` (no per-row
    /// weights).
    fn fit(&self, data: &Dataset<'_>) -> Result<RfwrModel> {
        if data.weights().is_some() {
            return Err(Error::UnusedWeights { method: "RFWR" });
        }
        let mut model = RfwrModel::new(self, data.n_inputs())?;
        model.train(data, self.epochs, self.order)?;
        Ok(model)
    }
}

/// A trained (or training) RFWR model with one output (see the module documentation and
/// `docs/methods.md`, RFWR).
///
/// A loaded model is checked: parameters in their domains, 1 to [`RFWR_MAX_INPUTS`] inputs,
/// `norm_in` that fits them, at most `max_fields` receptive fields, each with arrays of the
/// right lengths, finite values, a positive metric, a symmetric P, non-negative counts and
/// λ in (0, 1].
#[derive(Clone, Debug, Serialize)]
#[serde(into = "RfwrModelRepr")]
pub struct RfwrModel {
    params: RfwrValidParams,
    n_in: usize,
    inv_norm: Vec<f64>,
    rfs: Vec<Field>,
    n_updates: u64,
    n_pruned: u64,
    /// Scratch of one update: the normalized input, `x̃` and `P x̃`.
    ws: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// The activation pass's copy of every receptive field's centre and metric.
    act: Activations,
}

crate::checked_deserialize!(RfwrModel, RfwrModelRepr);

/// The serialized form of [`RfwrModel`]: what was learned; the rest is derived on load.
#[derive(Clone, Serialize, Deserialize)]
struct RfwrModelRepr {
    params: RfwrValidParams,
    n_in: usize,
    rfs: Vec<Field>,
    n_updates: u64,
    n_pruned: u64,
}

impl From<RfwrModel> for RfwrModelRepr {
    fn from(m: RfwrModel) -> Self {
        Self {
            params: m.params,
            n_in: m.n_in,
            rfs: m.rfs,
            n_updates: m.n_updates,
            n_pruned: m.n_pruned,
        }
    }
}

impl TryFrom<RfwrModelRepr> for RfwrModel {
    type Error = Error;
    fn try_from(r: RfwrModelRepr) -> Result<Self> {
        const M: &str = "RFWR";
        let mut model =
            RfwrModel::new(&r.params, r.n_in).map_err(|e| bad_model(M, "n_in", e.to_string()))?;
        if r.rfs.len() > r.params.max_fields {
            return Err(bad_model(
                M,
                "receptive fields",
                format!("{} of them, more than max_fields = {}", r.rfs.len(), r.params.max_fields),
            ));
        }
        for (k, rf) in r.rfs.iter().enumerate() {
            rf.check_loaded(r.n_in)
                .map_err(|reason| bad_model(M, format!("receptive field {k}"), reason))?;
        }
        model.rfs = r.rfs;
        for rf in &model.rfs {
            model.act.push(&rf.c, rf.d.iter().copied());
        }
        model.n_updates = r.n_updates;
        model.n_pruned = r.n_pruned;
        Ok(model)
    }
}

impl RfwrModel {
    /// An empty model for `n_inputs` inputs (1 to [`RFWR_MAX_INPUTS`]). Errors when
    /// `norm_in` does not fit `n_inputs`.
    pub fn new(params: &RfwrValidParams, n_inputs: usize) -> Result<RfwrModel> {
        let inv_norm = params.inv_norm(n_inputs)?;
        let q = n_inputs + 1;
        Ok(RfwrModel {
            n_in: n_inputs,
            inv_norm,
            rfs: Vec::new(),
            n_updates: 0,
            n_pruned: 0,
            ws: (vec![0.0; n_inputs], vec![0.0; q], vec![0.0; q]),
            act: Activations::default(),
            params: params.clone(),
        })
    }

    /// One incremental update with the sample `(x, y)`: every receptive field activated above
    /// 0.001 takes a recursive weighted least-squares step; then a field is added at `x` if
    /// none was activated above `w_gen` (and fewer than `max_fields` exist), or else the
    /// second most activated of two above `w_prune` is removed. Errors on a wrong length or a
    /// non-finite value, leaving the model unchanged.
    pub fn update(&mut self, x: &[f64], y: f64) -> Result<()> {
        check_query(x, self.n_in)?;
        if !y.is_finite() {
            return Err(Error::NonFinite { what: "targets", row: 0, column: 0, value: y });
        }
        self.update_unchecked(x, y);
        Ok(())
    }

    /// `epochs` (1 to [`RFWR_MAX_EPOCHS`]) further passes of [`RfwrModel::update`] over the
    /// rows of `data` (no per-row weights), in file order or shuffled.
    pub fn train(&mut self, data: &Dataset<'_>, epochs: usize, order: FitOrder) -> Result<()> {
        if data.weights().is_some() {
            return Err(Error::UnusedWeights { method: "RFWR" });
        }
        if !(1..=RFWR_MAX_EPOCHS).contains(&epochs) {
            return Err(invalid("epochs", epochs, format!("must lie in 1 to {RFWR_MAX_EPOCHS}")));
        }
        let (x, y) = (data.x(), data.y());
        if x.ncols() != self.n_in {
            return Err(Error::DimensionMismatch {
                what: "input columns vs RFWR inputs",
                expected: self.n_in,
                found: x.ncols(),
            });
        }
        let mut rng = match order {
            FitOrder::File => None,
            FitOrder::Shuffled { seed, stream } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(stream);
                Some(rng)
            }
        };
        let mut rows: Vec<usize> = (0..x.nrows()).collect();
        let mut buf = vec![0.0; self.n_in];
        for _ in 0..epochs {
            if let Some(rng) = rng.as_mut() {
                for (k, r) in rows.iter_mut().enumerate() {
                    *r = k;
                }
                rows.shuffle(rng);
            }
            for &i in &rows {
                for (j, b) in buf.iter_mut().enumerate() {
                    *b = x[(i, j)];
                }
                self.update_unchecked(&buf, y[i]);
            }
        }
        Ok(())
    }

    fn update_unchecked(&mut self, x: &[f64], y: f64) {
        let (xn, xt, px) = &mut self.ws;
        for ((v, xi), s) in xn.iter_mut().zip(x).zip(&self.inv_norm) {
            *v = xi * s;
        }
        self.n_updates += 1;
        let p = &self.params;
        let anneal = (p.tau_lambda, p.final_lambda);
        // A field activated at or below both W_UPDATE and w_gen (so below w_prune too) is
        // not updated and decides neither a new field (none is copied from another) nor a
        // pruning: its activation is not needed. The relative margin keeps a field whose
        // rounded activation could reach the bound.
        let skip = -2.0 * W_UPDATE.min(p.w_gen).ln() * (1.0 + 1e-9);
        let (mut w_max, mut i_max, mut w_sec, mut i_sec) = (0.0, usize::MAX, 0.0, usize::MAX);
        let mut group = [0.0; ACT_LANES];
        for (k, rf) in self.rfs.iter_mut().enumerate() {
            if k.is_multiple_of(ACT_LANES) {
                group = self.act.distances_dv_v(k / ACT_LANES, xn);
            }
            let q = group[k % ACT_LANES];
            if q > skip {
                continue;
            }
            let w = (-0.5 * q).exp();
            if w > w_sec {
                if w > w_max {
                    (w_sec, i_sec) = (w_max, i_max);
                    (w_max, i_max) = (w, k);
                } else {
                    (w_sec, i_sec) = (w, k);
                }
            }
            if w > W_UPDATE {
                rf.update(xn, y, w, anneal, xt, px);
            }
        }
        if w_max <= p.w_gen {
            if self.rfs.len() < p.max_fields {
                let d = vec![p.init_d; self.n_in];
                let field = Field::new(xn, d, y, p.init_p, p.init_lambda);
                self.act.push(&field.c, field.d.iter().copied());
                self.rfs.push(field);
            }
        } else if w_sec > p.w_prune && i_sec != usize::MAX {
            // Every metric is the same, so LWPR's "remove the wider" has no say: the second
            // most activated goes.
            self.rfs.swap_remove(i_sec);
            self.act.swap_remove(i_sec, self.n_in);
            self.n_pruned += 1;
        }
    }

    /// The prediction and a confidence bound in the form of LWPR's (2005 paper, Section
    /// 3.4) with RFWR's statistics: `σ²_k = (Σ w e_cv² / Σ w)_k (1 + w_k x̃ᵀ P_k x̃)` for each
    /// active receptive field, `conf = √|Σ w_k σ²_k + Σ w_k y_k² − (Σ w_k) ŷ²| / Σ w_k`.
    /// None active: `(0, ∞)`. Unchecked like [`Predict::predict`]; does not allocate.
    pub fn predict_with_confidence(&self, x: &[f64]) -> (f64, f64) {
        let n = self.n_in;
        let mut xbuf = [0.0; RFWR_MAX_INPUTS];
        let mut tbuf = [0.0; RFWR_MAX_INPUTS + 1];
        let xn = &mut xbuf[..n];
        for ((v, xi), s) in xn.iter_mut().zip(x).zip(&self.inv_norm) {
            *v = xi * s;
        }
        let (mut sw, mut swy, mut swyy, mut sconf) = (0.0, 0.0, 0.0, 0.0);
        for (rf, w) in self.active(xn) {
            let yk = rf.local_prediction(xn);
            let sigma2 = rf.sum_e_cv2 / rf.sum_w * (1.0 + w * rf.leverage(xn, &mut tbuf[..n + 1]));
            sw += w;
            swy += w * yk;
            swyy += w * yk * yk;
            sconf += w * sigma2;
        }
        if sw > 0.0 {
            let yp = swy / sw;
            (yp, (sconf + swyy - swy * yp).abs().sqrt() / sw)
        } else {
            (0.0, f64::INFINITY)
        }
    }

    /// The trusted receptive fields whose activation at the normalized input `xn` exceeds
    /// the cutoff, with their activations.
    #[inline]
    fn active<'m>(&'m self, xn: &'m [f64]) -> impl Iterator<Item = (&'m Field, f64)> + 'm {
        self.rfs.iter().filter(|rf| rf.trustworthy).filter_map(move |rf| {
            let w = (-0.5 * rf.dist(xn)).exp();
            (w > self.params.cutoff).then_some((rf, w))
        })
    }

    /// The parameters the model was built with.
    pub fn params(&self) -> &RfwrValidParams {
        &self.params
    }

    /// Number of receptive fields.
    pub fn n_receptive_fields(&self) -> usize {
        self.rfs.len()
    }

    /// Number of samples the model has been updated with.
    pub fn n_updates(&self) -> u64 {
        self.n_updates
    }

    /// Number of receptive fields removed by pruning.
    pub fn n_pruned(&self) -> u64 {
        self.n_pruned
    }

    /// Centres of the receptive fields in input units.
    pub fn centres(&self) -> Vec<Vec<f64>> {
        self.rfs
            .iter()
            .map(|rf| rf.c.iter().zip(&self.inv_norm).map(|(c, s)| c / s).collect())
            .collect()
    }
}

impl Predict for RfwrModel {
    fn n_inputs(&self) -> usize {
        self.n_in
    }

    /// [`Predict::evaluate`]'s value. Unchecked: a wrong length panics, a NaN gives NaN.
    fn predict(&self, x: &[f64]) -> f64 {
        self.evaluate(x).value
    }

    /// The activation-weighted mean of the active receptive fields' local models. A field
    /// is active at `x` when it is trusted (it has seen more than 2(n + 1) samples for n
    /// inputs: its regression has n + 1 unknowns) and its activation exceeds
    /// [`RfwrParams::cutoff`]. With none active the query is not supported and the value is
    /// 0. Unchecked like [`Predict::predict`]; never allocates.
    fn evaluate(&self, x: &[f64]) -> Prediction {
        let n = self.n_in;
        let mut xbuf = [0.0; RFWR_MAX_INPUTS];
        let xn = &mut xbuf[..n];
        for ((v, xi), s) in xn.iter_mut().zip(x).zip(&self.inv_norm) {
            *v = xi * s;
        }
        let (mut sw, mut swy) = (0.0, 0.0);
        for (rf, w) in self.active(xn) {
            sw += w;
            swy += w * rf.local_prediction(xn);
        }
        if sw > 0.0 {
            Prediction { value: swy / sw, supported: true }
        } else {
            Prediction { value: 0.0, supported: false }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ParamGuard;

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

    /// Field creation and pruning (swap_remove across groups) keep the grouped copy equal
    /// to the fields, in a trained model and in one loaded from its file, and its distances
    /// are each field's own, bit for bit.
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
                model.rfs.iter().map(|rf| (&rf.c[..], rf.d.clone())).collect();
            model.act.assert_mirrors(&fields, probe, Activations::distances_dv_v, |f| {
                model.rfs[f].dist(probe)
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
}

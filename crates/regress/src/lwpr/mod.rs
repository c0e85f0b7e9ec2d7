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
mod params;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use self::field::{Field, Workspace, dot};
pub use self::params::{
    FitOrder, LWPR_MAX_EPOCHS, LWPR_MAX_FIELDS, LWPR_MAX_INPUTS, LwprKey, LwprParams,
    LwprValidParams,
};
use crate::activations::{ACT_LANES, Activations};
use crate::data::{Dataset, check_query};
use crate::error::{Error, Result, bad_model, invalid};
use crate::params::Fit;
use crate::{Predict, Prediction};

/// A receptive field is updated by a sample only when its activation exceeds this (library
/// constant).
const W_UPDATE: f64 = 0.001;

/// The squared distance q at and beyond which a receptive field's activation
/// `exp(−q / 2)` is 0 in f64: e^−750 is below half the smallest subnormal (about e^−745.1),
/// so it rounds to 0. A field there is inactive at every cutoff, and its exponential need
/// not be computed.
const ACTIVATION_UNDERFLOW_Q: f64 = 1500.0;

impl Fit for LwprValidParams {
    type Model = LwprModel;

    /// Trains an empty model for `epochs` passes over the rows in `order` (no per-row
    /// weights).
    fn fit(&self, data: &Dataset<'_>) -> Result<LwprModel> {
        if data.weights().is_some() {
            return Err(Error::UnusedWeights { method: "LWPR" });
        }
        let mut model = LwprModel::new(self, data.n_inputs())?;
        model.train(data, self.epochs, self.order)?;
        Ok(model)
    }
}

/// A trained (or training) LWPR model with one output; the algorithm, its defaults and a
/// tuning recipe are in `docs/methods.md` (LWPR).
///
/// A loaded model is checked: parameters in their domains, 1 to [`LWPR_MAX_INPUTS`] inputs,
/// `norm_in` that fits them, at most `max_fields` receptive fields, each with arrays of the
/// right lengths, finite values, a projection count in range, positive statistics where they
/// are divided by, and a metric `D` that is `MᵀM` of its factor (positive semi-definite).
#[derive(Clone, Debug, Serialize)]
#[serde(into = "LwprModelRepr")]
pub struct LwprModel {
    params: LwprValidParams,
    n_in: usize,
    inv_norm: Vec<f64>,
    /// Squared distance beyond which the activation is at or below the cutoff.
    dist_bound: f64,
    /// Squared distance beyond which an update needs no activation (see
    /// [`LwprValidParams::skip_bound`]).
    skip_bound: f64,
    rfs: Vec<Field>,
    n_updates: u64,
    n_pruned: u64,
    ws: Workspace,
    /// The activation pass's copy of every receptive field's centre and metric diagonal
    /// (n each, field after field), contiguous; only when `diag_only`.
    act: Activations,
}

crate::checked_deserialize!(LwprModel, LwprModelRepr);

/// The activation pass's copy of `rfs` (n inputs).
fn lwpr_activations(rfs: &[Field], n: usize) -> Activations {
    let mut act = Activations::default();
    for rf in rfs {
        act.push(&rf.c, rf.metric_diagonal(n));
    }
    act
}

/// The serialized form of [`LwprModel`]: what was learned; the rest is derived on load.
#[derive(Clone, Serialize, Deserialize)]
struct LwprModelRepr {
    params: LwprValidParams,
    n_in: usize,
    rfs: Vec<Field>,
    n_updates: u64,
    n_pruned: u64,
}

impl From<LwprModel> for LwprModelRepr {
    fn from(m: LwprModel) -> Self {
        Self {
            params: m.params,
            n_in: m.n_in,
            rfs: m.rfs,
            n_updates: m.n_updates,
            n_pruned: m.n_pruned,
        }
    }
}

impl TryFrom<LwprModelRepr> for LwprModel {
    type Error = Error;
    fn try_from(r: LwprModelRepr) -> Result<Self> {
        const M: &str = "LWPR";
        let mut model =
            LwprModel::new(&r.params, r.n_in).map_err(|e| bad_model(M, "n_in", e.to_string()))?;
        if r.rfs.len() > r.params.max_fields {
            return Err(bad_model(
                M,
                "receptive fields",
                format!("{} of them, more than max_fields = {}", r.rfs.len(), r.params.max_fields),
            ));
        }
        for (k, rf) in r.rfs.iter().enumerate() {
            rf.check_loaded(r.n_in, r.params.diag_only)
                .map_err(|reason| bad_model(M, format!("receptive field {k}"), reason))?;
        }
        model.rfs = r.rfs;
        if model.params.diag_only {
            model.act = lwpr_activations(&model.rfs, model.n_in);
        }
        model.n_updates = r.n_updates;
        model.n_pruned = r.n_pruned;
        Ok(model)
    }
}

impl LwprModel {
    /// An empty model for `n_inputs` inputs (1 to [`LWPR_MAX_INPUTS`]) and one output, to
    /// train with [`LwprModel::update`] or [`LwprModel::train`]. Errors when `norm_in` does
    /// not fit `n_inputs`.
    pub fn new(params: &LwprValidParams, n_inputs: usize) -> Result<LwprModel> {
        let inv_norm = params.inv_norm(n_inputs)?;
        Ok(LwprModel {
            n_in: n_inputs,
            inv_norm,
            dist_bound: params.dist_bound(),
            skip_bound: params.skip_bound(),
            rfs: Vec::new(),
            n_updates: 0,
            n_pruned: 0,
            ws: Workspace::new(n_inputs),
            act: Activations::default(),
            params: params.clone(),
        })
    }

    /// One incremental update with the sample `(x, y)` (`x.len() == n_inputs`), in the
    /// library's order: every receptive field activated above 0.001 updates its means, PLS
    /// regression, distance metric and projections; then a receptive field is added at `x`
    /// if none was activated above `w_gen` (and fewer than `max_fields` exist), or else the
    /// wider of two activated above `w_prune` is pruned. Errors on a wrong length or a
    /// non-finite value, leaving the model unchanged.
    pub fn update(&mut self, x: &[f64], y: f64) -> Result<()> {
        check_query(x, self.n_in)?;
        if !y.is_finite() {
            return Err(Error::NonFinite { what: "targets", row: 0, column: 0, value: y });
        }
        self.update_unchecked(x, y);
        Ok(())
    }

    /// `epochs` (1 to [`LWPR_MAX_EPOCHS`]) further passes of [`LwprModel::update`] over the
    /// rows of `data` (no per-row weights), in file order or shuffled; what a fit does after
    /// [`LwprModel::new`], offered for training in stages.
    pub fn train(&mut self, data: &Dataset<'_>, epochs: usize, order: FitOrder) -> Result<()> {
        if data.weights().is_some() {
            return Err(Error::UnusedWeights { method: "LWPR" });
        }
        if !(1..=LWPR_MAX_EPOCHS).contains(&epochs) {
            return Err(invalid(
                "epochs",
                epochs,
                format!("must lie in 1 to {LWPR_MAX_EPOCHS}: each epoch is a full pass of updates"),
            ));
        }
        let (x, y) = (data.x(), data.y());
        if x.ncols() != self.n_in {
            return Err(Error::DimensionMismatch {
                what: "input columns vs LWPR inputs",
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
        let n = self.n_in;
        if self.ws.xn.len() != n {
            self.ws = Workspace::new(n);
        }
        let ws = &mut self.ws;
        for ((xn, xi), s) in ws.xn.iter_mut().zip(x).zip(&self.inv_norm) {
            *xn = xi * s;
        }
        self.n_updates += 1;
        let params = &self.params;
        let diag_only = params.diag_only;
        let skip = self.skip_bound;
        let (mut w_max, mut i_max, mut w_sec, mut i_sec) = (0.0, usize::MAX, 0.0, usize::MAX);
        let mut group = [0.0; ACT_LANES];
        for (k, rf) in self.rfs.iter_mut().enumerate() {
            let q = if diag_only {
                // The same products and sum, in the same order, as `Field::dist`. A field's
                // update changes only its own metric, so the distances of the rest of its
                // group, computed before, are still current.
                if k.is_multiple_of(ACT_LANES) {
                    group = self.act.distances_d_vv(k / ACT_LANES, &ws.xn[..n]);
                }
                group[k % ACT_LANES]
            } else {
                rf.dist(&ws.xn, n, false)
            };
            // A field this far is neither updated, nor the most active one a new field
            // could copy, nor one of two to prune: its activation is not needed.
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
                rf.update(params, n, ws, y, w);
                if diag_only && params.update_d {
                    self.act.set_metric(k, n, rf.metric_diagonal(n));
                }
            }
        }
        if w_max <= params.w_gen {
            if self.rfs.len() >= params.max_fields {
                return;
            }
            let template =
                (i_max != usize::MAX && w_max > 0.1 * params.w_gen && self.rfs[i_max].trustworthy)
                    .then(|| &self.rfs[i_max]);
            let field = Field::new(n, params, &ws.xn, y, template);
            if diag_only {
                self.act.push(&field.c, field.metric_diagonal(n));
            }
            self.rfs.push(field);
        } else if w_sec > params.w_prune && i_sec != usize::MAX {
            let trace = |rf: &Field| rf.metric_diagonal(n).sum::<f64>();
            // The field with the smaller trace of D (the wider one) goes, as in the library.
            let victim =
                if trace(&self.rfs[i_max]) < trace(&self.rfs[i_sec]) { i_max } else { i_sec };
            self.rfs.swap_remove(victim);
            if diag_only {
                self.act.swap_remove(victim, n);
            }
            self.n_pruned += 1;
        }
    }

    /// The prediction and the confidence bound of the 2005 paper (Section 3.4): with
    /// `σ²_k = (Σ w e²_cv / (Σ w − Σ w² sᵀPs))_k (1 + w_k s_kᵀ P_k s_k)` for each active
    /// receptive field (see [`LwprParams::cutoff`]),
    /// `conf = √|Σ w_k σ²_k + Σ w_k y_k² − (Σ w_k) ŷ²| / Σ w_k`. None active: `(0, ∞)`.
    /// Unchecked like [`Predict::predict`]; does not allocate.
    pub fn predict_with_confidence(&self, x: &[f64]) -> (f64, f64) {
        let n = self.n_in;
        let mut buf = [0.0; LWPR_MAX_INPUTS];
        let z = &mut buf[..n];
        let (mut sw, mut swy, mut swyy, mut sconf) = (0.0, 0.0, 0.0, 0.0);
        for (rf, w) in self.active(x) {
            for j in 0..n {
                z[j] = x[j] * self.inv_norm[j] - rf.mean_x[j];
            }
            let r_used = rf.n_used(n);
            let (mut yk, mut sps) = (rf.beta0, 0.0);
            for r in 0..r_used {
                let s = dot(&rf.u[r * n..(r + 1) * n], z);
                for (zi, pi) in z.iter_mut().zip(&rf.p[r * n..(r + 1) * n]) {
                    *zi -= pi * s;
                }
                yk += rf.beta[r] * s;
                sps += s * s / rf.ss2[r];
            }
            let last = r_used.max(1) - 1;
            let sigma2 = rf.sum_e_cv2[last] / (rf.sum_w[last] - rf.ssp) * (1.0 + w * sps);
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

    /// The trusted receptive fields active at the raw input `x`, with their activations.
    #[inline]
    fn active<'m>(&'m self, x: &[f64]) -> impl Iterator<Item = (&'m Field, f64)> + 'm {
        let n = self.n_in;
        let (diag_only, bound, cutoff) =
            (self.params.diag_only, self.dist_bound, self.params.cutoff);
        let mut xn = [0.0; LWPR_MAX_INPUTS];
        for ((xn, x), s) in xn.iter_mut().zip(x).zip(&self.inv_norm) {
            *xn = x * s;
        }
        let mut group = [0.0; ACT_LANES];
        self.rfs.iter().enumerate().filter_map(move |(k, rf)| {
            let q = if diag_only {
                // From the contiguous copy of every centre and metric diagonal: a query
                // tests every field, and with a cutoff most are too far for their own data
                // to be read.
                if k.is_multiple_of(ACT_LANES) {
                    group = self.act.distances_dv_v(k / ACT_LANES, &xn[..n]);
                }
                group[k % ACT_LANES]
            } else {
                rf.dist(&xn, n, false)
            };
            if q >= bound {
                return None;
            }
            let w = (-0.5 * q).exp();
            (w > cutoff && rf.trustworthy).then_some((rf, w))
        })
    }

    /// The parameters the model was built with.
    pub fn params(&self) -> &LwprValidParams {
        &self.params
    }

    /// Replaces the prediction cutoff ([`LwprParams::cutoff`], in [0, 1)). The cutoff acts
    /// on predictions only (updates use their own fixed activation threshold), so a
    /// trained model read with another cutoff is the model that training with that cutoff
    /// gives; the receptive fields are untouched.
    pub fn set_cutoff(&mut self, cutoff: f64) -> Result<()> {
        let mut params = self.params.clone();
        params.cutoff = cutoff;
        params.check_all()?;
        self.dist_bound = params.dist_bound();
        self.params = params;
        Ok(())
    }

    /// Number of receptive fields.
    pub fn n_receptive_fields(&self) -> usize {
        self.rfs.len()
    }

    /// Number of PLS projections of every receptive field, in order.
    pub fn n_projections(&self) -> Vec<usize> {
        self.rfs.iter().map(|rf| rf.n_reg).collect()
    }

    /// Number of samples the model has been updated with.
    pub fn n_updates(&self) -> u64 {
        self.n_updates
    }

    /// Number of receptive fields removed by pruning.
    pub fn n_pruned(&self) -> u64 {
        self.n_pruned
    }

    /// Diagonals of the receptive fields' distance metrics `D_k` in input units (one vector
    /// of n_inputs per receptive field, each in 1 / input unit²): `1/√D_jj` is receptive
    /// field k's width along input j, so a small entry marks an input it has learned to ignore.
    pub fn metric_diagonals(&self) -> Vec<Vec<f64>> {
        let n = self.n_in;
        self.rfs
            .iter()
            .map(|rf| (0..n).map(|j| rf.d[j * n + j] * self.inv_norm[j].powi(2)).collect())
            .collect()
    }

    /// Centres of the receptive fields in input units (one vector of n_inputs per receptive field).
    pub fn centres(&self) -> Vec<Vec<f64>> {
        self.rfs
            .iter()
            .map(|rf| rf.c.iter().zip(&self.inv_norm).map(|(c, s)| c / s).collect())
            .collect()
    }
}

impl Predict for LwprModel {
    fn n_inputs(&self) -> usize {
        self.n_in
    }

    /// [`Predict::evaluate`]'s value. Unchecked: a wrong length panics, a NaN gives NaN.
    fn predict(&self, x: &[f64]) -> f64 {
        self.evaluate(x).value
    }

    /// The activation-weighted mean of the active receptive fields' local models (2005
    /// paper, Eq. 2.1). A receptive field is active at `x` when it is trusted (it has seen
    /// more than 2n samples for n inputs) and its activation exceeds [`LwprParams::cutoff`]
    /// (default 0.001). With none active the query is not supported and the value is 0.
    /// Unchecked like [`Predict::predict`]; never allocates.
    fn evaluate(&self, x: &[f64]) -> Prediction {
        let (mut sw, mut swy) = (0.0, 0.0);
        for (rf, w) in self.active(x) {
            sw += w;
            swy += w * rf.local_prediction(x, &self.inv_norm);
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
    fn slope_matches_pls_pass() {
        let mut model = LwprModel::new(&LwprParams::default().check().unwrap(), 3).unwrap();
        let mut state = 1u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..3000 {
            let x = [next(), next(), next()];
            let y = x[0] * 2.0 - x[1] + 0.5 * x[2] * x[2];
            model.update(&x, y).unwrap();
        }
        for _ in 0..50 {
            let x = [next(), next(), next()];
            let a = model.predict(&x);
            let (b, conf) = model.predict_with_confidence(&x);
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
            assert!(conf.is_finite() && conf >= 0.0);
        }
    }

    /// Pushes, prunes (swap_remove across groups) and metric updates keep the grouped copy
    /// equal to the fields, and its distances are each field's own, bit for bit.
    #[test]
    fn grouped_activations_follow_the_fields() {
        let params = LwprParams::default().w_gen(0.2).w_prune(0.3).check().unwrap();
        assert!(params.diag_only());
        let n = 3;
        let mut model = LwprModel::new(&params, n).unwrap();
        let mut state = 7u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        let mut checked_odd_count = false;
        for i in 0..4000 {
            let x = [next(), next(), next()];
            model.update(&x, x[0] * x[1] - x[2]).unwrap();
            if i % 97 != 0 {
                continue;
            }
            let k = model.rfs.len();
            checked_odd_count |= !k.is_multiple_of(ACT_LANES);
            let fields: Vec<(&[f64], Vec<f64>)> =
                model.rfs.iter().map(|rf| (&rf.c[..], rf.metric_diagonal(n).collect())).collect();
            let probe = [next(), next(), next()];
            model.act.assert_mirrors(&fields, &probe, Activations::distances_d_vv, |f| {
                model.rfs[f].dist(&probe, n, true)
            });
        }
        assert!(model.n_pruned() > 0 && checked_odd_count);
    }

    #[test]
    fn an_activation_beyond_the_underflow_bound_is_zero() {
        // What lets a prediction at cutoff 0 skip the exponential of a field that far away.
        assert_eq!((-0.5 * ACTIVATION_UNDERFLOW_Q).exp(), 0.0);
        assert!((-0.5 * f64::from(1489u16)).exp() > 0.0);
        let params = LwprParams::default().cutoff(0.0).check().unwrap();
        assert_eq!(params.dist_bound(), ACTIVATION_UNDERFLOW_Q);
    }

    #[test]
    fn one_field_per_far_sample_and_template_rules() {
        let mut model = LwprModel::new(&LwprParams::default().check().unwrap(), 2).unwrap();
        model.update(&[0.0, 0.0], 1.0).unwrap();
        model.update(&[10.0, 0.0], 1.0).unwrap();
        assert_eq!(model.n_receptive_fields(), 2);
        assert_eq!(model.n_projections(), vec![2, 2]);
        // Untrusted fields do not predict.
        assert_eq!(model.predict(&[0.0, 0.0]), 0.0);
        assert_eq!(model.predict_with_confidence(&[0.0, 0.0]).1, f64::INFINITY);
    }
}

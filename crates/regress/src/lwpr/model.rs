//! The LWPR model: a [`Population`] of LWPR's receptive fields (`field.rs`), its stored
//! form and its queries.

use serde::{Deserialize, Serialize};

use super::field::{Field, Workspace};
use super::{FitOrder, LWPR_MAX_INPUTS, LwprValidParams};
use crate::activations::DistanceForm;
use crate::data::Dataset;
use crate::error::{Error, Result, bad_model};
use crate::incremental::{LocalModel, Population, Rules, dot};

crate::incremental::population_model!(
    LwprModel,
    LwprValidParams,
    "LWPR",
    /// The activation-weighted mean of the active receptive fields' local models (2005
    /// paper, Eq. 2.1). A receptive field is active at `x` when it is trusted (it has seen
    /// more than 2n samples for n inputs) and its activation exceeds
    /// [`LwprParams::cutoff`](crate::LwprParams::cutoff) (default 0.001). With none active
    /// the query is not supported and the value is 0. Unchecked like
    /// [`Predict::predict`](crate::Predict::predict); never allocates.
    evaluate
);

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
    /// Squared distance beyond which the activation is at or below the cutoff.
    dist_bound: f64,
    /// The receptive fields; its grouped copy of centres and metric diagonals is kept only
    /// when `diag_only`.
    pop: Population<Field>,
    ws: Workspace,
}

crate::checked_deserialize!(LwprModel, LwprModelRepr);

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
            n_in: m.pop.n_in,
            rfs: m.pop.rfs,
            n_updates: m.pop.n_updates,
            n_pruned: m.pop.n_pruned,
        }
    }
}

impl TryFrom<LwprModelRepr> for LwprModel {
    type Error = Error;
    fn try_from(r: LwprModelRepr) -> Result<Self> {
        const M: &str = "LWPR";
        let mut model =
            LwprModel::new(&r.params, r.n_in).map_err(|e| bad_model(M, "n_in", e.to_string()))?;
        let diag_only = r.params.diag_only;
        model.pop.load(r.rfs, r.n_updates, r.n_pruned, |rf| rf.check_loaded(r.n_in, diag_only))?;
        Ok(model)
    }
}

impl LwprModel {
    /// An empty model for `n_inputs` inputs (1 to [`LWPR_MAX_INPUTS`]) and one output, to
    /// train with [`LwprModel::update`] or [`LwprModel::train`]. Errors when `norm_in` does
    /// not fit `n_inputs`.
    pub fn new(params: &LwprValidParams, n_inputs: usize) -> Result<LwprModel> {
        let rules = Rules {
            w_gen: params.w_gen,
            w_prune: params.w_prune,
            max_fields: params.max_fields,
            skip_bound: params.skip_bound(),
            grouped_updates: params.diag_only,
        };
        Ok(LwprModel {
            dist_bound: params.dist_bound(),
            pop: Population::new("LWPR", &params.norm_in, n_inputs, rules)?,
            ws: Workspace::new(n_inputs),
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
        self.pop.update(&self.params, &mut self.ws, x, y)
    }

    /// `epochs` (1 to [`LWPR_MAX_EPOCHS`](crate::LWPR_MAX_EPOCHS)) further passes of
    /// [`LwprModel::update`] over the rows of `data` (no per-row weights), in file order or
    /// shuffled; what a fit does after [`LwprModel::new`], offered for training in stages.
    pub fn train(&mut self, data: &Dataset<'_>, epochs: usize, order: FitOrder) -> Result<()> {
        self.pop.train(&self.params, &mut self.ws, data, epochs, order)
    }

    /// The prediction and the confidence bound of the 2005 paper (Section 3.4): with
    /// `σ²_k = (Σ w e²_cv / (Σ w − Σ w² sᵀPs))_k (1 + w_k s_kᵀ P_k s_k)` for each active
    /// receptive field (see [`LwprParams::cutoff`](crate::LwprParams::cutoff)),
    /// `conf = √|Σ w_k σ²_k + Σ w_k y_k² − (Σ w_k) ŷ²| / Σ w_k`. None active: `(0, ∞)`.
    /// Unchecked like [`Predict::predict`](crate::Predict::predict); does not allocate.
    pub fn predict_with_confidence(&self, x: &[f64]) -> (f64, f64) {
        let n = self.pop.n_in;
        let mut buf = [0.0; LWPR_MAX_INPUTS];
        let z = &mut buf[..n];
        self.pop.predict_with_confidence(x, self.params.cutoff, self.dist_bound, |rf, xn, w| {
            for j in 0..n {
                z[j] = xn[j] - rf.mean_x[j];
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
            (yk, rf.sum_e_cv2[last] / (rf.sum_w[last] - rf.ssp) * (1.0 + w * sps))
        })
    }

    /// Replaces the prediction cutoff ([`LwprParams::cutoff`](crate::LwprParams::cutoff), in [0, 1)). The cutoff acts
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

    /// Number of PLS projections of every receptive field, in order.
    pub fn n_projections(&self) -> Vec<usize> {
        self.pop.rfs.iter().map(|rf| rf.n_reg).collect()
    }
}

impl LocalModel for Field {
    type Params = LwprValidParams;
    type Scratch = Workspace;

    fn centre(&self) -> &[f64] {
        &self.c
    }

    fn metric_diagonal(&self) -> impl Iterator<Item = f64> + '_ {
        Field::metric_diagonal(self, self.c.len())
    }

    fn trustworthy(&self) -> bool {
        self.trustworthy
    }

    /// The full quadratic form (the passes read the grouped copy when `diag_only`).
    fn dist(&self, xn: &[f64]) -> f64 {
        Field::dist(self, xn, self.c.len(), false)
    }

    /// `Σ_j d_j · (v_j · v_j)`: the arithmetic of [`Field::dist`] with `diag_only`.
    const UPDATE_DISTANCE: DistanceForm = DistanceForm::MetricTimesSquare;

    #[inline(always)]
    fn update<const N: usize>(
        &mut self,
        params: &LwprValidParams,
        ws: &mut Workspace,
        xn: &[f64],
        y: f64,
        w: f64,
    ) -> bool {
        if N == 0 {
            Field::update(self, params, xn.len(), ws, xn, y, w);
        } else {
            Field::update_n::<N>(self, params, N, ws, xn, y, w);
        }
        params.update_d
    }

    /// A field born next to a trusted one activated above `w_gen / 10` inherits its metric
    /// (the library's rule).
    fn spawn(params: &LwprValidParams, xn: &[f64], y: f64, nearest: Option<(&Self, f64)>) -> Self {
        let template =
            nearest.filter(|(rf, w)| *w > 0.1 * params.w_gen && rf.trustworthy).map(|(rf, _)| rf);
        Field::new(xn.len(), params, xn, y, template)
    }

    fn local_prediction(&self, xn: &[f64]) -> f64 {
        Field::local_prediction(self, xn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LwprParams;
    use crate::ParamGuard;
    use crate::Predict;
    use crate::activations::{ACT_LANES, Activations};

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
            let k = model.pop.rfs.len();
            checked_odd_count |= !k.is_multiple_of(ACT_LANES);
            let fields: Vec<(&[f64], Vec<f64>)> = model
                .pop
                .rfs
                .iter()
                .map(|rf| (&rf.c[..], rf.metric_diagonal(n).collect()))
                .collect();
            let probe = [next(), next(), next()];
            model.pop.act.assert_mirrors(&fields, &probe, Activations::distances_d_vv::<0>, |f| {
                model.pop.rfs[f].dist(&probe, n, true)
            });
        }
        assert!(model.n_pruned() > 0 && checked_odd_count);
    }

    #[test]
    fn an_activation_beyond_the_underflow_bound_is_zero() {
        // What lets a prediction at cutoff 0 skip the exponential of a field that far away.
        use crate::incremental::ACTIVATION_UNDERFLOW_Q;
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

    #[test]
    fn predictions_that_pass_over_fields_are_the_full_sums() {
        let (samples, queries) = crate::incremental::sine_ridge_and_queries();
        let mut model = LwprModel::new(&LwprParams::default().check().unwrap(), 2).unwrap();
        for (x, y) in &samples {
            model.update(x, *y).unwrap();
        }
        assert!(model.n_receptive_fields() > 20, "{}", model.n_receptive_fields());
        model.pop.assert_evaluate_is_the_full_sum(&queries);
    }
}

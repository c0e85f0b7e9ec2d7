//! One RFWR receptive field: a Gaussian activation with a diagonal distance metric
//! `D = MᵀM` (`M` diagonal) and a full local linear regression on `[x − c, 1]`, learned by
//! recursive weighted least squares with forgetting, and the gradient step of `M` on the
//! penalized leave-one-out cost with its memory traces (Schaal & Atkeson, Neural
//! Computation 10, 1998; docs/methods.md, RFWR).

use serde::{Deserialize, Serialize};

use crate::incremental::{by_input_dimension, dim, dot};

/// What an update does besides the regression: the forgetting factor's annealing and the
/// metric's adaptation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rule {
    pub(super) tau_lambda: f64,
    pub(super) final_lambda: f64,
    pub(super) update_d: bool,
    pub(super) penalty: f64,
}

/// One receptive field for n inputs; `q = n + 1` regression coefficients (the slopes on
/// `x − c`, then the intercept). `p` is q × q row-major and symmetric.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct Field {
    /// Centre, in normalized units.
    pub(super) c: Vec<f64>,
    /// Diagonal of the distance metric's factor M (every entry > 0), normalized units.
    pub(super) m: Vec<f64>,
    /// Diagonal of the distance metric `D = MᵀM`, normalized units: `init_d` at creation
    /// (`m_j = √init_d`), `m_j²` after each step of `m_j`.
    pub(super) d: Vec<f64>,
    /// Learning rate of each entry of `m` (halved when a step would move it by more than a
    /// tenth of itself).
    pub(super) alpha: Vec<f64>,
    /// Memory trace H of the leave-one-out cost (q values).
    pub(super) trace_h: Vec<f64>,
    /// Memory trace R of the leave-one-out cost (q × q, row-major, symmetric).
    pub(super) trace_r: Vec<f64>,
    /// Coefficients β on `[x − c, 1]`.
    pub(super) beta: Vec<f64>,
    /// The inverse weighted covariance P of the recursive least squares.
    pub(super) p: Vec<f64>,
    /// Forgetting-discounted sum of activations.
    pub(super) sum_w: f64,
    /// Forgetting-discounted sum of `w e_cv²` (the a-priori residuals).
    pub(super) sum_e_cv2: f64,
    /// Forgetting-discounted sample count.
    pub(super) n_data: f64,
    /// Current forgetting factor λ.
    pub(super) lambda: f64,
    /// Whether the field has seen enough samples to predict (`n_data > 2q`).
    pub(super) trustworthy: bool,
}

impl Field {
    /// A fresh field at `c` (normalized units) with metric diagonal `d` (each > 0), learning
    /// rate `alpha`, intercept `y`, zero slopes and `P = init_p · I`.
    pub(super) fn new(
        c: &[f64],
        d: Vec<f64>,
        alpha: f64,
        y: f64,
        init_p: f64,
        init_lambda: f64,
    ) -> Self {
        let n = c.len();
        let q = n + 1;
        let mut p = vec![0.0; q * q];
        for j in 0..q {
            p[j * q + j] = init_p;
        }
        let mut beta = vec![0.0; q];
        beta[n] = y;
        Self {
            c: c.to_vec(),
            m: d.iter().map(|d| d.sqrt()).collect(),
            d,
            alpha: vec![alpha; n],
            trace_h: vec![0.0; q],
            trace_r: vec![0.0; q * q],
            beta,
            p,
            sum_w: 0.0,
            sum_e_cv2: 0.0,
            n_data: 0.0,
            lambda: init_lambda,
            trustworthy: false,
        }
    }

    /// `(x − c)ᵀ D (x − c)` for the normalized input `xn`: what the update's grouped
    /// activation pass computes for this field. A query computes it from the field's own
    /// arrays, for the trusted fields only: with RFWR's few fields the grouped pass was
    /// slower there (docs/methods.md, RFWR).
    #[inline]
    pub(super) fn dist(&self, xn: &[f64]) -> f64 {
        let mut q = 0.0;
        for ((x, c), d) in xn.iter().zip(&self.c).zip(&self.d) {
            let v = x - c;
            q += d * v * v;
        }
        q
    }

    /// One weighted recursive-least-squares step with the sample `(xn, y)` and activation
    /// `w`: with `x̃ = [xn − c, 1]` and the a-priori residual `e_cv = y − βᵀx̃`,
    /// `P ← (P − P x̃ x̃ᵀ P / (λ/w + x̃ᵀ P x̃)) / λ` and `β ← β + w P x̃ e_cv` (the new P);
    /// then, with `rule.update_d` and a trusted field, one gradient step of the metric
    /// ([`Field::adapt_metric`]). `xt` and `px` are scratch of length q. Then λ is annealed
    /// towards `final_lambda`. Returns whether the metric moved. `N`: the input count when
    /// the caller is a copy specialized for it (then this is inlined into it), or 0.
    #[inline(always)]
    pub(super) fn update<const N: usize>(
        &mut self,
        xn: &[f64],
        y: f64,
        w: f64,
        rule: &Rule,
        xt: &mut [f64],
        px: &mut [f64],
    ) -> bool {
        if N == 0 {
            by_input_dimension!(self.c.len() => self.update_n::<N>(xn, y, w, rule, xt, px))
        } else {
            self.update_n::<N>(xn, y, w, rule, xt, px)
        }
    }

    #[inline(always)]
    fn update_n<const N: usize>(
        &mut self,
        xn: &[f64],
        y: f64,
        w: f64,
        rule: &Rule,
        xt: &mut [f64],
        px: &mut [f64],
    ) -> bool {
        let n = dim::<N>(self.c.len());
        let q = n + 1;
        // Exactly sized views: in a specialized copy every index below is provably in bounds.
        let (xn, c) = (&xn[..n], &self.c[..n]);
        let (xt, px) = (&mut xt[..q], &mut px[..q]);
        for j in 0..n {
            xt[j] = xn[j] - c[j];
        }
        xt[n] = 1.0;
        let beta = &mut self.beta[..q];
        let e = y - dot(beta, xt);
        let lam = self.lambda;
        let p = &mut self.p[..q * q];
        for (v, row) in px.iter_mut().zip(p.chunks_exact(q)) {
            *v = dot(row, xt);
        }
        let xpx = dot(xt, px);
        let denom = lam / w + xpx;
        let inv_lam = 1.0 / lam;
        for i in 0..q {
            for j in i..q {
                let v = (p[i * q + j] - px[i] * px[j] / denom) * inv_lam;
                // Written to both halves, so P stays exactly symmetric.
                p[i * q + j] = v;
                p[j * q + i] = v;
            }
        }
        // P_new x̃ = P_old x̃ / (w (λ/w + x̃ᵀ P_old x̃)), so w P_new x̃ = P_old x̃ / denom.
        let gain = 1.0 / denom;
        for (b, p) in beta.iter_mut().zip(px.iter()) {
            *b += gain * p * e;
        }
        self.sum_w = lam * self.sum_w + w;
        self.sum_e_cv2 = lam * self.sum_e_cv2 + w * e * e;
        self.n_data = lam * self.n_data + 1.0;
        let moved = if rule.update_d && self.trustworthy {
            // P_new x̃ (into px), the leverage h = w x̃ᵀ P_new x̃ = x̃ᵀPx̃ / denom and the
            // a-posteriori residual y − β_newᵀx̃ = e_cv (1 − h).
            for v in px.iter_mut() {
                *v *= gain / w;
            }
            let h = xpx * gain;
            self.adapt_metric::<N>(xn, w, e, e * (1.0 - h), h, rule.penalty, xt, px);
            true
        } else {
            false
        };
        if self.n_data > 2.0 * q as f64 {
            self.trustworthy = true;
        }
        self.lambda = rule.tau_lambda * lam + rule.final_lambda * (1.0 - rule.tau_lambda);
        moved
    }

    /// The derivative `∂J₁/∂w` of the leave-one-out part of the cost with respect to the
    /// current sample's activation, in the paper's incremental approximation with the
    /// memory traces: `−E/W² + (e_cv² − 2 e (P x̃)ᵀH − 2 (P x̃)ᵀ R (P x̃)) / W`, where `e` is
    /// the a-posteriori residual and `px` = `P x̃` with the updated P.
    #[inline(always)]
    pub(super) fn dj1_dw(&self, e_cv: f64, e: f64, px: &[f64]) -> f64 {
        let q = px.len();
        let (big_w, big_e) = (self.sum_w, self.sum_e_cv2);
        let ph = dot(px, &self.trace_h);
        let prp: f64 =
            px.iter().zip(self.trace_r.chunks_exact(q)).map(|(p, r)| p * dot(r, px)).sum();
        -big_e / (big_w * big_w) + (e_cv * e_cv - 2.0 * e * ph - 2.0 * prp) / big_w
    }

    /// `∂J/∂m_j` for the sample at normalized `xn` with activation `w`:
    /// `∂J₁/∂w · ∂w/∂m_j + (w/W) ∂J₂/∂m_j`, where `∂w/∂m_j = −w m_j (x_j − c_j)²` (from
    /// `w = exp(−½ Σ m_j² (x_j − c_j)²)`) and the penalty `J₂ = (γ/n) Σ D_ij²` =
    /// `(γ/n) Σ m_j⁴` gives `∂J₂/∂m_j = 4 (γ/n) m_j³`.
    #[inline(always)]
    pub(super) fn dj_dm(&self, j: usize, xn: &[f64], w: f64, dj1dw: f64, penalty: f64) -> f64 {
        let n = self.c.len();
        let dx = xn[j] - self.c[j];
        let m = self.m[j];
        let dw_dm = -w * m * dx * dx;
        let dj2_dm = 4.0 * penalty / n as f64 * m * m * m;
        dj1dw * dw_dm + w / self.sum_w * dj2_dm
    }

    /// One gradient step `m_j ← m_j − α_j ∂J/∂m_j` on every entry of the metric's factor
    /// (Schaal & Atkeson 1998): a step that would move `m_j` by more than a tenth of itself
    /// is not taken and halves `α_j` instead, so every `m_j` keeps its sign and `D` stays
    /// positive definite. Then the memory traces take the sample:
    /// `H ← λH + w e_cv x̃ / (1 − h)`, `R ← λR + w² e_cv² x̃x̃ᵀ / (1 − h)`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn adapt_metric<const N: usize>(
        &mut self,
        xn: &[f64],
        w: f64,
        e_cv: f64,
        e: f64,
        h: f64,
        penalty: f64,
        xt: &[f64],
        px: &[f64],
    ) {
        let n = dim::<N>(self.c.len());
        let q = n + 1;
        let (xn, xt, px) = (&xn[..n], &xt[..q], &px[..q]);
        let dj1dw = self.dj1_dw(e_cv, e, px);
        for j in 0..n {
            let delta = self.alpha[j] * self.dj_dm(j, xn, w, dj1dw, penalty);
            if delta.abs() > 0.1 * self.m[j] {
                self.alpha[j] *= 0.5;
            } else {
                self.m[j] -= delta;
                self.d[j] = self.m[j] * self.m[j];
            }
        }
        let lam = self.lambda;
        let a = w * e_cv / (1.0 - h);
        let (trace_h, trace_r) = (&mut self.trace_h[..q], &mut self.trace_r[..q * q]);
        for (t, x) in trace_h.iter_mut().zip(xt) {
            *t = lam * *t + a * x;
        }
        let b = a * w * e_cv;
        for i in 0..q {
            for k in i..q {
                let v = lam * trace_r[i * q + k] + b * xt[i] * xt[k];
                trace_r[i * q + k] = v;
                trace_r[k * q + i] = v;
            }
        }
    }

    /// The local prediction `βᵀ[xn − c, 1]` at the normalized input `xn`.
    #[inline]
    pub(super) fn local_prediction(&self, xn: &[f64]) -> f64 {
        let n = self.c.len();
        let mut y = self.beta[n];
        for ((b, x), c) in self.beta[..n].iter().zip(&xn[..n]).zip(&self.c) {
            y += b * (x - c);
        }
        y
    }

    /// `x̃ᵀ P x̃` at the normalized input `xn` (no allocation: `xt` is scratch of length q).
    pub(super) fn leverage(&self, xn: &[f64], xt: &mut [f64]) -> f64 {
        let n = self.c.len();
        let q = n + 1;
        for j in 0..n {
            xt[j] = xn[j] - self.c[j];
        }
        xt[n] = 1.0;
        let xt = &xt[..q];
        xt.iter().zip(self.p.chunks_exact(q)).map(|(t, row)| t * dot(row, xt)).sum()
    }

    /// Checks a loaded field for a model of n inputs: every array of its length, every value
    /// finite, a positive metric factor `m` and metric `d`, positive learning rates, a
    /// symmetric P and R, counts ≥ 0 and λ in (0, 1].
    pub(super) fn check_loaded(&self, n: usize) -> Result<(), String> {
        let q = n + 1;
        let vectors: [(&str, &Vec<f64>, usize); 8] = [
            ("c", &self.c, n),
            ("m", &self.m, n),
            ("d", &self.d, n),
            ("alpha", &self.alpha, n),
            ("beta", &self.beta, q),
            ("p", &self.p, q * q),
            ("trace_h", &self.trace_h, q),
            ("trace_r", &self.trace_r, q * q),
        ];
        for (name, v, len) in vectors {
            if v.len() != len {
                return Err(format!("{name}: {} values, {len} expected for {n} inputs", v.len()));
            }
            if let Some(i) = v.iter().position(|v| !v.is_finite()) {
                return Err(format!("{name}[{i}] = {} is not finite", v[i]));
            }
        }
        for (name, v) in [("m", &self.m), ("d", &self.d), ("alpha", &self.alpha)] {
            if let Some(j) = v.iter().position(|v| *v <= 0.0) {
                return Err(format!("{name}[{j}] = {} is not positive", v[j]));
            }
        }
        for (name, a) in [("p", &self.p), ("trace_r", &self.trace_r)] {
            for i in 0..q {
                for j in 0..i {
                    if a[i * q + j] != a[j * q + i] {
                        return Err(format!("{name} is not symmetric at ({i}, {j})"));
                    }
                }
            }
        }
        for (name, v) in
            [("sum_w", self.sum_w), ("sum_e_cv2", self.sum_e_cv2), ("n_data", self.n_data)]
        {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v} is not finite and ≥ 0"));
            }
        }
        if !(self.lambda > 0.0 && self.lambda <= 1.0) {
            return Err(format!("lambda = {} is not in (0, 1]", self.lambda));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With λ = 1 and w = 1 throughout, RLS from a vague prior reproduces the batch
    /// least-squares fit of a line.
    #[test]
    fn rls_matches_batch_least_squares() {
        let mut f = Field::new(&[0.0], vec![1.0], 50.0, 0.0, 1e8, 1.0);
        let rule = Rule { tau_lambda: 0.0, final_lambda: 1.0, update_d: false, penalty: 0.0 };
        let (mut xt, mut px) = (vec![0.0; 2], vec![0.0; 2]);
        let xs = [-1.0, -0.5, 0.0, 0.3, 0.9, 1.4];
        let ys = [-1.1, 0.1, 0.9, 1.7, 2.6, 3.9];
        for (x, y) in xs.iter().zip(&ys) {
            f.update::<0>(&[*x], *y, 1.0, &rule, &mut xt, &mut px);
        }
        // Batch: slope = cov/var, intercept = ȳ − slope x̄.
        let n = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
        let slope = sxy / sxx;
        assert!((f.beta[0] - slope).abs() < 1e-6, "{} vs {slope}", f.beta[0]);
        assert!((f.beta[1] - (my - slope * mx)).abs() < 1e-6);
        assert!(f.trustworthy);
    }

    /// The leave-one-out cost of a batch with λ = 1: `J₁ = Σ w_i e_cv,i² / Σ w_i` with
    /// `e_cv,i = r_i / (1 − w_i x̃_iᵀ P x̃_i)`, `r_i = y_i − x̃_iᵀβ`, where β and P are the
    /// weighted least squares of all samples with the prior `P₀ = p0 · I`, `β₀ = 0` (one
    /// input, x̃ = [x, 1]). Returns J₁ with the field's statistics set to the batch's:
    /// W, E, P, β and the exact memory traces H and R.
    fn batch(xs: &[f64], ys: &[f64], ws: &[f64], p0: f64) -> (f64, Field) {
        let mut a = [1.0 / p0, 0.0, 0.0, 1.0 / p0];
        let mut b = [0.0; 2];
        for ((x, y), w) in xs.iter().zip(ys).zip(ws) {
            let t = [*x, 1.0];
            for i in 0..2 {
                b[i] += w * t[i] * y;
                for j in 0..2 {
                    a[i * 2 + j] += w * t[i] * t[j];
                }
            }
        }
        let det = a[0] * a[3] - a[1] * a[2];
        let p = vec![a[3] / det, -a[1] / det, -a[2] / det, a[0] / det];
        let beta = vec![p[0] * b[0] + p[1] * b[1], p[2] * b[0] + p[3] * b[1]];
        let mut f = Field::new(&[0.0], vec![1.0], 1.0, 0.0, p0, 1.0);
        f.p = p;
        f.beta = beta;
        let (mut sw, mut se) = (0.0, 0.0);
        for ((x, y), w) in xs.iter().zip(ys).zip(ws) {
            let t = [*x, 1.0];
            let r = y - dot(&f.beta, &t);
            let h = w * f.leverage(&[*x], &mut [0.0; 2]);
            let e_cv = r / (1.0 - h);
            sw += w;
            se += w * e_cv * e_cv;
            for i in 0..2 {
                f.trace_h[i] += w * t[i] * e_cv / (1.0 - h);
                for j in 0..2 {
                    f.trace_r[i * 2 + j] += w * w * e_cv * e_cv * t[i] * t[j] / (1.0 - h);
                }
            }
        }
        f.sum_w = sw;
        f.sum_e_cv2 = se;
        (se / sw, f)
    }

    /// `∂J₁/∂w` of the last sample, as [`Field::dj1_dw`] computes it from the statistics and
    /// memory traces, against central differences of the batch cost in that sample's
    /// weight. The paper's approximation leaves out one term, `2 w r² x̃ᵀPx̃ / ((1 − h)³ W)`
    /// (the derivative of the sample's own leverage); the test adds it back.
    #[test]
    fn dj1_dw_matches_finite_differences_of_the_cost() {
        let xs = [-0.9, -0.5, -0.2, 0.1, 0.3, 0.6, 0.8, 0.45];
        let ys = [0.2, -0.4, 0.5, 0.1, 0.9, 0.3, -0.2, 0.7];
        let ws = [0.3, 0.8, 0.5, 1.0, 0.9, 0.6, 0.2, 0.7];
        let k = xs.len() - 1;
        let (_, f) = batch(&xs, &ys, &ws, 1e3);
        let t = [xs[k], 1.0];
        let r = ys[k] - dot(&f.beta, &t);
        let px: Vec<f64> = f.p.chunks_exact(2).map(|row| dot(row, &t)).collect();
        let s = dot(&t, &px);
        let h = ws[k] * s;
        let e_cv = r / (1.0 - h);
        let own = 2.0 * ws[k] * r * r * s / ((1.0 - h).powi(3) * f.sum_w);
        let analytic = f.dj1_dw(e_cv, r, &px) + own;
        let eps = 1e-6;
        let cost = |wk: f64| {
            let mut w = ws;
            w[k] = wk;
            batch(&xs, &ys, &w, 1e3).0
        };
        let numeric = (cost(ws[k] + eps) - cost(ws[k] - eps)) / (2.0 * eps);
        assert!(
            (analytic - numeric).abs() < 1e-6 * numeric.abs().max(1.0),
            "analytic {analytic} vs numeric {numeric}"
        );
        // The term the approximation leaves out matters here: without it the two differ.
        assert!((analytic - own - numeric).abs() > 1e-3 * numeric.abs(), "{own}");
    }

    /// `∂J/∂m_j` = `∂J₁/∂w ∂w/∂m_j + (w/W) ∂J₂/∂m_j`: each factor against central
    /// differences of the activation and of the penalty in `m_j`, in two dimensions.
    #[test]
    fn dj_dm_matches_finite_differences() {
        let mut f = Field::new(&[0.1, -0.3], vec![20.0, 35.0], 1.0, 0.0, 1e4, 1.0);
        f.sum_w = 3.5;
        let xn = [0.25, -0.1];
        let activation = |m: &[f64]| {
            let q: f64 = (0..2).map(|j| (m[j] * (xn[j] - f.c[j])).powi(2)).sum();
            (-0.5 * q).exp()
        };
        let gamma = 0.3;
        let penalty = |m: &[f64]| gamma / 2.0 * m.iter().map(|m| m.powi(4)).sum::<f64>();
        let w = activation(&f.m);
        let eps = 1e-6;
        for j in 0..2 {
            let (mut up, mut down) = (f.m.clone(), f.m.clone());
            up[j] += eps;
            down[j] -= eps;
            let dw = (activation(&up) - activation(&down)) / (2.0 * eps);
            let dj2 = (penalty(&up) - penalty(&down)) / (2.0 * eps);
            let a = f.dj_dm(j, &xn, w, 1.0, 0.0);
            assert!((a - dw).abs() < 1e-7 * dw.abs().max(1e-3), "∂w/∂m_{j}: {a} vs {dw}");
            let b = f.dj_dm(j, &xn, w, 0.0, gamma);
            let want = w / f.sum_w * dj2;
            assert!((b - want).abs() < 1e-6 * want.abs(), "∂J₂/∂m_{j}: {b} vs {want}");
        }
    }

    /// With the metric adapted, every step keeps each `m_j` within a tenth of itself, so
    /// D stays positive definite even under large learning rates.
    #[test]
    fn metric_steps_keep_the_metric_positive() {
        let mut f = Field::new(&[0.0, 0.0], vec![25.0, 25.0], 1e6, 0.0, 1e4, 0.999);
        let rule = Rule { tau_lambda: 0.99, final_lambda: 0.9999, update_d: true, penalty: 1e-2 };
        let (mut xt, mut px) = (vec![0.0; 3], vec![0.0; 3]);
        let mut state = 5u64;
        let mut moved = 0;
        for _ in 0..5000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let a = (state >> 11) as f64 / (1u64 << 53) as f64 * 0.6 - 0.3;
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let b = (state >> 11) as f64 / (1u64 << 53) as f64 * 0.6 - 0.3;
            let w = (-0.5 * f.dist(&[a, b])).exp();
            if w > 0.001 {
                let before = f.m.clone();
                moved += usize::from(f.update::<0>(
                    &[a, b],
                    (8.0 * a).sin() + b,
                    w,
                    &rule,
                    &mut xt,
                    &mut px,
                ));
                for (m, m0) in f.m.iter().zip(&before) {
                    assert!(*m > 0.0 && (m - m0).abs() <= 0.1 * m0, "{m} from {m0}");
                }
            }
        }
        assert!(moved > 100, "{moved} metric steps");
        assert!(f.alpha.iter().all(|a| *a < 1e6), "learning rates halved: {:?}", f.alpha);
        assert!(f.check_loaded(2).is_ok());
    }
}

//! One RFWR receptive field: a Gaussian activation with a fixed diagonal metric and a full
//! local linear regression on `[x − c, 1]`, learned by recursive weighted least squares with
//! forgetting (Schaal & Atkeson, Neural Computation 10, 1998, Eqs. 8–9).

use serde::{Deserialize, Serialize};

/// One receptive field for n inputs; `q = n + 1` regression coefficients (the slopes on
/// `x − c`, then the intercept). `p` is q × q row-major and symmetric.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct Field {
    /// Centre, in normalized units.
    pub(super) c: Vec<f64>,
    /// Diagonal of the distance metric D, in normalized units (fixed at creation).
    pub(super) d: Vec<f64>,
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
    /// A fresh field at `c` (normalized units) with metric diagonal `d`, intercept `y`, zero
    /// slopes and `P = init_p · I`.
    pub(super) fn new(c: &[f64], d: Vec<f64>, y: f64, init_p: f64, init_lambda: f64) -> Self {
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
            d,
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
    /// `w`: with `x̃ = [xn − c, 1]` and the a-priori residual `e = y − βᵀx̃`,
    /// `P ← (P − P x̃ x̃ᵀ P / (λ/w + x̃ᵀ P x̃)) / λ` and `β ← β + w P x̃ e` (the new P).
    /// `xt` and `px` are scratch of length q. Then λ is annealed towards `final_lambda`.
    pub(super) fn update(
        &mut self,
        xn: &[f64],
        y: f64,
        w: f64,
        (tau_lambda, final_lambda): (f64, f64),
        xt: &mut [f64],
        px: &mut [f64],
    ) {
        let n = self.c.len();
        let q = n + 1;
        for j in 0..n {
            xt[j] = xn[j] - self.c[j];
        }
        xt[n] = 1.0;
        let e = y - dot(&self.beta, xt);
        let lam = self.lambda;
        for (v, row) in px.iter_mut().zip(self.p.chunks_exact(q)) {
            *v = dot(row, xt);
        }
        let denom = lam / w + dot(xt, px);
        let inv_lam = 1.0 / lam;
        for i in 0..q {
            for j in i..q {
                let v = (self.p[i * q + j] - px[i] * px[j] / denom) * inv_lam;
                // Written to both halves, so P stays exactly symmetric.
                self.p[i * q + j] = v;
                self.p[j * q + i] = v;
            }
        }
        // P_new x̃ = P_old x̃ / (w (λ/w + x̃ᵀ P_old x̃)), so w P_new x̃ = P_old x̃ / denom.
        let gain = 1.0 / denom;
        for (b, p) in self.beta.iter_mut().zip(px.iter()) {
            *b += gain * p * e;
        }
        self.sum_w = lam * self.sum_w + w;
        self.sum_e_cv2 = lam * self.sum_e_cv2 + w * e * e;
        self.n_data = lam * self.n_data + 1.0;
        if self.n_data > 2.0 * q as f64 {
            self.trustworthy = true;
        }
        self.lambda = tau_lambda * lam + final_lambda * (1.0 - tau_lambda);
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
    /// finite, a positive metric, a symmetric P, counts ≥ 0 and λ in (0, 1].
    pub(super) fn check_loaded(&self, n: usize) -> Result<(), String> {
        let q = n + 1;
        let vectors: [(&str, &Vec<f64>, usize); 4] =
            [("c", &self.c, n), ("d", &self.d, n), ("beta", &self.beta, q), ("p", &self.p, q * q)];
        for (name, v, len) in vectors {
            if v.len() != len {
                return Err(format!("{name}: {} values, {len} expected for {n} inputs", v.len()));
            }
            if let Some(i) = v.iter().position(|v| !v.is_finite()) {
                return Err(format!("{name}[{i}] = {} is not finite", v[i]));
            }
        }
        if let Some(j) = self.d.iter().position(|d| *d <= 0.0) {
            return Err(format!("d[{j}] = {} is not positive", self.d[j]));
        }
        for i in 0..q {
            for j in 0..i {
                if self.p[i * q + j] != self.p[j * q + i] {
                    return Err(format!("p is not symmetric at ({i}, {j})"));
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

#[inline]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With λ = 1 and w = 1 throughout, RLS from a vague prior reproduces the batch
    /// least-squares fit of a line.
    #[test]
    fn rls_matches_batch_least_squares() {
        let mut f = Field::new(&[0.0], vec![1.0], 0.0, 1e8, 1.0);
        let (mut xt, mut px) = (vec![0.0; 2], vec![0.0; 2]);
        let xs = [-1.0, -0.5, 0.0, 0.3, 0.9, 1.4];
        let ys = [-1.1, 0.1, 0.9, 1.7, 2.6, 3.9];
        for (x, y) in xs.iter().zip(&ys) {
            f.update(&[*x], *y, 1.0, (0.0, 1.0), &mut xt, &mut px);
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
}

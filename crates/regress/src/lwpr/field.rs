//! One LWPR receptive field: its Gaussian activation, the incremental PLS regression, the
//! gradient step on its distance metric and the growth of its projections (Vijayakumar,
//! D'Souza & Schaal, Neural Computation 17, 2005, with the reference library's safeguards).

use serde::{Deserialize, Serialize};

use super::LwprValidParams;
use crate::incremental::{by_input_dimension, dim, dot};

/// One receptive field. Projection r of the PLS regression occupies `[r·n, (r+1)·n)` of the
/// n × n arrays (`u`, `p`, `sxresyres`, `ssxres`): capacity for n projections is allocated up
/// front, so the field never reallocates. `m`, `d`, `alpha`, `b`, `h` are n × n row-major; `m`
/// is upper triangular.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct Field {
    pub(super) n_reg: usize,
    pub(super) trustworthy: bool,
    pub(super) c: Vec<f64>,
    pub(super) m: Vec<f64>,
    pub(super) d: Vec<f64>,
    pub(super) alpha: Vec<f64>,
    pub(super) b: Vec<f64>,
    pub(super) h: Vec<f64>,
    pub(super) beta0: f64,
    pub(super) mean_x: Vec<f64>,
    pub(super) var_x: Vec<f64>,
    pub(super) beta: Vec<f64>,
    pub(super) u: Vec<f64>,
    pub(super) p: Vec<f64>,
    pub(super) sxresyres: Vec<f64>,
    pub(super) ssxres: Vec<f64>,
    pub(super) ss2: Vec<f64>,
    pub(super) ssyres: Vec<f64>,
    pub(super) trace_h: Vec<f64>,
    pub(super) trace_r: Vec<f64>,
    pub(super) sum_w: Vec<f64>,
    pub(super) sum_e_cv2: Vec<f64>,
    pub(super) n_data: Vec<f64>,
    pub(super) lambda: Vec<f64>,
    pub(super) s: Vec<f64>,
    pub(super) sum_e2: f64,
    pub(super) ssp: f64,
    /// The local model as one linear map of the centred input, `yₖ = β₀ + slopeᵀ (x − mean_x)`,
    /// refreshed after every update so predictions need no PLS pass.
    pub(super) slope: Vec<f64>,
}

/// Scratch vectors of one update, allocated once per model.
#[derive(Clone, Debug, Default)]
pub(super) struct Workspace {
    pub(super) dx: Vec<f64>,
    pub(super) xmz: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) xres: Vec<f64>,
    pub(super) e_cv: Vec<f64>,
    pub(super) ok: Vec<bool>,
    pub(super) ps: Vec<f64>,
    pub(super) pse: Vec<f64>,
    pub(super) djdm: Vec<f64>,
    pub(super) ddjdmdm: Vec<f64>,
}

impl Workspace {
    pub(super) fn new(n: usize) -> Self {
        Self {
            dx: vec![0.0; n],
            xmz: vec![0.0; n],
            z: vec![0.0; n],
            xres: vec![0.0; n * n],
            e_cv: vec![0.0; n],
            ok: vec![false; n],
            ps: vec![0.0; n],
            pse: vec![0.0; n],
            djdm: vec![0.0; n * n],
            ddjdmdm: vec![0.0; n * n],
        }
    }
}

/// The step on element `k` of `M` (inlined into each copy of the update): `[alpha, b, h, m]`
/// are the field's learning rates, their logarithms, the meta-learning traces and `M`.
#[inline(always)]
fn metric_step(
    params: &LwprValidParams,
    k: usize,
    tm: f64,
    max_m: f64,
    djdm: &[f64],
    ddjdmdm: &[f64],
    [alpha, b, h, m]: [&mut [f64]; 4],
) {
    let djdm = djdm[k];
    if params.meta {
        // Incremental delta-bar-delta (Sutton 1992) on log learning rates, clipped.
        let aux = (params.meta_rate * tm * djdm * h[k]).clamp(-0.1, 0.1);
        b[k] = (b[k] - aux).clamp(-10.0, 10.0);
        let rate = b[k].exp();
        alpha[k] = rate;
        let decay = (1.0 - rate * ddjdmdm[k] * tm).max(0.0);
        h[k] = h[k] * decay - rate * tm * djdm;
    }
    let delta = alpha[k] * tm * djdm;
    if delta > 0.1 * max_m {
        alpha[k] *= 0.5;
    } else {
        m[k] -= delta;
    }
}

impl Field {
    /// A fresh field at `c` (normalized units) with offset `y`; metric from the model defaults
    /// or copied from `template` (library: a field born next to a trusted one inherits its metric).
    pub(super) fn new(
        n: usize,
        params: &LwprValidParams,
        c: &[f64],
        y: f64,
        template: Option<&Field>,
    ) -> Self {
        let (m, d, alpha, beta0, n_reg) = match template {
            Some(t) => (t.m.clone(), t.d.clone(), t.alpha.clone(), t.beta0, t.n_reg),
            None => {
                let mut m = vec![0.0; n * n];
                let mut d = vec![0.0; n * n];
                for j in 0..n {
                    m[j * n + j] = params.init_d.sqrt();
                    d[j * n + j] = params.init_d;
                }
                (m, d, vec![params.init_alpha; n * n], y, if n > 1 { 2 } else { 1 })
            }
        };
        let b = alpha.iter().map(|a| (a + 1e-10).ln()).collect();
        let mut u = vec![0.0; n * n];
        let mut p = vec![0.0; n * n];
        for r in 0..n_reg {
            u[r * n + r] = 1.0;
            p[r * n + r] = 1.0;
        }
        let per_reg = |init: f64| {
            let mut v = vec![0.0; n];
            v[..n_reg].fill(init);
            v
        };
        let mut field = Self {
            n_reg,
            trustworthy: false,
            c: c.to_vec(),
            m,
            d,
            alpha,
            b,
            h: vec![0.0; n * n],
            beta0,
            mean_x: vec![0.0; n],
            var_x: vec![0.0; n],
            beta: vec![0.0; n],
            u,
            p,
            sxresyres: vec![0.0; n * n],
            ssxres: vec![0.0; n * n],
            ss2: per_reg(params.init_s2),
            ssyres: vec![0.0; n],
            trace_h: vec![0.0; n],
            trace_r: vec![0.0; n],
            sum_w: per_reg(1e-10),
            sum_e_cv2: vec![0.0; n],
            n_data: per_reg(1e-10),
            lambda: per_reg(params.init_lambda),
            s: vec![0.0; n],
            sum_e2: 0.0,
            ssp: 0.0,
            slope: vec![0.0; n],
        };
        field.refresh_slope::<0>(n);
        field
    }

    /// Projections used for prediction: the newest one only after it has seen 2n samples.
    #[inline]
    pub(super) fn n_used(&self, n: usize) -> usize {
        if self.n_data[self.n_reg - 1] <= 2.0 * n as f64 { self.n_reg - 1 } else { self.n_reg }
    }

    /// The diagonal of the distance metric D (n × n).
    pub(super) fn metric_diagonal(&self, n: usize) -> impl Iterator<Item = f64> + '_ {
        (0..n).map(move |j| self.d[j * n + j])
    }

    /// `(x − c)ᵀ D (x − c)` for normalized `xn`.
    #[inline]
    pub(super) fn dist(&self, xn: &[f64], n: usize, diag_only: bool) -> f64 {
        if diag_only {
            (0..n).map(|j| self.d[j * n + j] * (xn[j] - self.c[j]).powi(2)).sum()
        } else {
            let mut q = 0.0;
            for i in 0..n {
                let xi = xn[i] - self.c[i];
                let row = &self.d[i * n..(i + 1) * n];
                let mut acc = 0.0;
                for j in 0..n {
                    acc += row[j] * (xn[j] - self.c[j]);
                }
                q += xi * acc;
            }
            q
        }
    }

    /// One sample with activation `w > 0.001`: means, PLS regression, distance metric,
    /// projection growth, then the data counts and forgetting factors (library order).
    pub(super) fn update(
        &mut self,
        params: &LwprValidParams,
        n: usize,
        ws: &mut Workspace,
        xn: &[f64],
        y: f64,
        w: f64,
    ) {
        // One copy per small input dimension (also of the loops over projections).
        by_input_dimension!(n => self.update_n::<N>(params, n, ws, xn, y, w))
    }

    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    pub(super) fn update_n<const N: usize>(
        &mut self,
        params: &LwprValidParams,
        n: usize,
        ws: &mut Workspace,
        xn: &[f64],
        y: f64,
        w: f64,
    ) {
        let n = dim::<N>(n);
        let swl = self.sum_w[0] * self.lambda[0];
        let inv = 1.0 / (swl + w);
        let (xn, xmz) = (&xn[..n], &mut ws.xmz[..n]);
        let (mean_x, var_x) = (&mut self.mean_x[..n], &mut self.var_x[..n]);
        for i in 0..n {
            let mx = (swl * mean_x[i] + w * xn[i]) * inv;
            mean_x[i] = mx;
            let d = xn[i] - mx;
            xmz[i] = d;
            var_x[i] = (swl * var_x[i] + w * d * d) * inv;
        }
        self.beta0 = (swl * self.beta0 + w * y) * inv;
        let ymz = y - self.beta0;

        let (e_cv, e) = self.update_regression::<N>(n, ws, ymz, w);
        if params.update_d {
            self.update_metric::<N>(params, n, ws, xn, w, e_cv, e);
        }
        self.check_add_projection::<N>(params, n);
        let (n_data, lambda) = (&mut self.n_data[..n], &mut self.lambda[..n]);
        for r in 0..self.n_reg.min(n) {
            n_data[r] = n_data[r] * lambda[r] + 1.0;
            lambda[r] =
                params.tau_lambda * lambda[r] + params.final_lambda * (1.0 - params.tau_lambda);
        }
        self.refresh_slope::<N>(n);
    }

    /// Incremental PLS (2005 paper, Table 3): returns the leave-one-out error of the
    /// projections used for prediction and the error after the update.
    #[inline(always)]
    fn update_regression<const N: usize>(
        &mut self,
        n: usize,
        ws: &mut Workspace,
        y: f64,
        w: f64,
    ) -> (f64, f64) {
        let n = dim::<N>(n);
        // `n_reg ≤ n` always; saying so lets the specialized copies drop bounds checks.
        let r_all = self.n_reg.min(n);
        // Exactly sized views: in a specialized copy every index below is provably in bounds.
        let nn = n * n;
        let (u, p) = (&mut self.u[..nn], &mut self.p[..nn]);
        let (sxresyres, ssxres) = (&mut self.sxresyres[..nn], &mut self.ssxres[..nn]);
        let (s, beta, sum_w, lambda) =
            (&mut self.s[..n], &mut self.beta[..n], &mut self.sum_w[..n], &self.lambda[..n]);
        let (ss2, ssyres) = (&mut self.ss2[..n], &mut self.ssyres[..n]);
        let (xres, e_cv_all) = (&mut ws.xres[..nn], &mut ws.e_cv[..n]);
        let (xmz, z_new) = (&ws.xmz[..n], &mut ws.z[..n]);
        // Residual inputs before each projection, with the current (old) directions.
        xres[..n].copy_from_slice(xmz);
        for j in 0..r_all {
            let (head, tail) = xres.split_at_mut((j + 1) * n);
            let z = &head[j * n..];
            let sj = dot(&u[j * n..(j + 1) * n], z);
            s[j] = sj;
            if j + 1 < r_all {
                let pj = &p[j * n..(j + 1) * n];
                for ((next, zi), pi) in tail[..n].iter_mut().zip(z).zip(pj) {
                    *next = zi - pi * sj;
                }
            }
        }
        let mut acc = 0.0;
        for j in 0..r_all {
            acc += beta[j] * s[j];
            sum_w[j] = sum_w[j] * lambda[j] + w;
            e_cv_all[j] = y - acc;
        }
        let mut ws2_ss2 = 0.0;
        for j in 0..r_all {
            let ytarget = if j == 0 { y } else { e_cv_all[j - 1] };
            let lam = lambda[j];
            // The projection directions forget more slowly than the regressions on them.
            let lam_slow = 0.9 + 0.1 * lam;
            let wy = w * ytarget;
            let z = &xres[j * n..(j + 1) * n];
            let sx = &mut sxresyres[j * n..(j + 1) * n];
            let mut norm2 = 0.0;
            for (sxi, zi) in sx.iter_mut().zip(z) {
                *sxi = *sxi * lam_slow + wy * zi;
                norm2 += *sxi * *sxi;
            }
            if norm2 > 1e-24 {
                let inv = 1.0 / norm2.sqrt();
                for (ui, sxi) in u[j * n..(j + 1) * n].iter_mut().zip(sx.iter()) {
                    *ui = sxi * inv;
                }
            }
            let wsj = w * s[j];
            ss2[j] = lam * ss2[j] + s[j] * wsj;
            ssyres[j] = lam * ssyres[j] + ytarget * wsj;
            let inv_ss2 = 1.0 / ss2[j];
            beta[j] = ssyres[j] * inv_ss2;
            let ssx = &mut ssxres[j * n..(j + 1) * n];
            let pj = &mut p[j * n..(j + 1) * n];
            for ((q, pp), zi) in ssx.iter_mut().zip(pj.iter_mut()).zip(z) {
                *q = lam * *q + wsj * zi;
                *pp = *q * inv_ss2;
            }
            ws2_ss2 += wsj * wsj * inv_ss2;
        }
        self.ssp = lambda[r_all - 1] * self.ssp + ws2_ss2;

        // Projections with the updated directions.
        z_new.copy_from_slice(xmz);
        for j in 0..r_all {
            let sj = dot(&u[j * n..(j + 1) * n], z_new);
            s[j] = sj;
            if j + 1 < r_all {
                for (zi, pi) in z_new.iter_mut().zip(&p[j * n..(j + 1) * n]) {
                    *zi -= pi * sj;
                }
            }
        }
        let r_used = self.n_used(n);
        let s = &self.s[..n];
        let ypred: f64 = (0..r_used).map(|j| self.beta[j] * s[j]).sum();
        let e_cv = if r_used == 0 { y } else { e_cv_all[r_used - 1] };
        let e = y - ypred;
        if self.n_data[0] * (1.0 - lambda[0]) > 0.1 {
            self.sum_e2 = self.sum_e2 * lambda[r_all - 1] + w * e * e;
            let sum_e_cv2 = &mut self.sum_e_cv2[..n];
            for j in 0..r_all {
                sum_e_cv2[j] = sum_e_cv2[j] * lambda[j] + w * e_cv_all[j] * e_cv_all[j];
            }
        }
        if self.n_data[0] > 2.0 * n as f64 {
            self.trustworthy = true;
        }
        (e_cv, e)
    }

    /// One gradient step on `M` for the penalized leave-one-out cost (2005 paper, Eqs. 3.1,
    /// 3.2 and Table 4), with the library's safeguards: only projections that have seen enough
    /// data contribute, a transient multiplier damps steps while the cost is still being
    /// estimated, and an element whose step would exceed a tenth of `max |M|` is not moved but
    /// has its learning rate halved.
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    #[inline(always)]
    fn update_metric<const N: usize>(
        &mut self,
        params: &LwprValidParams,
        n: usize,
        ws: &mut Workspace,
        xn: &[f64],
        w: f64,
        e_cv: f64,
        e: f64,
    ) {
        let n = dim::<N>(n);
        // `n_reg ≤ n` always; saying so lets the specialized copies drop bounds checks.
        let r_all = self.n_reg.min(n);
        // Exactly sized views: in a specialized copy every index below is provably in bounds.
        let nn = n * n;
        let (s, ss2, sum_w, sum_e_cv2) =
            (&self.s[..n], &self.ss2[..n], &self.sum_w[..n], &self.sum_e_cv2[..n]);
        let (n_data, lambda) = (&self.n_data[..n], &self.lambda[..n]);
        let (trace_h, trace_r) = (&mut self.trace_h[..n], &mut self.trace_r[..n]);
        let (m, d, c) = (&mut self.m[..nn], &mut self.d[..nn], &self.c[..n]);
        let (alpha, b, hm) = (&mut self.alpha[..nn], &mut self.b[..nn], &mut self.h[..nn]);
        let (ok, ps_all, pse_all) = (&mut ws.ok[..n], &mut ws.ps[..n], &mut ws.pse[..n]);
        let (dx, djdm, ddjdmdm) = (&mut ws.dx[..n], &mut ws.djdm[..nn], &mut ws.ddjdmdm[..nn]);
        let xn = &xn[..n];
        let lam0 = lambda[0];
        for r in 0..r_all {
            ok[r] = n_data[r] * (1.0 - lam0) > 0.1;
        }
        if !ok[0] {
            return;
        }
        let penalty = params.penalty / n as f64;
        let e2 = e * e;
        let e_cv2 = e_cv * e_cv;
        let mut h = 0.0;
        for r in 0..r_all {
            if ok[r] {
                h += s[r] * s[r] / ss2[r];
            }
        }
        h *= w;
        let big_w = sum_w[0];
        let big_e = if r_all == 1 {
            sum_e_cv2[0]
        } else if n_data[r_all - 1] > 2.0 * n as f64 {
            sum_e_cv2[r_all - 1]
        } else {
            sum_e_cv2[r_all - 2]
        };
        let mut tm = self.sum_e2 / (big_e + 1e-10);
        tm *= tm;
        tm *= tm;
        let tm = tm.min(1.0);

        let mut dj1dw = -big_e / big_w + e_cv2;
        for r in 0..r_all {
            if ok[r] {
                let ps = s[r] / ss2[r];
                let pse = e * ps;
                ps_all[r] = ps;
                pse_all[r] = pse;
                dj1dw -= 2.0 * pse * trace_h[r] + 2.0 * ps * ps * trace_r[r];
            } else {
                ps_all[r] = 0.0;
                pse_all[r] = 0.0;
            }
        }
        dj1dw /= big_w;
        let ddj1dwdw = if params.meta {
            let spse: f64 = (0..r_all).map(|r| s[r] * pse_all[r]).sum();
            let mut v = 2.0 * (e2 * h / w - e_cv2 / big_w) + big_e / (big_w * big_w);
            for r in 0..r_all {
                v += 4.0 * (pse_all[r] / big_w + ps_all[r] * spse) * trace_h[r];
            }
            v / big_w
        } else {
            0.0
        };
        let ww = w / big_w;
        let dwdq = -0.5 * w;
        let ddwdqdq = 0.25 * w;
        let pen2 = 2.0 * penalty;
        for ((dxi, x), ci) in dx.iter_mut().zip(xn).zip(c) {
            *dxi = x - ci;
        }

        // dJ/dM (and the curvature for meta-learning) on the free elements of M.
        let mut max_m: f64 = 0.0;
        if params.diag_only {
            for j in 0..n {
                let k = j * n + j;
                max_m = max_m.max(m[k].abs());
                let aux = 2.0 * m[k];
                let dqdm = dx[j] * dx[j] * aux;
                let dwdm = dqdm * dwdq;
                djdm[k] = ww * pen2 * d[k] * aux + dwdm * dj1dw;
                if params.meta {
                    let ddwdmdm = ddwdqdq * dqdm * dqdm + 2.0 * dwdq * dx[j] * dx[j];
                    let ddj2 = pen2 * (2.0 * d[k] + aux * aux);
                    ddjdmdm[k] = ww * ddj2 + ddwdmdm * dj1dw + dwdm * dwdm * ddj1dwdw;
                }
            }
        } else {
            for a in 0..n {
                for mm in a..n {
                    let mut dq = 0.0;
                    let mut sum_aux = 0.0;
                    let mut sum_aux1 = 0.0;
                    for i in a..n {
                        let m_ai = m[a * n + i];
                        dq += dx[i] * m_ai;
                        sum_aux += d[i * n + mm] * m_ai;
                        sum_aux1 += if i == mm { 2.0 * m_ai * m_ai } else { m_ai * m_ai };
                    }
                    let k = a * n + mm;
                    max_m = max_m.max(m[k].abs());
                    let dqdm = 2.0 * dx[mm] * dq;
                    let dwdm = dqdm * dwdq;
                    djdm[k] = ww * 2.0 * pen2 * sum_aux + dwdm * dj1dw;
                    if params.meta {
                        let ddwdmdm = ddwdqdq * dqdm * dqdm + 2.0 * dwdq * dx[mm] * dx[mm];
                        let ddj2 = 2.0 * pen2 * (d[mm * n + mm] + sum_aux1);
                        ddjdmdm[k] = ww * ddj2 + ddwdmdm * dj1dw + dwdm * dwdm * ddj1dwdw;
                    }
                }
            }
        }

        if params.diag_only {
            for j in 0..n {
                metric_step(params, j * n + j, tm, max_m, djdm, ddjdmdm, [alpha, b, hm, m]);
                d[j * n + j] = m[j * n + j] * m[j * n + j];
            }
        } else {
            for a in 0..n {
                for mm in a..n {
                    metric_step(params, a * n + mm, tm, max_m, djdm, ddjdmdm, [alpha, b, hm, m]);
                }
            }
            for i in 0..n {
                for j in i..n {
                    let v: f64 = (0..=i).map(|k| m[k * n + i] * m[k * n + j]).sum();
                    d[i * n + j] = v;
                    d[j * n + i] = v;
                }
            }
        }

        // Memory traces of the leave-one-out cost, after the step, from trusted projections.
        for r in 0..r_all {
            if ok[r] {
                let lam = lambda[r];
                trace_h[r] = lam * trace_h[r] + (w / (1.0 - h)) * s[r] * e_cv * tm;
                trace_r[r] = lam * trace_r[r] + (w * w * e_cv2 / (1.0 - h)) * s[r] * s[r] * tm;
            }
        }
    }

    /// Adds a projection when the newest one reduced the leave-one-out error below
    /// `add_threshold` times that of the one before, with enough data behind both.
    #[inline(always)]
    fn check_add_projection<const N: usize>(&mut self, params: &LwprValidParams, n: usize) {
        let n = dim::<N>(n);
        let r = self.n_reg;
        if r >= n {
            return;
        }
        let mse_r = self.sum_e_cv2[r - 1] / self.sum_w[r - 1] + 1e-10;
        let mse_r1 = self.sum_e_cv2[r - 2] / self.sum_w[r - 2] + 1e-10;
        if mse_r < params.add_threshold * mse_r1
            && self.n_data[r - 1] > 0.99 * self.n_data[0]
            && self.n_data[r - 1] * (1.0 - self.lambda[r - 1]) > 0.5
        {
            let span = r * n..(r + 1) * n;
            for v in [&mut self.u, &mut self.p, &mut self.sxresyres, &mut self.ssxres] {
                v[span.clone()].fill(0.0);
            }
            self.u[r * n + r] = 1.0;
            self.p[r * n + r] = 1.0;
            self.beta[r] = 0.0;
            self.ss2[r] = params.init_s2;
            self.ssyres[r] = 0.0;
            self.trace_h[r] = 0.0;
            self.trace_r[r] = 0.0;
            self.sum_w[r] = 1e-10;
            self.sum_e_cv2[r] = 0.0;
            self.n_data[r] = 0.0;
            self.lambda[r] = params.init_lambda;
            self.s[r] = 0.0;
            self.ssp = 0.0;
            self.n_reg = r + 1;
        }
    }

    /// Collapses the used projections into one slope: with `z₁ = x − mean_x`,
    /// `s_r = u_rᵀ z_r`, `z_{r+1} = z_r − p_r s_r`, the local prediction `Σ β_r s_r` is linear
    /// in `z₁` with gradient `v₁`, `v_r = v_{r+1} + u_r (β_r − p_rᵀ v_{r+1})`.
    #[inline(always)]
    fn refresh_slope<const N: usize>(&mut self, n: usize) {
        let n = dim::<N>(n);
        let r_used = self.n_used(n).min(n);
        let (u, p, beta) = (&self.u[..n * n], &self.p[..n * n], &self.beta[..n]);
        let slope = &mut self.slope[..n];
        slope.fill(0.0);
        for r in (0..r_used).rev() {
            let ur = &u[r * n..(r + 1) * n];
            let pv = dot(&p[r * n..(r + 1) * n], slope);
            let coef = beta[r] - pv;
            for (v, ui) in slope.iter_mut().zip(ur) {
                *v += ui * coef;
            }
        }
    }
}

impl Field {
    /// The local model's prediction at the normalized input `xn`.
    #[inline]
    pub(super) fn local_prediction(&self, xn: &[f64]) -> f64 {
        let mut yk = self.beta0;
        for ((s, x), m) in self.slope.iter().zip(xn).zip(&self.mean_x) {
            yk += s * (x - m);
        }
        yk
    }

    /// Checks a loaded field for a model of `n` inputs: every array of its length, every
    /// value finite, the projection count in range, the statistics that are divided by
    /// positive, and the distance metric `D` the product `MᵀM` of its factor (its diagonal when
    /// `diag_only`, which is all the activation reads then).
    pub(super) fn check_loaded(&self, n: usize, diag_only: bool) -> Result<(), String> {
        let vectors: [(&str, &Vec<f64>, usize); 23] = [
            ("c", &self.c, n),
            ("m", &self.m, n * n),
            ("d", &self.d, n * n),
            ("alpha", &self.alpha, n * n),
            ("b", &self.b, n * n),
            ("h", &self.h, n * n),
            ("mean_x", &self.mean_x, n),
            ("var_x", &self.var_x, n),
            ("beta", &self.beta, n),
            ("u", &self.u, n * n),
            ("p", &self.p, n * n),
            ("sxresyres", &self.sxresyres, n * n),
            ("ssxres", &self.ssxres, n * n),
            ("ss2", &self.ss2, n),
            ("ssyres", &self.ssyres, n),
            ("trace_h", &self.trace_h, n),
            ("trace_r", &self.trace_r, n),
            ("sum_w", &self.sum_w, n),
            ("sum_e_cv2", &self.sum_e_cv2, n),
            ("n_data", &self.n_data, n),
            ("lambda", &self.lambda, n),
            ("s", &self.s, n),
            ("slope", &self.slope, n),
        ];
        for (name, v, len) in vectors {
            if v.len() != len {
                return Err(format!("{name}: {} values, {len} expected for {n} inputs", v.len()));
            }
            if let Some(i) = v.iter().position(|v| !v.is_finite()) {
                return Err(format!("{name}[{i}] = {} is not finite", v[i]));
            }
        }
        for (name, v) in [("beta0", self.beta0), ("sum_e2", self.sum_e2), ("ssp", self.ssp)] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} is not finite"));
            }
        }
        // A field of two or more inputs starts with two projections, and the growth test
        // compares the last two; one input allows one.
        let min_reg = n.min(2);
        if !(min_reg..=n).contains(&self.n_reg) {
            return Err(format!("{} projections, not {min_reg} to {n}", self.n_reg));
        }
        for r in 0..self.n_reg {
            if !(self.ss2[r] > 0.0 && self.sum_w[r] > 0.0 && self.n_data[r] >= 0.0) {
                return Err(format!(
                    "projection {r}: ss2 and sum_w must be > 0 and n_data ≥ 0, found {}, {}, {}",
                    self.ss2[r], self.sum_w[r], self.n_data[r]
                ));
            }
            if !(self.lambda[r] > 0.0 && self.lambda[r] <= 1.0) {
                return Err(format!(
                    "projection {r}: lambda = {} is not in (0, 1]",
                    self.lambda[r]
                ));
            }
        }
        metric_is_gram_of_factor(&self.d, &self.m, n, diag_only)
    }
}

/// Whether the metric `d` is `mᵀm` for its upper-triangular factor `m`, to the rounding of
/// the sums that form it (the diagonal alone when `diag_only`, which is all the activation
/// reads then). That is how training forms `d`, so it holds for every trained field, and
/// it makes `d` positive semi-definite: every activation lies in (0, 1]. Positive
/// definiteness is not required: the gradient step may drive an entry of `m` to zero (a
/// field that no longer narrows along that input), as in the reference library.
fn metric_is_gram_of_factor(d: &[f64], m: &[f64], n: usize, diag_only: bool) -> Result<(), String> {
    // Each entry is a sum of at most n products, each rounded: n + 1 roundings of the
    // sum of magnitudes bound the difference (a field's initial metric is init_d against
    // sqrt(init_d)², one rounding apart).
    let slack = (n as f64 + 1.0) * f64::EPSILON;
    for i in 0..n {
        for j in i..n {
            if diag_only && i != j {
                continue;
            }
            let (exact, magnitude) = if diag_only {
                let v = m[i * n + i] * m[i * n + i];
                (v, v)
            } else {
                (0..=i).fold((0.0, 0.0), |(sum, mag), k| {
                    let v = m[k * n + i] * m[k * n + j];
                    (sum + v, mag + v.abs())
                })
            };
            let (dij, dji) = (d[i * n + j], d[j * n + i]);
            if dij != dji || (dij - exact).abs() > slack * magnitude.max(dij.abs()) {
                return Err(format!(
                    "d[{i}][{j}] = {dij} is not the metric of its factor m (mᵀm gives {exact}{}): \
                     the metric must be mᵀm, positive semi-definite",
                    if dij != dji { format!(", and d[{j}][{i}] = {dji}") } else { String::new() }
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_metric_must_be_the_gram_matrix_of_its_factor() {
        // Full: m = [[2, 1], [0, 3]] gives d = [[4, 2], [2, 10]].
        let m = [2.0, 1.0, 0.0, 3.0];
        assert!(metric_is_gram_of_factor(&[4.0, 2.0, 2.0, 10.0], &m, 2, false).is_ok());
        // A singular factor is a valid, positive semi-definite metric.
        let singular = [2.0, 0.0, 0.0, 0.0];
        assert!(metric_is_gram_of_factor(&[4.0, 0.0, 0.0, 0.0], &singular, 2, false).is_ok());
        assert!(metric_is_gram_of_factor(&[4.0, 0.0, 0.0, 0.0], &singular, 2, true).is_ok());
        // Not symmetric, not mᵀm, or indefinite: refused, naming the entry.
        let e = metric_is_gram_of_factor(&[4.0, 2.0, 2.5, 10.0], &m, 2, false).unwrap_err();
        assert!(e.contains("d[0][1] = 2") && e.contains("d[1][0] = 2.5"), "{e}");
        let e = metric_is_gram_of_factor(&[4.0, 2.0, 2.0, -1.0], &m, 2, false).unwrap_err();
        assert!(e.contains("d[1][1] = -1") && e.contains("gives 10"), "{e}");
        // Diagonal: init_d against sqrt(init_d)² is one rounding apart and accepted.
        let init_d = 50.0_f64;
        let root = init_d.sqrt();
        assert!(metric_is_gram_of_factor(&[init_d], &[root], 1, true).is_ok());
        assert!(metric_is_gram_of_factor(&[init_d * 1.001], &[root], 1, true).is_err());
    }
}

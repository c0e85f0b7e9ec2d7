//! Locally weighted projection regression (LWPR): Vijayakumar & Schaal (ICML 2000), the full
//! incremental algorithm of Vijayakumar, D'Souza & Schaal (Neural Computation 17, 2005), with
//! the defaults and safety heuristics of the reference library (Klanke, Vijayakumar & Schaal,
//! JMLR 9, 2008).
//!
//! A model is a growing set of receptive fields. Field k has a centre `c_k`, a distance metric
//! `D_k = M_kᵀ M_k` (learned through its upper-triangular Cholesky factor `M_k`, or only its
//! diagonal), the Gaussian activation `w_k = exp(−½ (x − c_k)ᵀ D_k (x − c_k))` and a local
//! partial-least-squares (PLS) regression with `R_k` projections that grows while a further
//! projection halves the leave-one-out error. The prediction is the activation-weighted mean
//! of the trusted local predictions (2005 paper, Eq. 2.1).
//!
//! ```
//! use forcegen_regress::{FitOrder, Lwpr, LwprParams, Predict};
//!
//! // y = sin(2x) on [-2, 2], 200 samples, 10 shuffled epochs.
//! let xs: Vec<f64> = (0..200).map(|i| -2.0 + 4.0 * i as f64 / 199.0).collect();
//! let ys: Vec<f64> = xs.iter().map(|x| (2.0 * x).sin()).collect();
//! let x = faer::Mat::from_fn(xs.len(), 1, |i, _| xs[i]);
//! let mut model = Lwpr::new(LwprParams::default(), 1)?;
//! model.fit(x.as_ref(), &ys, 10, FitOrder::Shuffled { seed: 0, stream: 0 })?;
//! assert!((model.predict(&[0.5]) - 1.0f64.sin()).abs() < 0.05);
//! let (_, confidence) = model.predict_with_confidence(&[0.5]);
//! assert!(confidence > 0.0 && confidence < 0.5);
//! # Ok::<(), forcegen_regress::Error>(())
//! ```

use faer::MatRef;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Error, Predict, Result, check_query, check_xy};

/// A field is updated by a sample only when its activation exceeds this (library constant).
const W_UPDATE: f64 = 0.001;

/// Number of epochs of the paper's LWPR baseline ([`fit_lwpr_baseline`]).
pub const BASELINE_EPOCHS: usize = 10;

/// Hyperparameters of LWPR. [`Default`] gives the reference library's defaults.
///
/// Units: every input is divided by its `norm_in` entry before anything else, so `init_d`
/// is in units of `1 / norm_in²`; the output is used as given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LwprParams {
    /// Initial distance metric of a new field, `D = init_d · I` (> 0; default 25).
    pub init_d: f64,
    /// Initial learning rate of every element of `M` (> 0; default 50).
    pub init_alpha: f64,
    /// A new field is created at a sample that activates no field above this ((0, 1); default 0.1).
    pub w_gen: f64,
    /// When two fields are both activated above this, the wider one is pruned (> `w_gen`;
    /// default 1.0, which never happens because activations are ≤ 1).
    pub w_prune: f64,
    /// Weight γ of the penalty `γ/n Σ D_ij²` that keeps fields from shrinking (≥ 0; default 1e-6).
    pub penalty: f64,
    /// Learn only the diagonal of `D` (default true).
    pub diag_only: bool,
    /// Learn `D` by gradient descent on the leave-one-out cost (default true).
    pub update_d: bool,
    /// Adapt the learning rates by incremental delta-bar-delta meta-learning (default false).
    pub meta: bool,
    /// Meta-learning rate (> 0; default 250).
    pub meta_rate: f64,
    /// Initial forgetting factor λ of a field's statistics ((0, 1]; default 0.999).
    pub init_lambda: f64,
    /// Final forgetting factor ((0, 1]; default 0.99999).
    pub final_lambda: f64,
    /// Annealing rate: `λ ← τ λ + (1 − τ) final_lambda` after each update ([0, 1); default 0.9999).
    pub tau_lambda: f64,
    /// Initial weighted variance of a new projection (> 0; default 1e-10).
    pub init_s2: f64,
    /// A projection is added when the last one's error ratio falls below this (> 0; default 0.5).
    pub add_threshold: f64,
    /// Per-input divisors applied to every input (each > 0). Empty means all 1; a single value
    /// applies to every input; otherwise one per input.
    pub norm_in: Vec<f64>,
    /// Fields activated at or below this are left out of a prediction ([0, 1); default 0.001).
    pub cutoff: f64,
}

impl Default for LwprParams {
    fn default() -> Self {
        Self {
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
        }
    }
}

fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Error {
    Error::InvalidParameter { name, value: value.to_string(), reason: reason.into() }
}

impl LwprParams {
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
    ];

    /// The same parameters with the given input divisors (see [`LwprParams::norm_in`]).
    pub fn with_norm_in(mut self, norm_in: Vec<f64>) -> Self {
        self.norm_in = norm_in;
        self
    }

    /// The population standard deviation of every column of `x` (n × p), 1 for a constant
    /// column: the `norm_in` that puts `init_d` in z-units, as the library's documentation
    /// advises and the paper's baseline uses.
    pub fn std_norm_in(x: MatRef<'_, f64>) -> Vec<f64> {
        let n = x.nrows().max(1) as f64;
        (0..x.ncols())
            .map(|j| {
                let mean = (0..x.nrows()).map(|i| x[(i, j)]).sum::<f64>() / n;
                let var = (0..x.nrows()).map(|i| (x[(i, j)] - mean).powi(2)).sum::<f64>() / n;
                let sd = var.sqrt();
                if sd.is_finite() && sd > 1e-12 * (1.0 + mean.abs()) { sd } else { 1.0 }
            })
            .collect()
    }

    /// Sets one parameter from text: numbers as Rust parses them, booleans as `true`/`false`,
    /// `norm_in` as one number or a comma-separated list. The value is checked against the
    /// parameter's domain.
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
        match name {
            "init_d" => self.init_d = num(value)?,
            "init_alpha" => self.init_alpha = num(value)?,
            "w_gen" => self.w_gen = num(value)?,
            "w_prune" => self.w_prune = num(value)?,
            "penalty" => self.penalty = num(value)?,
            "diag_only" => self.diag_only = flag(value)?,
            "update_d" => self.update_d = flag(value)?,
            "meta" => self.meta = flag(value)?,
            "meta_rate" => self.meta_rate = num(value)?,
            "init_lambda" => self.init_lambda = num(value)?,
            "final_lambda" => self.final_lambda = num(value)?,
            "tau_lambda" => self.tau_lambda = num(value)?,
            "init_s2" => self.init_s2 = num(value)?,
            "add_threshold" => self.add_threshold = num(value)?,
            "norm_in" => self.norm_in = value.split(',').map(num).collect::<Result<_>>()?,
            _ => self.cutoff = num(value)?,
        }
        self.check_domains()
    }

    /// Checks every parameter against its domain (not the length of `norm_in`).
    fn check_domains(&self) -> Result<()> {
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
        Ok(())
    }

    /// Full check for a model with `n_in` inputs; returns the per-input reciprocals of `norm_in`.
    fn validate(&self, n_in: usize) -> Result<Vec<f64>> {
        if n_in == 0 {
            return Err(Error::DimensionMismatch {
                what: "number of LWPR inputs".into(),
                expected: 1,
                found: 0,
            });
        }
        self.check_domains()?;
        match self.norm_in.len() {
            0 => Ok(vec![1.0; n_in]),
            1 => Ok(vec![1.0 / self.norm_in[0]; n_in]),
            len if len == n_in => Ok(self.norm_in.iter().map(|v| 1.0 / v).collect()),
            len => Err(Error::DimensionMismatch {
                what: "entries of norm_in (one per input, or one for all)".into(),
                expected: n_in,
                found: len,
            }),
        }
    }
}

/// The order in which [`LwprModel::fit`] presents the rows in each epoch.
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

/// Entry point: `Lwpr::new(params, n_inputs)` returns an empty model to train incrementally.
#[derive(Clone, Copy, Debug)]
pub struct Lwpr;

impl Lwpr {
    /// An empty LWPR model for `n_inputs` inputs and one output, after checking `params`.
    // `Lwpr` is only the entry point; the model is a separate type, as for the other methods.
    #[allow(clippy::new_ret_no_self)]
    pub fn new(params: LwprParams, n_inputs: usize) -> Result<LwprModel> {
        let inv_norm = params.validate(n_inputs)?;
        let dist_bound = if params.cutoff > 0.0 {
            -2.0 * params.cutoff.ln() * (1.0 + 1e-12)
        } else {
            f64::INFINITY
        };
        Ok(LwprModel {
            n_in: n_inputs,
            inv_norm,
            dist_bound,
            rfs: Vec::new(),
            n_updates: 0,
            n_pruned: 0,
            ws: Workspace::new(n_inputs),
            params,
        })
    }
}

/// One receptive field. Projection r of the PLS regression occupies `[r·n, (r+1)·n)` of the
/// n × n arrays (`u`, `p`, `sxresyres`, `ssxres`): capacity for n projections is allocated up
/// front, so the field never reallocates. `m`, `d`, `alpha`, `b`, `h` are n × n row-major; `m`
/// is upper triangular.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Field {
    n_reg: usize,
    trustworthy: bool,
    c: Vec<f64>,
    m: Vec<f64>,
    d: Vec<f64>,
    alpha: Vec<f64>,
    b: Vec<f64>,
    h: Vec<f64>,
    beta0: f64,
    mean_x: Vec<f64>,
    var_x: Vec<f64>,
    beta: Vec<f64>,
    u: Vec<f64>,
    p: Vec<f64>,
    sxresyres: Vec<f64>,
    ssxres: Vec<f64>,
    ss2: Vec<f64>,
    ssyres: Vec<f64>,
    trace_h: Vec<f64>,
    trace_r: Vec<f64>,
    sum_w: Vec<f64>,
    sum_e_cv2: Vec<f64>,
    n_data: Vec<f64>,
    lambda: Vec<f64>,
    s: Vec<f64>,
    sum_e2: f64,
    ssp: f64,
    /// The local model as one linear map of the centred input, `yₖ = β₀ + slopeᵀ (x − mean_x)`,
    /// refreshed after every update so predictions need no PLS pass.
    slope: Vec<f64>,
}

/// Scratch vectors of one update, allocated once per model.
#[derive(Clone, Debug, Default)]
struct Workspace {
    xn: Vec<f64>,
    dx: Vec<f64>,
    xmz: Vec<f64>,
    z: Vec<f64>,
    xres: Vec<f64>,
    e_cv: Vec<f64>,
    ok: Vec<bool>,
    ps: Vec<f64>,
    pse: Vec<f64>,
    djdm: Vec<f64>,
    ddjdmdm: Vec<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        Self {
            xn: vec![0.0; n],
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

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

impl Field {
    /// A fresh field at `c` (normalized units) with offset `y`; metric from the model defaults
    /// or copied from `template` (library: a field born next to a trusted one inherits its metric).
    fn new(n: usize, params: &LwprParams, c: &[f64], y: f64, template: Option<&Field>) -> Self {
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
        field.refresh_slope(n);
        field
    }

    /// Projections used for prediction: the newest one only after it has seen 2n samples.
    #[inline]
    fn n_used(&self, n: usize) -> usize {
        if self.n_data[self.n_reg - 1] <= 2.0 * n as f64 { self.n_reg - 1 } else { self.n_reg }
    }

    /// `(x − c)ᵀ D (x − c)` for normalized `xn`.
    #[inline]
    fn dist(&self, xn: &[f64], n: usize, diag_only: bool) -> f64 {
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
    fn update(&mut self, params: &LwprParams, n: usize, ws: &mut Workspace, y: f64, w: f64) {
        let swl = self.sum_w[0] * self.lambda[0];
        let inv = 1.0 / (swl + w);
        for i in 0..n {
            let mx = (swl * self.mean_x[i] + w * ws.xn[i]) * inv;
            self.mean_x[i] = mx;
            let d = ws.xn[i] - mx;
            ws.xmz[i] = d;
            self.var_x[i] = (swl * self.var_x[i] + w * d * d) * inv;
        }
        self.beta0 = (swl * self.beta0 + w * y) * inv;
        let ymz = y - self.beta0;

        let (e_cv, e) = self.update_regression(n, ws, ymz, w);
        if params.update_d {
            self.update_metric(params, n, ws, w, e_cv, e);
        }
        self.check_add_projection(params, n);
        for r in 0..self.n_reg {
            self.n_data[r] = self.n_data[r] * self.lambda[r] + 1.0;
            self.lambda[r] = params.tau_lambda * self.lambda[r]
                + params.final_lambda * (1.0 - params.tau_lambda);
        }
        self.refresh_slope(n);
    }

    /// Incremental PLS (2005 paper, Table 3): returns the leave-one-out error of the
    /// projections used for prediction and the error after the update.
    fn update_regression(&mut self, n: usize, ws: &mut Workspace, y: f64, w: f64) -> (f64, f64) {
        let r_all = self.n_reg;
        // Residual inputs before each projection, with the current (old) directions.
        ws.xres[..n].copy_from_slice(&ws.xmz[..n]);
        for j in 0..r_all {
            let (head, tail) = ws.xres.split_at_mut((j + 1) * n);
            let z = &head[j * n..];
            let sj = dot(&self.u[j * n..(j + 1) * n], z);
            self.s[j] = sj;
            if j + 1 < r_all {
                let pj = &self.p[j * n..(j + 1) * n];
                for ((next, zi), pi) in tail[..n].iter_mut().zip(z).zip(pj) {
                    *next = zi - pi * sj;
                }
            }
        }
        let mut acc = 0.0;
        for j in 0..r_all {
            acc += self.beta[j] * self.s[j];
            self.sum_w[j] = self.sum_w[j] * self.lambda[j] + w;
            ws.e_cv[j] = y - acc;
        }
        let mut ws2_ss2 = 0.0;
        for j in 0..r_all {
            let ytarget = if j == 0 { y } else { ws.e_cv[j - 1] };
            let lam = self.lambda[j];
            // The projection directions forget more slowly than the regressions on them.
            let lam_slow = 0.9 + 0.1 * lam;
            let wy = w * ytarget;
            let z = &ws.xres[j * n..(j + 1) * n];
            let sx = &mut self.sxresyres[j * n..(j + 1) * n];
            let mut norm2 = 0.0;
            for (s, zi) in sx.iter_mut().zip(z) {
                *s = *s * lam_slow + wy * zi;
                norm2 += *s * *s;
            }
            if norm2 > 1e-24 {
                let inv = 1.0 / norm2.sqrt();
                for (u, s) in self.u[j * n..(j + 1) * n].iter_mut().zip(sx.iter()) {
                    *u = s * inv;
                }
            }
            let wsj = w * self.s[j];
            self.ss2[j] = lam * self.ss2[j] + self.s[j] * wsj;
            self.ssyres[j] = lam * self.ssyres[j] + ytarget * wsj;
            let inv_ss2 = 1.0 / self.ss2[j];
            self.beta[j] = self.ssyres[j] * inv_ss2;
            let ssx = &mut self.ssxres[j * n..(j + 1) * n];
            let pj = &mut self.p[j * n..(j + 1) * n];
            for ((q, pp), zi) in ssx.iter_mut().zip(pj.iter_mut()).zip(z) {
                *q = lam * *q + wsj * zi;
                *pp = *q * inv_ss2;
            }
            ws2_ss2 += wsj * wsj * inv_ss2;
        }
        self.ssp = self.lambda[r_all - 1] * self.ssp + ws2_ss2;

        // Projections with the updated directions.
        ws.z.copy_from_slice(&ws.xmz);
        for j in 0..r_all {
            let sj = dot(&self.u[j * n..(j + 1) * n], &ws.z);
            self.s[j] = sj;
            if j + 1 < r_all {
                for (zi, pi) in ws.z.iter_mut().zip(&self.p[j * n..(j + 1) * n]) {
                    *zi -= pi * sj;
                }
            }
        }
        let r_used = self.n_used(n);
        let ypred: f64 = (0..r_used).map(|j| self.beta[j] * self.s[j]).sum();
        let e_cv = if r_used == 0 { y } else { ws.e_cv[r_used - 1] };
        let e = y - ypred;
        if self.n_data[0] * (1.0 - self.lambda[0]) > 0.1 {
            self.sum_e2 = self.sum_e2 * self.lambda[r_all - 1] + w * e * e;
            for j in 0..r_all {
                self.sum_e_cv2[j] =
                    self.sum_e_cv2[j] * self.lambda[j] + w * ws.e_cv[j] * ws.e_cv[j];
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
    fn update_metric(
        &mut self,
        params: &LwprParams,
        n: usize,
        ws: &mut Workspace,
        w: f64,
        e_cv: f64,
        e: f64,
    ) {
        let r_all = self.n_reg;
        let lam0 = self.lambda[0];
        for r in 0..r_all {
            ws.ok[r] = self.n_data[r] * (1.0 - lam0) > 0.1;
        }
        if !ws.ok[0] {
            return;
        }
        let penalty = params.penalty / n as f64;
        let e2 = e * e;
        let e_cv2 = e_cv * e_cv;
        let mut h = 0.0;
        for r in 0..r_all {
            if ws.ok[r] {
                h += self.s[r] * self.s[r] / self.ss2[r];
            }
        }
        h *= w;
        let big_w = self.sum_w[0];
        let big_e = if r_all == 1 {
            self.sum_e_cv2[0]
        } else if self.n_data[r_all - 1] > 2.0 * n as f64 {
            self.sum_e_cv2[r_all - 1]
        } else {
            self.sum_e_cv2[r_all - 2]
        };
        let mut tm = self.sum_e2 / (big_e + 1e-10);
        tm *= tm;
        tm *= tm;
        let tm = tm.min(1.0);

        let mut dj1dw = -big_e / big_w + e_cv2;
        for r in 0..r_all {
            if ws.ok[r] {
                let ps = self.s[r] / self.ss2[r];
                let pse = e * ps;
                ws.ps[r] = ps;
                ws.pse[r] = pse;
                dj1dw -= 2.0 * pse * self.trace_h[r] + 2.0 * ps * ps * self.trace_r[r];
            } else {
                ws.ps[r] = 0.0;
                ws.pse[r] = 0.0;
            }
        }
        dj1dw /= big_w;
        let ddj1dwdw = if params.meta {
            let spse: f64 = (0..r_all).map(|r| self.s[r] * ws.pse[r]).sum();
            let mut v = 2.0 * (e2 * h / w - e_cv2 / big_w) + big_e / (big_w * big_w);
            for r in 0..r_all {
                v += 4.0 * (ws.pse[r] / big_w + ws.ps[r] * spse) * self.trace_h[r];
            }
            v / big_w
        } else {
            0.0
        };
        let ww = w / big_w;
        let dwdq = -0.5 * w;
        let ddwdqdq = 0.25 * w;
        let pen2 = 2.0 * penalty;
        for i in 0..n {
            ws.dx[i] = ws.xn[i] - self.c[i];
        }

        // dJ/dM (and the curvature for meta-learning) on the free elements of M.
        let mut max_m: f64 = 0.0;
        if params.diag_only {
            for j in 0..n {
                let k = j * n + j;
                max_m = max_m.max(self.m[k].abs());
                let aux = 2.0 * self.m[k];
                let dqdm = ws.dx[j] * ws.dx[j] * aux;
                let dwdm = dqdm * dwdq;
                ws.djdm[k] = ww * pen2 * self.d[k] * aux + dwdm * dj1dw;
                if params.meta {
                    let ddwdmdm = ddwdqdq * dqdm * dqdm + 2.0 * dwdq * ws.dx[j] * ws.dx[j];
                    let ddj2 = pen2 * (2.0 * self.d[k] + aux * aux);
                    ws.ddjdmdm[k] = ww * ddj2 + ddwdmdm * dj1dw + dwdm * dwdm * ddj1dwdw;
                }
            }
        } else {
            for a in 0..n {
                for mm in a..n {
                    let mut dq = 0.0;
                    let mut sum_aux = 0.0;
                    let mut sum_aux1 = 0.0;
                    for i in a..n {
                        let m_ai = self.m[a * n + i];
                        dq += ws.dx[i] * m_ai;
                        sum_aux += self.d[i * n + mm] * m_ai;
                        sum_aux1 += if i == mm { 2.0 * m_ai * m_ai } else { m_ai * m_ai };
                    }
                    let k = a * n + mm;
                    max_m = max_m.max(self.m[k].abs());
                    let dqdm = 2.0 * ws.dx[mm] * dq;
                    let dwdm = dqdm * dwdq;
                    ws.djdm[k] = ww * 2.0 * pen2 * sum_aux + dwdm * dj1dw;
                    if params.meta {
                        let ddwdmdm = ddwdqdq * dqdm * dqdm + 2.0 * dwdq * ws.dx[mm] * ws.dx[mm];
                        let ddj2 = 2.0 * pen2 * (self.d[mm * n + mm] + sum_aux1);
                        ws.ddjdmdm[k] = ww * ddj2 + ddwdmdm * dj1dw + dwdm * dwdm * ddj1dwdw;
                    }
                }
            }
        }

        let step = |k: usize, field: &mut Field, ws: &Workspace| {
            let djdm = ws.djdm[k];
            if params.meta {
                // Incremental delta-bar-delta (Sutton 1992) on log learning rates, clipped.
                let aux = (params.meta_rate * tm * djdm * field.h[k]).clamp(-0.1, 0.1);
                field.b[k] = (field.b[k] - aux).clamp(-10.0, 10.0);
                let alpha = field.b[k].exp();
                field.alpha[k] = alpha;
                let decay = (1.0 - alpha * ws.ddjdmdm[k] * tm).max(0.0);
                field.h[k] = field.h[k] * decay - alpha * tm * djdm;
            }
            let delta = field.alpha[k] * tm * djdm;
            if delta > 0.1 * max_m {
                field.alpha[k] *= 0.5;
            } else {
                field.m[k] -= delta;
            }
        };
        if params.diag_only {
            for j in 0..n {
                step(j * n + j, self, ws);
                self.d[j * n + j] = self.m[j * n + j] * self.m[j * n + j];
            }
        } else {
            for a in 0..n {
                for mm in a..n {
                    step(a * n + mm, self, ws);
                }
            }
            for i in 0..n {
                for j in i..n {
                    let v: f64 = (0..=i).map(|k| self.m[k * n + i] * self.m[k * n + j]).sum();
                    self.d[i * n + j] = v;
                    self.d[j * n + i] = v;
                }
            }
        }

        // Memory traces of the leave-one-out cost, after the step, from trusted projections.
        for r in 0..r_all {
            if ws.ok[r] {
                let lam = self.lambda[r];
                self.trace_h[r] = lam * self.trace_h[r] + (w / (1.0 - h)) * self.s[r] * e_cv * tm;
                self.trace_r[r] = lam * self.trace_r[r]
                    + (w * w * e_cv2 / (1.0 - h)) * self.s[r] * self.s[r] * tm;
            }
        }
    }

    /// Adds a projection when the newest one reduced the leave-one-out error below
    /// `add_threshold` times that of the one before, with enough data behind both.
    fn check_add_projection(&mut self, params: &LwprParams, n: usize) {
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
    fn refresh_slope(&mut self, n: usize) {
        let r_used = self.n_used(n);
        self.slope.fill(0.0);
        for r in (0..r_used).rev() {
            let u = &self.u[r * n..(r + 1) * n];
            let pv = dot(&self.p[r * n..(r + 1) * n], &self.slope);
            let coef = self.beta[r] - pv;
            for (v, ui) in self.slope.iter_mut().zip(u) {
                *v += ui * coef;
            }
        }
    }
}

/// A trained (or training) LWPR model with one output; the algorithm, its defaults and a
/// tuning recipe are in `docs/methods.md` (LWPR).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LwprModel {
    params: LwprParams,
    n_in: usize,
    inv_norm: Vec<f64>,
    /// Squared distance beyond which the activation is at or below the cutoff.
    dist_bound: f64,
    rfs: Vec<Field>,
    n_updates: u64,
    n_pruned: u64,
    #[serde(skip)]
    ws: Workspace,
}

impl LwprModel {
    /// One incremental update with the sample `(x, y)` (`x.len() == n_inputs`), in the
    /// library's order: every field activated above 0.001 updates its means, PLS regression,
    /// distance metric and projections; then a field is added at `x` if none was activated
    /// above `w_gen`, or else the wider of two fields activated above `w_prune` is pruned.
    /// Errors on a wrong length or a non-finite value, leaving the model unchanged.
    pub fn update(&mut self, x: &[f64], y: f64) -> Result<()> {
        check_query(x, self.n_in)?;
        if !y.is_finite() {
            return Err(Error::NonFinite { what: "targets", row: 0, column: 0, value: y });
        }
        self.update_unchecked(x, y);
        Ok(())
    }

    /// `epochs` passes of [`LwprModel::update`] over the rows of `x` (n × p) and `y` (n), in
    /// file order or shuffled. All data are checked before the first update.
    pub fn fit(
        &mut self,
        x: MatRef<'_, f64>,
        y: &[f64],
        epochs: usize,
        order: FitOrder,
    ) -> Result<()> {
        check_xy(x, y)?;
        if x.ncols() != self.n_in {
            return Err(Error::DimensionMismatch {
                what: "input columns vs LWPR inputs".into(),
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
        let (mut w_max, mut i_max, mut w_sec, mut i_sec) = (0.0, usize::MAX, 0.0, usize::MAX);
        for (k, rf) in self.rfs.iter_mut().enumerate() {
            let w = (-0.5 * rf.dist(&ws.xn, n, params.diag_only)).exp();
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
            }
        }
        if w_max <= params.w_gen {
            let template =
                (i_max != usize::MAX && w_max > 0.1 * params.w_gen && self.rfs[i_max].trustworthy)
                    .then(|| &self.rfs[i_max]);
            let field = Field::new(n, params, &ws.xn, y, template);
            self.rfs.push(field);
        } else if w_sec > params.w_prune && i_sec != usize::MAX {
            let trace = |rf: &Field| (0..n).map(|j| rf.d[j * n + j]).sum::<f64>();
            // The field with the smaller trace of D (the wider one) goes, as in the library.
            let victim =
                if trace(&self.rfs[i_max]) < trace(&self.rfs[i_sec]) { i_max } else { i_sec };
            self.rfs.swap_remove(victim);
            self.n_pruned += 1;
        }
    }

    /// The prediction and the confidence bound of the 2005 paper (Section 3.4): with
    /// `σ²_k = (Σ w e²_cv / (Σ w − Σ w² sᵀPs))_k (1 + w_k s_kᵀ P_k s_k)` for each trusted field
    /// activated above the cutoff, `conf = √|Σ w_k σ²_k + Σ w_k y_k² − (Σ w_k) ŷ²| / Σ w_k`.
    /// No field active: `(0, ∞)`. Allocates only for more than 32 inputs.
    pub fn predict_with_confidence(&self, x: &[f64]) -> (f64, f64) {
        let n = self.n_in;
        let mut stack = [0.0; 32];
        let mut heap = Vec::new();
        let z: &mut [f64] = if n <= stack.len() {
            &mut stack[..n]
        } else {
            heap.resize(n, 0.0);
            &mut heap
        };
        let (mut sw, mut swy, mut swyy, mut sconf) = (0.0, 0.0, 0.0, 0.0);
        for rf in self.rfs.iter().filter(|rf| rf.trustworthy) {
            let Some(w) = self.activation(rf, x) else { continue };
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

    /// Activation of `rf` at the raw input `x`, or `None` at or below the cutoff.
    #[inline]
    fn activation(&self, rf: &Field, x: &[f64]) -> Option<f64> {
        let n = self.n_in;
        let xc = |j: usize| x[j] * self.inv_norm[j] - rf.c[j];
        let dist = if self.params.diag_only {
            let mut q = 0.0;
            for j in 0..n {
                let v = xc(j);
                q += rf.d[j * n + j] * v * v;
            }
            q
        } else {
            let mut q = 0.0;
            for i in 0..n {
                let row = &rf.d[i * n..(i + 1) * n];
                q += xc(i) * (0..n).map(|j| row[j] * xc(j)).sum::<f64>();
            }
            q
        };
        if dist >= self.dist_bound {
            return None;
        }
        let w = (-0.5 * dist).exp();
        (w > self.params.cutoff).then_some(w)
    }

    /// The parameters the model was built with.
    pub fn params(&self) -> &LwprParams {
        &self.params
    }

    /// Number of receptive fields.
    pub fn n_receptive_fields(&self) -> usize {
        self.rfs.len()
    }

    /// Number of PLS projections of every receptive field, in field order.
    pub fn n_projections(&self) -> Vec<usize> {
        self.rfs.iter().map(|rf| rf.n_reg).collect()
    }

    /// Number of samples the model has been updated with.
    pub fn n_updates(&self) -> u64 {
        self.n_updates
    }

    /// Number of fields removed by pruning.
    pub fn n_pruned(&self) -> u64 {
        self.n_pruned
    }

    /// Diagonals of the fields' distance metrics `D_k` in input units (n_fields vectors of
    /// n_inputs, each in 1 / input unit²): `1/√D_jj` is field k's width along input j, so a
    /// small entry marks an input the field has learned to ignore.
    pub fn metric_diagonals(&self) -> Vec<Vec<f64>> {
        let n = self.n_in;
        self.rfs
            .iter()
            .map(|rf| (0..n).map(|j| rf.d[j * n + j] * self.inv_norm[j].powi(2)).collect())
            .collect()
    }

    /// Centres of the receptive fields in input units (n_fields vectors of n_inputs).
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

    /// The activation-weighted mean of the trusted local models activated above the cutoff
    /// (2005 paper, Eq. 2.1); 0 when no field is active. Never allocates.
    fn predict(&self, x: &[f64]) -> f64 {
        let (mut sw, mut swy) = (0.0, 0.0);
        for rf in self.rfs.iter().filter(|rf| rf.trustworthy) {
            let Some(w) = self.activation(rf, x) else { continue };
            let mut yk = rf.beta0;
            for (((s, xi), k), m) in rf.slope.iter().zip(x).zip(&self.inv_norm).zip(&rf.mean_x) {
                yk += s * (xi * k - m);
            }
            sw += w;
            swy += w * yk;
        }
        if sw > 0.0 { swy / sw } else { 0.0 }
    }
}

/// The paper's LWPR baseline: the library's defaults with `norm_in` = the population standard
/// deviation of every column of `x` (n × p; 1 for a constant column), trained for
/// [`BASELINE_EPOCHS`] epochs in `Shuffled { seed: 0, stream }` order.
pub fn fit_lwpr_baseline(x: MatRef<'_, f64>, y: &[f64], stream: u64) -> Result<LwprModel> {
    check_xy(x, y)?;
    let params = LwprParams::default().with_norm_in(LwprParams::std_norm_in(x));
    let mut model = Lwpr::new(params, x.ncols())?;
    model.fit(x, y, BASELINE_EPOCHS, FitOrder::Shuffled { seed: 0, stream })?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_matches_pls_pass() {
        let mut model = Lwpr::new(LwprParams::default(), 3).unwrap();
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

    #[test]
    fn one_field_per_far_sample_and_template_rules() {
        let mut model = Lwpr::new(LwprParams::default(), 2).unwrap();
        model.update(&[0.0, 0.0], 1.0).unwrap();
        model.update(&[10.0, 0.0], 1.0).unwrap();
        assert_eq!(model.n_receptive_fields(), 2);
        assert_eq!(model.n_projections(), vec![2, 2]);
        // Untrusted fields do not predict.
        assert_eq!(model.predict(&[0.0, 0.0]), 0.0);
        assert_eq!(model.predict_with_confidence(&[0.0, 0.0]).1, f64::INFINITY);
    }
}

//! Locally weighted regression (the paper's Eq. 6): a normalized, Gaussian-weighted sum of
//! local affine models in standardized input units.
//!
//! ```text
//! π(s) = Σ_m w_m(z) b_mᵀ[z − c_m, 1] / Σ_m w_m(z),   w_m(z) = exp(−‖z − c_m‖² / 2σ²),
//! b_m  = (S̃ᵀ W_m S̃ + Γ_m)⁻¹ S̃ᵀ W_m f,               Γ_m = γ_m on the slope entries,
//! γ_m  = ridge · tr(S̃ᵀ W_m S̃) / p,
//! ```
//! with `z` the z-scores of the input `s` (standardizer fitted on the training inputs),
//! `S̃` the n × (p + 1) matrix of rows `[z_i − c_m, 1]` and `W_m = diag(w_m(z_i))`.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::Predict;
use crate::Prediction;
use crate::centres::{arc_length, kmeans_pp, merge_close};
use crate::data::Dataset;
use crate::data::check_vector;
use crate::error::{Error, Result, bad_model, invalid};
use crate::params::{Fit, param_guard};
use crate::standardize::Standardizer;

/// The most inputs an [`LwrModel`] takes: its `predict` standardizes into a stack buffer of
/// this size so that it never allocates.
pub const LWR_MAX_INPUTS: usize = 32;

/// The most receptive fields an LWR model places (`fields`, or the rows of explicit
/// centres; with `odd`, the positive half). Every query evaluates every receptive field and
/// a fit solves one local system per receptive field over all rows, so query time, fit time
/// and model size grow linearly with it; the bound is far above the tens of receptive fields
/// the paper's tasks need.
pub const LWR_MAX_FIELDS: usize = 10_000;

/// A query where every receptive field's kernel weight is below this has no support: the
/// normalized sum of Eq. 6 would divide rounding noise by rounding noise, so the local model
/// of the nearest centre answers instead and [`Prediction::supported`] is false.
pub const LWR_MIN_WEIGHT: f64 = 1e-12;

/// Where the receptive-field centres go.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Centres {
    /// Seeded k-means++ on the standardized training inputs (ChaCha8 stream of `seed`),
    /// refined by Lloyd iterations; the default for plain data sets. With fewer distinct
    /// input rows than `fields`, one centre per distinct row.
    KMeansPlusPlus {
        /// Seed of the ChaCha8 generator.
        seed: u64,
    },
    /// Equal arc-length spacing along one or more sequences of raw-unit input rows, measured
    /// in z-units; arc length accumulates within each sequence (no jumps between sequences);
    /// both ends of the whole length included; centres closer than 1e-9 merged.
    ArcLength {
        /// Sequences of rows, each row one raw input vector (p values).
        sequences: Vec<Vec<Vec<f64>>>,
    },
    /// These centres, in raw units, standardized by the model's standardizer (`fields` is
    /// ignored: one receptive field per row).
    Explicit {
        /// Rows of p raw input values.
        raw: Vec<Vec<f64>>,
    },
}

impl Default for Centres {
    fn default() -> Self {
        Centres::KMeansPlusPlus { seed: 0 }
    }
}

/// Checked parameters of LWR, built by [`LwrParams::check`](crate::ParamGuard::check); see
/// [`LwrParams`] for their meaning. Stored in every [`LwrModel`].
///
/// Deserializing one checks it, so a stored value is as valid as a checked one.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "LwrParamsRepr")]
pub struct LwrValidParams {
    fields: usize,
    bandwidth: f64,
    ridge: f64,
    centres: Centres,
    odd: bool,
}

crate::checked_deserialize!(LwrValidParams, LwrParamsRepr);

/// The serialized form of [`LwrValidParams`].
#[derive(Clone, Serialize, Deserialize)]
struct LwrParamsRepr {
    fields: usize,
    bandwidth: f64,
    ridge: f64,
    centres: Centres,
    odd: bool,
}

impl From<LwrValidParams> for LwrParamsRepr {
    fn from(p: LwrValidParams) -> Self {
        let LwrValidParams { fields, bandwidth, ridge, centres, odd } = p;
        Self { fields, bandwidth, ridge, centres, odd }
    }
}

impl TryFrom<LwrParamsRepr> for LwrValidParams {
    type Error = Error;
    fn try_from(r: LwrParamsRepr) -> Result<Self> {
        let LwrParamsRepr { fields, bandwidth, ridge, centres, odd } = r;
        let p = Self { fields, bandwidth, ridge, centres, odd };
        p.check_all()?;
        Ok(p)
    }
}

impl LwrValidParams {
    /// Number of receptive fields M placed by k-means++ or arc length.
    pub fn fields(&self) -> usize {
        self.fields
    }
    /// Gaussian kernel width σ in z-units.
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }
    /// Relative ridge on the local slopes.
    pub fn ridge(&self) -> f64 {
        self.ridge
    }
    /// Centre placement.
    pub fn centres(&self) -> &Centres {
        &self.centres
    }
    /// Whether the model is odd.
    pub fn odd(&self) -> bool {
        self.odd
    }

    /// The one check of LWR's parameters; the length of centre rows against the data's
    /// inputs is checked by the fit, which knows them.
    fn check_all(&self) -> Result<()> {
        if !(self.bandwidth.is_finite() && self.bandwidth > 0.0) {
            return Err(invalid("bandwidth", self.bandwidth, "must be finite and > 0"));
        }
        if !(self.ridge.is_finite() && self.ridge >= 0.0) {
            return Err(invalid("ridge", self.ridge, "must be finite and >= 0"));
        }
        let too_many = |name: &'static str, n: usize| {
            invalid(
                name,
                n,
                format!(
                    "at most {LWR_MAX_FIELDS} receptive fields: every query evaluates all of \
                     them, so query time and model size grow with their number"
                ),
            )
        };
        match &self.centres {
            Centres::KMeansPlusPlus { .. } | Centres::ArcLength { .. } => {
                if self.fields == 0 {
                    return Err(invalid("fields", 0, "must be >= 1"));
                }
                if self.fields > LWR_MAX_FIELDS {
                    return Err(too_many("fields", self.fields));
                }
            }
            Centres::Explicit { .. } => {}
        }
        match &self.centres {
            Centres::Explicit { raw } => {
                if raw.is_empty() {
                    return Err(invalid(
                        "centres",
                        "Explicit with no rows",
                        "give at least one centre",
                    ));
                }
                if raw.len() > LWR_MAX_FIELDS {
                    return Err(too_many("centres", raw.len()));
                }
                check_rows(raw.iter())
            }
            Centres::ArcLength { sequences } => {
                if sequences.iter().all(Vec::is_empty) {
                    return Err(invalid(
                        "centres",
                        "ArcLength with no rows",
                        "give at least one row",
                    ));
                }
                check_rows(sequences.iter().flatten())
            }
            Centres::KMeansPlusPlus { .. } => Ok(()),
        }
    }

    /// The number of values of every centre row, if the placement has rows.
    fn centre_row_len(&self) -> Option<usize> {
        match &self.centres {
            Centres::Explicit { raw } => raw.first().map(Vec::len),
            Centres::ArcLength { sequences } => sequences.iter().flatten().next().map(Vec::len),
            Centres::KMeansPlusPlus { .. } => None,
        }
    }
}

/// Centre rows: non-empty, all of one length, finite.
fn check_rows<'a>(mut rows: impl Iterator<Item = &'a Vec<f64>>) -> Result<()> {
    let Some(first) = rows.next() else { return Ok(()) };
    let p = first.len();
    if p == 0 {
        return Err(invalid(
            "centres",
            "row 0 with no values",
            "every centre row needs one value per input",
        ));
    }
    for (i, r) in std::iter::once(first).chain(rows).enumerate() {
        if r.len() != p {
            return Err(invalid(
                "centres",
                format!("row {i} with {} values", r.len()),
                format!("every centre row needs the {p} values of row 0 (one per input)"),
            ));
        }
        if let Some(j) = r.iter().position(|v| !v.is_finite()) {
            return Err(invalid(
                "centres",
                format!("row {i}, column {j} = {}", r[j]),
                "centre rows must be finite",
            ));
        }
    }
    Ok(())
}

/// Locally weighted regression (Eq. 6); see the module documentation for the formulas.
///
/// Each receptive field's local model is a real weighted least-squares solve over the
/// augmented, centred input `[z − c_m, 1]` (the paper prints `b_m` as a vector divided by a
/// scalar, which is weighted least squares only for one regressor): the (p + 1) × (p + 1)
/// normal matrix is formed row by row and solved by Cholesky, with the relative ridge `γ_m`
/// on the slopes only. Receptive fields with too few effective points are left out and
/// reported ([`LwrModel::skipped_fields`]). Fields are solved in parallel; the result does
/// not depend on the thread count. Inputs: at most [`LWR_MAX_INPUTS`]; no per-row weights.
///
/// With `odd = true` the standardizer is [`Standardizer::zero_mean`], every placed centre
/// `c` gets a twin `−c` whose local model is the mirror of `c`'s (same slopes, negated
/// intercept), and the model is odd bit for bit, so `f(0) = 0` exactly. On training data
/// that are symmetric under negation (a set and its negative) this is, in exact arithmetic,
/// the unconstrained fit with the same centres.
///
/// ```
/// use forcegen_regress::{Dataset, Fit, LwrParams, ParamGuard, Predict};
/// use forcegen_regress::faer::Mat;
///
/// let x = Mat::from_fn(50, 1, |i, _| i as f64 * 0.1);
/// let y: Vec<f64> = (0..50).map(|i| (i as f64 * 0.1).sin()).collect();
/// let params = LwrParams::default().fields(10).bandwidth(0.3).check()?;
/// let model = params.fit(&Dataset::new(x.as_ref(), &y)?)?;
/// assert!((model.predict(&[2.0]) - 2f64.sin()).abs() < 0.05);
/// assert!(!model.evaluate(&[1e3]).supported);
/// # Ok::<(), forcegen_regress::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct LwrParams(LwrValidParams);

impl Default for LwrParams {
    /// 30 receptive fields by k-means++ with seed 0, bandwidth 1, ridge 1e-6, not odd.
    fn default() -> Self {
        Self(LwrValidParams {
            fields: 30,
            bandwidth: 1.0,
            ridge: 1e-6,
            centres: Centres::default(),
            odd: false,
        })
    }
}

impl LwrParams {
    /// Number of receptive fields M placed by k-means++ or arc length (1 to
    /// [`LWR_MAX_FIELDS`]; default 30; with `odd`, the number of the positive half).
    pub fn fields(mut self, fields: usize) -> Self {
        self.0.fields = fields;
        self
    }
    /// Gaussian kernel width σ in z-units (> 0; default 1.0: a receptive field sees about
    /// one standard deviation of every input around its centre).
    pub fn bandwidth(mut self, bandwidth: f64) -> Self {
        self.0.bandwidth = bandwidth;
        self
    }
    /// Relative ridge on the local slopes, `γ_m = ridge · tr(S̃ᵀW_mS̃)/p` (≥ 0; default 1e-6:
    /// scale-free, and small enough to leave well-determined directions untouched).
    pub fn ridge(mut self, ridge: f64) -> Self {
        self.0.ridge = ridge;
        self
    }
    /// Centre placement (default k-means++ with seed 0; at most [`LWR_MAX_FIELDS`] explicit
    /// rows).
    pub fn centres(mut self, centres: Centres) -> Self {
        self.0.centres = centres;
        self
    }
    /// Constrain the model to be odd, `f(−x) = −f(x)` bit for bit (default false).
    pub fn odd(mut self, odd: bool) -> Self {
        self.0.odd = odd;
        self
    }
}

param_guard!(LwrParams, LwrValidParams);

/// Why a field was left out of a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SkipReason {
    /// `n_eff = (Σw)²/Σw² < p + 1`: the kernel sees too few points to fit p + 1 parameters.
    NarrowKernel,
    /// The local normal matrix is not numerically positive definite (only without ridge).
    Singular,
}

/// A receptive field that was placed but not used.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SkippedField {
    /// Index among the placed centres (the positive half when `odd`).
    pub index: usize,
    /// Its centre in z-units.
    pub centre_z: Vec<f64>,
    /// Its effective sample size `(Σw)² / Σw²` on the training inputs.
    pub n_eff: f64,
    /// Why it was left out.
    pub reason: SkipReason,
}

/// The outcome of one receptive field's solve.
enum FieldFit {
    Used { slopes: Vec<f64>, intercept: f64 },
    Skipped { n_eff: f64, reason: SkipReason },
}

impl Fit for LwrValidParams {
    type Model = LwrModel;

    fn fit(&self, data: &Dataset<'_>) -> Result<LwrModel> {
        if data.weights().is_some() {
            return Err(Error::UnusedWeights { method: "LWR" });
        }
        let (x, y) = (data.x(), data.y());
        let (n, p) = (x.nrows(), x.ncols());
        if p > LWR_MAX_INPUTS {
            return Err(Error::TooManyInputs { method: "LWR", found: p, max: LWR_MAX_INPUTS });
        }
        if let Some(len) = self.centre_row_len().filter(|&len| len != p) {
            return Err(invalid(
                "centres",
                format!("rows of {len} values"),
                format!("the data have {p} inputs: every centre row needs one value per input"),
            ));
        }
        let standardizer =
            if self.odd { Standardizer::zero_mean(x)? } else { Standardizer::fit(x)? };
        let mut z = vec![0.0; n * p];
        let mut xrow = vec![0.0; p];
        for i in 0..n {
            for (j, v) in xrow.iter_mut().enumerate() {
                *v = x[(i, j)];
            }
            standardizer.transform_into(&xrow, &mut z[i * p..(i + 1) * p]);
        }
        let to_z = |raw: &Vec<f64>| {
            let mut out = vec![0.0; p];
            standardizer.transform_into(raw, &mut out);
            out
        };
        let placed: Vec<f64> = match &self.centres {
            Centres::KMeansPlusPlus { seed } => kmeans_pp(&z, p, self.fields, *seed),
            Centres::Explicit { raw } => raw.iter().flat_map(to_z).collect(),
            Centres::ArcLength { sequences } => {
                let zs: Vec<Vec<Vec<f64>>> =
                    sequences.iter().map(|s| s.iter().map(to_z).collect()).collect();
                merge_close(arc_length(&zs, p, self.fields), p)
            }
        };
        let inv2s2 = 0.5 / (self.bandwidth * self.bandwidth);
        let ridge = self.ridge;
        let fits: Vec<FieldFit> = placed
            .par_chunks(p * FIELD_LANES)
            .flat_map_iter(|group| field_sums(&z, y, group, p, inv2s2))
            .map(|sums| solve_field(sums, p, ridge))
            .collect();
        let mut centres = Vec::new();
        let mut slopes = Vec::new();
        let mut intercepts = Vec::new();
        let mut skipped = Vec::new();
        for (index, (c, fit)) in placed.chunks_exact(p).zip(fits).enumerate() {
            match fit {
                FieldFit::Used { slopes: b, intercept } => {
                    centres.extend_from_slice(c);
                    slopes.extend(b);
                    intercepts.push(intercept);
                }
                FieldFit::Skipped { n_eff, reason } => {
                    skipped.push(SkippedField { index, centre_z: c.to_vec(), n_eff, reason })
                }
            }
        }
        if intercepts.is_empty() {
            return Err(Error::NoUsableFields {
                fields: skipped.len(),
                max_n_eff: skipped.iter().map(|s| s.n_eff).fold(0.0, f64::max),
                required: p + 1,
            });
        }
        // The model keeps the centres it placed, not the data they were placed along: an
        // arc-length placement over long sequences would otherwise store every input row.
        let mut params = self.clone();
        if let Centres::ArcLength { .. } = params.centres {
            params.centres = Centres::Explicit {
                raw: placed
                    .chunks_exact(p)
                    .map(|c| {
                        let mut raw = vec![0.0; p];
                        standardizer.inverse_into(c, &mut raw);
                        raw
                    })
                    .collect(),
            };
        }
        let grouped = GroupedFields::new(&centres, &slopes, &intercepts, p);
        Ok(LwrModel {
            params,
            standardizer,
            dim: p,
            centres,
            slopes,
            intercepts,
            skipped,
            inv2s2,
            grouped,
        })
    }
}

/// Receptive fields accumulated together in one pass over the data. Each lane is one
/// field and does exactly the operations, in exactly the order, that the field would do
/// alone (element-wise `+` and `×`, which the compiler does not fuse), so a field's fit
/// does not depend on which fields share its pass: the grouping is only for speed (the
/// data are read once per group, and the lanes fill a SIMD register).
const FIELD_LANES: usize = 8;

/// One field's weighted sums over the data: the upper triangle of `Σ w s sᵀ` (q × q,
/// row-major, `s = [z − c, 1]`), `Σ w s y`, `Σ w` and `Σ w²`.
struct FieldSums {
    a: Vec<f64>,
    r: Vec<f64>,
    sw: f64,
    sw2: f64,
}

/// The sums of the fields centred at `centres` (up to [`FIELD_LANES`] rows of p), in
/// their order. Compiled for the widest SIMD the processor offers.
fn field_sums(z: &[f64], y: &[f64], centres: &[f64], p: usize, inv2s2: f64) -> Vec<FieldSums> {
    struct Sums<'a> {
        z: &'a [f64],
        y: &'a [f64],
        centres: &'a [f64],
        p: usize,
        inv2s2: f64,
    }
    impl pulp::WithSimd for Sums<'_> {
        type Output = Vec<FieldSums>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, simd: S) -> Vec<FieldSums> {
            field_sums_lanes(simd, self.z, self.y, self.centres, self.p, self.inv2s2)
        }
    }
    pulp::Arch::new().dispatch(Sums { z, y, centres, p, inv2s2 })
}

/// Samples whose weighted terms are gathered before they are added to the sums: each sum
/// then runs over a block in registers instead of being loaded and stored once per sample.
const SAMPLE_BLOCK: usize = 32;

/// How many sums of the upper triangle one pass over a block keeps in registers.
const ENTRY_CHUNK: usize = 4;

#[inline(always)]
fn field_sums_lanes<S: pulp::Simd>(
    simd: S,
    z: &[f64],
    y: &[f64],
    centres: &[f64],
    p: usize,
    inv2s2: f64,
) -> Vec<FieldSums> {
    const L: usize = FIELD_LANES;
    let q = p + 1;
    let used = centres.len() / p;
    // Lanes past `used` repeat the last centre; their sums are dropped.
    let c: Vec<[f64; L]> =
        (0..p).map(|k| std::array::from_fn(|f| centres[f.min(used - 1) * p + k])).collect();
    let mut a = vec![[0.0; L]; q * q];
    let mut r = vec![[0.0; L]; q];
    let (mut sw, mut sw2) = ([0.0; L], [0.0; L]);
    // A block of samples: per sample and lane, `w·s` and `s` (q values each, `s = [z − c,
    // 1]`) and y. A lane whose weight is 0 stores zeros for both, so its products are exact
    // zeros (a field alone skips the sample) even where `s` is so large that `0 · s` would
    // not be 0. Every sum still adds its terms in sample order, so the grouping changes no
    // bit of it.
    let mut ws_block = vec![[0.0; L]; SAMPLE_BLOCK * q];
    let mut s_block = vec![[0.0; L]; SAMPLE_BLOCK * q];
    let mut y_block = [0.0; SAMPLE_BLOCK];
    let mut filled = 0;
    let mut s = vec![[0.0; L]; q];
    s[p] = [1.0; L];
    let zero = simd.splat_f64s(0.0);
    let mut samples = z.chunks_exact(p).zip(y).peekable();
    while let Some((zi, &yi)) = samples.next() {
        let mut d2 = [0.0; L];
        {
            let (d2v, _) = S::as_mut_simd_f64s(&mut d2);
            for (sk, (&zv, ck)) in s.iter_mut().zip(zi.iter().zip(&c)) {
                let zv = simd.splat_f64s(zv);
                let (skv, _) = S::as_mut_simd_f64s(sk);
                let (ckv, _) = S::as_simd_f64s(ck);
                for ((d, sv), &cv) in d2v.iter_mut().zip(skv).zip(ckv) {
                    *sv = simd.sub_f64s(zv, cv);
                    *d = simd.add_f64s(*d, simd.mul_f64s(*sv, *sv));
                }
            }
        }
        let w: [f64; L] = std::array::from_fn(|f| (-d2[f] * inv2s2).exp());
        if w != [0.0; L] {
            // A weight of 0 is +0, so adding it and its square leaves the sums as skipping
            // would.
            for f in 0..L {
                sw[f] += w[f];
                sw2[f] += w[f] * w[f];
            }
            let (wv, _) = S::as_simd_f64s(&w);
            let ws_row = &mut ws_block[filled * q..(filled + 1) * q];
            let s_row = &mut s_block[filled * q..(filled + 1) * q];
            for ((wsk, sk_out), sk) in ws_row.iter_mut().zip(s_row.iter_mut()).zip(&s) {
                let (wsv, _) = S::as_mut_simd_f64s(wsk);
                let (sov, _) = S::as_mut_simd_f64s(sk_out);
                let (skv, _) = S::as_simd_f64s(sk);
                for (((ws, so), &sv), &w) in wsv.iter_mut().zip(sov).zip(skv).zip(wv) {
                    let live = simd.less_than_f64s(zero, w);
                    *ws = simd.select_f64s(live, simd.mul_f64s(w, sv), zero);
                    *so = simd.select_f64s(live, sv, zero);
                }
            }
            y_block[filled] = yi;
            filled += 1;
        }
        if filled == SAMPLE_BLOCK || (samples.peek().is_none() && filled > 0) {
            add_block(&mut a, &mut r, &ws_block, &s_block, &y_block[..filled], q);
            filled = 0;
        }
    }
    (0..used)
        .map(|f| FieldSums {
            a: a.iter().map(|v| v[f]).collect(),
            r: r.iter().map(|v| v[f]).collect(),
            sw: sw[f],
            sw2: sw2[f],
        })
        .collect()
}

/// Adds a block's terms to the sums: `r[k] += ws_k · y` and, over the upper triangle,
/// `a[k][l] += ws_k · s_l`, sample after sample.
#[inline(always)]
fn add_block(
    a: &mut [[f64; FIELD_LANES]],
    r: &mut [[f64; FIELD_LANES]],
    ws_block: &[[f64; FIELD_LANES]],
    s_block: &[[f64; FIELD_LANES]],
    y_block: &[f64],
    q: usize,
) {
    for k in 0..q {
        let mut acc = r[k];
        for (i, &yi) in y_block.iter().enumerate() {
            let wsk = ws_block[i * q + k];
            for f in 0..FIELD_LANES {
                acc[f] += wsk[f] * yi;
            }
        }
        r[k] = acc;
        let mut l = k;
        while l < q {
            let row = &mut a[k * q..(k + 1) * q];
            match q - l {
                1 => add_entries::<1>(row, ws_block, s_block, y_block.len(), q, k, l),
                2 => add_entries::<2>(row, ws_block, s_block, y_block.len(), q, k, l),
                3 => add_entries::<3>(row, ws_block, s_block, y_block.len(), q, k, l),
                _ => add_entries::<ENTRY_CHUNK>(row, ws_block, s_block, y_block.len(), q, k, l),
            }
            l += ENTRY_CHUNK;
        }
    }
}

/// `row[l + j] += Σ_i ws_k(i) · s_(l+j)(i)` for j < N, over the block's `n` samples in order.
#[inline(always)]
fn add_entries<const N: usize>(
    row: &mut [[f64; FIELD_LANES]],
    ws_block: &[[f64; FIELD_LANES]],
    s_block: &[[f64; FIELD_LANES]],
    n: usize,
    q: usize,
    k: usize,
    l: usize,
) {
    let mut acc: [[f64; FIELD_LANES]; N] = std::array::from_fn(|j| row[l + j]);
    for i in 0..n {
        let wsk = ws_block[i * q + k];
        let s = &s_block[i * q + l..i * q + l + N];
        for j in 0..N {
            for f in 0..FIELD_LANES {
                acc[j][f] += wsk[f] * s[j][f];
            }
        }
    }
    row[l..l + N].copy_from_slice(&acc);
}

/// Solves one field by weighted least squares on `[z − c, 1]` via its normal equations,
/// from its sums.
fn solve_field(sums: FieldSums, p: usize, ridge: f64) -> FieldFit {
    let q = p + 1;
    let FieldSums { mut a, mut r, sw, sw2 } = sums;
    let n_eff = if sw2 > 0.0 { sw * sw / sw2 } else { 0.0 };
    if n_eff < (p + 1) as f64 {
        return FieldFit::Skipped { n_eff, reason: SkipReason::NarrowKernel };
    }
    let trace: f64 = (0..q).map(|k| a[k * q + k]).sum();
    let gamma = ridge * trace / p as f64;
    for k in 0..p {
        a[k * q + k] += gamma;
    }
    match cholesky_solve(&mut a, &mut r, q) {
        Some(()) => FieldFit::Used { slopes: r[..p].to_vec(), intercept: r[p] },
        None => FieldFit::Skipped { n_eff, reason: SkipReason::Singular },
    }
}

/// A pivot this small relative to its diagonal entry means the local system has (nearly) no
/// information in that direction; solving would amplify rounding into the slopes.
const PIVOT_REL: f64 = 1e-13;

/// Solves `A x = r` in place for symmetric positive definite `A` (q × q, upper triangle
/// filled, row-major); `None` when a pivot is not clearly positive.
fn cholesky_solve(a: &mut [f64], r: &mut [f64], q: usize) -> Option<()> {
    // Upper factor U with A = UᵀU, stored over the upper triangle of `a`.
    for k in 0..q {
        let diag = a[k * q + k];
        let mut piv = diag;
        for i in 0..k {
            piv -= a[i * q + k] * a[i * q + k];
        }
        if !piv.is_finite() || piv <= PIVOT_REL * diag.abs() {
            return None;
        }
        let ukk = piv.sqrt();
        a[k * q + k] = ukk;
        for l in k + 1..q {
            let mut v = a[k * q + l];
            for i in 0..k {
                v -= a[i * q + k] * a[i * q + l];
            }
            a[k * q + l] = v / ukk;
        }
    }
    for k in 0..q {
        let mut v = r[k];
        for i in 0..k {
            v -= a[i * q + k] * r[i];
        }
        r[k] = v / a[k * q + k];
    }
    for k in (0..q).rev() {
        let mut v = r[k];
        for l in k + 1..q {
            v -= a[k * q + l] * r[l];
        }
        r[k] = v / a[k * q + k];
    }
    r.iter().all(|v| v.is_finite()).then_some(())
}

/// A fitted LWR model (Eq. 6): the standardizer, the used receptive fields' centres
/// (z-units) and local models `b_mᵀ[z − c_m, 1]`, and the receptive fields that were left out.
///
/// A loaded model is checked: its parameters pass [`LwrParams`]'s check, 1 to
/// [`LWR_MAX_INPUTS`] inputs, 1 to [`LWR_MAX_FIELDS`] receptive fields, centres and slopes of
/// fields × inputs values, every value finite, the standardizer valid (zero means when odd).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "LwrModelRepr")]
pub struct LwrModel {
    params: LwrValidParams,
    standardizer: Standardizer,
    dim: usize,
    /// Used fields (the positive half when odd), row-major K × p, z-units.
    centres: Vec<f64>,
    /// Local slopes, row-major K × p, output units per z-unit.
    slopes: Vec<f64>,
    /// Local intercepts (the local model's value at its centre), K.
    intercepts: Vec<f64>,
    skipped: Vec<SkippedField>,
    /// 1 / (2σ²).
    inv2s2: f64,
    /// The used fields again, interleaved for prediction (derived, not serialized).
    grouped: GroupedFields,
}

crate::checked_deserialize!(LwrModel, LwrModelRepr);

/// Receptive fields whose distances and local models a prediction computes side by side.
const QUERY_LANES: usize = 4;

/// The used fields' centres, slopes and intercepts interleaved in groups of
/// [`QUERY_LANES`] (group g, input j: `c[g·p + j][lane]`), so that a query computes a
/// group's distances and local models in one SIMD register, each lane with exactly the
/// operations of its field alone. Lanes past the last field hold zeros and are never read.
#[derive(Clone, Debug, PartialEq)]
struct GroupedFields {
    c: Vec<[f64; QUERY_LANES]>,
    b: Vec<[f64; QUERY_LANES]>,
    a: Vec<[f64; QUERY_LANES]>,
}

impl GroupedFields {
    fn new(centres: &[f64], slopes: &[f64], intercepts: &[f64], p: usize) -> Self {
        let groups = intercepts.len().div_ceil(QUERY_LANES);
        let mut g = Self {
            c: vec![[0.0; QUERY_LANES]; groups * p],
            b: vec![[0.0; QUERY_LANES]; groups * p],
            a: vec![[0.0; QUERY_LANES]; groups],
        };
        for (k, &a) in intercepts.iter().enumerate() {
            let (group, lane) = (k / QUERY_LANES, k % QUERY_LANES);
            for j in 0..p {
                g.c[group * p + j][lane] = centres[k * p + j];
                g.b[group * p + j][lane] = slopes[k * p + j];
            }
            g.a[group][lane] = a;
        }
        g
    }
}

/// The serialized form of [`LwrModel`], checked on load so that a corrupted file gives an
/// error instead of a model that panics in `predict`.
#[derive(Clone, Serialize, Deserialize)]
struct LwrModelRepr {
    params: LwrValidParams,
    standardizer: Standardizer,
    centres: Vec<f64>,
    slopes: Vec<f64>,
    intercepts: Vec<f64>,
    skipped: Vec<SkippedField>,
}

impl From<LwrModel> for LwrModelRepr {
    fn from(m: LwrModel) -> Self {
        Self {
            params: m.params,
            standardizer: m.standardizer,
            centres: m.centres,
            slopes: m.slopes,
            intercepts: m.intercepts,
            skipped: m.skipped,
        }
    }
}

impl TryFrom<LwrModelRepr> for LwrModel {
    type Error = Error;
    fn try_from(r: LwrModelRepr) -> Result<Self> {
        const M: &str = "LWR";
        let p = r.standardizer.dim();
        let k = r.intercepts.len();
        if !(1..=LWR_MAX_INPUTS).contains(&p) {
            return Err(bad_model(
                M,
                "standardizer",
                format!("{p} inputs, not 1 to {LWR_MAX_INPUTS}"),
            ));
        }
        if !(1..=LWR_MAX_FIELDS).contains(&k) {
            return Err(bad_model(
                M,
                "intercepts",
                format!("{k} receptive fields, not 1 to {LWR_MAX_FIELDS}"),
            ));
        }
        for (part, v) in [("centres", &r.centres), ("slopes", &r.slopes)] {
            if v.len() != k * p {
                return Err(bad_model(
                    M,
                    part,
                    format!("{} values for {k} receptive fields × {p} inputs", v.len()),
                ));
            }
        }
        for (part, v) in
            [("centres", &r.centres), ("slopes", &r.slopes), ("intercepts", &r.intercepts)]
        {
            check_vector("model", v).map_err(|e| bad_model(M, part, e.to_string()))?;
        }
        if let Some(len) = r.params.centre_row_len().filter(|&len| len != p) {
            return Err(bad_model(
                M,
                "params.centres",
                format!("rows of {len} values for {p} inputs"),
            ));
        }
        if r.params.odd && r.standardizer.mean().iter().any(|&m| m != 0.0) {
            return Err(bad_model(M, "standardizer", "an odd model standardizes with mean 0"));
        }
        for (i, f) in r.skipped.iter().enumerate() {
            if f.centre_z.len() != p || !(f.n_eff.is_finite() && f.n_eff >= 0.0) {
                return Err(bad_model(
                    M,
                    format!("skipped field {i}"),
                    "needs one centre value per input and a finite effective sample size ≥ 0",
                ));
            }
        }
        let inv2s2 = 0.5 / (r.params.bandwidth * r.params.bandwidth);
        if !inv2s2.is_finite() {
            return Err(bad_model(M, "params.bandwidth", "so small that 1/(2σ²) overflows"));
        }
        Ok(Self {
            grouped: GroupedFields::new(&r.centres, &r.slopes, &r.intercepts, p),
            params: r.params,
            standardizer: r.standardizer,
            dim: p,
            centres: r.centres,
            slopes: r.slopes,
            intercepts: r.intercepts,
            skipped: r.skipped,
            inv2s2,
        })
    }
}

impl LwrModel {
    /// The input standardizer (z-scores of the training inputs; zero-mean RMS when odd).
    pub fn standardizer(&self) -> &Standardizer {
        &self.standardizer
    }

    /// Centres of the used fields in z-units: the fitted half, then (when odd) their twins
    /// `−c` in the same order.
    pub fn centres_z(&self) -> Vec<Vec<f64>> {
        let half = self.centres.chunks_exact(self.dim).map(<[f64]>::to_vec);
        if self.params.odd {
            let twins: Vec<Vec<f64>> = self
                .centres
                .chunks_exact(self.dim)
                .map(|c| c.iter().map(|v| -v).collect())
                .collect();
            half.chain(twins).collect()
        } else {
            half.collect()
        }
    }

    /// Local models of the used fields, in the order of [`LwrModel::centres_z`]:
    /// `(slopes per z-unit, value at the centre)`.
    pub fn local_models(&self) -> Vec<(Vec<f64>, f64)> {
        let half = self.slopes.chunks_exact(self.dim).zip(&self.intercepts);
        let mut out: Vec<(Vec<f64>, f64)> = half.clone().map(|(b, &a)| (b.to_vec(), a)).collect();
        if self.params.odd {
            out.extend(half.map(|(b, &a)| (b.to_vec(), -a)));
        }
        out
    }

    /// Fields placed but left out (narrow kernel or singular local system).
    pub fn skipped_fields(&self) -> &[SkippedField] {
        &self.skipped
    }

    /// The parameters the model was fitted with; arc-length placements are recorded as
    /// the explicit centres they produced (raw units), so the model does not carry the
    /// sequences it was placed along.
    pub fn params(&self) -> &LwrValidParams {
        &self.params
    }

    /// Number of receptive fields the model uses (with `odd`, both halves).
    pub fn n_receptive_fields(&self) -> usize {
        self.intercepts.len() * if self.params.odd { 2 } else { 1 }
    }

    /// The largest kernel weight any used field gives the raw input `x` (p values): near 1
    /// inside the data, small far from every centre. Does not allocate.
    pub fn max_weight(&self, x: &[f64]) -> f64 {
        let mut buf = [0.0; LWR_MAX_INPUTS];
        let z = &mut buf[..self.dim];
        self.standardizer.transform_into(x, z);
        let mut best = f64::INFINITY;
        for c in self.centres.chunks_exact(self.dim) {
            let (mut dp, mut dm) = (0.0, 0.0);
            for (&zj, &cj) in z.iter().zip(c) {
                dp += (zj - cj) * (zj - cj);
                dm += (zj + cj) * (zj + cj);
            }
            best = best.min(if self.params.odd { dp.min(dm) } else { dp });
        }
        (-best * self.inv2s2).exp()
    }

    #[inline]
    fn predict_plain(&self, z: &[f64]) -> Prediction {
        const G: usize = QUERY_LANES;
        let (mut wsum, mut ysum, mut wmax) = (0.0, 0.0, 0.0f64);
        let (mut near_d2, mut near_y) = (f64::INFINITY, 0.0);
        let (p, k) = (self.dim, self.intercepts.len());
        let fields = &self.grouped;
        for (g, a) in fields.a.iter().enumerate() {
            let (mut d2, mut dot) = ([0.0; G], [0.0; G]);
            for (j, &zj) in z.iter().enumerate() {
                let (c, b) = (&fields.c[g * p + j], &fields.b[g * p + j]);
                for l in 0..G {
                    let u = zj - c[l];
                    d2[l] += u * u;
                    dot[l] += b[l] * u;
                }
            }
            for l in 0..G.min(k - g * G) {
                let local = dot[l] + a[l];
                let w = (-d2[l] * self.inv2s2).exp();
                wsum += w;
                ysum += w * local;
                wmax = wmax.max(w);
                if d2[l] < near_d2 {
                    near_d2 = d2[l];
                    near_y = local;
                }
            }
        }
        if wmax >= LWR_MIN_WEIGHT {
            Prediction { value: ysum / wsum, supported: true }
        } else {
            Prediction { value: near_y, supported: false }
        }
    }

    /// The odd model sums each field and its twin first, so that the sum at `−z` is the
    /// negated sum at `z` term by term, bit for bit.
    #[inline]
    fn predict_odd(&self, z: &[f64]) -> Prediction {
        const G: usize = QUERY_LANES;
        let (mut wsum, mut ysum, mut wmax) = (0.0, 0.0, 0.0f64);
        let (mut near_d2, mut near_y) = (f64::INFINITY, 0.0);
        let (p, k) = (self.dim, self.intercepts.len());
        let fields = &self.grouped;
        for (g, a) in fields.a.iter().enumerate() {
            let (mut dp, mut dm, mut bp, mut bm) = ([0.0; G], [0.0; G], [0.0; G], [0.0; G]);
            for (j, &zj) in z.iter().enumerate() {
                let (c, b) = (&fields.c[g * p + j], &fields.b[g * p + j]);
                for l in 0..G {
                    let up = zj - c[l];
                    let um = zj + c[l];
                    dp[l] += up * up;
                    dm[l] += um * um;
                    bp[l] += b[l] * up;
                    bm[l] += b[l] * um;
                }
            }
            for l in 0..G.min(k - g * G) {
                let (lp, lm) = (bp[l] + a[l], bm[l] - a[l]);
                let (wp, wm) = ((-dp[l] * self.inv2s2).exp(), (-dm[l] * self.inv2s2).exp());
                wsum += wp + wm;
                ysum += wp * lp + wm * lm;
                wmax = wmax.max(wp.max(wm));
                let d2 = dp[l].min(dm[l]);
                if d2 < near_d2 {
                    near_d2 = d2;
                    near_y = if dp[l] < dm[l] {
                        lp
                    } else if dm[l] < dp[l] {
                        lm
                    } else {
                        0.5 * (lp + lm)
                    };
                }
            }
        }
        if wmax >= LWR_MIN_WEIGHT {
            Prediction { value: ysum / wsum, supported: true }
        } else {
            Prediction { value: near_y, supported: false }
        }
    }
}

impl Predict for LwrModel {
    fn n_inputs(&self) -> usize {
        self.dim
    }

    /// [`Predict::evaluate`]'s value. Unchecked: a wrong length panics, a NaN gives NaN.
    #[inline]
    fn predict(&self, x: &[f64]) -> f64 {
        self.evaluate(x).value
    }

    /// Eq. 6 at the raw input `x`, supported when some receptive field's kernel weight is at
    /// least [`LWR_MIN_WEIGHT`]. Otherwise unsupported, with the local model of the nearest
    /// centre (z-units) as the value: the same local model that answers just inside the
    /// edge, continued linearly (0 when even the squared distances overflow). Unchecked like
    /// [`Predict::predict`]; does not allocate.
    #[inline]
    fn evaluate(&self, x: &[f64]) -> Prediction {
        let mut buf = [0.0; LWR_MAX_INPUTS];
        let z = &mut buf[..self.dim];
        self.standardizer.transform_into(x, z);
        if self.params.odd { self.predict_odd(z) } else { self.predict_plain(z) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ParamGuard;
    use faer::Mat;

    fn fit(params: LwrParams, x: &Mat<f64>, y: &[f64]) -> Result<LwrModel> {
        params.fit(&Dataset::new(x.as_ref(), y).unwrap())
    }

    fn grid(n: usize) -> Mat<f64> {
        Mat::from_fn(n * n, 2, |i, j| if j == 0 { (i % n) as f64 } else { (i / n) as f64 * 0.5 })
    }

    /// Eq. 6 with the fields one by one, in order (plain or odd), as the grouped
    /// prediction must give it bit for bit.
    fn one_by_one(m: &LwrModel, x: &[f64]) -> Prediction {
        let p = m.dim;
        let mut z = vec![0.0; p];
        m.standardizer.transform_into(x, &mut z);
        let (mut wsum, mut ysum, mut wmax) = (0.0, 0.0, 0.0f64);
        let (mut near_d2, mut near_y) = (f64::INFINITY, 0.0);
        for (k, &a) in m.intercepts.iter().enumerate() {
            let (c, b) = (&m.centres[k * p..(k + 1) * p], &m.slopes[k * p..(k + 1) * p]);
            let twins: &[f64] = if m.params.odd { &[1.0, -1.0] } else { &[1.0] };
            let mut terms = Vec::new();
            for &sign in twins {
                let (mut d2, mut dot) = (0.0, 0.0);
                for j in 0..p {
                    let u = z[j] - sign * c[j];
                    d2 += u * u;
                    dot += b[j] * u;
                }
                let local = dot + sign * a;
                terms.push(((-d2 * m.inv2s2).exp(), local, d2));
            }
            let (ws, ys, d_min, l_near) = match terms[..] {
                [(w, l, d)] => (w, w * l, d, l),
                [(wp, lp, dp), (wm, lm, dm)] => {
                    let l_near = if dp < dm {
                        lp
                    } else if dm < dp {
                        lm
                    } else {
                        0.5 * (lp + lm)
                    };
                    (wp + wm, wp * lp + wm * lm, dp.min(dm), l_near)
                }
                _ => unreachable!(),
            };
            wsum += ws;
            ysum += ys;
            wmax = terms.iter().fold(wmax, |acc, t| acc.max(t.0));
            if d_min < near_d2 {
                (near_d2, near_y) = (d_min, l_near);
            }
        }
        if wmax >= LWR_MIN_WEIGHT {
            Prediction { value: ysum / wsum, supported: true }
        } else {
            Prediction { value: near_y, supported: false }
        }
    }

    #[test]
    fn grouped_predictions_are_the_fields_one_by_one() {
        let x =
            Mat::from_fn(400, 3, |i, j| ((i * (j + 2)) as f64 * 0.173).sin() * (1.0 + j as f64));
        let y: Vec<f64> = (0..400).map(|i| x[(i, 0)] * x[(i, 1)] - x[(i, 2)]).collect();
        let data = Dataset::new(x.as_ref(), &y).unwrap();
        for (fields, odd) in [(7, false), (9, true), (4, false), (1, true)] {
            let m = LwrParams::default().fields(fields).odd(odd).check().unwrap().fit(&data);
            let m = m.unwrap();
            assert!(!m.n_receptive_fields().is_multiple_of(QUERY_LANES) || fields == 4);
            for q in 0..200 {
                let t = q as f64 * 0.37;
                // Inside the data, and far out where no field supports the query.
                let scale = if q % 5 == 0 { 50.0 } else { 1.0 };
                let x = [t.sin() * scale, (1.3 * t).cos() * 2.0 * scale, t.cos() - 0.5];
                let (got, want) = (m.evaluate(&x), one_by_one(&m, &x));
                assert_eq!(got.supported, want.supported, "{fields} fields, odd {odd}, q {q}");
                assert_eq!(got.value.to_bits(), want.value.to_bits(), "{fields}, {odd}, q {q}");
            }
        }
    }

    /// The grouped, blocked pass gives every field the sums of the plain formula, added in
    /// sample order, bit for bit: across block boundaries (n is not a multiple of the
    /// block), with samples that some lanes or all lanes weigh 0, and with fewer centres
    /// than lanes.
    #[test]
    fn field_sums_are_the_plain_sums_in_sample_order() {
        let (n, p) = (3 * SAMPLE_BLOCK + 7, 3);
        let z: Vec<f64> = (0..n * p)
            .map(|k| {
                let (i, j) = (k / p, k % p);
                // Every 10th sample lies far from every centre: weight 0 in all lanes.
                let far = if i % 10 == 3 { 40.0 } else { 0.0 };
                far + (0.37 * i as f64 + 1.3 * j as f64).sin() * (1.0 + j as f64)
            })
            .collect();
        let y: Vec<f64> = (0..n).map(|i| (0.11 * i as f64).cos() * 3.0 - 1.0).collect();
        // Centre 4 sits where samples have weight 0 in its lane only.
        let centres =
            [0.0, 0.5, -0.5, 1.0, -1.0, 0.2, -0.3, 0.8, 1.5, 25.0, 25.0, 25.0, 0.1, 0.1, 0.1];
        let inv2s2 = 0.5 / (0.7 * 0.7);
        let q = p + 1;
        let got = field_sums(&z, &y, &centres, p, inv2s2);
        assert_eq!(got.len(), 5);
        for (f, sums) in got.iter().enumerate() {
            let c = &centres[f * p..(f + 1) * p];
            let (mut a, mut r, mut sw, mut sw2) = (vec![0.0; q * q], vec![0.0; q], 0.0, 0.0);
            let mut zero_weight = 0;
            for (zi, &yi) in z.chunks_exact(p).zip(&y) {
                let mut s: Vec<f64> = zi.iter().zip(c).map(|(a, b)| a - b).collect();
                let d2 = s.iter().fold(0.0, |acc, v| acc + v * v);
                s.push(1.0);
                let w = (-d2 * inv2s2).exp();
                if w == 0.0 {
                    zero_weight += 1;
                    continue;
                }
                sw += w;
                sw2 += w * w;
                for k in 0..q {
                    let ws = w * s[k];
                    r[k] += ws * yi;
                    for l in k..q {
                        a[k * q + l] += ws * s[l];
                    }
                }
            }
            assert!(zero_weight >= n / 10, "field {f}: only {zero_weight} samples weigh 0");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&sums.a), bits(&a), "field {f}: a");
            assert_eq!(bits(&sums.r), bits(&r), "field {f}: r");
            assert_eq!((sums.sw.to_bits(), sums.sw2.to_bits()), (sw.to_bits(), sw2.to_bits()));
        }
    }

    #[test]
    fn cholesky_solves_a_small_system() {
        // A = [[4, 2], [2, 3]], x = [1, -1] → r = [2, -1].
        let mut a = vec![4.0, 2.0, 0.0, 3.0];
        let mut r = vec![2.0, -1.0];
        cholesky_solve(&mut a, &mut r, 2).unwrap();
        assert!((r[0] - 1.0).abs() < 1e-15 && (r[1] + 1.0).abs() < 1e-15, "{r:?}");
        let mut a = vec![1.0, 1.0, 0.0, 1.0];
        assert!(cholesky_solve(&mut a, &mut [1.0, 1.0], 2).is_none());
    }

    #[test]
    fn narrow_fields_are_skipped_and_reported() {
        let x = grid(6);
        let y: Vec<f64> = (0..36).map(|i| i as f64).collect();
        let far = vec![vec![100.0, 100.0], vec![2.5, 1.25]];
        let m = fit(LwrParams::default().centres(Centres::Explicit { raw: far }), &x, &y).unwrap();
        assert_eq!(m.n_receptive_fields(), 1);
        assert_eq!(m.skipped_fields().len(), 1);
        assert_eq!(m.skipped_fields()[0].index, 0);
        assert_eq!(m.skipped_fields()[0].reason, SkipReason::NarrowKernel);
    }

    #[test]
    fn all_fields_skipped_is_an_error() {
        let x = grid(3);
        let y = vec![1.0; 9];
        let e = fit(LwrParams::default().bandwidth(1e-3), &x, &y).unwrap_err();
        assert!(matches!(e, Error::NoUsableFields { required: 3, .. }), "{e}");
    }

    #[test]
    fn far_queries_use_the_nearest_field() {
        let x = grid(6);
        let y: Vec<f64> = (0..36).map(|i| ((i % 6) as f64).sin()).collect();
        let m = fit(LwrParams::default().fields(4).bandwidth(0.5), &x, &y).unwrap();
        let q = [1e4, 1e4];
        let mut z = [0.0; 2];
        m.standardizer().transform_into(&q, &mut z);
        let (cs, ls) = (m.centres_z(), m.local_models());
        let d2 = |c: &Vec<f64>| (z[0] - c[0]).powi(2) + (z[1] - c[1]).powi(2);
        let k = (0..cs.len()).min_by(|&a, &b| d2(&cs[a]).total_cmp(&d2(&cs[b]))).unwrap();
        let want = ls[k].0[0] * (z[0] - cs[k][0]) + ls[k].0[1] * (z[1] - cs[k][1]) + ls[k].1;
        assert_eq!(m.predict(&q), want);
        assert_eq!(m.evaluate(&q), Prediction { value: want, supported: false });
        assert!(m.max_weight(&q) < LWR_MIN_WEIGHT);
        assert!(m.evaluate(&[2.0, 1.0]).supported);
    }

    #[test]
    fn check_names_the_bound_and_why() {
        let e = LwrParams::default().fields(LWR_MAX_FIELDS + 1).check().unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("`fields` = 10001") && msg.contains("at most 10000"), "{msg}");
    }

    #[test]
    fn bad_parameters_are_named() {
        let x = grid(3);
        let y = vec![0.0; 9];
        for (p, name) in [
            (LwrParams::default().fields(0), "fields"),
            (LwrParams::default().bandwidth(-1.0), "bandwidth"),
            (LwrParams::default().ridge(f64::NAN), "ridge"),
            (LwrParams::default().fields(LWR_MAX_FIELDS + 1), "fields"),
            (LwrParams::default().centres(Centres::Explicit { raw: vec![vec![1.0]] }), "centres"),
            (
                LwrParams::default()
                    .centres(Centres::Explicit { raw: vec![vec![1.0, 2.0], vec![1.0]] }),
                "centres",
            ),
        ] {
            let e = fit(p, &x, &y).unwrap_err();
            assert!(matches!(e, Error::InvalidParameter { name: n, .. } if n == name), "{e}");
        }
    }

    #[test]
    fn serde_rejects_inconsistent_models() {
        let x = grid(4);
        let y: Vec<f64> = (0..16).map(|i| i as f64).collect();
        let m = fit(LwrParams::default().fields(2), &x, &y).unwrap();
        let mut repr = LwrModelRepr::from(m.clone());
        let back = LwrModel::try_from(repr.clone()).unwrap();
        assert_eq!(back, m);
        let mut short = repr.clone();
        short.slopes.pop();
        assert!(matches!(LwrModel::try_from(short), Err(Error::InvalidModel { .. })));
        let mut nan = repr.clone();
        nan.centres[0] = f64::NAN;
        assert!(LwrModel::try_from(nan).is_err());
        repr.params.bandwidth = 0.0;
        assert!(LwrModel::try_from(repr).is_err());
    }
}

//! A fitted LWR model: its serialized form, checked on load, and its grouped prediction.

use serde::{Deserialize, Serialize};

use super::fit::SkippedField;
use super::params::LwrValidParams;
use super::{LWR_MAX_FIELDS, LWR_MAX_INPUTS, LWR_MIN_WEIGHT};
use crate::data::check_vector;
use crate::error::{Error, Result, bad_model};
use crate::predict::{Predict, Prediction};
use crate::standardize::Standardizer;

/// A fitted LWR model (Eq. 6): the standardizer, the used receptive fields' centres
/// (z-units) and local models `b_mᵀ[z − c_m, 1]`, and the receptive fields that were left out.
///
/// A loaded model is checked: its parameters pass [`LwrParams`](crate::LwrParams)'s check, 1 to
/// [`LWR_MAX_INPUTS`] inputs, 1 to [`LWR_MAX_FIELDS`] receptive fields, centres and slopes of
/// fields × inputs values, every value finite, the standardizer valid (zero means when odd).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "LwrModelRepr")]
pub struct LwrModel {
    pub(super) params: LwrValidParams,
    pub(super) standardizer: Standardizer,
    pub(super) dim: usize,
    /// Used fields (the positive half when odd), row-major K × p, z-units.
    pub(super) centres: Vec<f64>,
    /// Local slopes, row-major K × p, output units per z-unit.
    pub(super) slopes: Vec<f64>,
    /// Local intercepts (the local model's value at its centre), K.
    pub(super) intercepts: Vec<f64>,
    pub(super) skipped: Vec<SkippedField>,
    /// 1 / (2σ²).
    pub(super) inv2s2: f64,
    /// The used fields again, interleaved for prediction (derived, not serialized).
    pub(super) grouped: GroupedFields,
}

crate::checked_deserialize!(LwrModel, LwrModelRepr);

/// Receptive fields whose distances and local models a prediction computes side by side.
const QUERY_LANES: usize = 4;

/// The used fields' centres, slopes and intercepts interleaved in groups of
/// [`QUERY_LANES`] (group g, input j: `c[g·p + j][lane]`), so that a query computes a
/// group's distances and local models in one SIMD register, each lane with exactly the
/// operations of its field alone. Lanes past the last field hold zeros and are never read.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct GroupedFields {
    c: Vec<[f64; QUERY_LANES]>,
    b: Vec<[f64; QUERY_LANES]>,
    a: Vec<[f64; QUERY_LANES]>,
}

impl GroupedFields {
    pub(super) fn new(centres: &[f64], slopes: &[f64], intercepts: &[f64], p: usize) -> Self {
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
        let mut blend = Blend::EMPTY;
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
                blend.add(w, w * local, w, d2[l], || local);
            }
        }
        blend.prediction()
    }

    /// The odd model sums each field and its twin first, so that the sum at `−z` is the
    /// negated sum at `z` term by term, bit for bit.
    #[inline]
    fn predict_odd(&self, z: &[f64]) -> Prediction {
        const G: usize = QUERY_LANES;
        let mut blend = Blend::EMPTY;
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
                // The nearer twin's local model; their mean at equal distances.
                let (dpl, dml) = (dp[l], dm[l]);
                let nearer = || {
                    if dpl < dml {
                        lp
                    } else if dml < dpl {
                        lm
                    } else {
                        0.5 * (lp + lm)
                    }
                };
                blend.add(wp + wm, wp * lp + wm * lm, wp.max(wm), dpl.min(dml), nearer);
            }
        }
        blend.prediction()
    }
}

/// The running sums of a prediction over the receptive fields (plain or odd): Eq. 6's sums
/// of weights and of weighted local models, the largest weight, and the local model of the
/// nearest centre, which answers where no field supports the query.
struct Blend {
    wsum: f64,
    ysum: f64,
    wmax: f64,
    near_d2: f64,
    near_y: f64,
}

impl Blend {
    const EMPTY: Self =
        Self { wsum: 0.0, ysum: 0.0, wmax: 0.0, near_d2: f64::INFINITY, near_y: 0.0 };

    /// One field (or an odd field with its twin): `w` and `wy` added to the sums, `w_top`
    /// its largest weight, `d2` its squared distance and `local` its local model's value
    /// there (read only when it is the nearest so far).
    #[inline(always)]
    fn add(&mut self, w: f64, wy: f64, w_top: f64, d2: f64, local: impl FnOnce() -> f64) {
        self.wsum += w;
        self.ysum += wy;
        self.wmax = self.wmax.max(w_top);
        if d2 < self.near_d2 {
            self.near_d2 = d2;
            self.near_y = local();
        }
    }

    /// Eq. 6 where some weight reaches [`LWR_MIN_WEIGHT`], else the nearest local model.
    #[inline(always)]
    fn prediction(&self) -> Prediction {
        if self.wmax >= LWR_MIN_WEIGHT {
            Prediction { value: self.ysum / self.wsum, supported: true }
        } else {
            Prediction { value: self.near_y, supported: false }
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
    use super::super::testing::{fit, grid};
    use super::*;
    use crate::{Dataset, Fit, LwrParams, ParamGuard};
    use faer::Mat;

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

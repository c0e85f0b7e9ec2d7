//! Input standardization: z-scores computed from the training inputs and stored with a model.
//! Every statistic of standardization in the workspace comes from here, so there is one rule
//! for a constant column.

use faer::{Mat, MatRef};
use serde::{Deserialize, Serialize};

use crate::data::check_matrix;
use crate::error::{Error, Result, bad_model};

/// A per-column affine map `z_j = (x_j − mean_j) / scale_j` from raw units to z-units.
///
/// [`mean`](Standardizer::mean) and [`scale`](Standardizer::scale) have one entry per input
/// column; every mean is finite and every scale finite and positive, so transforming never
/// divides by zero. A loaded standardizer is checked the same way.
///
/// **The constant-column rule.** A column is *constant* when its spread `s` (population
/// standard deviation; root mean square for [`Standardizer::zero_mean`]) satisfies
/// `s ≤ 1e-12 · |mean|`, which includes `s = 0`. Such a spread is the rounding noise of a
/// constant column, not information, and dividing by it would blow rounding errors up to order
/// one; a constant column gets scale 1 (it is only shifted). [`Standardizer::fit_weighted`]
/// reports which columns were constant, for solvers that must refuse them.
///
/// ```
/// use forcegen::regress::Standardizer;
/// use forcegen::regress::faer::Mat;
///
/// let x = Mat::from_fn(4, 2, |i, j| if j == 0 { 3.0 } else { i as f64 });
/// let s = Standardizer::fit(x.as_ref())?;
/// assert_eq!(s.mean(), &[3.0, 1.5]);
/// assert_eq!(s.scale()[0], 1.0); // constant column: shifted only
/// let mut z = [0.0; 2];
/// s.transform_into(&[3.0, 1.5], &mut z);
/// assert_eq!(z, [0.0, 0.0]);
/// # Ok::<(), forcegen::regress::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "StandardizerRepr")]
pub struct Standardizer {
    mean: Vec<f64>,
    scale: Vec<f64>,
}

crate::checked_deserialize!(Standardizer, StandardizerRepr);

/// The serialized form of [`Standardizer`], checked on load.
#[derive(Clone, Serialize, Deserialize)]
struct StandardizerRepr {
    mean: Vec<f64>,
    scale: Vec<f64>,
}

impl From<Standardizer> for StandardizerRepr {
    fn from(s: Standardizer) -> Self {
        Self { mean: s.mean, scale: s.scale }
    }
}

impl TryFrom<StandardizerRepr> for Standardizer {
    type Error = Error;
    fn try_from(r: StandardizerRepr) -> Result<Self> {
        Self::from_parts(r.mean, r.scale)
    }
}

/// The relative spread at or below which a column is constant (see [`Standardizer`]).
pub const CONSTANT_REL: f64 = 1e-12;

/// The constant-column rule: a spread `s` with `s ≤ CONSTANT_REL · |mean|` carries no
/// information.
#[inline]
fn is_constant(spread: f64, mean: f64) -> bool {
    !(spread > CONSTANT_REL * mean.abs() && spread > 0.0)
}

fn max_abs(x: MatRef<'_, f64>, j: usize) -> f64 {
    x.col(j).iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn check_rows(x: MatRef<'_, f64>) -> Result<()> {
    if x.nrows() == 0 {
        return Err(Error::TooFewRows { what: "a standardizer", found: 0, required: 1 });
    }
    check_matrix("inputs", x)
}

impl Standardizer {
    /// Mean and population standard deviation of each column of `x` (n × p, n ≥ 1, finite);
    /// a constant column (see [`Standardizer`]) gets scale 1. Errors: [`Error::TooFewRows`],
    /// [`Error::NonFinite`], and [`Error::StatisticOverflow`] when a column's values are so
    /// large that their mean or spread is not finite.
    pub fn fit(x: MatRef<'_, f64>) -> Result<Self> {
        Ok(Self::fit_weighted(x, None)?.0)
    }

    /// Weighted means and weighted population standard deviations of the columns of `x`
    /// (n × p, finite) with the weights `w` (n values, finite, ≥ 0, positive sum; `None`: all
    /// 1), and the indices of the constant columns, which get scale 1. Rows of weight 0 do
    /// not change the statistics.
    pub fn fit_weighted(x: MatRef<'_, f64>, w: Option<&[f64]>) -> Result<(Self, Vec<usize>)> {
        check_rows(x)?;
        let weight = |i: usize| w.map_or(1.0, |w| w[i]);
        let rows = || (0..x.nrows()).filter(|&i| weight(i) > 0.0);
        let wsum: f64 = rows().map(weight).sum();
        let mut mean = Vec::with_capacity(x.ncols());
        let mut scale = Vec::with_capacity(x.ncols());
        let mut constant = Vec::new();
        for j in 0..x.ncols() {
            let m = rows().map(|i| weight(i) * x[(i, j)]).sum::<f64>() / wsum;
            // Two passes: the centred sum of squares does not cancel catastrophically.
            let var =
                rows().map(|i| weight(i) * ((x[(i, j)] - m) * (x[(i, j)] - m))).sum::<f64>() / wsum;
            let s = var.sqrt();
            for (statistic, v) in [("mean", m), ("standard deviation", s)] {
                if !v.is_finite() {
                    return Err(Error::StatisticOverflow {
                        column: j,
                        statistic,
                        max_abs: max_abs(x, j),
                    });
                }
            }
            mean.push(m);
            if is_constant(s, m) {
                constant.push(j);
                scale.push(1.0);
            } else {
                scale.push(s);
            }
        }
        Ok((Self { mean, scale }, constant))
    }

    /// Mean fixed at 0 and scale the root mean square of each column of `x` (n × p, n ≥ 1,
    /// finite); a constant column (with mean 0, the rule reads: an all-zero column) gets
    /// scale 1. The map is odd, `z(−x) = −z(x)` bit for bit, which odd models (LWR with
    /// `odd = true`) rely on.
    pub fn zero_mean(x: MatRef<'_, f64>) -> Result<Self> {
        check_rows(x)?;
        let n = x.nrows() as f64;
        let mut scale = Vec::with_capacity(x.ncols());
        for j in 0..x.ncols() {
            let rms = (x.col(j).iter().map(|v| v * v).sum::<f64>() / n).sqrt();
            if !rms.is_finite() {
                return Err(Error::StatisticOverflow {
                    column: j,
                    statistic: "root mean square",
                    max_abs: max_abs(x, j),
                });
            }
            scale.push(if is_constant(rms, 0.0) { 1.0 } else { rms });
        }
        Ok(Self { mean: vec![0.0; x.ncols()], scale })
    }

    /// The identity map on `p` inputs (mean 0, scale 1).
    pub fn identity(p: usize) -> Self {
        Self { mean: vec![0.0; p], scale: vec![1.0; p] }
    }

    /// A standardizer with the given means and scales, as stored elsewhere: the lengths must
    /// agree, every mean be finite and every scale finite and positive
    /// ([`Error::InvalidModel`] otherwise).
    pub fn from_parts(mean: Vec<f64>, scale: Vec<f64>) -> Result<Self> {
        const M: &str = "standardizer";
        if mean.len() != scale.len() {
            return Err(bad_model(
                M,
                "scale",
                format!("{} entries for {} means", scale.len(), mean.len()),
            ));
        }
        if let Some(j) = mean.iter().position(|v| !v.is_finite()) {
            return Err(bad_model(M, format!("mean {j}"), format!("{} is not finite", mean[j])));
        }
        if let Some(j) = scale.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(bad_model(
                M,
                format!("scale {j}"),
                format!("{} is not finite and positive", scale[j]),
            ));
        }
        Ok(Self { mean, scale })
    }

    /// Column means in raw units (zeros for [`Standardizer::zero_mean`]).
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Column scales in raw units: the population standard deviation (root mean square for
    /// [`Standardizer::zero_mean`]), 1 for a constant column.
    pub fn scale(&self) -> &[f64] {
        &self.scale
    }

    /// Number of inputs.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Writes the z-scores of one raw input row `x` into `z`. Does not allocate.
    ///
    /// # Panics
    /// If `x.len()` or `z.len()` differs from [`Standardizer::dim`].
    #[inline]
    pub fn transform_into(&self, x: &[f64], z: &mut [f64]) {
        assert!(x.len() == self.dim() && z.len() == self.dim(), "standardizer length mismatch");
        for (((z, x), m), s) in z.iter_mut().zip(x).zip(&self.mean).zip(&self.scale) {
            *z = (x - m) / s;
        }
    }

    /// Writes the raw-unit row of the z-scores `z` into `x` (the inverse of
    /// [`Standardizer::transform_into`], up to rounding). Does not allocate.
    ///
    /// # Panics
    /// If `z.len()` or `x.len()` differs from [`Standardizer::dim`].
    #[inline]
    pub fn inverse_into(&self, z: &[f64], x: &mut [f64]) {
        assert!(x.len() == self.dim() && z.len() == self.dim(), "standardizer length mismatch");
        for (((x, z), m), s) in x.iter_mut().zip(z).zip(&self.mean).zip(&self.scale) {
            *x = z * s + m;
        }
    }

    /// The z-scores of every row of `x` (n × p, p = [`Standardizer::dim`]).
    ///
    /// # Panics
    /// If `x.ncols()` differs from [`Standardizer::dim`].
    pub fn transform(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        assert_eq!(x.ncols(), self.dim(), "standardizer column count mismatch");
        Mat::from_fn(x.nrows(), x.ncols(), |i, j| (x[(i, j)] - self.mean[j]) / self.scale[j])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_column_gets_unit_scale() {
        let x = Mat::from_fn(5, 2, |i, j| if j == 0 { 0.1 } else { i as f64 });
        let (s, constant) = Standardizer::fit_weighted(x.as_ref(), None).unwrap();
        assert_eq!(constant, vec![0]);
        assert_eq!(s.scale()[0], 1.0);
        assert!((s.scale()[1] - 2f64.sqrt()).abs() < 1e-15);
        let z = s.transform(x.as_ref());
        assert!(z.col(0).iter().all(|v| v.abs() < 1e-15));
    }

    #[test]
    fn rounding_noise_of_a_large_constant_is_constant() {
        // 1e6 ± 1e-7: a spread of 1e-13 relative to the mean, below the 1e-12 rule.
        let x = Mat::from_fn(4, 1, |i, _| 1e6 + if i % 2 == 0 { 1e-7 } else { -1e-7 });
        let (s, constant) = Standardizer::fit_weighted(x.as_ref(), None).unwrap();
        assert_eq!(constant, vec![0]);
        assert_eq!(s.scale(), &[1.0]);
    }

    #[test]
    fn zero_weight_rows_do_not_count() {
        let x = Mat::from_fn(4, 1, |i, _| [1.0, 3.0, 100.0, -7.0][i]);
        let (a, _) = Standardizer::fit_weighted(x.as_ref(), Some(&[1.0, 1.0, 0.0, 0.0])).unwrap();
        let two = Mat::from_fn(2, 1, |i, _| [1.0, 3.0][i]);
        assert_eq!(a, Standardizer::fit(two.as_ref()).unwrap());
    }

    #[test]
    fn zero_mean_is_odd_and_rms_scaled() {
        let x = Mat::from_fn(4, 2, |i, j| if j == 0 { [1.0, -1.0, 3.0, -3.0][i] } else { 0.0 });
        let s = Standardizer::zero_mean(x.as_ref()).unwrap();
        assert_eq!(s.mean(), &[0.0, 0.0]);
        assert!((s.scale()[0] - 5f64.sqrt()).abs() < 1e-15);
        assert_eq!(s.scale()[1], 1.0);
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        s.transform_into(&[0.7, -2.5], &mut a);
        s.transform_into(&[-0.7, 2.5], &mut b);
        assert_eq!(a[0].to_bits(), (-b[0]).to_bits());
        assert_eq!(a[1].to_bits(), (-b[1]).to_bits());
    }

    #[test]
    fn empty_nan_and_overflowing_inputs_are_errors() {
        let x = Mat::<f64>::zeros(0, 3);
        assert!(matches!(Standardizer::fit(x.as_ref()), Err(Error::TooFewRows { .. })));
        let x = Mat::from_fn(3, 2, |i, j| if (i, j) == (2, 1) { f64::NAN } else { 1.0 });
        let e = Standardizer::fit(x.as_ref()).unwrap_err();
        assert!(matches!(e, Error::NonFinite { row: 2, column: 1, .. }), "{e}");
        let x = Mat::from_fn(3, 2, |i, j| if j == 1 { [1e300, -1e300, 0.0][i] } else { 1.0 });
        let e = Standardizer::fit(x.as_ref()).unwrap_err();
        assert!(matches!(e, Error::StatisticOverflow { column: 1, .. }), "{e}");
        assert!(Standardizer::zero_mean(x.as_ref()).is_err());
    }

    #[test]
    fn from_parts_checks_what_a_loaded_standardizer_needs() {
        assert!(Standardizer::from_parts(vec![0.0], vec![1.0]).is_ok());
        for (m, s) in [
            (vec![0.0], vec![]),
            (vec![f64::NAN], vec![1.0]),
            (vec![0.0], vec![0.0]),
            (vec![0.0], vec![-1.0]),
            (vec![0.0], vec![f64::INFINITY]),
        ] {
            assert!(
                matches!(Standardizer::from_parts(m, s), Err(Error::InvalidModel { .. })),
                "accepted"
            );
        }
    }
}

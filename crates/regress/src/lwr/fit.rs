//! The LWR fit: centres placed, every field's local system solved from its sums, fields
//! with too little data left out.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::LWR_MAX_INPUTS;
use super::kernel::{FIELD_LANES, FieldSums, field_sums};
use super::model::{GroupedFields, LwrModel};
use super::params::{Centres, LwrValidParams};
use crate::centres::{arc_length, kmeans_pp, merge_close};
use crate::cholesky::cholesky_solve;
use crate::data::Dataset;
use crate::error::{Error, Result, invalid};
use crate::params::Fit;
use crate::standardize::Standardizer;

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

#[cfg(test)]
mod tests {
    use super::super::testing::{fit, grid};
    use super::*;
    use crate::LwrParams;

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
}

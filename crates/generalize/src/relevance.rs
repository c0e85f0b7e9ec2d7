//! Pearson relevance of coupling inputs (Eq. 15, Section 5.2.1).

use motion::Demonstration;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One coefficient: `P = (E[X₁X₂] − E[X₁]E[X₂]) / (σ_X₁ σ_X₂)` between a coupling input
/// of one axis's policy and that axis's force.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RelevanceRow {
    /// The input `X₁` (`x_p`, `v_p`, …: a state of the other axis).
    pub input: String,
    /// The force `X₂` (`f_n`, …).
    pub force: String,
    /// The coefficient; NaN when either series is constant.
    pub pearson: f64,
}

/// The Eq. 15 table: for every axis i and every other axis j, the Pearson coefficient
/// of `x_j` and of `ẋ_j` (the Eq. 14 coupling inputs) with `f_i`, over all samples of
/// all demonstrations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Relevance {
    /// One row per (force axis, coupling input), force axes in order.
    pub rows: Vec<RelevanceRow>,
    /// Samples each coefficient is computed over.
    pub samples: usize,
}

/// Eq. 15 with population moments.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return f64::NAN;
    }
    let nf = n as f64;
    let (ma, mb) = (a[..n].iter().sum::<f64>() / nf, b[..n].iter().sum::<f64>() / nf);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a[..n].iter().zip(&b[..n]) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    if saa == 0.0 || sbb == 0.0 {
        return f64::NAN;
    }
    sab / (saa.sqrt() * sbb.sqrt())
}

/// The Eq. 15 table over `demos` (any lengths; they need the same axes). Pearson
/// coefficients need no common timeline, so the demonstrations are not aligned.
pub fn relevance(demos: &[Demonstration]) -> Result<Relevance> {
    let first = demos.first().ok_or(Error::TooFewDemonstrations { found: 0, required: 1 })?;
    crate::training::check_same_axes(demos)?;
    let axes = first.axes();
    let cat = |get: &dyn Fn(&Demonstration) -> &[f64]| -> Vec<f64> {
        demos.iter().flat_map(|d| get(d).iter().copied()).collect()
    };
    let mut rows = Vec::new();
    for (i, ai) in axes.iter().enumerate() {
        let f = cat(&|d| d.force(i));
        for (j, aj) in axes.iter().enumerate().filter(|&(j, _)| j != i) {
            let x = cat(&|d| d.trajectory().position(j));
            let v = cat(&|d| d.trajectory().velocity(j));
            rows.push(RelevanceRow {
                input: format!("x_{aj}"),
                force: format!("f_{ai}"),
                pearson: pearson(&x, &f),
            });
            rows.push(RelevanceRow {
                input: format!("v_{aj}"),
                force: format!("f_{ai}"),
                pearson: pearson(&v, &f),
            });
        }
    }
    Ok(Relevance { rows, samples: demos.iter().map(Demonstration::len).sum() })
}

impl std::fmt::Display for Relevance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "input,force,pearson")?;
        for r in &self.rows {
            writeln!(f, "{},{},{:.4}", r.input, r.force, r.pearson)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pearson_of_lines_and_constants() {
        let a = [1.0, 2.0, 3.0, 4.0];
        assert!((pearson(&a, &[2.0, 4.0, 6.0, 8.0]) - 1.0).abs() < 1e-15);
        assert!((pearson(&a, &[-1.0, -2.0, -3.0, -4.0]) + 1.0).abs() < 1e-15);
        assert!(pearson(&a, &[1.0; 4]).is_nan());
        // E[X1 X2] − E[X1]E[X2] over σσ, by hand: a = (1,2,3,4), b = (1,3,2,4):
        // means 2.5, 2.5; cov = (2.25 − 0.25 − 0.25 + 2.25)/4 = 1.0; var = 1.25 each.
        assert!((pearson(&a, &[1.0, 3.0, 2.0, 4.0]) - 0.8).abs() < 1e-15);
    }
}

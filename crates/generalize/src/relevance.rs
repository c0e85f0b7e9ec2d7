//! Pearson relevance of coupling inputs (Eq. 15, Section 5.2.1), and beside it their mutual
//! information with the force (KSG estimator), which also sees dependences that are not
//! linear.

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

/// The series of every (force axis, coupling input) pair over `demos`, concatenated over
/// the demonstrations: `(input name, force name, input, force)`, in the order of
/// [`relevance`]'s rows.
type Pairs = Vec<(String, String, Vec<f64>, std::rc::Rc<Vec<f64>>)>;

fn coupling_pairs(demos: &[Demonstration]) -> Result<Pairs> {
    let first = demos.first().ok_or(Error::TooFewDemonstrations { found: 0, required: 1 })?;
    crate::training::check_same_axes(demos)?;
    let axes = first.axes();
    let cat = |get: &dyn Fn(&Demonstration) -> &[f64]| -> Vec<f64> {
        demos.iter().flat_map(|d| get(d).iter().copied()).collect()
    };
    let mut pairs = Vec::new();
    for (i, ai) in axes.iter().enumerate() {
        let f = std::rc::Rc::new(cat(&|d| d.force(i)));
        for (j, aj) in axes.iter().enumerate().filter(|&(j, _)| j != i) {
            let x = cat(&|d| d.trajectory().position(j));
            let v = cat(&|d| d.trajectory().velocity(j));
            pairs.push((format!("x_{aj}"), format!("f_{ai}"), x, f.clone()));
            pairs.push((format!("v_{aj}"), format!("f_{ai}"), v, f.clone()));
        }
    }
    Ok(pairs)
}

/// The Eq. 15 table over `demos` (any lengths; they need the same axes). Pearson
/// coefficients need no common timeline, so the demonstrations are not aligned.
pub fn relevance(demos: &[Demonstration]) -> Result<Relevance> {
    let rows = coupling_pairs(demos)?
        .into_iter()
        .map(|(input, force, x, f)| RelevanceRow { pearson: pearson(&x, &f), input, force })
        .collect();
    Ok(Relevance { rows, samples: demos.iter().map(Demonstration::len).sum() })
}

/// One mutual-information estimate between a coupling input and a force, in nats.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MiRelevanceRow {
    /// The input (`x_p`, `v_p`, …: a state of the other axis).
    pub input: String,
    /// The force (`f_n`, …).
    pub force: String,
    /// `I(input; force)` in nats by the KSG estimator (0 when either is constant; it can be
    /// slightly negative for independent series).
    pub mi: f64,
}

/// The table of [`relevance`] with mutual information in place of the Pearson coefficient.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MiRelevance {
    /// One row per (force axis, coupling input), in the order of [`relevance`]'s rows.
    pub rows: Vec<MiRelevanceRow>,
    /// Samples each estimate is computed over.
    pub samples: usize,
    /// The neighbour order k of the estimator.
    pub k: usize,
}

/// The mutual information of every coupling input with its axis's force over all samples of
/// `demos` (concatenated, not aligned, as in [`relevance`]), by
/// [`regress::MiParams`] with neighbour order `k` and its default jitter and seed. The
/// samples of a demonstration are not independent draws, so the estimate ranks inputs
/// rather than measuring bits exactly.
pub fn mi_relevance(demos: &[Demonstration], k: usize) -> Result<MiRelevance> {
    let params = regress::MiParams::default().k(k);
    let rows = coupling_pairs(demos)?
        .into_iter()
        .map(|(input, force, x, f)| {
            let mi = params.estimate(&x, &f).map_err(|source| Error::Regress {
                axis: force.trim_start_matches("f_").to_string(),
                what: "mutual information",
                source,
            })?;
            Ok(MiRelevanceRow { input, force, mi })
        })
        .collect::<Result<_>>()?;
    Ok(MiRelevance { rows, samples: demos.iter().map(Demonstration::len).sum(), k })
}

impl std::fmt::Display for MiRelevance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "input,force,mi")?;
        for r in &self.rows {
            writeln!(f, "{},{},{:.4}", r.input, r.force, r.mi)?;
        }
        Ok(())
    }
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

    /// Two axes: f_n depends on x_p through a parabola (Pearson ≈ 0), f_p on nothing the
    /// other axis does (an independent series); MI ranks the first far above the second.
    #[test]
    fn mi_sees_a_parabola_that_pearson_misses() {
        use motion::Trajectory;
        let n = 2000;
        let mut state = 9u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let xp: Vec<f64> = (0..n).map(|_| next()).collect();
        let xn: Vec<f64> = (0..n).map(|_| next()).collect();
        let vn: Vec<f64> = (0..n).map(|_| next()).collect();
        let vp: Vec<f64> = (0..n).map(|_| next()).collect();
        let fp: Vec<f64> = (0..n).map(|_| next()).collect();
        let fnn: Vec<f64> = xp.iter().map(|x| x * x + 0.05 * next()).collect();
        let tr = Trajectory::new(
            vec!["n".into(), "p".into()],
            t,
            vec![xn, xp],
            vec![vn, vp],
            vec![vec![0.0; n], vec![0.0; n]],
        )
        .unwrap();
        let d = Demonstration::new(tr, vec![fnn, fp]).unwrap();
        let demos = [d];
        let p = relevance(&demos).unwrap();
        let m = mi_relevance(&demos, 3).unwrap();
        assert_eq!(m.rows.len(), p.rows.len());
        assert_eq!((m.rows[0].input.as_str(), m.rows[0].force.as_str()), ("x_p", "f_n"));
        assert!(p.rows[0].pearson.abs() < 0.1, "{}", p.rows[0].pearson);
        assert!(m.rows[0].mi > 1.0, "{}", m.rows[0].mi);
        // Independent pairs: the estimate's spread at n = 2000 is about 0.016 nats
        // (0.010 at n = 5000, crates/regress/tests/mi.rs), so 0.07 is over four of them.
        for r in &m.rows[1..] {
            assert!(r.mi.abs() < 0.07, "{} with {}: {}", r.input, r.force, r.mi);
        }
        assert!(mi_relevance(&demos, 0).is_err());
        assert!(mi_relevance(&[], 3).is_err());
    }
}

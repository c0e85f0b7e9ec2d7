//! Diagnostics of one execution, computed so that explanations can cite them: Eq. 16
//! split by the phases of the desired motion, the state when the stroke starts, the
//! spans where a learned force had no support or was clamped, and where the inputs first
//! left the demonstrated range.

use serde::Serialize;

use crate::difference_span::DifferenceSpan;
use crate::error::{Error, Result};

/// The phases of a desired trajectory, in time order.
pub const PHASES: [&str; 5] = ["rest", "plunge", "dwell", "stroke", "hold"];

/// A phase boundary is where an axis's desired position first leaves (or last comes
/// within) this fraction of its range from its value at rest (or at the end).
pub const PHASE_FRACTION: f64 = 0.005;

/// Where the phases of a desired trajectory begin: sample indices, non-decreasing;
/// phase k covers `[start[k], start[k + 1])`, the last one ends at `len`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Phases {
    /// First sample of rest, plunge, dwell, stroke, hold.
    pub start: [usize; 5],
    /// Number of samples.
    pub len: usize,
}

impl Phases {
    /// The phases of the desired positions `x_n` (depth) and `x_p` (stroke), each phase
    /// boundary at [`PHASE_FRACTION`] of the axis's range: the plunge starts when `x_n`
    /// leaves its rest value, the stroke when `x_p` does; the dwell starts when `x_n` has
    /// come within that fraction of its depth at the stroke's start (the plunge lasts at
    /// most until the stroke starts), and the hold when `x_p` has come within it of its
    /// final value for good.
    pub fn detect(x_n: &[f64], x_p: &[f64]) -> Result<Self> {
        let len = x_n.len();
        if len < 2 || x_p.len() != len {
            return Err(Error::PhaseSeries { n: len, p: x_p.len() });
        }
        let range = |x: &[f64]| x.iter().map(|v| (v - x[0]).abs()).fold(0.0, f64::max);
        let (rn, rp) = (range(x_n), range(x_p));
        if !(rn > 0.0 && rp > 0.0 && rn.is_finite() && rp.is_finite()) {
            return Err(Error::NoMotion);
        }
        let (en, ep) = (PHASE_FRACTION * rn, PHASE_FRACTION * rp);
        let leaves = |x: &[f64], e: f64| x.iter().position(|v| (v - x[0]).abs() > e);
        let plunge = leaves(x_n, en).unwrap_or(len);
        let stroke = leaves(x_p, ep).unwrap_or(len).max(plunge);
        let depth = x_n[stroke.min(len - 1)];
        let dwell = (plunge..stroke).find(|&k| (x_n[k] - depth).abs() <= en).unwrap_or(stroke);
        let last = x_p[len - 1];
        let hold = x_p.iter().rposition(|v| (v - last).abs() > ep).map_or(len, |k| k + 1);
        let hold = hold.max(stroke);
        Ok(Self { start: [0, plunge, dwell, stroke, hold], len })
    }

    /// The sample range of phase `k`.
    pub fn range(&self, k: usize) -> std::ops::Range<usize> {
        let end = if k + 1 < 5 { self.start[k + 1] } else { self.len };
        self.start[k]..end
    }

    /// The first sample of the stroke.
    pub fn stroke_start(&self) -> usize {
        self.start[3]
    }

    /// Start times of the phases (s), given the sample times.
    pub fn start_times(&self, t: &[f64]) -> [f64; 5] {
        self.start.map(|k| t.get(k).copied().unwrap_or(f64::NAN))
    }
}

/// Eq. 16 of one axis split by phase: the parts sum to the total.
pub fn phase_errors(desired: &[f64], measured: &[f64], phases: &Phases) -> Result<[f64; 5]> {
    if desired.len() != phases.len || measured.len() != phases.len {
        return Err(Error::PhaseLengths {
            desired: desired.len(),
            measured: measured.len(),
            phases: phases.len,
        });
    }
    Ok(std::array::from_fn(|k| {
        phases.range(k).map(|i| (desired[i] - measured[i]) * (desired[i] - measured[i])).sum()
    }))
}

/// A maximal run of consecutive samples with some property.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Span {
    /// Time of the first sample (s).
    pub start_s: f64,
    /// Time of the last sample (s).
    pub end_s: f64,
    /// Number of samples.
    pub samples: usize,
    /// Desired depth x_n at the first sample (mm).
    pub depth_mm: f64,
}

/// The maximal runs of `true` in `mask`, with times `t` and desired depths `x_n` (m).
pub fn spans(mask: &[bool], t: &[f64], x_n: &[f64]) -> Vec<Span> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < mask.len() {
        if !mask[k] {
            k += 1;
            continue;
        }
        let start = k;
        while k < mask.len() && mask[k] {
            k += 1;
        }
        out.push(Span {
            start_s: t[start],
            end_s: t[k - 1],
            samples: k - start,
            depth_mm: 1e3 * x_n[start],
        });
    }
    out
}

/// How one input of a learned policy left the range of the demonstrations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Excursion {
    /// The input (`a_n`, `x_p`, …).
    pub input: String,
    /// Time of the first sample outside the range (s).
    pub first_s: f64,
    /// Desired depth there (mm).
    pub depth_mm: f64,
    /// The value farthest outside the range (SI units).
    pub extreme: f64,
    /// The demonstrated range `[min, max]` of that input.
    pub range: (f64, f64),
    /// Samples outside the range.
    pub samples: usize,
}

/// The diagnostics of one axis of one (case, row).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisDiagnostics {
    /// Eq. 16 of the axis by phase ([`PHASES`] order, m²); sums to the total.
    pub phase_errors: [f64; 5],
    /// Measured minus desired position when the stroke starts (mm).
    pub error_at_stroke_start_mm: f64,
    /// Spans where no receptive field supports the query (LWR: every weight below
    /// `regress::LWR_MIN_WEIGHT`, the model answers with the nearest field's local model;
    /// LWPR: no field activated above the cutoff, the model answers 0 N).
    pub no_support: Vec<Span>,
    /// Spans where the force was clamped to the policy's limit.
    pub clamped: Vec<Span>,
    /// Every input that left the demonstrated range, in input order.
    pub out_of_range: Vec<Excursion>,
    /// DLWR rows: how much of each query offset `s′ − s_min` lies outside the span of the
    /// differences Δπ was fitted on, and where Δπ had no support.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub difference_span: Option<DifferenceSpan>,
}

/// The diagnostics of one (case, row).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Diagnostics {
    /// Axes n, p.
    pub axes: [AxisDiagnostics; 2],
    /// Eq. 16 (E_n, E_p in m²) of the counterfactual execution: the ORACLE's force until
    /// the stroke starts, the row's force from then on.
    pub oracle_until_stroke: [f64; 2],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_of_a_plunge_then_a_stroke() {
        // rest 10, plunge 10, dwell 5, stroke 20, hold 5 samples.
        let mut x_n = vec![0.0; 10];
        x_n.extend((1..=10).map(|k| k as f64));
        x_n.extend(vec![10.0; 30]);
        let mut x_p = vec![0.0; 25];
        x_p.extend((1..=20).map(|k| k as f64));
        x_p.extend(vec![20.0; 5]);
        let p = Phases::detect(&x_n, &x_p).unwrap();
        assert_eq!(p.start, [0, 10, 19, 25, 44]);
        assert_eq!(p.range(4), 44..50);
        let parts = phase_errors(&x_n, &vec![0.0; 50], &p).unwrap();
        let total: f64 = x_n.iter().map(|v| v * v).sum();
        assert_eq!(parts.iter().sum::<f64>(), total);
        assert_eq!(parts[0], 0.0);
        assert!(Phases::detect(&x_n, &vec![0.0; 50]).is_err());
    }

    #[test]
    fn spans_are_maximal_runs() {
        let mask = [false, true, true, false, true];
        let t = [0.0, 0.1, 0.2, 0.3, 0.4];
        let s = spans(&mask, &t, &[0.0, 0.001, 0.002, 0.003, 0.004]);
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].start_s, s[0].end_s, s[0].samples), (0.1, 0.2, 2));
        assert!((s[1].depth_mm - 4.0).abs() < 1e-12);
    }
}

//! Scores of one execution: the paper's Eq. 16 and the figures we report beside it.

use serde::Serialize;

use crate::error::{Error, Result};

/// Scores of one execution against its desired trajectory (axes n, p).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scores {
    /// Eq. 16 on axis n: `Σ_t (x_d,t − x̃_m,t)²` over the L samples, in m².
    pub e_n: f64,
    /// Eq. 16 on axis p, in m².
    pub e_p: f64,
    /// RMS of the applied force minus the reference force on axis n (N); NaN when no
    /// reference force was given.
    pub force_rmse_n: f64,
    /// The same on axis p (N).
    pub force_rmse_p: f64,
    /// Final measured depth minus final desired depth, in mm.
    pub final_depth_error_mm: f64,
    /// Final measured stroke position minus final desired stroke position, in mm.
    pub final_stroke_error_mm: f64,
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<()> {
    if expected != found {
        return Err(Error::Length { what, expected, found });
    }
    Ok(())
}

/// Eq. 16: the sum over samples of the squared tracking error, in the square of the
/// positions' unit.
pub fn tracking_error(desired: &[f64], measured: &[f64]) -> Result<f64> {
    check_len("the measured positions", desired.len(), measured.len())?;
    Ok(desired.iter().zip(measured).map(|(d, m)| (d - m) * (d - m)).sum())
}

/// Root-mean-square difference of two force series.
pub fn rmse(a: &[f64], b: &[f64]) -> Result<f64> {
    check_len("the force profile", b.len(), a.len())?;
    if a.is_empty() {
        return Err(Error::Empty { what: "force profile" });
    }
    let s: f64 = a.iter().zip(b).map(|(p, q)| (p - q) * (p - q)).sum();
    Ok((s / a.len() as f64).sqrt())
}

/// The forces of one execution, per axis (N): what was applied and what it is compared to.
#[derive(Debug, Clone, Copy)]
pub struct Forces<'a> {
    /// The applied force profile.
    pub applied: [&'a [f64]; 2],
    /// The reference (the continuous oracle in the benchmark).
    pub reference: [&'a [f64]; 2],
}

/// Scores an execution: `desired[axis]` and `measured[axis]` positions (m), and
/// optionally the applied and reference forces.
pub fn score(
    desired: [&[f64]; 2],
    measured: [&[f64]; 2],
    forces: Option<Forces<'_>>,
) -> Result<Scores> {
    if desired[0].is_empty() {
        return Err(Error::Empty { what: "desired trajectory" });
    }
    let e_n = tracking_error(desired[0], measured[0])?;
    let e_p = tracking_error(desired[1], measured[1])?;
    let (force_rmse_n, force_rmse_p) = match forces {
        Some(Forces { applied, reference }) => {
            (rmse(applied[0], reference[0])?, rmse(applied[1], reference[1])?)
        }
        None => (f64::NAN, f64::NAN),
    };
    let last = |s: &[f64]| s[s.len() - 1];
    Ok(Scores {
        e_n,
        e_p,
        force_rmse_n,
        force_rmse_p,
        final_depth_error_mm: 1e3 * (last(measured[0]) - last(desired[0])),
        final_stroke_error_mm: 1e3 * (last(measured[1]) - last(desired[1])),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq16_is_a_sum_of_squares() {
        let e = tracking_error(&[0.0, 1.0, 2.0], &[0.5, 1.0, 1.0]).unwrap();
        assert_eq!(e, 0.25 + 1.0);
        assert!(tracking_error(&[0.0], &[0.0, 1.0]).is_err());
    }

    #[test]
    fn scores_report_final_errors_in_mm() {
        let d = [0.0, 0.010];
        let m = [0.0, 0.011];
        let s = score([&d, &d], [&m, &d], Some(Forces { applied: [&d, &d], reference: [&m, &d] }))
            .unwrap();
        assert!((s.final_depth_error_mm - 1.0).abs() < 1e-12);
        assert_eq!(s.final_stroke_error_mm, 0.0);
        assert!((s.force_rmse_n - (0.001f64.powi(2) / 2.0).sqrt()).abs() < 1e-15);
    }
}

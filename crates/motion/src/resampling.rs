//! Logs at any rate, or with jittered stamps, onto a uniform grid.
//!
//! Every channel is interpolated linearly between the two samples around each grid
//! time (positions, forces, and logged velocities and accelerations alike); the grid
//! starts at the first sample and ends at the last grid time not after the last sample.
//! Velocities and accelerations that are recomputed (the default) are computed after
//! resampling, by the Savitzky–Golay filter on the uniform grid. The largest gap between
//! consecutive samples is measured in median steps: above [`GAP_WARNING_STEPS`] it is
//! worth a warning, above [`Resampling::max_gap_steps`] it is an error.

use crate::error::{Error, Result};
use crate::schema::quantity_of;
use crate::table::Table;
use crate::trajectory::resample;

/// Default limit on a gap between samples, in median steps: resampling refuses to
/// bridge more than four missing samples in a row.
pub const DEFAULT_MAX_GAP_STEPS: f64 = 5.0;

/// A gap of at least this many median steps (one missing sample and jitter) is reported
/// as suspicious ([`ResampleReport::gap_is_suspicious`]).
pub const GAP_WARNING_STEPS: f64 = 1.5;

/// At most this many samples per channel come out of a resampling (5.5 hours at 1 kHz),
/// so that a mistyped rate is an error, not an exhausted memory.
pub const MAX_RESAMPLED_SAMPLES: usize = 20_000_000;

/// A resampling onto a uniform grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resampling {
    /// The rate of the grid (Hz).
    pub rate: f64,
    /// The longest gap between consecutive samples that is bridged, in median steps.
    pub max_gap_steps: f64,
}

impl Resampling {
    /// A resampling at `rate` Hz with the default gap limit ([`DEFAULT_MAX_GAP_STEPS`]).
    pub fn new(rate: f64) -> Self {
        Self { rate, max_gap_steps: DEFAULT_MAX_GAP_STEPS }
    }
}

/// What a resampling did.
#[derive(Debug, Clone, PartialEq)]
pub struct ResampleReport {
    /// Samples read.
    pub input_samples: usize,
    /// Samples on the grid.
    pub output_samples: usize,
    /// The grid's rate (Hz).
    pub rate: f64,
    /// Median step between the samples read (s).
    pub median_step: f64,
    /// Largest step between consecutive samples read (s).
    pub largest_gap: f64,
    /// Time of the sample before the largest gap (s).
    pub gap_start: f64,
}

impl ResampleReport {
    /// The largest gap in median steps.
    pub fn gap_steps(&self) -> f64 {
        self.largest_gap / self.median_step
    }
    /// Whether the largest gap is at least [`GAP_WARNING_STEPS`] median steps.
    pub fn gap_is_suspicious(&self) -> bool {
        self.gap_steps() >= GAP_WARNING_STEPS
    }
}

impl std::fmt::Display for ResampleReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} samples (median step {} s, {:.3} Hz) resampled onto {} samples at {} Hz; the \
             largest gap between samples is {} s ({:.2} median steps) after t = {} s",
            self.input_samples,
            self.median_step,
            1.0 / self.median_step,
            self.output_samples,
            self.rate,
            self.largest_gap,
            self.gap_steps(),
            self.gap_start
        )
    }
}

/// Median step, largest step and the time before it; `t` strictly increasing, ≥ 2 samples.
fn steps(t: &[f64]) -> (f64, f64, f64) {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let (k, gap) = d
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |(bk, bg), (k, &g)| if g > bg { (k, g) } else { (bk, bg) });
    let mid = d.len() / 2;
    let median = *d.select_nth_unstable_by(mid, f64::total_cmp).1;
    (median, gap, t[k])
}

/// Checks a resampling's rate and gap limit.
fn check(opts: &Resampling) -> Result<()> {
    check_rate_and_gap(opts.rate, opts.max_gap_steps)
}

/// Checks a resampling rate (Hz) and a gap limit (median steps), as a resampling and a bag
/// import take them.
pub(crate) fn check_rate_and_gap(rate: f64, max_gap_steps: f64) -> Result<()> {
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::InvalidParameter {
            name: "rate",
            value: rate.to_string(),
            reason: "must be a positive number of Hz".into(),
        });
    }
    if max_gap_steps.is_nan() || max_gap_steps < 1.0 {
        return Err(Error::InvalidParameter {
            name: "max_gap_steps",
            value: max_gap_steps.to_string(),
            reason: "must be at least 1 (median steps)".into(),
        });
    }
    Ok(())
}

/// `columns` sampled at the strictly increasing times `t` (any spacing), linearly
/// interpolated onto the uniform grid `t[0] + k / rate`; errors when a gap exceeds the
/// limit or the grid would exceed [`MAX_RESAMPLED_SAMPLES`].
///
/// ```
/// use forcegen::motion::{Resampling, resample_uniform};
/// let t = [0.0, 0.0021, 0.0039, 0.0061];
/// let (grid, c, report) = resample_uniform(&t, &[vec![0.0, 2.1, 3.9, 6.1]], &Resampling::new(500.0))?;
/// assert_eq!(grid.len(), 4);
/// assert!((c[0][2] - 4.0).abs() < 1e-12);
/// assert!(!report.gap_is_suspicious());
/// # Ok::<(), forcegen::motion::Error>(())
/// ```
pub fn resample_uniform(
    t: &[f64],
    columns: &[Vec<f64>],
    opts: &Resampling,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, ResampleReport)> {
    check(opts)?;
    if t.len() >= 2 && t.iter().all(|v| v.is_finite()) {
        let samples = (t[t.len() - 1] - t[0]) * opts.rate;
        if samples >= MAX_RESAMPLED_SAMPLES as f64 {
            return Err(Error::InvalidParameter {
                name: "rate",
                value: opts.rate.to_string(),
                reason: "gives more than 20 000 000 samples over the recording (is the rate \
                         in Hz and the time in seconds?)"
                    .into(),
            });
        }
    }
    let (grid, out) = resample(t, columns, 1.0 / opts.rate)?;
    let (median, gap, start) = steps(t);
    let report = ResampleReport {
        input_samples: t.len(),
        output_samples: grid.len(),
        rate: opts.rate,
        median_step: median,
        largest_gap: gap,
        gap_start: start,
    };
    if report.gap_steps() > opts.max_gap_steps {
        return Err(Error::GapTooLong {
            gap,
            start,
            steps: report.gap_steps(),
            median,
            limit: opts.max_gap_steps,
        });
    }
    if grid.len() < 2 {
        return Err(Error::TooFewSamples {
            what: format!("a grid at {} Hz over {} s", opts.rate, t[t.len() - 1] - t[0]),
            found: grid.len(),
            required: 2,
        });
    }
    Ok((grid, out, report))
}

/// The table's `t` and schema columns (`x_`, `v_`, `a_`, `f_`) resampled onto a uniform
/// grid; other columns are dropped. Errors name the file, and the line of a bad time.
pub fn resample_table(table: &Table, opts: &Resampling) -> Result<(Table, ResampleReport)> {
    let t = table.column("t")?;
    let (headers, columns): (Vec<String>, Vec<Vec<f64>>) = table
        .headers()
        .iter()
        .zip(table.columns())
        .filter(|(h, _)| h.as_str() != "t" && quantity_of(h).is_some())
        .map(|(h, c)| (h.clone(), c.clone()))
        .unzip();
    let (grid, out, report) = resample_uniform(t, &columns, opts).map_err(|e| Error::Csv {
        file: table.source().to_path_buf(),
        line: match &e {
            Error::TimeNotIncreasing { index, .. } => Some(*index as u64 + 2),
            _ => None,
        },
        column: match &e {
            Error::TimeNotIncreasing { .. } | Error::GapTooLong { .. } => Some("t".into()),
            _ => None,
        },
        message: e.to_string(),
    })?;
    let mut h = vec!["t".to_string()];
    h.extend(headers);
    let mut c = vec![grid];
    c.extend(out);
    Ok((Table::new(h, c)?.with_source(table.source()), report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jittered_stamps_onto_a_grid_with_the_largest_gap() {
        // 500 Hz with ±0.2 ms jitter and one dropped sample after sample 40.
        let mut t: Vec<f64> = (0..100)
            .map(|k| k as f64 * 2e-3 + 2e-4 * ((k * 7919 % 11) as f64 / 5.0 - 1.0))
            .collect();
        t.remove(41);
        let x: Vec<f64> = t.iter().map(|t| 3.0 * t - 1.0).collect();
        let (g, c, r) = resample_uniform(&t, &[x], &Resampling::new(1000.0)).unwrap();
        for (tq, v) in g.iter().zip(&c[0]) {
            assert!((v - (3.0 * tq - 1.0)).abs() < 1e-12);
        }
        assert_eq!(r.input_samples, 99);
        assert_eq!(r.gap_start, t[40]);
        assert!(r.gap_is_suspicious() && r.gap_steps() > 1.6 && r.gap_steps() < 2.4, "{r}");
        crate::check_uniform_time(&g).unwrap();
        let strict = Resampling { rate: 1000.0, max_gap_steps: 1.5 };
        let e = resample_uniform(&t, &[t.clone()], &strict).unwrap_err();
        assert!(matches!(e, Error::GapTooLong { .. }), "{e}");
        assert!(e.to_string().contains("--max-gap"), "{e}");
    }

    #[test]
    fn refuses_bad_rates() {
        let t = [0.0, 1.0, 2.0];
        let c = [t.to_vec()];
        for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(resample_uniform(&t, &c, &Resampling::new(rate)).is_err());
        }
        let e = resample_uniform(&t, &c, &Resampling::new(1e8)).unwrap_err().to_string();
        assert!(e.contains("20 000 000"), "{e}");
        let e = resample_uniform(&t, &c, &Resampling::new(0.4)).unwrap_err().to_string();
        assert!(e.contains("too few samples"), "{e}");
    }
}

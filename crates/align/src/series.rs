//! Input checks, channel normalization and weighting: everything that turns the user's
//! series into the plain row-major arrays the DTW kernels work on.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How channels are scaled before the local cost is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Normalization {
    /// Raw values (the convention of dtaidistance, tslearn and dtw-python).
    #[default]
    None,
    /// Each series z-scored per channel with its own mean and standard deviation
    /// (Keogh's convention; the default when aligning demonstrations by phase).
    PerSeries,
    /// Every series z-scored per channel with the mean and standard deviation of all the
    /// series of the call pooled together (both series of a pair; every demonstration of
    /// an alignment), so relative amplitudes are kept.
    Pooled,
}

impl std::str::FromStr for Normalization {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "none" => Ok(Self::None),
            "series" | "per-series" => Ok(Self::PerSeries),
            "pooled" => Ok(Self::Pooled),
            _ => Err(format!("unknown normalization `{s}` (expected none, series or pooled)")),
        }
    }
}

impl std::fmt::Display for Normalization {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::None => "none",
            Self::PerSeries => "series",
            Self::Pooled => "pooled",
        })
    }
}

/// Checks one row-major series and returns its number of rows.
pub(crate) fn check_series(which: &str, data: &[f64], channels: usize) -> Result<usize> {
    if channels == 0 {
        return Err(Error::NoChannels);
    }
    if data.is_empty() {
        return Err(Error::EmptySeries { which: which.to_string(), channels });
    }
    if !data.len().is_multiple_of(channels) {
        return Err(Error::Ragged { which: which.to_string(), len: data.len(), channels });
    }
    if let Some(k) = data.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite {
            which: which.to_string(),
            row: k / channels,
            channel: k % channels,
            value: data[k],
        });
    }
    Ok(data.len() / channels)
}

/// Square roots of the channel weights (so that a plain squared distance of the scaled
/// series is the weighted cost), or `None` when every weight is 1.
pub(crate) fn weight_scales(weights: Option<&[f64]>, channels: usize) -> Result<Option<Vec<f64>>> {
    let Some(w) = weights else { return Ok(None) };
    if w.len() != channels {
        return Err(Error::WeightsLength { found: w.len(), channels });
    }
    if let Some(index) = w.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(Error::InvalidWeight { index, value: w[index] });
    }
    Ok(Some(w.iter().map(|v| v.sqrt()).collect()))
}

/// Per-channel mean and standard deviation (population, ddof = 0) over `series`.
pub(crate) fn moments(series: &[&[f64]], channels: usize) -> (Vec<f64>, Vec<f64>) {
    let mut mean = vec![0.0; channels];
    let mut count = 0usize;
    for s in series {
        for row in s.chunks_exact(channels) {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v;
            }
        }
        count += s.len() / channels;
    }
    let count = count.max(1) as f64;
    mean.iter_mut().for_each(|m| *m /= count);
    // Two passes: the centred sum of squares does not cancel catastrophically.
    let mut var = vec![0.0; channels];
    for s in series {
        for row in s.chunks_exact(channels) {
            for ((q, v), m) in var.iter_mut().zip(row).zip(&mean) {
                *q += (v - m) * (v - m);
            }
        }
    }
    let std = var
        .iter()
        .zip(&mean)
        .map(|(q, m)| {
            let spread = (q / count).sqrt();
            if is_constant(spread, *m) { 1.0 } else { spread }
        })
        .collect();
    (mean, std)
}

/// The relative spread at or below which a channel is constant: the same constant-column
/// rule, with the same value, as `forcegen_regress::Standardizer` (a test checks both agree;
/// align does not depend on regress). A constant channel is only shifted, so it enters the
/// cost as (rounding-level) zeros instead of having its rounding noise blown up to order one.
pub const CONSTANT_REL: f64 = 1e-12;

fn is_constant(spread: f64, mean: f64) -> bool {
    !(spread > CONSTANT_REL * mean.abs() && spread > 0.0)
}

pub(crate) fn scale_into(
    out: &mut [f64],
    channels: usize,
    mean: &[f64],
    std: &[f64],
    w: Option<&[f64]>,
) {
    for row in out.chunks_exact_mut(channels) {
        for (k, v) in row.iter_mut().enumerate() {
            // `moments` gives a constant channel the scale 1, so `std` is never 0 here.
            *v = (*v - mean[k]) * (1.0 / std[k]) * w.map_or(1.0, |w| w[k]);
        }
    }
}

/// Normalized, weighted copies of already-checked series (all with `channels` channels).
pub(crate) fn prepare(
    series: &[&[f64]],
    channels: usize,
    normalization: Normalization,
    scales: Option<&[f64]>,
) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = series.iter().map(|s| s.to_vec()).collect();
    match normalization {
        Normalization::None => {
            if let Some(w) = scales {
                let zero = vec![0.0; channels];
                let one = vec![1.0; channels];
                out.iter_mut().for_each(|o| scale_into(o, channels, &zero, &one, Some(w)));
            }
        }
        Normalization::PerSeries => {
            for o in &mut out {
                let (mean, std) = moments(&[o.as_slice()], channels);
                scale_into(o, channels, &mean, &std, scales);
            }
        }
        Normalization::Pooled => {
            let (mean, std) = moments(series, channels);
            out.iter_mut().for_each(|o| scale_into(o, channels, &mean, &std, scales));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_the_problem() {
        assert!(matches!(check_series("a", &[], 2), Err(Error::EmptySeries { .. })));
        assert!(matches!(check_series("a", &[1.0], 0), Err(Error::NoChannels)));
        let e = check_series("b", &[1.0, 2.0, 3.0], 2).unwrap_err();
        assert!(e.to_string().contains("3 values") && e.to_string().contains("2 channels"), "{e}");
        let e = check_series("b", &[1.0, 2.0, 3.0, f64::NAN], 2).unwrap_err();
        assert!(matches!(e, Error::NonFinite { row: 1, channel: 1, .. }), "{e}");
        assert!(matches!(weight_scales(Some(&[1.0]), 2), Err(Error::WeightsLength { .. })));
        assert!(matches!(
            weight_scales(Some(&[1.0, -1.0]), 2),
            Err(Error::InvalidWeight { index: 1, .. })
        ));
    }

    #[test]
    fn per_series_z_scores_and_constant_channels_are_only_shifted() {
        let s = [1.0, 5.0, 2.0, 5.0, 3.0, 5.0];
        let p = prepare(&[&s], 2, Normalization::PerSeries, None);
        let col0: Vec<f64> = p[0].iter().step_by(2).copied().collect();
        let mean: f64 = col0.iter().sum::<f64>() / 3.0;
        let var: f64 = col0.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 3.0;
        assert!(mean.abs() < 1e-15 && (var - 1.0).abs() < 1e-12);
        assert!(p[0].iter().skip(1).step_by(2).all(|v| *v == 0.0));
    }

    #[test]
    fn rounding_noise_of_a_large_constant_is_not_blown_up() {
        // 1e6 plus noise at the 1e-10 level: a spread far below 1e-12 · |mean|.
        let s = [1e6, 0.0, 1e6 + 1e-10, 1.0, 1e6 - 1e-10, 2.0];
        let p = prepare(&[&s], 2, Normalization::PerSeries, None);
        assert!(p[0].iter().step_by(2).all(|v| v.abs() < 1e-9), "{:?}", p[0]);
    }

    #[test]
    fn pooled_keeps_relative_amplitude() {
        let a = [0.0, 2.0];
        let b = [0.0, 4.0];
        let p = prepare(&[&a, &b], 1, Normalization::Pooled, None);
        assert!(((p[1][1] - p[1][0]) / (p[0][1] - p[0][0]) - 2.0).abs() < 1e-12);
    }
}

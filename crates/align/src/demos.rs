//! Aligning K demonstrations onto the timeline of one reference (the paper's
//! Section 5.2.1): every demonstration is warped onto the reference's N indices.

use motion::{Demonstration, Trajectory};
use rayon::prelude::*;

use crate::dtw::{DtwOptions, distance_prepared, dtw_prepared};
use crate::error::{Error, Result};
use crate::series::{Normalization, check_series, moments, scale_into, weight_scales};

/// Which reference the demonstrations are aligned onto.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Demonstration `k` (0-based) of the list.
    Index(usize),
    /// The medoid: the demonstration with the least total DTW distance to the others
    /// (the lowest index on ties).
    Medoid,
    /// A DTW barycenter average (DBA; Petitjean, Ketterlin & Gançarski 2011), started
    /// from the medoid and refined `iterations` times; it has the medoid's length and
    /// time stamps.
    Dba {
        /// Number of DBA refinement steps (0 gives the medoid).
        iterations: usize,
    },
}

/// Which channels of every axis enter the DTW cost. All channels are carried through
/// the warp either way. The cost channels are ordered as in the demonstration CSV: the
/// enabled kinds in the order x, v, a, f, and within a kind the axes in order (this is
/// the order of [`DtwOptions::weights`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AlignChannels {
    /// Positions x.
    pub position: bool,
    /// Velocities v.
    pub velocity: bool,
    /// Accelerations a.
    pub acceleration: bool,
    /// Forces f.
    pub force: bool,
}

impl Default for AlignChannels {
    /// x, v and f of every axis, not a (the paper's Section 5.2.1).
    fn default() -> Self {
        Self { position: true, velocity: true, acceleration: false, force: true }
    }
}

impl AlignChannels {
    fn kinds(&self) -> Vec<usize> {
        [self.position, self.velocity, self.acceleration, self.force]
            .iter()
            .enumerate()
            .filter_map(|(k, on)| on.then_some(k))
            .collect()
    }
}

/// Options of [`align_demonstrations`].
#[derive(Clone, Debug, PartialEq)]
pub struct AlignOptions {
    /// The DTW of each demonstration against the reference; `upper_bound` is not used.
    /// Default: z-scored per series, no band, weights 1.
    pub dtw: DtwOptions,
    /// The channels of the cost (default: x, v, f of every axis).
    pub channels: AlignChannels,
}

impl Default for AlignOptions {
    fn default() -> Self {
        Self {
            dtw: DtwOptions { normalization: Normalization::PerSeries, ..Default::default() },
            channels: AlignChannels::default(),
        }
    }
}

/// Demonstrations on one common timeline.
#[derive(Clone, Debug)]
pub struct Aligned {
    /// The K demonstrations, each with the reference's N samples and time stamps.
    pub demonstrations: Vec<Demonstration>,
    /// Per demonstration, its warping path as pairs (reference index, own index).
    pub paths: Vec<Vec<(usize, usize)>>,
    /// Per demonstration, its DTW distance to the reference (0 for the reference).
    pub distances: Vec<f64>,
    /// The reference's 0-based index, or `usize::MAX` for a DBA average.
    pub reference: usize,
    /// The common time stamps (s), N of them.
    pub reference_timeline: Vec<f64>,
    /// The DBA average itself (every channel), for [`Reference::Dba`]; `None` otherwise.
    pub average: Option<Demonstration>,
}

/// One aligned demonstration, its path and its distance to the reference.
type Warped = (Demonstration, Vec<(usize, usize)>, f64);

/// Every channel of a demonstration, row-major n × 4A: x, v, a, f of each axis.
fn full_matrix(d: &Demonstration) -> Vec<f64> {
    let axes = d.axes().len();
    let tr = d.trajectory();
    let cols: Vec<&[f64]> = (0..4)
        .flat_map(|kind| {
            (0..axes).map(move |i| match kind {
                0 => tr.position(i),
                1 => tr.velocity(i),
                2 => tr.acceleration(i),
                _ => d.force(i),
            })
        })
        .collect();
    let mut out = Vec::with_capacity(d.len() * cols.len());
    for k in 0..d.len() {
        out.extend(cols.iter().map(|c| c[k]));
    }
    out
}

/// The cost channels (selected kinds) of a row-major n × 4A matrix.
fn features(full: &[f64], axes: usize, kinds: &[usize]) -> Vec<f64> {
    let width = 4 * axes;
    let mut out = Vec::with_capacity(full.len() / width * kinds.len() * axes);
    for row in full.chunks_exact(width) {
        for &kind in kinds {
            out.extend_from_slice(&row[kind * axes..(kind + 1) * axes]);
        }
    }
    out
}

/// Normalizes and weights cost features; `pooled` holds the statistics of
/// [`Normalization::Pooled`].
struct Prep {
    channels: usize,
    normalization: Normalization,
    scales: Option<Vec<f64>>,
    pooled: Option<(Vec<f64>, Vec<f64>)>,
}

impl Prep {
    fn apply(&self, mut f: Vec<f64>) -> Vec<f64> {
        let c = self.channels;
        let (mean, std) = match (self.normalization, &self.pooled) {
            (Normalization::None, _) => (vec![0.0; c], vec![1.0; c]),
            (Normalization::Pooled, Some(p)) => p.clone(),
            _ => moments(&[f.as_slice()], c),
        };
        scale_into(&mut f, c, &mean, &std, self.scales.as_deref());
        f
    }
}

/// Maps `values` (m × c, row-major) onto the n indices of a reference along a warping
/// path of pairs (reference index, own index) from (0, 0) to (n − 1, m − 1): row i of
/// the result is the mean of the rows matched to reference index i.
///
/// ```
/// let path = [(0, 0), (0, 1), (1, 2)];
/// let out = forcegen_align::warp_to_reference(&[1.0, 3.0, 7.0], 1, 2, &path)?;
/// assert_eq!(out, [2.0, 7.0]);
/// # Ok::<(), forcegen_align::Error>(())
/// ```
pub fn warp_to_reference(
    values: &[f64],
    channels: usize,
    n: usize,
    path: &[(usize, usize)],
) -> Result<Vec<f64>> {
    let m = check_series("values", values, channels)?;
    let valid = path.first() == Some(&(0, 0))
        && path.last() == Some(&(n.wrapping_sub(1), m - 1))
        && path.windows(2).all(|w| {
            let (di, dj) = (w[1].0.wrapping_sub(w[0].0), w[1].1.wrapping_sub(w[0].1));
            matches!((di, dj), (1, 1) | (1, 0) | (0, 1))
        });
    if !valid {
        return Err(Error::InvalidParameter {
            name: "path",
            value: format!("{} pairs", path.len()),
            reason: format!(
                "not a warping path from (0, 0) to ({}, {}) with steps (1,1), (1,0), (0,1)",
                n as isize - 1,
                m - 1
            ),
        });
    }
    let mut out = vec![0.0; n * channels];
    let mut count = vec![0usize; n];
    for &(i, j) in path {
        count[i] += 1;
        for (o, v) in out[i * channels..(i + 1) * channels]
            .iter_mut()
            .zip(&values[j * channels..(j + 1) * channels])
        {
            *o += v;
        }
    }
    for (row, &k) in out.chunks_exact_mut(channels).zip(&count) {
        if k > 1 {
            let inv = k as f64;
            row.iter_mut().for_each(|v| *v /= inv);
        }
    }
    Ok(out)
}

/// Aligns demonstrations (all with the same axes) onto one reference's timeline.
///
/// The DTW cost uses the channels of `opts.channels` (default x, v and f of every axis),
/// normalized as `opts.dtw` says (default z-scored per series). Every demonstration is
/// then mapped onto the reference's N indices — for each reference index, the mean of
/// that demonstration's samples matched to it — for every channel x, v, a and f: nothing
/// is re-derived after the warp, so compute derivatives on each demonstration's own time
/// base first. The aligned reference equals the reference. Parallel over demonstrations.
///
/// ```
/// use motion::{Demonstration, Trajectory};
/// let demo = |shift: usize| {
///     let t: Vec<f64> = (0..40).map(|k| k as f64 * 0.01).collect();
///     let x: Vec<f64> = (0..40).map(|k| ((k.max(shift) - shift) as f64 * 0.2).sin()).collect();
///     let tr = Trajectory::new(vec!["n".into()], t, vec![x.clone()], vec![x.clone()], vec![x.clone()])?;
///     Demonstration::new(tr, vec![x])
/// };
/// let demos = vec![demo(0)?, demo(3)?];
/// let al = forcegen_align::align_demonstrations(&demos, forcegen_align::Reference::Index(0), &Default::default())?;
/// assert_eq!(al.demonstrations[0], demos[0]);
/// assert_eq!(al.demonstrations[1].len(), 40);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn align_demonstrations(
    demos: &[Demonstration],
    reference: Reference,
    opts: &AlignOptions,
) -> Result<Aligned> {
    let first =
        demos.first().ok_or_else(|| Error::Demonstrations("no demonstrations to align".into()))?;
    let axes = first.axes();
    for (k, d) in demos.iter().enumerate().skip(1) {
        if d.axes() != axes {
            return Err(Error::Demonstrations(format!(
                "demonstration {} has axes [{}], demonstration 1 has [{}]",
                k + 1,
                d.axes().join(", "),
                axes.join(", ")
            )));
        }
    }
    let kinds = opts.channels.kinds();
    if kinds.is_empty() {
        return Err(Error::InvalidParameter {
            name: "channels",
            value: format!("{:?}", opts.channels),
            reason: "at least one of x, v, a, f must enter the cost".into(),
        });
    }
    let a = axes.len();
    let c = kinds.len() * a;
    let full: Vec<Vec<f64>> = demos.iter().map(full_matrix).collect();
    let raw: Vec<Vec<f64>> = full.iter().map(|f| features(f, a, &kinds)).collect();
    for (k, r) in raw.iter().enumerate() {
        check_series(&format!("demonstration {}", k + 1), r, c)?;
    }
    let pooled = (opts.dtw.normalization == Normalization::Pooled).then(|| {
        let views: Vec<&[f64]> = raw.iter().map(Vec::as_slice).collect();
        moments(&views, c)
    });
    let prep = Prep {
        channels: c,
        normalization: opts.dtw.normalization,
        scales: weight_scales(opts.dtw.weights.as_deref(), c)?,
        pooled,
    };
    let feats: Vec<Vec<f64>> = raw.into_par_iter().map(|r| prep.apply(r)).collect();
    let band = opts.dtw.band;
    let width = 4 * a;

    let medoid = || -> Result<usize> {
        let k = feats.len();
        let pairs: Vec<(usize, usize)> =
            (0..k).flat_map(|p| (p + 1..k).map(move |q| (p, q))).collect();
        let d: Vec<f64> = pairs
            .par_iter()
            .map(|&(p, q)| {
                distance_prepared(&feats[p], &feats[q], c, band, None)
                    .map(|d| d.unwrap_or(f64::INFINITY))
            })
            .collect::<Result<_>>()?;
        let mut total = vec![0.0; k];
        for (&(p, q), d) in pairs.iter().zip(&d) {
            total[p] += d;
            total[q] += d;
        }
        Ok((0..k).fold(0, |best, i| if total[i] < total[best] { i } else { best }))
    };

    let (ref_index, ref_full, ref_t) = match reference {
        Reference::Index(k) => {
            if k >= demos.len() {
                return Err(Error::InvalidParameter {
                    name: "reference",
                    value: k.to_string(),
                    reason: format!(
                        "0-based index out of range for {} demonstrations",
                        demos.len()
                    ),
                });
            }
            (k, full[k].clone(), demos[k].t().to_vec())
        }
        Reference::Medoid => {
            let k = medoid()?;
            (k, full[k].clone(), demos[k].t().to_vec())
        }
        Reference::Dba { iterations } => {
            let k = medoid()?;
            let mut avg = full[k].clone();
            let n = avg.len() / width;
            for _ in 0..iterations {
                let avg_feat = prep.apply(features(&avg, a, &kinds));
                let parts: Vec<(Vec<f64>, Vec<usize>)> = full
                    .par_iter()
                    .zip(&feats)
                    .map(|(fk, feat)| {
                        let al = dtw_prepared(&avg_feat, feat, c, band)?;
                        let mut sum = vec![0.0; n * width];
                        let mut count = vec![0usize; n];
                        for &(i, j) in &al.path {
                            count[i] += 1;
                            for (s, v) in sum[i * width..(i + 1) * width]
                                .iter_mut()
                                .zip(&fk[j * width..(j + 1) * width])
                            {
                                *s += v;
                            }
                        }
                        Ok((sum, count))
                    })
                    .collect::<Result<_>>()?;
                let mut sum = vec![0.0; n * width];
                let mut count = vec![0usize; n];
                for (s, cnt) in &parts {
                    sum.iter_mut().zip(s).for_each(|(a, b)| *a += b);
                    count.iter_mut().zip(cnt).for_each(|(a, b)| *a += b);
                }
                for (row, &k) in sum.chunks_exact_mut(width).zip(&count) {
                    let k = k as f64;
                    row.iter_mut().for_each(|v| *v /= k);
                }
                avg = sum;
            }
            (usize::MAX, avg, demos[k].t().to_vec())
        }
    };
    let n = ref_t.len();
    let ref_feat = if ref_index == usize::MAX {
        prep.apply(features(&ref_full, a, &kinds))
    } else {
        feats[ref_index].clone()
    };

    let average = if ref_index == usize::MAX {
        let col =
            |j: usize| -> Vec<f64> { ref_full.iter().skip(j).step_by(width).copied().collect() };
        let kind = |kd: usize| -> Vec<Vec<f64>> { (0..a).map(|i| col(kd * a + i)).collect() };
        let traj = Trajectory::new(axes.to_vec(), ref_t.clone(), kind(0), kind(1), kind(2))?;
        Some(Demonstration::new(traj, kind(3))?)
    } else {
        None
    };
    let results: Vec<Warped> = full
        .par_iter()
        .zip(&feats)
        .enumerate()
        .map(|(k, (fk, feat))| {
            let (path, distance) = if k == ref_index {
                ((0..n).map(|i| (i, i)).collect(), 0.0)
            } else {
                let al = dtw_prepared(&ref_feat, feat, c, band)?;
                (al.path, al.distance)
            };
            let warped =
                if k == ref_index { fk.clone() } else { warp_to_reference(fk, width, n, &path)? };
            let col =
                |j: usize| -> Vec<f64> { warped.iter().skip(j).step_by(width).copied().collect() };
            let kind = |kd: usize| -> Vec<Vec<f64>> { (0..a).map(|i| col(kd * a + i)).collect() };
            let traj = Trajectory::new(axes.to_vec(), ref_t.clone(), kind(0), kind(1), kind(2))?;
            Ok((Demonstration::new(traj, kind(3))?, path, distance))
        })
        .collect::<Result<_>>()?;
    let mut aligned = Aligned {
        demonstrations: Vec::with_capacity(demos.len()),
        paths: Vec::with_capacity(demos.len()),
        distances: Vec::with_capacity(demos.len()),
        reference: ref_index,
        reference_timeline: ref_t,
        average,
    };
    for (d, p, dist) in results {
        aligned.demonstrations.push(d);
        aligned.paths.push(p);
        aligned.distances.push(dist);
    }
    Ok(aligned)
}

//! Aligning K demonstrations onto the timeline of one reference (the paper's
//! Section 5.2.1): every demonstration is warped onto the reference's N indices.

use std::sync::atomic::{AtomicU64, Ordering};

use motion::{Demonstration, Trajectory};
use rayon::prelude::*;

use crate::dtw::{Cost, DtwOptions, band_cells, distance_prepared, dtw_prepared};
use crate::error::{Error, Result};
use crate::lb::lb_band_prepared;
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

impl Reference {
    /// Reads a reference as the front ends take it: `medoid`, `dba` (when
    /// `dba_iterations` is given: [`Reference::Dba`] with that many refinement steps), or
    /// a position among `count` demonstrations counted from `first` (1 on the command
    /// line, 0 in Python). Anything else is [`Error::InvalidReference`].
    ///
    /// ```
    /// use forcegen::align::Reference;
    /// assert_eq!(Reference::parse("3", 3, 1, None)?, Reference::Index(2));
    /// assert_eq!(Reference::parse("medoid", 3, 1, None)?, Reference::Medoid);
    /// assert!(Reference::parse("4", 3, 1, None).is_err());
    /// assert!(Reference::parse("dba", 3, 1, None).is_err());
    /// # Ok::<(), forcegen::align::Error>(())
    /// ```
    pub fn parse(
        spec: &str,
        count: usize,
        first: usize,
        dba_iterations: Option<usize>,
    ) -> Result<Self> {
        match (spec.trim(), dba_iterations) {
            ("medoid", _) => Ok(Self::Medoid),
            ("dba", Some(iterations)) => Ok(Self::Dba { iterations }),
            (k, _) => match k.parse::<usize>() {
                Ok(k) if k >= first && k - first < count => Ok(Self::Index(k - first)),
                _ => Err(Error::InvalidReference {
                    spec: spec.to_string(),
                    count,
                    first,
                    dba: dba_iterations.is_some(),
                }),
            },
        }
    }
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

/// How far an alignment has got, as reported to the callback of
/// [`align_demonstrations_with_progress`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AlignmentProgress {
    /// DTW cells computed so far.
    pub cells_done: u64,
    /// The estimate of all the cells ([`Cost::cells`]): an upper bound, since the medoid
    /// search skips what it can prove unnecessary; the last report has `cells_done ==
    /// cells_total`.
    pub cells_total: u64,
}

/// The work of [`align_demonstrations`] on demonstrations of `lengths` samples, before
/// any of it is done: the cells of every DTW (the K(K − 1)/2 pairs of the medoid search,
/// an upper bound since it prunes; the DBA iterations; the K − 1 final paths) and the
/// warping-path memory of the paths computed together (one byte per band cell).
pub fn estimate_alignment(lengths: &[usize], reference: &Reference, band: Option<usize>) -> Cost {
    let k = lengths.len();
    let pairs = |r: usize| -> (u64, u64) {
        let cells: Vec<u64> =
            (0..k).filter(|&q| q != r).map(|q| band_cells(lengths[r], lengths[q], band)).collect();
        (cells.iter().sum(), cells.iter().sum())
    };
    let medoid_cells: u64 = (0..k)
        .flat_map(|p| (p + 1..k).map(move |q| (p, q)))
        .map(|(p, q)| band_cells(lengths[p], lengths[q], band))
        .fold(0u64, u64::saturating_add);
    match *reference {
        Reference::Index(r) if r < k => {
            let (cells, bytes) = pairs(r);
            Cost { cells, path_bytes: bytes }
        }
        Reference::Index(_) => Cost::default(),
        Reference::Medoid => {
            // The final paths are against the medoid, unknown yet: the longest case.
            let (cells, bytes) = (0..k).map(pairs).max().unwrap_or_default();
            let medoid = if k > 2 { medoid_cells } else { 0 };
            Cost { cells: medoid.saturating_add(cells), path_bytes: bytes }
        }
        Reference::Dba { iterations } => {
            let (cells, bytes) = (0..k).map(pairs).max().unwrap_or_default();
            let medoid = if k > 2 { medoid_cells } else { 0 };
            // Every iteration aligns all K onto the average (the medoid's length).
            let per_iteration = (0..k)
                .map(|r| (0..k).map(|q| band_cells(lengths[r], lengths[q], band)).sum::<u64>())
                .max()
                .unwrap_or(0);
            let dba = per_iteration.saturating_mul(iterations as u64);
            Cost {
                cells: medoid
                    .saturating_add(dba)
                    .saturating_add(cells)
                    .saturating_add(per_iteration),
                path_bytes: bytes.max(per_iteration),
            }
        }
    }
}

/// What an alignment's common timeline is: one of the demonstrations, or the DBA
/// average of them ([`Aligned::reference`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AlignedReference {
    /// Demonstration `k` (0-based) of the list, unchanged by the alignment
    /// ([`Reference::Index`] or the medoid).
    Demonstration(usize),
    /// The DBA average ([`Reference::Dba`]), kept in [`Aligned::average`].
    DbaAverage,
}

impl AlignedReference {
    /// The demonstration's 0-based index, or `None` for the DBA average.
    pub fn index(self) -> Option<usize> {
        match self {
            Self::Demonstration(k) => Some(k),
            Self::DbaAverage => None,
        }
    }
}

impl std::fmt::Display for AlignedReference {
    /// `demonstration k` (0-based) or `the DBA average`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Demonstration(k) => write!(f, "demonstration {k} (0-based)"),
            Self::DbaAverage => f.write_str("the DBA average"),
        }
    }
}

/// Options of [`align_demonstrations`].
#[derive(Clone, Debug, PartialEq)]
pub struct AlignOptions {
    /// The DTW of each demonstration against the reference; `upper_bound` is not used.
    /// Default: z-scored per series, no band, weights 1, the default [`crate::ResourceLimits`]
    /// (checked against [`estimate_alignment`] before any work).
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
    /// What the demonstrations were aligned onto: one of them, or the DBA average.
    pub reference: AlignedReference,
    /// The common time stamps (s), N of them.
    pub reference_timeline: Vec<f64>,
    /// The DBA average itself (every channel), for [`Reference::Dba`]; `None` otherwise.
    pub average: Option<Demonstration>,
}

/// One aligned demonstration, its path and its distance to the reference.
type Warped = (Demonstration, Vec<(usize, usize)>, f64);

/// Results made in parallel, in order, or the error of the first that failed in input
/// order (not whichever thread failed first), so that the message is the same every run.
fn in_order<T>(results: Vec<Result<T>>) -> Result<Vec<T>> {
    results.into_iter().collect()
}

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
/// let out = forcegen::align::warp_to_reference(&[1.0, 3.0, 7.0], 1, 2, &path)?;
/// assert_eq!(out, [2.0, 7.0]);
/// # Ok::<(), forcegen::align::Error>(())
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
/// use forcegen::motion::{Demonstration, Trajectory};
/// let demo = |shift: usize| {
///     let t: Vec<f64> = (0..40).map(|k| k as f64 * 0.01).collect();
///     let x: Vec<f64> = (0..40).map(|k| ((k.max(shift) - shift) as f64 * 0.2).sin()).collect();
///     let tr = Trajectory::new(vec!["n".into()], t, vec![x.clone()], vec![x.clone()], vec![x.clone()])?;
///     Demonstration::new(tr, vec![x])
/// };
/// let demos = vec![demo(0)?, demo(3)?];
/// let al = forcegen::align::align_demonstrations(&demos, forcegen::align::Reference::Index(0), &Default::default())?;
/// assert_eq!(al.demonstrations[0], demos[0]);
/// assert_eq!(al.demonstrations[1].len(), 40);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn align_demonstrations(
    demos: &[Demonstration],
    reference: Reference,
    opts: &AlignOptions,
) -> Result<Aligned> {
    align_demonstrations_with_progress(demos, reference, opts, &|_| {})
}

/// [`align_demonstrations`], reporting its progress to `progress` (from any thread, at
/// least every 1024 rows of a DTW). The library never writes to a terminal; a program
/// shows the reports as it likes.
pub fn align_demonstrations_with_progress(
    demos: &[Demonstration],
    reference: Reference,
    opts: &AlignOptions,
    progress: &(dyn Fn(AlignmentProgress) + Sync),
) -> Result<Aligned> {
    let first = demos.first().ok_or(Error::NoDemonstrations)?;
    let axes = first.axes();
    for (k, d) in demos.iter().enumerate().skip(1) {
        if d.axes() != axes {
            return Err(Error::AxesMismatch {
                index: k,
                expected: axes.to_vec(),
                found: d.axes().to_vec(),
            });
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
    let lengths: Vec<usize> = demos.iter().map(Demonstration::len).collect();
    let cost = estimate_alignment(&lengths, &reference, opts.dtw.band);
    opts.dtw.limits.check(&cost)?;
    let done = AtomicU64::new(0);
    let tick = |cells: u64| {
        let cells_done = done.fetch_add(cells, Ordering::Relaxed) + cells;
        progress(AlignmentProgress {
            cells_done: cells_done.min(cost.cells),
            cells_total: cost.cells,
        });
    };
    let a = axes.len();
    let c = kinds.len() * a;
    let full: Vec<Vec<f64>> = demos.iter().map(full_matrix).collect();
    let raw: Vec<Vec<f64>> = full.iter().map(|f| features(f, a, &kinds)).collect();
    for (k, r) in raw.iter().enumerate() {
        check_series("cost features", r, c)
            .map_err(|e| Error::Demonstration { index: k, source: Box::new(e) })?;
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

    let medoid = || medoid_of(&feats, c, band, &tick);
    let (onto, ref_full, ref_t) = match reference {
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
            (AlignedReference::Demonstration(k), full[k].clone(), demos[k].t().to_vec())
        }
        Reference::Medoid => {
            let k = medoid()?;
            (AlignedReference::Demonstration(k), full[k].clone(), demos[k].t().to_vec())
        }
        Reference::Dba { iterations } => {
            let k = medoid()?;
            let mut avg = full[k].clone();
            let n = avg.len() / width;
            for _ in 0..iterations {
                let avg_feat = prep.apply(features(&avg, a, &kinds));
                let parts: Vec<(Vec<f64>, Vec<usize>)> = in_order(
                    full.par_iter()
                        .zip(&feats)
                        .map(|(fk, feat)| {
                            let al = dtw_prepared(&avg_feat, feat, c, band, &tick)?;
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
                        .collect::<Vec<Result<_>>>(),
                )?;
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
            (AlignedReference::DbaAverage, avg, demos[k].t().to_vec())
        }
    };
    let n = ref_t.len();
    let ref_feat = match onto {
        AlignedReference::DbaAverage => prep.apply(features(&ref_full, a, &kinds)),
        AlignedReference::Demonstration(k) => feats[k].clone(),
    };

    let average = if onto == AlignedReference::DbaAverage {
        let col =
            |j: usize| -> Vec<f64> { ref_full.iter().skip(j).step_by(width).copied().collect() };
        let kind = |kd: usize| -> Vec<Vec<f64>> { (0..a).map(|i| col(kd * a + i)).collect() };
        let traj = Trajectory::new(axes.to_vec(), ref_t.clone(), kind(0), kind(1), kind(2))?;
        Some(Demonstration::new(traj, kind(3))?)
    } else {
        None
    };
    let results: Vec<Warped> = in_order(
        full.par_iter()
            .zip(&feats)
            .enumerate()
            .map(|(k, (fk, feat))| {
                let is_reference = onto == AlignedReference::Demonstration(k);
                let (path, distance) = if is_reference {
                    ((0..n).map(|i| (i, i)).collect(), 0.0)
                } else {
                    let al = dtw_prepared(&ref_feat, feat, c, band, &tick)?;
                    (al.path, al.distance)
                };
                let warped =
                    if is_reference { fk.clone() } else { warp_to_reference(fk, width, n, &path)? };
                let col = |j: usize| -> Vec<f64> {
                    warped.iter().skip(j).step_by(width).copied().collect()
                };
                let kind =
                    |kd: usize| -> Vec<Vec<f64>> { (0..a).map(|i| col(kd * a + i)).collect() };
                let traj =
                    Trajectory::new(axes.to_vec(), ref_t.clone(), kind(0), kind(1), kind(2))?;
                Ok((Demonstration::new(traj, kind(3))?, path, distance))
            })
            .collect::<Vec<Result<_>>>(),
    )?;
    progress(AlignmentProgress { cells_done: cost.cells, cells_total: cost.cells });
    let mut aligned = Aligned {
        demonstrations: Vec::with_capacity(demos.len()),
        paths: Vec::with_capacity(demos.len()),
        distances: Vec::with_capacity(demos.len()),
        reference: onto,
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

/// The medoid of prepared series: the least total DTW distance to the others, the lowest
/// index on ties, as the exhaustive computation of all K(K − 1)/2 distances gives it.
///
/// Distances only (no path), and pruned: candidates are tried in the order of their total
/// lower bound ([`lb_band_prepared`], LB_Keogh over the band); once one total is known, a
/// candidate whose known distances plus the bounds of the others exceed it is dropped,
/// and each remaining distance is computed with early abandoning at the bound that
/// would drop it. Every total that is kept is the sum of its exact distances in index
/// order, so the answer does not depend on the pruning.
fn medoid_of(
    feats: &[Vec<f64>],
    c: usize,
    band: Option<usize>,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<usize> {
    let k = feats.len();
    if k <= 2 {
        // One distance at most, the same in both totals: the lowest index wins.
        return Ok(0);
    }
    // Above this factor of the best total a candidate is dropped: the bounds are sums in
    // another order than the DTW's, so they may exceed it by rounding.
    const SLACK: f64 = 1.0 + 1e-9;
    let pairs: Vec<(usize, usize)> = (0..k).flat_map(|p| (p + 1..k).map(move |q| (p, q))).collect();
    let lbs: Vec<f64> = pairs
        .par_iter()
        .map(|&(p, q)| lb_band_prepared(&feats[p], &feats[q], c, band).sqrt())
        .collect();
    let mut lb = vec![vec![0.0; k]; k];
    for (&(p, q), &l) in pairs.iter().zip(&lbs) {
        lb[p][q] = l;
        lb[q][p] = l;
    }
    let mut known: Vec<Vec<Option<f64>>> = vec![vec![None; k]; k];
    let mut order: Vec<usize> = (0..k).collect();
    let lb_total = |p: usize| -> f64 { (0..k).filter(|&q| q != p).map(|q| lb[p][q]).sum() };
    order.sort_by(|&x, &y| lb_total(x).total_cmp(&lb_total(y)).then(x.cmp(&y)));
    let distance = |p: usize, q: usize, ub: Option<f64>| {
        distance_prepared(&feats[p], &feats[q], c, band, ub, tick)
    };
    let mut best: Option<(f64, usize)> = None;
    for &p in &order {
        let others: Vec<usize> = (0..k).filter(|&q| q != p).collect();
        match best {
            None => {
                // Nothing to prune against yet: this candidate's distances, in parallel.
                let d: Vec<f64> = in_order(
                    others
                        .par_iter()
                        .map(|&q| distance(p, q, None).map(|d| d.unwrap_or(f64::INFINITY)))
                        .collect::<Vec<Result<_>>>(),
                )?;
                for (&q, &d) in others.iter().zip(&d) {
                    known[p][q] = Some(d);
                    known[q][p] = Some(d);
                }
            }
            Some((best_total, _)) => {
                let limit = best_total * SLACK;
                let mut dropped = false;
                let mut unknown: Vec<usize> =
                    others.iter().copied().filter(|&q| known[p][q].is_none()).collect();
                unknown.sort_by(|&x, &y| lb[p][x].total_cmp(&lb[p][y]).then(x.cmp(&y)));
                for (idx, &q) in unknown.iter().enumerate() {
                    let partial: f64 = others.iter().filter_map(|&r| known[p][r]).sum();
                    let rest: f64 = unknown[idx + 1..].iter().map(|&r| lb[p][r]).sum();
                    let room = limit - partial - rest;
                    if room < lb[p][q] {
                        dropped = true;
                        break;
                    }
                    match distance(p, q, Some(room))? {
                        Some(d) => {
                            known[p][q] = Some(d);
                            known[q][p] = Some(d);
                        }
                        None => {
                            dropped = true;
                            break;
                        }
                    }
                }
                if dropped {
                    continue;
                }
            }
        }
        let total: f64 = others.iter().map(|&q| known[p][q].unwrap_or(f64::INFINITY)).sum();
        let better = match best {
            None => true,
            Some((bt, bi)) => total < bt || (total == bt && p < bi),
        };
        if better {
            best = Some((total, p));
        }
    }
    Ok(best.map_or(0, |(_, p)| p))
}

//! Dependent multidimensional DTW: options, limits and the public entry points, over the
//! threaded pipeline ([`crate::pipeline`]) over the kernels ([`crate::kernel`]).

use crate::error::{Error, Result};
use crate::kernel::{Band, INF, rows_dispatch};
use crate::pipeline::{CHUNK, rows_threads};
use crate::series::{Normalization, check_series, prepare, weight_scales};

/// Default of [`ResourceLimits::max_cells`]: 2·10¹⁰ DTW cells, about a minute of one core's
/// work (see `docs/methods.md`, "Alignment resources").
pub const DEFAULT_MAX_CELLS: u64 = 20_000_000_000;

/// Default of [`ResourceLimits::max_path_bytes`]: 2 GiB of warping-path memory.
pub const DEFAULT_MAX_PATH_BYTES: u64 = 2 << 30;

/// What a DTW computation or an alignment may use before it starts. The work is
/// estimated first ([`Cost`]); above a limit the call returns [`Error::TooLarge`] without
/// doing any of it. Raise a limit (or narrow the band) to go further.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResourceLimits {
    /// DTW cells (band cells of every pair the call computes), the measure of time.
    pub max_cells: u64,
    /// Bytes of warping-path memory (one byte per band cell of every path computed; for an
    /// alignment, of all the paths together, since they may be computed at once).
    pub max_path_bytes: u64,
}

impl Default for ResourceLimits {
    fn default() -> Self {
        Self { max_cells: DEFAULT_MAX_CELLS, max_path_bytes: DEFAULT_MAX_PATH_BYTES }
    }
}

impl ResourceLimits {
    /// No limit at all.
    pub const UNLIMITED: ResourceLimits =
        ResourceLimits { max_cells: u64::MAX, max_path_bytes: u64::MAX };

    /// Checks an estimate against the limits.
    pub fn check(&self, cost: &Cost) -> Result<()> {
        if cost.cells > self.max_cells {
            return Err(Error::TooLarge {
                what: "DTW cells",
                needed: cost.cells,
                limit: self.max_cells,
                limit_name: "max_cells",
            });
        }
        if cost.path_bytes > self.max_path_bytes {
            return Err(Error::TooLarge {
                what: "bytes of warping-path memory",
                needed: cost.path_bytes,
                limit: self.max_path_bytes,
                limit_name: "max_path_bytes",
            });
        }
        Ok(())
    }
}

/// An estimate of the work of a DTW computation or an alignment, made before it starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cost {
    /// DTW cells to compute (an upper bound when pruning may skip some).
    pub cells: u64,
    /// Bytes of warping-path memory.
    pub path_bytes: u64,
}

/// The number of band cells of an n × m problem with half-width `band`.
pub fn band_cells(n: usize, m: usize, band: Option<usize>) -> u64 {
    if n == 0 || m == 0 {
        return 0;
    }
    match band {
        None => n as u64 * m as u64,
        Some(_) => {
            let bd = Band::new(n, m, band);
            (0..n).map(|i| (bd.hi(i) - bd.lo(i) + 1) as u64).sum()
        }
    }
}

/// Options of a DTW computation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DtwOptions {
    /// Sakoe–Chiba half-width w, widened by |n − m| on the longer side:
    /// `−w − max(0, n−m) ≤ j − i ≤ w + max(0, m−n)`. `None`: no band.
    pub band: Option<usize>,
    /// Channel scaling before the cost (default: raw values).
    pub normalization: Normalization,
    /// Per-channel weights w_k ≥ 0 of the local cost `Σ_k w_k (a[i,k] − b[j,k])²`
    /// (applied after normalization); `None`: all 1.
    pub weights: Option<Vec<f64>>,
    /// Early abandoning: [`dtw_distance`] returns `None` as soon as the distance is
    /// certain to exceed this bound (on the reported distance, not the cost). Ignored by
    /// [`dtw`], which always completes.
    pub upper_bound: Option<f64>,
    /// What the computation may use; checked before it starts (default [`ResourceLimits`]).
    pub limits: ResourceLimits,
}

/// The result of [`dtw`].
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// `sqrt(cost)`.
    pub distance: f64,
    /// The accumulated cost D(n−1, m−1) of the optimal warping path.
    pub cost: f64,
    /// The warping path, from (0, 0) to (n−1, m−1): pairs (i in `a`, j in `b`), each
    /// step one of (+1, +1), (+1, 0), (0, +1).
    pub path: Vec<(usize, usize)>,
}

fn check_pair(a: &[f64], b: &[f64], channels: usize, opts: &DtwOptions) -> Result<[Vec<f64>; 2]> {
    check_series("a", a, channels)?;
    check_series("b", b, channels)?;
    let scales = weight_scales(opts.weights.as_deref(), channels)?;
    let mut p = prepare(&[a, b], channels, opts.normalization, scales.as_deref());
    let pb = p.pop().unwrap_or_default();
    let pa = p.pop().unwrap_or_default();
    Ok([pa, pb])
}

/// DTW with its warping path between `a` (n × c) and `b` (m × c), both row-major
/// (`a[i * channels + k]` is channel k at step i).
///
/// Local cost `Σ_k w_k (a[i,k] − b[j,k])²` after the normalization of `opts`; recursion
/// `D(i,j) = cost(i,j) + min(D(i−1,j−1), D(i−1,j), D(i,j−1))` with `D(0,0) = cost(0,0)`
/// (the symmetric1 step pattern); `cost = D(n−1,m−1)`, `distance = sqrt(cost)`. Ties
/// on the way back are broken diagonal first, then (i−1, j), then (i, j−1).
///
/// Memory: one byte per band cell (n·m without a band, about n·(2w + 1) with a band of
/// half-width w) plus O(m). Refused with [`Error::TooLarge`] before any work when the
/// cells or that memory exceed `opts.limits`.
///
/// ```
/// let a = [0.0, 1.0, 2.0, 3.0];
/// let b = [0.0, 1.0, 1.0, 2.0, 3.0];
/// let al = forcegen::align::dtw(&a, &b, 1, &Default::default())?;
/// assert_eq!(al.distance, 0.0);
/// assert_eq!(al.path, [(0, 0), (1, 1), (1, 2), (2, 3), (3, 4)]);
/// # Ok::<(), forcegen::align::Error>(())
/// ```
pub fn dtw(a: &[f64], b: &[f64], channels: usize, opts: &DtwOptions) -> Result<Alignment> {
    let [pa, pb] = checked_for_path(a, b, channels, opts)?;
    dtw_prepared(&pa, &pb, channels, opts.band, &|_| {})
}

/// The DTW distance `sqrt(D(n−1, m−1))` of [`dtw`] without the path, in O(min(n, m))
/// memory; `None` when `opts.upper_bound` is set and the distance exceeds it (the
/// computation stops at the first row whose every cell is above the bound). Refused
/// with [`Error::TooLarge`] when the cells exceed `opts.limits.max_cells`.
///
/// ```
/// let a = [0.0, 0.0, 1.0, 3.0];
/// let b = [0.0, 1.0, 1.0];
/// let d = forcegen::align::dtw_distance(&a, &b, 1, &Default::default())?;
/// assert_eq!(d, Some(2.0));
/// # Ok::<(), forcegen::align::Error>(())
/// ```
pub fn dtw_distance(
    a: &[f64],
    b: &[f64],
    channels: usize,
    opts: &DtwOptions,
) -> Result<Option<f64>> {
    let [pa, pb] = checked_for_distance(a, b, channels, opts)?;
    distance_prepared(&pa, &pb, channels, opts.band, opts.upper_bound, &|_| {})
}

/// [`dtw`] on `threads` threads, for long series: the same alignment, bit for bit
/// (distance, cost and path), computed as a pipeline of row blocks (a block of eight rows
/// starts as soon as the one above has finished its first columns), so it scales with the
/// threads when n is many times 8 · `threads`. One thread, fewer than two blocks of rows,
/// or more than 8 channels: the one-thread kernel. `threads` = 0 is an error.
///
/// ```
/// let a: Vec<f64> = (0..400).map(|i| (i as f64 * 0.05).sin()).collect();
/// let b: Vec<f64> = (0..300).map(|i| (i as f64 * 0.07).sin()).collect();
/// let one = forcegen::align::dtw(&a, &b, 1, &Default::default())?;
/// let two = forcegen::align::dtw_parallel(&a, &b, 1, &Default::default(), 2)?;
/// assert_eq!(one, two);
/// # Ok::<(), forcegen::align::Error>(())
/// ```
pub fn dtw_parallel(
    a: &[f64],
    b: &[f64],
    channels: usize,
    opts: &DtwOptions,
    threads: usize,
) -> Result<Alignment> {
    check_threads(threads)?;
    let [pa, pb] = checked_for_path(a, b, channels, opts)?;
    let (n, m) = (pa.len() / channels, pb.len() / channels);
    let (bd, mut dirs) = path_directions(n, m, opts.band)?;
    let cost = rows_threads(&pa, &pb, channels, n, m, opts.band, &mut dirs, threads, CHUNK);
    path_from(cost, &dirs, n, m, bd)
}

/// [`dtw_distance`] on `threads` threads: the same distance, bit for bit, by the pipeline
/// of [`dtw_parallel`] without the path. With `opts.upper_bound` the whole problem is
/// computed and then compared with the bound (no early abandoning), so the answer is
/// [`dtw_distance`]'s.
///
/// ```
/// let a: Vec<f64> = (0..400).map(|i| (i as f64 * 0.05).sin()).collect();
/// let b: Vec<f64> = (0..300).map(|i| (i as f64 * 0.07).sin()).collect();
/// let one = forcegen::align::dtw_distance(&a, &b, 1, &Default::default())?;
/// let two = forcegen::align::dtw_distance_parallel(&a, &b, 1, &Default::default(), 2)?;
/// assert_eq!(one, two);
/// # Ok::<(), forcegen::align::Error>(())
/// ```
pub fn dtw_distance_parallel(
    a: &[f64],
    b: &[f64],
    channels: usize,
    opts: &DtwOptions,
    threads: usize,
) -> Result<Option<f64>> {
    check_threads(threads)?;
    let [pa, pb] = checked_for_distance(a, b, channels, opts)?;
    // As in `distance_prepared`: the longer series along the rows (more blocks to share).
    let (pa, pb) = if pa.len() < pb.len() { (pb, pa) } else { (pa, pb) };
    let (n, m) = (pa.len() / channels, pb.len() / channels);
    match rows_threads(&pa, &pb, channels, n, m, opts.band, &mut [], threads, CHUNK) {
        Some(cost) if cost.is_finite() => {
            let d = cost.sqrt();
            Ok(opts.upper_bound.is_none_or(|ub| d <= ub).then_some(d))
        }
        _ => Err(Error::Overflow { n, m }),
    }
}

/// The prepared pair of [`dtw`] and [`dtw_parallel`], after the limits on cells and path
/// memory.
fn checked_for_path(
    a: &[f64],
    b: &[f64],
    channels: usize,
    opts: &DtwOptions,
) -> Result<[Vec<f64>; 2]> {
    let [pa, pb] = check_pair(a, b, channels, opts)?;
    let cells = band_cells(pa.len() / channels, pb.len() / channels, opts.band);
    opts.limits.check(&Cost { cells, path_bytes: cells })?;
    Ok([pa, pb])
}

/// The prepared pair of [`dtw_distance`] and [`dtw_distance_parallel`], after the checks of
/// the upper bound and the limit on cells.
fn checked_for_distance(
    a: &[f64],
    b: &[f64],
    channels: usize,
    opts: &DtwOptions,
) -> Result<[Vec<f64>; 2]> {
    if let Some(ub) = opts.upper_bound
        && ub.is_nan()
    {
        return Err(Error::InvalidParameter {
            name: "upper_bound",
            value: ub.to_string(),
            reason: "must not be NaN".into(),
        });
    }
    let [pa, pb] = check_pair(a, b, channels, opts)?;
    let cells = band_cells(pa.len() / channels, pb.len() / channels, opts.band);
    opts.limits.check(&Cost { cells, path_bytes: 0 })?;
    Ok([pa, pb])
}

/// The band of an n × m problem and one zeroed direction byte per band cell, or the error
/// that says how many bytes could not be had.
fn path_directions(n: usize, m: usize, band: Option<usize>) -> Result<(Band, Vec<u8>)> {
    let bd = Band::new(n, m, band);
    let cells: usize = (0..n).map(|i| bd.hi(i) - bd.lo(i) + 1).sum();
    let mut dirs: Vec<u8> = Vec::new();
    dirs.try_reserve_exact(cells).map_err(|_| Error::InvalidParameter {
        name: "band",
        value: format!("{band:?}"),
        reason: format!("the warping path of a {n} × {m} problem needs {cells} bytes"),
    })?;
    dirs.resize(cells, 0);
    Ok((bd, dirs))
}

fn check_threads(threads: usize) -> Result<()> {
    if threads == 0 {
        return Err(Error::InvalidParameter {
            name: "threads",
            value: "0".into(),
            reason: "at least one thread".into(),
        });
    }
    Ok(())
}
/// [`dtw_distance`] on prepared series (checked, normalized, weighted).
pub(crate) fn distance_prepared(
    a: &[f64],
    b: &[f64],
    c: usize,
    band: Option<usize>,
    upper_bound: Option<f64>,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<Option<f64>> {
    // The transpose has the same band and the same cell values (min is exact), so the
    // shorter series goes along the rolling rows.
    let (a, b) = if a.len() < b.len() { (b, a) } else { (a, b) };
    let (n, m) = (a.len() / c, b.len() / c);
    let cost = match upper_bound {
        None => rows_dispatch::<false>(a, b, c, n, m, band, INF, &mut [], tick),
        Some(ub) => {
            // Slightly above ub², so rounding never abandons a distance equal to the bound;
            // the exact test is the one on sqrt(cost) below.
            let ub2 = if ub < 0.0 { -1.0 } else { ub * ub * (1.0 + 1e-14) };
            let cost = rows_dispatch::<true>(a, b, c, n, m, band, ub2, &mut [], tick);
            match cost {
                Some(cost) if cost.sqrt() <= ub => Some(cost),
                _ => return Ok(None),
            }
        }
    };
    match cost {
        Some(cost) if cost.is_finite() => Ok(Some(cost.sqrt())),
        _ => Err(Error::Overflow { n, m }),
    }
}

/// [`dtw`] on prepared series.
pub(crate) fn dtw_prepared(
    a: &[f64],
    b: &[f64],
    c: usize,
    band: Option<usize>,
    tick: &(dyn Fn(u64) + Sync),
) -> Result<Alignment> {
    let (n, m) = (a.len() / c, b.len() / c);
    let (bd, mut dirs) = path_directions(n, m, band)?;
    let cost = rows_dispatch::<false>(a, b, c, n, m, band, INF, &mut dirs, tick);
    path_from(cost, &dirs, n, m, bd)
}

/// The alignment from the cost D(n−1, m−1) and the direction of every band cell.
fn path_from(cost: Option<f64>, dirs: &[u8], n: usize, m: usize, bd: Band) -> Result<Alignment> {
    let cost = cost.unwrap_or(INF);
    if !cost.is_finite() {
        return Err(Error::Overflow { n, m });
    }
    let cells = dirs.len();
    let mut path = Vec::with_capacity(n + m);
    let (mut i, mut j) = (n - 1, m - 1);
    let mut row_start = cells - (bd.hi(i) - bd.lo(i) + 1);
    loop {
        path.push((i, j));
        if i == 0 && j == 0 {
            break;
        }
        match dirs[row_start + j - bd.lo(i)] {
            0 => {
                i -= 1;
                j -= 1;
                row_start -= bd.hi(i) - bd.lo(i) + 1;
            }
            1 => {
                i -= 1;
                row_start -= bd.hi(i) - bd.lo(i) + 1;
            }
            _ => j -= 1,
        }
    }
    path.reverse();
    Ok(Alignment { distance: cost.sqrt(), cost, path })
}

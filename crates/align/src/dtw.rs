//! Dependent multidimensional DTW: options, the public entry points and the kernels.
//!
//! The kernels work on prepared (normalized, weighted) row-major series, so the local
//! cost is a plain squared Euclidean distance between rows.

use crate::error::{Error, Result};
use crate::pipeline::CHUNK;
use crate::series::{Normalization, check_series, prepare, weight_scales};

/// Default of [`Limits::max_cells`]: 2·10¹⁰ DTW cells, about a minute of one core's
/// work (see `docs/methods.md`, "Alignment resources").
pub const DEFAULT_MAX_CELLS: u64 = 20_000_000_000;

/// Default of [`Limits::max_path_bytes`]: 2 GiB of warping-path memory.
pub const DEFAULT_MAX_PATH_BYTES: u64 = 2 << 30;

/// What a DTW computation or an alignment may use before it starts. The work is
/// estimated first ([`Cost`]); above a limit the call returns [`Error::TooLarge`] without
/// doing any of it. Raise a limit (or narrow the band) to go further.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// DTW cells (band cells of every pair the call computes), the measure of time.
    pub max_cells: u64,
    /// Bytes of warping-path memory (one byte per band cell of every path computed; for an
    /// alignment, of all the paths together, since they may be computed at once).
    pub max_path_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { max_cells: DEFAULT_MAX_CELLS, max_path_bytes: DEFAULT_MAX_PATH_BYTES }
    }
}

impl Limits {
    /// No limit at all.
    pub const UNLIMITED: Limits = Limits { max_cells: u64::MAX, max_path_bytes: u64::MAX };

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
    /// What the computation may use; checked before it starts (default [`Limits`]).
    pub limits: Limits,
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

pub(crate) const INF: f64 = f64::INFINITY;

/// `a < b ? a : b`, which is a single `minsd`; `f64::min` also handles NaN, which the
/// kernels never see (inputs are checked finite), at the price of a longer dependency
/// chain.
#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// The band of rows of an n × m problem: the in-band columns of row i are
/// `lo(i) ..= hi(i)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Band {
    below: usize,
    above: usize,
    m: usize,
}

impl Band {
    pub(crate) fn new(n: usize, m: usize, band: Option<usize>) -> Self {
        match band {
            None => Self { below: usize::MAX, above: usize::MAX, m },
            Some(w) => Self {
                below: w.saturating_add(n.saturating_sub(m)),
                above: w.saturating_add(m.saturating_sub(n)),
                m,
            },
        }
    }
    #[inline(always)]
    pub(crate) fn lo(&self, i: usize) -> usize {
        i.saturating_sub(self.below)
    }
    #[inline(always)]
    pub(crate) fn hi(&self, i: usize) -> usize {
        i.saturating_add(self.above).min(self.m - 1)
    }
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
/// let al = forcegen_align::dtw(&a, &b, 1, &Default::default())?;
/// assert_eq!(al.distance, 0.0);
/// assert_eq!(al.path, [(0, 0), (1, 1), (1, 2), (2, 3), (3, 4)]);
/// # Ok::<(), forcegen_align::Error>(())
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
/// let d = forcegen_align::dtw_distance(&a, &b, 1, &Default::default())?;
/// assert_eq!(d, Some(2.0));
/// # Ok::<(), forcegen_align::Error>(())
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
/// let one = forcegen_align::dtw(&a, &b, 1, &Default::default())?;
/// let two = forcegen_align::dtw_parallel(&a, &b, 1, &Default::default(), 2)?;
/// assert_eq!(one, two);
/// # Ok::<(), forcegen_align::Error>(())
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
/// let one = forcegen_align::dtw_distance(&a, &b, 1, &Default::default())?;
/// let two = forcegen_align::dtw_distance_parallel(&a, &b, 1, &Default::default(), 2)?;
/// assert_eq!(one, two);
/// # Ok::<(), forcegen_align::Error>(())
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

/// The whole dynamic program of prepared series on `threads` threads: the blocks through
/// [`crate::pipeline`], the rows left over on this one.
#[allow(clippy::too_many_arguments)]
fn rows_threads(
    a: &[f64],
    b: &[f64],
    c: usize,
    n: usize,
    m: usize,
    band: Option<usize>,
    dirs: &mut [u8],
    threads: usize,
    chunk: usize,
) -> Option<f64> {
    let tick = |_: u64| {};
    if threads < 2 || n / LANES < 2 || !(1..=8).contains(&c) {
        return rows_dispatch::<false>(a, b, c, n, m, band, INF, dirs, &tick);
    }
    let bd = Band::new(n, m, band);
    let interior = Interior::detect();
    let first = (n / LANES) * LANES;
    let offset =
        if dirs.is_empty() { 0 } else { (0..first).map(|i| bd.hi(i) - bd.lo(i) + 1).sum() };
    macro_rules! pipeline {
        ($c:literal) => {{
            match crate::pipeline::blocks_on_threads::<$c>(
                a, b, n, m, bd, dirs, &tick, interior, threads, chunk,
            ) {
                Some(row) => rows::<$c, false>(
                    a,
                    b,
                    $c,
                    n,
                    m,
                    bd,
                    INF,
                    dirs,
                    &mut |_, _, _| {},
                    first,
                    row,
                    offset,
                ),
                None => rows_dispatch::<false>(a, b, c, n, m, band, INF, dirs, &tick),
            }
        }};
    }
    match c {
        1 => pipeline!(1),
        2 => pipeline!(2),
        3 => pipeline!(3),
        4 => pipeline!(4),
        5 => pipeline!(5),
        6 => pipeline!(6),
        7 => pipeline!(7),
        _ => pipeline!(8),
    }
}

/// Rows between two reports of progress to the `tick` callback of the kernels.
const TICK_ROWS: usize = 1024;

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

/// Monomorphizes the row kernel for common channel counts, so the cost loop is fully
/// unrolled over a compile-time number of channels.
#[allow(clippy::too_many_arguments)]
fn rows_dispatch<const ABANDON: bool>(
    a: &[f64],
    b: &[f64],
    c: usize,
    n: usize,
    m: usize,
    band: Option<usize>,
    ub2: f64,
    dirs: &mut [u8],
    tick: &(dyn Fn(u64) + Sync),
) -> Option<f64> {
    let bd = Band::new(n, m, band);
    let mut cells_since = 0u64;
    // Reports every TICK_ROWS rows and once at the end, so progress adds up to the cells.
    let mut row_done = |i: usize, cells: usize, last: bool| {
        cells_since += cells as u64;
        if last || (i + 1).is_multiple_of(TICK_ROWS) {
            tick(cells_since);
            cells_since = 0;
        }
    };
    let row_done: &mut dyn FnMut(usize, usize, bool) = &mut row_done;
    // Blocks of LANES rows along anti-diagonals first (compiled for the widest SIMD the
    // processor offers), then the remaining rows one by one.
    macro_rules! wave {
        ($c:literal) => {{
            #[cfg(target_arch = "x86_64")]
            if let Some(simd) = pulp::x86::V3::try_new().filter(|_| !scalar_only()) {
                let interior = Interior(Some(simd));
                return pulp::Simd::vectorize(
                    simd,
                    Wave::<$c, ABANDON> { a, b, n, m, bd, ub2, dirs, row_done, interior },
                );
            }
            let interior = Interior::default();
            pulp::Arch::new().dispatch(Wave::<$c, ABANDON> {
                a,
                b,
                n,
                m,
                bd,
                ub2,
                dirs,
                row_done,
                interior,
            })
        }};
    }
    match c {
        1 => wave!(1),
        2 => wave!(2),
        3 => wave!(3),
        4 => wave!(4),
        5 => wave!(5),
        6 => wave!(6),
        7 => wave!(7),
        8 => wave!(8),
        _ => {
            let mut prev = vec![INF; m + 2];
            prev[0] = 0.0;
            rows::<0, ABANDON>(a, b, c, n, m, bd, ub2, dirs, row_done, 0, prev, 0)
        }
    }
}

/// Whether the blocked kernel must do without explicit SIMD, as on a processor without
/// AVX2: only tests set it, to check that path on machines that have AVX2.
#[cfg(target_arch = "x86_64")]
fn scalar_only() -> bool {
    #[cfg(test)]
    return tests::SCALAR_ONLY.with(std::cell::Cell::get);
    #[cfg(not(test))]
    false
}

/// Rows per block of the anti-diagonal kernel: its lanes.
pub(crate) const LANES: usize = 8;

/// [`rows_wave`]'s arguments, for `pulp`'s dispatch, which compiles it for each SIMD
/// level (the kernel is inlined into each).
struct Wave<'a, 'r, const C: usize, const ABANDON: bool> {
    a: &'a [f64],
    b: &'a [f64],
    n: usize,
    m: usize,
    bd: Band,
    ub2: f64,
    dirs: &'a mut [u8],
    row_done: &'r mut dyn FnMut(usize, usize, bool),
    interior: Interior,
}

impl<const C: usize, const ABANDON: bool> pulp::WithSimd for Wave<'_, '_, C, ABANDON> {
    type Output = Option<f64>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Option<f64> {
        let Self { a, b, n, m, bd, ub2, dirs, row_done, interior } = self;
        rows_wave::<C, ABANDON>(a, b, n, m, bd, ub2, dirs, row_done, interior)
    }
}

/// How [`rows_wave`] runs the steps of a block at which every lane is inside its row's
/// band (all but the first and last [`LANES`] − 1 of a wide block): with explicit AVX2
/// when the processor has it, otherwise with the lane arrays of the other steps, which
/// the compiler vectorizes only in part.
#[derive(Clone, Copy, Default)]
pub(crate) struct Interior(#[cfg(target_arch = "x86_64")] Option<pulp::x86::V3>);

/// One block of [`rows_wave`] as the interior steps take it over and hand it back.
struct Block<'s, const C: usize> {
    /// `b` reversed and channel-major, with its padding (see [`rows_wave`]).
    br: &'s [f64],
    m: usize,
    /// The first column of the block's first row.
    base: usize,
    /// The block's rows of `a`, channel by channel.
    ablk: &'s [[f64; LANES]; C],
    /// D of the row above the block, overwritten by the block's last row.
    row: &'s mut [f64],
    /// The direction bytes of every step, `LANES` per step; empty without a path.
    dblk: &'s mut [u8],
    /// D of every lane at the previous step.
    cur: &'s mut [f64; LANES],
    /// D of every lane two steps back.
    prv: &'s mut [f64; LANES],
    /// The smallest D of every lane so far (early abandoning).
    row_min: &'s mut [f64; LANES],
}

impl Interior {
    /// The explicit kernel if the processor has AVX2 (and a test has not turned it off).
    pub(crate) fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        return Interior(pulp::x86::V3::try_new().filter(|_| !scalar_only()));
        #[cfg(not(target_arch = "x86_64"))]
        Interior::default()
    }

    /// The SIMD level the explicit kernel needs, to compile its caller for.
    #[cfg(target_arch = "x86_64")]
    pub(crate) fn simd(self) -> Option<pulp::x86::V3> {
        self.0
    }

    /// Whether there is an explicit kernel for the interior steps.
    #[inline(always)]
    fn available(self) -> bool {
        #[cfg(target_arch = "x86_64")]
        return self.0.is_some();
        #[cfg(not(target_arch = "x86_64"))]
        false
    }

    /// Runs `steps` of `block` (every lane in band at each), or returns false when there
    /// is no explicit kernel and the caller runs them.
    #[inline(always)]
    fn run<const C: usize, const ABANDON: bool>(
        self,
        block: Block<'_, C>,
        steps: std::ops::RangeInclusive<usize>,
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = self.0 {
            // Compiled apart with and without directions, so that the loop without them
            // keeps more of its values in registers.
            if block.dblk.is_empty() {
                interior_avx2::<C, ABANDON, false>(simd, block, steps);
            } else {
                interior_avx2::<C, ABANDON, true>(simd, block, steps);
            }
            return true;
        }
        let _ = (block, steps);
        false
    }
}

/// Byte k of `SPREAD[mask]` is bit k of `mask`: eight lanes' comparison bits as the
/// direction bytes of eight consecutive cells.
#[cfg(target_arch = "x86_64")]
const SPREAD: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut mask = 0;
    while mask < 256 {
        let mut k = 0;
        while k < 8 {
            if mask & (1 << k) != 0 {
                t[mask] |= 1 << (8 * k);
            }
            k += 1;
        }
        mask += 1;
    }
    t
};

/// The interior steps of [`rows_wave`] in AVX2, lanes 0–3 and 4–7 in two registers. Each
/// cell is the same sum of the same products and the minimum of the same three values as
/// in the scalar kernels, so D, the directions and the distance are bit-identical (the
/// minimum of non-NaN values does not depend on the order in which it is taken, and no
/// D is −0). Two facts shorten the dependency chain from one step to the next: a lane's
/// diagonal predecessor is the upper predecessor of the step before (so only `cur` is
/// shifted by a lane), and `min(left, diag)` does not wait for that shift.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn interior_avx2<const C: usize, const ABANDON: bool, const TRACK: bool>(
    simd: pulp::x86::V3,
    block: Block<'_, C>,
    steps: std::ops::RangeInclusive<usize>,
) {
    use core::arch::x86_64::{__m256d, _CMP_LT_OQ};
    const K: usize = LANES;
    const HALF: usize = LANES / 2;
    let (avx, avx2) = (simd.avx, simd.avx2);
    let Block { br, m, base, ablk, row, dblk, cur, prv, row_min } = block;
    let stride = m + 2 * K;
    let load = |s: &[f64]| -> __m256d {
        let mut q = [0.0; HALF];
        q.copy_from_slice(&s[..HALF]);
        pulp::cast(q)
    };
    let store = |v: __m256d| -> [f64; HALF] { pulp::cast(v) };
    let split = |v: &[f64; K]| (load(&v[..HALF]), load(&v[HALF..]));
    let join = |lo: __m256d, hi: __m256d| -> [f64; K] {
        let (lo, hi) = (store(lo), store(hi));
        std::array::from_fn(|k| if k < HALF { lo[k] } else { hi[k - HALF] })
    };
    let (t0, t1) = (*steps.start(), *steps.end());
    // Step t reads entries `K + m − 1 − base − t ..` of each channel of `br`: the windows
    // of one range, last to first.
    let first = K + m - 1 - base - t1;
    let last = K + m - 1 - base - t0;
    let len = last - first + K;
    let bch: [&[f64]; C] = std::array::from_fn(|ch| &br[ch * stride + first..][..len]);
    // The diagonal predecessors of the first step, as the scalar step reads them.
    let diag: [f64; K] = std::array::from_fn(|k| if k == 0 { row[base + t0] } else { prv[k - 1] });
    let (mut c_lo, mut c_hi) = split(cur);
    let (mut d_lo, mut d_hi) = split(&diag);
    let (mut mn_lo, mut mn_hi) = split(row_min);
    for (at, t) in (0..=last - first).rev().zip(steps) {
        let (mut cost_lo, mut cost_hi) = (avx._mm256_setzero_pd(), avx._mm256_setzero_pd());
        for (ac, b) in ablk.iter().zip(&bch) {
            let bs = &b[at..at + K];
            let dl = avx._mm256_sub_pd(load(&ac[..HALF]), load(&bs[..HALF]));
            let dh = avx._mm256_sub_pd(load(&ac[HALF..]), load(&bs[HALF..]));
            cost_lo = avx._mm256_add_pd(cost_lo, avx._mm256_mul_pd(dl, dl));
            cost_hi = avx._mm256_add_pd(cost_hi, avx._mm256_mul_pd(dh, dh));
        }
        let j0 = base + t;
        // `up`: lane k − 1's value at the previous step; lane 0 reads the row above.
        let r_lo = avx2._mm256_permute4x64_pd::<0b10_01_00_11>(c_lo);
        let r_hi = avx2._mm256_permute4x64_pd::<0b10_01_00_11>(c_hi);
        let up_lo = avx._mm256_blend_pd::<0b0001>(r_lo, avx._mm256_set1_pd(row[j0 + 1]));
        let up_hi = avx._mm256_blend_pd::<0b0001>(r_hi, r_lo);
        let n_lo =
            avx._mm256_add_pd(cost_lo, avx._mm256_min_pd(avx._mm256_min_pd(c_lo, d_lo), up_lo));
        let n_hi =
            avx._mm256_add_pd(cost_hi, avx._mm256_min_pd(avx._mm256_min_pd(c_hi, d_hi), up_hi));
        if TRACK {
            let m1_lo = avx._mm256_min_pd(d_lo, up_lo);
            let m1_hi = avx._mm256_min_pd(d_hi, up_hi);
            let bits = |x: __m256d, y: __m256d| {
                avx._mm256_movemask_pd(avx._mm256_cmp_pd::<_CMP_LT_OQ>(x, y)) as usize
            };
            let from_left = SPREAD[bits(c_lo, m1_lo) | bits(c_hi, m1_hi) << HALF];
            let from_up = SPREAD[bits(up_lo, d_lo) | bits(up_hi, d_hi) << HALF];
            let dirs = (from_left << 1) | (from_up & !from_left);
            dblk[t * K..(t + 1) * K].copy_from_slice(&dirs.to_le_bytes());
        }
        if ABANDON {
            mn_lo = avx._mm256_min_pd(mn_lo, n_lo);
            mn_hi = avx._mm256_min_pd(mn_hi, n_hi);
        }
        row[j0 + 2 - K] = store(n_hi)[HALF - 1];
        (c_lo, c_hi) = (n_lo, n_hi);
        (d_lo, d_hi) = (up_lo, up_hi);
    }
    *cur = join(c_lo, c_hi);
    // Lane k's value two steps back is lane k + 1's diagonal predecessor of the last
    // step; that of lane K − 1 is never read (no lane is below it).
    let diag = join(d_lo, d_hi);
    *prv = std::array::from_fn(|k| if k + 1 < K { diag[k + 1] } else { INF });
    *row_min = join(mn_lo, mn_hi);
}

/// The dynamic program in blocks of [`LANES`] rows (rows `i0 .. i0 + LANES`), computed
/// along anti-diagonals: at step t lane k holds cell `(i0 + k, lo(i0) + t − k)`, whose
/// three predecessors are lane k's and lane k − 1's previous values (lane 0 reads the row
/// above the block), so the lanes are independent and every cell is the same `+` and
/// `min`s of the same values as in [`rows`] (bit-identical). Cells of a block outside a
/// row's band get the cost +∞ and so the value +∞, which is what the band boundary needs.
/// The rows left over (fewer than a block) go through [`rows`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rows_wave<const C: usize, const ABANDON: bool>(
    a: &[f64],
    b: &[f64],
    n: usize,
    m: usize,
    bd: Band,
    ub2: f64,
    dirs: &mut [u8],
    row_done: &mut dyn FnMut(usize, usize, bool),
    interior: Interior,
) -> Option<f64> {
    let track = !dirs.is_empty();
    let br = reversed_channels::<C>(b, m);
    let mut row = first_row(m);
    let mut dblk = if track { vec![0u8; (m + LANES) * LANES] } else { Vec::new() };
    let mut offset = 0;
    let blocks = n / LANES;
    for blk in 0..blocks {
        let mut block = BlockState::<C>::new(a, bd, blk * LANES);
        block.advance::<ABANDON>(&br, m, &mut row, &mut dblk, interior, block.steps());
        if blk == 0 {
            row[0] = INF;
        }
        if !block.finish::<ABANDON>(&dblk, dirs, &mut offset, n, ub2, row_done) {
            return None;
        }
    }
    row.truncate(m + 2);
    rows::<C, ABANDON>(a, b, C, n, m, bd, ub2, dirs, row_done, blocks * LANES, row, offset)
}

/// `b` reversed and channel-major, [`LANES`] padding entries on either side, so that the
/// lanes of one step of [`BlockState::advance`] read consecutive entries of each channel.
pub(crate) fn reversed_channels<const C: usize>(b: &[f64], m: usize) -> Vec<f64> {
    let stride = m + 2 * LANES;
    let mut br = vec![0.0; C * stride];
    for r in 0..m {
        for ch in 0..C {
            br[ch * stride + LANES + r] = b[(m - 1 - r) * C + ch];
        }
    }
    br
}

/// The row above the first block as [`BlockState::advance`] reads it: `row[j + 1]` =
/// D(row above the block, j), `row[0]` is column −1, holding the virtual D(−1, −1) = 0 for
/// the first block; entries past the band are +∞.
pub(crate) fn first_row(m: usize) -> Vec<f64> {
    let mut row = vec![INF; m + LANES + 2];
    row[0] = 0.0;
    row
}

/// One block of [`LANES`] rows while [`rows_wave`] computes it: where its lanes are in
/// their bands and what they hold, so that its steps can run in several calls.
pub(crate) struct BlockState<const C: usize> {
    i0: usize,
    lo: [usize; LANES],
    hi: [usize; LANES],
    /// Lane k is in its row's band at steps `tlo[k] ..= thi[k]`.
    tlo: [usize; LANES],
    thi: [usize; LANES],
    /// Steps at which every lane is in its band.
    all_in: (usize, usize),
    /// The first column of the block's first row.
    pub(crate) base: usize,
    width: usize,
    ablk: [[f64; LANES]; C],
    cur: [f64; LANES],
    prv: [f64; LANES],
    row_min: [f64; LANES],
    /// The next step to run.
    pub(crate) t: usize,
}

impl<const C: usize> BlockState<C> {
    /// The block of rows `i0 .. i0 + LANES`, before its first step.
    #[inline(always)]
    pub(crate) fn new(a: &[f64], bd: Band, i0: usize) -> Self {
        const K: usize = LANES;
        let lo: [usize; K] = std::array::from_fn(|k| bd.lo(i0 + k));
        let hi: [usize; K] = std::array::from_fn(|k| bd.hi(i0 + k));
        let base = lo[0];
        let tlo: [usize; K] = std::array::from_fn(|k| lo[k] - base + k);
        let thi: [usize; K] = std::array::from_fn(|k| hi[k] - base + k);
        Self {
            i0,
            lo,
            hi,
            tlo,
            thi,
            all_in: (
                tlo.iter().copied().max().unwrap_or(0),
                thi.iter().copied().min().unwrap_or(0),
            ),
            base,
            width: hi[K - 1] - base + 1,
            ablk: std::array::from_fn(|ch| std::array::from_fn(|k| a[(i0 + k) * C + ch])),
            cur: [INF; K],
            prv: [INF; K],
            row_min: [INF; K],
            t: 0,
        }
    }

    /// The number of steps of the block.
    pub(crate) fn steps(&self) -> usize {
        self.width + LANES - 1
    }

    /// The entries of `row` that step t reads: `base + t` and `base + t + 1`; the one it
    /// writes (from step `LANES − 1` on) is `base + t + 2 − LANES`.
    ///
    /// Runs steps `self.t .. t_end`, reading and writing `row` (see [`first_row`]) and,
    /// with a path, `dblk` ([`LANES`] direction bytes per step).
    #[inline(always)]
    pub(crate) fn advance<const ABANDON: bool>(
        &mut self,
        br: &[f64],
        m: usize,
        row: &mut [f64],
        dblk: &mut [u8],
        interior: Interior,
        t_end: usize,
    ) {
        const K: usize = LANES;
        let track = !dblk.is_empty();
        let stride = m + 2 * K;
        let (base, tlo, thi, all_in) = (self.base, self.tlo, self.thi, self.all_in);
        let t_end = t_end.min(self.steps());
        while self.t < t_end {
            let t = self.t;
            if interior.available() && all_in.0 < all_in.1 && (all_in.0..=all_in.1).contains(&t) {
                let last = all_in.1.min(t_end - 1);
                let block = Block {
                    br,
                    m,
                    base,
                    ablk: &self.ablk,
                    row: &mut *row,
                    dblk: &mut *dblk,
                    cur: &mut self.cur,
                    prv: &mut self.prv,
                    row_min: &mut self.row_min,
                };
                if interior.run::<C, ABANDON>(block, t..=last) {
                    self.t = last + 1;
                    continue;
                }
            }
            // Lane k's column is base + t − k, i.e. reversed index m − 1 − base − t + k.
            let r0 = K + m - 1 - base - t;
            let mut cost = [0.0; K];
            for ch in 0..C {
                let bs = &br[ch * stride + r0..ch * stride + r0 + K];
                let ac = &self.ablk[ch];
                for k in 0..K {
                    let d = ac[k] - bs[k];
                    cost[k] += d * d;
                }
            }
            if t < all_in.0 || t > all_in.1 {
                for k in 0..K {
                    if t < tlo[k] || t > thi[k] {
                        cost[k] = INF;
                    }
                }
            }
            let j0 = base + t;
            let (diag0, up0) = (row[j0], row[j0 + 1]);
            let (cur, prv) = (self.cur, self.prv);
            let mut new = [0.0; K];
            for k in 0..K {
                let (diag, up) = if k == 0 { (diag0, up0) } else { (prv[k - 1], cur[k - 1]) };
                let left = cur[k];
                let m1 = min(diag, up);
                new[k] = cost[k] + min(m1, left);
                if track {
                    dblk[t * K + k] = if left < m1 { 2 } else { (up < diag) as u8 };
                }
                if ABANDON {
                    self.row_min[k] = min(self.row_min[k], new[k]);
                }
            }
            if t + 1 >= K {
                row[j0 + 2 - K] = new[K - 1];
            }
            self.prv = cur;
            self.cur = new;
            self.t += 1;
        }
    }

    /// After the last step: copies the block's directions from `dblk` into `dirs` at
    /// `offset` (advanced past them), reports its rows, and returns false when early
    /// abandoning stops the computation here.
    #[inline(always)]
    pub(crate) fn finish<const ABANDON: bool>(
        &self,
        dblk: &[u8],
        dirs: &mut [u8],
        offset: &mut usize,
        n: usize,
        ub2: f64,
        row_done: &mut dyn FnMut(usize, usize, bool),
    ) -> bool {
        const K: usize = LANES;
        for k in 0..K {
            let cells = self.hi[k] - self.lo[k] + 1;
            if !dblk.is_empty() {
                let d = &mut dirs[*offset..*offset + cells];
                for (q, o) in d.iter_mut().enumerate() {
                    *o = dblk[(self.tlo[k] + q) * K + k];
                }
                *offset += cells;
            }
            row_done(self.i0 + k, cells, self.i0 + k + 1 == n);
            if ABANDON && self.row_min[k] > ub2 {
                return false;
            }
        }
        true
    }
}

#[inline(always)]
fn sqdist<const C: usize>(x: &[f64], y: &[f64], c: usize) -> f64 {
    if C > 0 {
        let mut s = 0.0;
        for k in 0..C {
            let d = x[k] - y[k];
            s += d * d;
        }
        s
    } else {
        x[..c].iter().zip(&y[..c]).map(|(p, q)| (p - q) * (p - q)).sum()
    }
}

/// The dynamic program over rows `first..n` of `a`, two rolling rows of m + 2 entries
/// (entry j + 1 is column j; entry 0 and the entries just outside the band are +∞, except
/// the virtual D(−1, −1) = 0 that starts the recursion); `prev` is row `first − 1` in that
/// layout (for `first = 0`, +∞ but the 0 in entry 0). With a non-empty `dirs`, the
/// choice of every band cell is recorded there (0 diagonal, 1 from (i−1, j), 2 from
/// (i, j−1)), row after row from `offset`. Returns `None` when abandoned.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rows<const C: usize, const ABANDON: bool>(
    a: &[f64],
    b: &[f64],
    c: usize,
    n: usize,
    m: usize,
    bd: Band,
    ub2: f64,
    dirs: &mut [u8],
    row_done: &mut dyn FnMut(usize, usize, bool),
    first: usize,
    mut prev: Vec<f64>,
    mut offset: usize,
) -> Option<f64> {
    let c = if C > 0 { C } else { c };
    let track = !dirs.is_empty();
    let mut cur = vec![INF; m + 2];
    for i in first..n {
        let (lo, hi) = (bd.lo(i), bd.hi(i));
        let ai = &a[i * c..(i + 1) * c];
        let bs = &b[lo * c..(hi + 1) * c];
        cur[lo] = INF;
        let up_row = &prev[lo..hi + 2];
        let out = &mut cur[lo + 1..hi + 2];
        let mut left = INF;
        let mut row_min = INF;
        if track {
            let d = &mut dirs[offset..offset + (hi - lo + 1)];
            offset += hi - lo + 1;
            for (((bj, o), w), dir) in
                bs.chunks_exact(c).zip(out.iter_mut()).zip(up_row.windows(2)).zip(d.iter_mut())
            {
                let (diag, up) = (w[0], w[1]);
                let m1 = min(diag, up);
                let from_up = (up < diag) as u8;
                let v = sqdist::<C>(ai, bj, c) + min(m1, left);
                *dir = if left < m1 { 2 } else { from_up };
                *o = v;
                left = v;
            }
        } else {
            for ((bj, o), w) in bs.chunks_exact(c).zip(out.iter_mut()).zip(up_row.windows(2)) {
                let v = sqdist::<C>(ai, bj, c) + min(min(w[0], w[1]), left);
                *o = v;
                left = v;
                if ABANDON {
                    row_min = min(row_min, v);
                }
            }
        }
        if hi + 2 < m + 2 {
            cur[hi + 2] = INF;
        }
        row_done(i, hi - lo + 1, i + 1 == n);
        // Every warping path crosses every row, and costs are ≥ 0.
        if ABANDON && row_min > ub2 {
            return None;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    Some(prev[m])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The generic row kernel: one cell after another, no blocks, no SIMD.
    fn by_rows(a: &[f64], b: &[f64], c: usize, band: Option<usize>) -> (f64, Vec<u8>) {
        let (n, m) = (a.len() / c, b.len() / c);
        let bd = Band::new(n, m, band);
        let cells: usize = (0..n).map(|i| bd.hi(i) - bd.lo(i) + 1).sum();
        let mut dirs = vec![0u8; cells];
        let mut prev = vec![INF; m + 2];
        prev[0] = 0.0;
        let cost =
            rows::<0, false>(a, b, c, n, m, bd, INF, &mut dirs, &mut |_, _, _| {}, 0, prev, 0)
                .unwrap();
        (cost, dirs)
    }

    /// A random series of `len` values; with `ties`, small integers, which make ties
    /// between predecessors common.
    fn draw(rng: &mut ChaCha8Rng, len: usize, ties: bool) -> Vec<f64> {
        (0..len)
            .map(|_| if ties { rng.random_range(0..3) as f64 } else { rng.random_range(-2.0..2.0) })
            .collect()
    }

    thread_local! {
        pub(super) static SCALAR_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }

    /// The pipeline on several threads gives the one-thread bits, paths included, with
    /// rows handed on in runs as short as one entry, on shapes with bands and leftover
    /// rows, with AVX2 and without.
    #[test]
    fn threads_are_bit_identical_to_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let tick = |_: u64| {};
        for case in 0..240 {
            SCALAR_ONLY.with(|s| s.set(case % 2 == 1));
            let c = 1 + case % 8;
            let n = rng.random_range(16..300);
            let m = rng.random_range(1..140);
            let band = match case % 3 {
                0 => None,
                1 => Some(rng.random_range(0..6)),
                _ => Some(rng.random_range(0..50)),
            };
            let ties = case % 4 == 0;
            let (a, b) = (draw(&mut rng, n * c, ties), draw(&mut rng, m * c, ties));
            let bd = Band::new(n, m, band);
            let cells: usize = (0..n).map(|i| bd.hi(i) - bd.lo(i) + 1).sum();
            let mut want_dirs = vec![0u8; cells];
            let want = rows_dispatch::<false>(&a, &b, c, n, m, band, INF, &mut want_dirs, &tick);
            let threads = 2 + case % 3;
            let chunk = [1, 3, 17, CHUNK][case % 4];
            let mut dirs = vec![0u8; cells];
            let got = rows_threads(&a, &b, c, n, m, band, &mut dirs, threads, chunk);
            let what = format!("case {case}: {n}×{m}×{c}, band {band:?}, {threads} threads");
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{what}");
            assert_eq!(dirs, want_dirs, "{what}");
            let got = rows_threads(&a, &b, c, n, m, band, &mut [], threads, chunk);
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{what}, distance only");
        }
    }

    /// The blocked kernels, with AVX2 where the processor has it and without, give the same
    /// bits as the rows, paths included, on shapes that exercise the first and last blocks,
    /// narrow bands and leftover rows.
    #[test]
    fn blocked_kernels_are_bit_identical_to_the_rows() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let tick = |_: u64| {};
        for case in 0..800 {
            // Every other case without explicit SIMD, as on a processor without AVX2.
            SCALAR_ONLY.with(|s| s.set(case % 2 == 1));
            let case = case / 2;
            let c = 1 + case % 8;
            let n = rng.random_range(1..90);
            let m = rng.random_range(1..90);
            let band = match case % 3 {
                0 => None,
                1 => Some(rng.random_range(0..6)),
                _ => Some(rng.random_range(0..40)),
            };
            let ties = case % 4 == 0;
            let (a, b) = (draw(&mut rng, n * c, ties), draw(&mut rng, m * c, ties));
            let (want, want_dirs) = by_rows(&a, &b, c, band);
            let mut dirs = vec![0u8; want_dirs.len()];
            let got = rows_dispatch::<false>(&a, &b, c, n, m, band, INF, &mut dirs, &tick);
            assert_eq!(got.map(f64::to_bits), Some(want.to_bits()), "case {case}: {n}×{m}×{c}");
            assert_eq!(dirs, want_dirs, "case {case}: {n}×{m}×{c}, band {band:?}");
            let got = rows_dispatch::<false>(&a, &b, c, n, m, band, INF, &mut [], &tick);
            assert_eq!(got.map(f64::to_bits), Some(want.to_bits()), "case {case}, distance only");
            let at = rows_dispatch::<true>(&a, &b, c, n, m, band, want, &mut [], &tick);
            assert_eq!(at.map(f64::to_bits), Some(want.to_bits()), "case {case}, bound at D");
            if want > 0.0 {
                let below =
                    rows_dispatch::<true>(&a, &b, c, n, m, band, want * 0.5, &mut [], &tick);
                assert!(
                    below.is_none_or(|d| d.to_bits() == want.to_bits()),
                    "case {case}, below D"
                );
            }
        }
    }
}

//! The DTW kernels on prepared (normalized, weighted) row-major series, where the local
//! cost is a plain squared Euclidean distance between rows: the band, the rows one after
//! another ([`rows`]) and the blocks of [`LANES`] rows along anti-diagonals (SIMD where
//! the processor has it). [`crate::pipeline`] runs the blocks on several threads;
//! [`crate::dtw`] holds the public functions over both.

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

const TICK_ROWS: usize = 1024;

/// Monomorphizes the row kernel for common channel counts, so the cost loop is fully
/// unrolled over a compile-time number of channels.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rows_dispatch<const ABANDON: bool>(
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
            rows::<0, ABANDON>(Rows {
                a,
                b,
                c,
                n,
                m,
                bd,
                ub2,
                dirs,
                row_done,
                first: 0,
                prev,
                offset: 0,
            })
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
    let first = blocks * LANES;
    rows::<C, ABANDON>(Rows { a, b, c: C, n, m, bd, ub2, dirs, row_done, first, prev: row, offset })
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

/// The arguments of [`rows`]: the dynamic program of prepared `a` (n rows) and `b` (m
/// rows) of `c` channels (the kernel's `C` when that is not 0) in `bd`, abandoned above
/// `ub2` (with `ABANDON`), directions recorded in `dirs` from `offset` when it is not
/// empty, `row_done(i, cells, last)` after every row, from row `first` on, with `prev`
/// the row before it.
pub(crate) struct Rows<'s, 'd, 'r> {
    pub(crate) a: &'s [f64],
    pub(crate) b: &'s [f64],
    pub(crate) c: usize,
    pub(crate) n: usize,
    pub(crate) m: usize,
    pub(crate) bd: Band,
    pub(crate) ub2: f64,
    pub(crate) dirs: &'d mut [u8],
    pub(crate) row_done: &'r mut dyn FnMut(usize, usize, bool),
    pub(crate) first: usize,
    pub(crate) prev: Vec<f64>,
    pub(crate) offset: usize,
}

/// The dynamic program over rows `first..n` of `a`, two rolling rows of m + 2 entries
/// (entry j + 1 is column j; entry 0 and the entries just outside the band are +∞, except
/// the virtual D(−1, −1) = 0 that starts the recursion); `prev` is row `first − 1` in that
/// layout (for `first = 0`, +∞ but the 0 in entry 0). With a non-empty `dirs`, the
/// choice of every band cell is recorded there (0 diagonal, 1 from (i−1, j), 2 from
/// (i, j−1)), row after row from `offset`. Returns `None` when abandoned.
#[inline(always)]
pub(crate) fn rows<const C: usize, const ABANDON: bool>(r: Rows<'_, '_, '_>) -> Option<f64> {
    let Rows { a, b, c, n, m, bd, ub2, dirs, row_done, first, mut prev, mut offset } = r;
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
pub(crate) mod tests {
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
        let row_done = &mut |_, _, _| {};
        let (dirs_ref, ub2) = (&mut dirs[..], INF);
        let problem =
            Rows { a, b, c, n, m, bd, ub2, dirs: dirs_ref, row_done, first: 0, prev, offset: 0 };
        let cost = rows::<0, false>(problem).unwrap();
        (cost, dirs)
    }

    /// A random series of `len` values; with `ties`, small integers, which make ties
    /// between predecessors common.
    pub(crate) fn draw(rng: &mut ChaCha8Rng, len: usize, ties: bool) -> Vec<f64> {
        (0..len)
            .map(|_| if ties { rng.random_range(0..3) as f64 } else { rng.random_range(-2.0..2.0) })
            .collect()
    }

    thread_local! {
        pub(crate) static SCALAR_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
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

//! DTW on several threads: the single-thread kernel's blocks of [`LANES`] rows run as a
//! pipeline. A block reads the row above it (the previous block's last row) left to right
//! and overwrites it with its own last row just behind, so it can start as soon as the
//! previous block has finished the first columns: every block keeps its own copy of that
//! row and hands the next block every run of entries it will not change again. Groups of
//! [`GROUP`] consecutive blocks go to the threads in turn (group q on thread q mod P);
//! inside a group the hand-on is a copy, between groups a message, so that a message
//! carries enough work (a group's rows over a run of columns) to outweigh waking a thread.
//! Every cell is computed by the same code from the same values as on one thread, so D,
//! the directions and the distance are bit-identical to it.

use std::sync::mpsc;

use crate::kernel::{
    Band, BlockState, INF, Interior, LANES, Rows, first_row, reversed_channels, rows, rows_dispatch,
};

/// Entries of the row a group hands the next group at a time (at most; an eighth of a
/// block's steps when that is fewer, so that a band's short blocks still overlap).
pub(crate) const CHUNK: usize = 1024;

/// Steps a block runs before the next block of its group may follow: short, since each
/// block of a group starts that much later than the one before it.
const STRIDE: usize = 64;

/// Consecutive blocks one thread computes together.
const GROUP: usize = 8;

/// A run of final entries of a block's row: its first entry and the values.
type Chunk = (usize, Vec<f64>);

/// The blocks of an n × m problem (`n / LANES` of them) on `threads` threads (at most one
/// per group of blocks), handing rows on `chunk` entries (at least 1) at a time between
/// groups. Returns the row below the last block in [`first_row`]'s layout (for the rows
/// left over), after writing the directions of every block's rows to the front of `dirs`
/// when it is not empty; `None` if a thread stopped before its blocks were done, which
/// the hand-ons rule out (the caller then computes on one thread). `tick` receives the
/// cells of every row done.
#[allow(clippy::too_many_arguments)]
pub(crate) fn blocks_on_threads<const C: usize>(
    a: &[f64],
    b: &[f64],
    n: usize,
    m: usize,
    bd: Band,
    dirs: &mut [u8],
    tick: &(dyn Fn(u64) + Sync),
    interior: Interior,
    threads: usize,
    chunk: usize,
) -> Option<Vec<f64>> {
    let blocks = n / LANES;
    // A thread without a group would only wait.
    let threads = threads.clamp(1, blocks.div_ceil(GROUP).max(1));
    let br = reversed_channels::<C>(b, m);
    let track = !dirs.is_empty();
    // Each block's directions, in the row-major band layout of `dirs`.
    let mut regions: Vec<Vec<&mut [u8]>> = (0..threads).map(|_| Vec::new()).collect();
    let mut rest = dirs;
    for blk in 0..blocks {
        let cells: usize = (blk * LANES..(blk + 1) * LANES).map(|i| bd.hi(i) - bd.lo(i) + 1).sum();
        let (mine, after) = std::mem::take(&mut rest).split_at_mut(if track { cells } else { 0 });
        regions[(blk / GROUP) % threads].push(mine);
        rest = after;
    }
    let (senders, receivers): (Vec<_>, Vec<_>) =
        (0..threads).map(|_| mpsc::channel::<Chunk>()).unzip();
    let mut senders: Vec<Option<mpsc::Sender<Chunk>>> = senders.into_iter().map(Some).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = receivers
            .into_iter()
            .zip(regions)
            .enumerate()
            .map(|(w, (rx, regions))| {
                let tx = senders[(w + 1) % threads].take();
                let br = &br;
                scope.spawn(move || {
                    let job = Worker::<C> {
                        a,
                        br,
                        n,
                        m,
                        bd,
                        first: w,
                        step: threads,
                        regions,
                        rx,
                        tx,
                        tick,
                        interior,
                        chunk,
                    };
                    job.run()
                })
            })
            .collect();
        // The thread of the last block returns the row below it.
        let mut last = None;
        for h in handles {
            if let Ok(Some(row)) = h.join() {
                last = Some(row);
            }
        }
        last
    })
}

/// One thread of the pipeline: the groups `first`, `first + step`, … of [`GROUP`] blocks,
/// in order.
struct Worker<'a, const C: usize> {
    a: &'a [f64],
    br: &'a [f64],
    n: usize,
    m: usize,
    bd: Band,
    first: usize,
    step: usize,
    regions: Vec<&'a mut [u8]>,
    rx: mpsc::Receiver<Chunk>,
    tx: Option<mpsc::Sender<Chunk>>,
    tick: &'a (dyn Fn(u64) + Sync),
    interior: Interior,
    chunk: usize,
}

impl<const C: usize> Worker<'_, C> {
    /// Runs this thread's blocks; returns the row below the last block of the problem if
    /// it is one of them.
    fn run(self) -> Option<Vec<f64>> {
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = self.interior.simd() {
            return pulp::Simd::vectorize(simd, self);
        }
        pulp::Arch::new().dispatch(self)
    }
}

impl<const C: usize> pulp::WithSimd for Worker<'_, C> {
    type Output = Option<Vec<f64>>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Option<Vec<f64>> {
        let Self { a, br, n, m, bd, first, step, regions, rx, tx, tick, interior, chunk } = self;
        const K: usize = LANES;
        let len = m + K + 2;
        let blocks = n / K;
        let track = regions.first().is_some_and(|r| !r.is_empty());
        let mut row_done = |_: usize, cells: usize, _: bool| tick(cells as u64);
        let mut regions = regions.into_iter();
        let mut out = None;
        // What block `blk` hands on: entries `lo(next block's first row)` (the next blocks
        // read none below, as the band only moves right) up to its last row's `hi + 1`
        // (none above was ever written: they are +∞ in every copy).
        let stream = |blk: usize| {
            let start = if blk + 1 < blocks { bd.lo((blk + 1) * K) } else { 0 };
            (start, (bd.hi(blk * K + K - 1) + 2).min(len))
        };
        let groups = blocks.div_ceil(GROUP);
        for group in (first..groups).step_by(step) {
            let mut lanes: Vec<InFlight<C>> = (group * GROUP..((group + 1) * GROUP).min(blocks))
                .map(|blk| {
                    let block = BlockState::<C>::new(a, bd, blk * K);
                    let steps = block.steps();
                    let (row, received, needed) = if blk == 0 {
                        (first_row(m), len, len)
                    } else {
                        (vec![INF; len], stream(blk - 1).0, stream(blk - 1).1)
                    };
                    let (sent, end) = stream(blk);
                    InFlight {
                        blk,
                        block,
                        steps,
                        row,
                        received,
                        needed,
                        sent,
                        end,
                        chunk: chunk.min(steps.div_ceil(8)).max(1),
                        dblk: if track { vec![0u8; (m + K) * K] } else { Vec::new() },
                        finished: false,
                    }
                })
                .collect();
            loop {
                let mut progress = false;
                for g in 0..lanes.len() {
                    let (mine, after) = lanes.split_at_mut(g + 1);
                    let f = &mut mine[g];
                    if f.finished {
                        continue;
                    }
                    // Step t reads entries up to base + t + 1.
                    let allowed = if f.received >= f.needed {
                        f.steps
                    } else {
                        f.received.saturating_sub(f.block.base + 1)
                    };
                    let allowed = allowed.min(f.block.t + f.chunk.min(STRIDE));
                    if f.block.t < allowed {
                        f.block.advance::<false>(br, m, &mut f.row, &mut f.dblk, interior, allowed);
                        progress = true;
                        if f.blk == 0 {
                            // The virtual D(−1, −1) = 0 was read by step 0 only.
                            f.row[0] = INF;
                        }
                    }
                    let done = f.block.t >= f.steps;
                    // The entries a block writes (base + 1 on) are final once written, and
                    // a step writes behind what it reads.
                    let final_end = if done {
                        f.end
                    } else if f.blk == 0 && f.block.t == 0 {
                        0
                    } else {
                        let written = f.block.base + 1 + (f.block.t + 1).saturating_sub(K);
                        f.received.min(written).min(f.end)
                    };
                    // Inside the group every stride is handed on; to the next group, runs
                    // of `chunk`.
                    let run_len = if after.is_empty() { f.chunk } else { f.chunk.min(STRIDE) };
                    if final_end > f.sent && (final_end - f.sent >= run_len || final_end == f.end) {
                        let run = &f.row[f.sent..final_end];
                        match after.first_mut() {
                            Some(next) => {
                                next.row[f.sent..final_end].copy_from_slice(run);
                                next.received = final_end;
                            }
                            // The next group's thread has stopped only if the problem is
                            // done.
                            None => {
                                if let Some(tx) = &tx {
                                    let _ = tx.send((f.sent, run.to_vec()));
                                }
                            }
                        }
                        f.sent = final_end;
                        progress = true;
                    }
                    if done && f.sent >= f.end {
                        f.finished = true;
                        let mut offset = 0;
                        let region = regions.next().unwrap_or_default();
                        f.block.finish::<false>(
                            &f.dblk,
                            region,
                            &mut offset,
                            n,
                            INF,
                            &mut row_done,
                        );
                        if f.blk + 1 == blocks {
                            out = Some(std::mem::take(&mut f.row));
                        }
                    }
                }
                if lanes.iter().all(|f| f.finished) {
                    break;
                }
                // The group's first block waits for the previous group only when nothing
                // else in the group can move.
                let head = &mut lanes[0];
                if head.received < head.needed {
                    let message = if progress { rx.try_recv().ok() } else { rx.recv().ok() };
                    if let Some((start, values)) = message {
                        head.row[start..start + values.len()].copy_from_slice(&values);
                        head.received = start + values.len();
                    } else if !progress {
                        // Every group hands on its whole stream before its thread stops,
                        // so the previous one cannot be gone; stop rather than wait.
                        return None;
                    }
                } else if !progress {
                    return None;
                }
            }
        }
        out.map(|mut row| {
            row.truncate(m + 2);
            row
        })
    }
}

/// A block of a group while its thread computes it.
struct InFlight<const C: usize> {
    blk: usize,
    block: BlockState<C>,
    steps: usize,
    /// The block's copy of the row above it, overwritten by its own last row.
    row: Vec<f64>,
    /// Entries of `row` up to here are the previous block's final ones.
    received: usize,
    /// The previous block hands on entries up to here; those above are +∞.
    needed: usize,
    /// Entries of `row` handed on so far (from the next block's `received` start).
    sent: usize,
    /// Entries handed on in all.
    end: usize,
    chunk: usize,
    dblk: Vec<u8>,
    finished: bool,
}

/// The whole dynamic program of prepared series on `threads` threads: the blocks through
/// [`crate::pipeline`], the rows left over on this one.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rows_threads(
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
                Some(row) => rows::<$c, false>(Rows {
                    a,
                    b,
                    c: $c,
                    n,
                    m,
                    bd,
                    ub2: INF,
                    dirs,
                    row_done: &mut |_, _, _| {},
                    first,
                    prev: row,
                    offset,
                }),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::tests::{SCALAR_ONLY, draw};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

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
}

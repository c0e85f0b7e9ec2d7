//! Mutual information of two scalar series by the k-nearest-neighbour estimator of Kraskov,
//! Stögbauer & Grassberger (Phys. Rev. E 69, 066138, 2004), their algorithm 1, in nats:
//!
//! `Î(X; Y) = ψ(k) + ψ(N) − ⟨ψ(n_x + 1) + ψ(n_y + 1)⟩`,
//!
//! where for each sample i, `ε_i` is the max-norm distance `max(|x_i − x_j|, |y_i − y_j|)` to
//! its k-th nearest neighbour j ≠ i in the joint space, `n_x(i)` counts the samples j ≠ i with
//! `|x_i − x_j| < ε_i` (strictly), `n_y(i)` likewise, ψ is the digamma function and ⟨·⟩ the
//! mean over i.
//!
//! Before the estimate each series is standardized to zero mean and unit (population)
//! standard deviation, because the max-norm compares the two coordinates directly: the
//! estimate is then the same for a position in metres or millimetres. A tiny uniform jitter
//! of amplitude `jitter` (default 1e-10 standard deviations, drawn from ChaCha8 with `seed`)
//! is then added to both, as Kraskov et al. advise, so that repeated values (a held
//! position, a quantized force) do not give `ε_i = 0`; with `jitter = 0` no noise is added and
//! duplicates stay as they are (their `ε_i` may be 0, and the strict counts are then 0).
//! Which of several neighbours at the same distance is "the k-th" never matters: only the
//! distance `ε_i` enters.
//!
//! The k-th neighbour is found by a sweep over the samples sorted by x, outwards from i in
//! both directions, stopping on each side once `|x_j − x_i|` reaches the current k-th
//! smallest joint distance; the counts are two binary searches in the sorted x and the sorted
//! y. For N samples that is `O(N log N)` plus, per sample, the samples in an x-strip of width
//! `2ε_i` (about `√(kN)` for independent series, fewer for dependent ones).
//!
//! A constant series carries no information: its estimate is exactly 0 (and is not
//! computed), since standardizing it would divide by zero.
//!
//! ```
//! use forcegen::regress::MiParams;
//!
//! let x: Vec<f64> = (0..500).map(|i| (i as f64 * 0.37).sin()).collect();
//! let y: Vec<f64> = x.iter().map(|v| v * v).collect(); // Pearson ≈ 0, yet y is a function of x
//! let mi = MiParams::default().k(3).estimate(&x, &y)?;
//! assert!(mi > 1.0);
//! # Ok::<(), forcegen::regress::Error>(())
//! ```

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result, invalid};

/// The largest `k` accepted: every sample keeps its k nearest joint distances in a stack
/// buffer of this size, so the estimate never allocates per sample.
pub const MI_MAX_K: usize = 64;

/// The default jitter, in standard deviations of each series.
pub const MI_DEFAULT_JITTER: f64 = 1e-10;

/// Parameters of the KSG estimator (see the module documentation of [`MiParams::estimate`]),
/// with builder setters; checked by every estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MiParams {
    k: usize,
    jitter: f64,
    seed: u64,
}

impl Default for MiParams {
    /// `k = 3` (Kraskov et al. recommend 2 to 4 for a small bias with a moderate variance),
    /// jitter [`MI_DEFAULT_JITTER`], seed 0.
    fn default() -> Self {
        Self { k: 3, jitter: MI_DEFAULT_JITTER, seed: 0 }
    }
}

impl MiParams {
    /// The neighbour order k (1 to [`MI_MAX_K`], and below the number of samples).
    pub fn k(mut self, k: usize) -> Self {
        self.k = k;
        self
    }

    /// The jitter amplitude in standard deviations (finite, 0 to 1e-3; 0 adds none).
    pub fn jitter(mut self, jitter: f64) -> Self {
        self.jitter = jitter;
        self
    }

    /// The ChaCha8 seed of the jitter.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The neighbour order.
    pub fn get_k(&self) -> usize {
        self.k
    }

    fn check(&self, n: usize) -> Result<()> {
        if !(1..=MI_MAX_K).contains(&self.k) {
            return Err(invalid("k", self.k, format!("must lie in 1 to {MI_MAX_K}")));
        }
        if !(self.jitter.is_finite() && (0.0..=1e-3).contains(&self.jitter)) {
            return Err(invalid(
                "jitter",
                self.jitter,
                "must be finite and in [0, 1e-3] standard deviations (it only breaks ties)",
            ));
        }
        if n <= self.k {
            return Err(Error::TooFewRows {
                what: "the KSG estimator needs more samples than k",
                found: n,
                required: self.k + 1,
            });
        }
        Ok(())
    }

    /// The KSG (algorithm 1) estimate of `I(X; Y)` in nats from the paired samples `x`, `y`.
    /// Errors on different lengths, a non-finite value (naming its row and which series),
    /// `k` out of range or too few samples. Deterministic: the same input, `k`, jitter and
    /// seed give the same bits. The estimate can be slightly negative for independent series
    /// (it is unbiased around 0 there, not clamped).
    pub fn estimate(&self, x: &[f64], y: &[f64]) -> Result<f64> {
        if x.len() != y.len() {
            return Err(Error::DimensionMismatch {
                what: "samples of y vs samples of x",
                expected: x.len(),
                found: y.len(),
            });
        }
        for (column, s) in [x, y].into_iter().enumerate() {
            if let Some(row) = s.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: "inputs", row, column, value: s[row] });
            }
        }
        let n = x.len();
        self.check(n)?;
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let (Some(xs), Some(ys)) =
            (standardize(x, self.jitter, &mut rng), standardize(y, self.jitter, &mut rng))
        else {
            return Ok(0.0);
        };
        Ok(ksg(&xs, &ys, self.k))
    }
}

/// `I(X; Y)` by [`MiParams`] with neighbour order `k` and the default jitter and seed.
pub fn mutual_information(x: &[f64], y: &[f64], k: usize) -> Result<f64> {
    MiParams::default().k(k).estimate(x, y)
}

/// `(v − mean) / sd` plus jitter; `None` when `v` is constant (sd 0) or its spread overflows.
fn standardize(v: &[f64], jitter: f64, rng: &mut ChaCha8Rng) -> Option<Vec<f64>> {
    let nf = v.len() as f64;
    let mean = v.iter().sum::<f64>() / nf;
    let var = v.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / nf;
    let sd = var.sqrt();
    if !(sd.is_finite() && sd > 0.0) {
        return None;
    }
    Some(
        v.iter()
            .map(|a| {
                let e = if jitter > 0.0 { jitter * rng.random_range(-1.0..1.0) } else { 0.0 };
                (a - mean) / sd + e
            })
            .collect(),
    )
}

/// Algorithm 1 on standardized, finite series of equal length `n > k`.
fn ksg(x: &[f64], y: &[f64], k: usize) -> f64 {
    let n = x.len();
    // Sample indices sorted by x (ties by index, so the order is fixed), and the values.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]).then(a.cmp(&b)));
    let xs: Vec<f64> = order.iter().map(|&i| x[i]).collect();
    let ys_by_x: Vec<f64> = order.iter().map(|&i| y[i]).collect();
    let mut ys_sorted = y.to_vec();
    ys_sorted.sort_by(f64::total_cmp);

    let mut acc = 0.0;
    let mut best = [f64::INFINITY; MI_MAX_K];
    for p in 0..n {
        let (xp, yp) = (xs[p], ys_by_x[p]);
        let eps = kth_distance(&xs, &ys_by_x, p, k, &mut best[..k]);
        let nx = count_within(&xs, xp, eps);
        let ny = count_within(&ys_sorted, yp, eps);
        acc += digamma(nx as f64 + 1.0) + digamma(ny as f64 + 1.0);
    }
    digamma(k as f64) + digamma(n as f64) - acc / n as f64
}

/// The max-norm distance from sample `p` (in x-sorted order) to its k-th nearest other
/// sample; `best` (length k) is scratch holding the k smallest distances, ascending.
fn kth_distance(xs: &[f64], ys: &[f64], p: usize, k: usize, best: &mut [f64]) -> f64 {
    best.fill(f64::INFINITY);
    let (xp, yp) = (xs[p], ys[p]);
    let (mut lo, mut hi) = (p, p + 1);
    let (mut left_open, mut right_open) = (p > 0, p + 1 < xs.len());
    while left_open || right_open {
        if left_open {
            let j = lo - 1;
            let dx = xp - xs[j];
            if dx >= best[k - 1] {
                left_open = false;
            } else {
                offer(best, dx.max((ys[j] - yp).abs()));
                lo = j;
                left_open = j > 0;
            }
        }
        if right_open {
            let j = hi;
            let dx = xs[j] - xp;
            if dx >= best[k - 1] {
                right_open = false;
            } else {
                offer(best, dx.max((ys[j] - yp).abs()));
                hi = j + 1;
                right_open = hi < xs.len();
            }
        }
    }
    best[k - 1]
}

/// Inserts `d` into the ascending `best` if it is smaller than its last (largest) entry.
#[inline]
fn offer(best: &mut [f64], d: f64) {
    let k = best.len();
    if d < best[k - 1] {
        let mut i = k - 1;
        while i > 0 && best[i - 1] > d {
            best[i] = best[i - 1];
            i -= 1;
        }
        best[i] = d;
    }
}

/// Number of values of `sorted` strictly within `eps` of `v`, less one for the sample itself
/// (`v` is one of them).
fn count_within(sorted: &[f64], v: f64, eps: f64) -> usize {
    // The same comparisons as `|a − v| < eps`, each monotone along the sorted values (a
    // rounded difference is monotone in its operands), so the two ends are binary searches.
    let lo = sorted.partition_point(|&a| a <= v && v - a >= eps);
    let hi = sorted.partition_point(|&a| a <= v || a - v < eps);
    // With eps = 0 the interval is empty; otherwise it holds the sample itself.
    hi.saturating_sub(lo).saturating_sub(1)
}

/// The digamma function ψ(x) for x > 0: the recurrence `ψ(x) = ψ(x + 1) − 1/x` up to x ≥ 10,
/// then the asymptotic series `ln x − 1/(2x) − Σ B₂ₖ/(2k x²ᵏ)` to x⁻¹⁴ (absolute error below
/// 1e-16 there, the next term being below 5e-17).
pub fn digamma(mut x: f64) -> f64 {
    let mut shift = 0.0;
    while x < 10.0 {
        shift -= 1.0 / x;
        x += 1.0;
    }
    let r = 1.0 / (x * x);
    // Bernoulli terms B2k/(2k): 1/12, −1/120, 1/252, −1/240, 1/132, −691/32760, 1/12.
    let series = r
        * (1.0 / 12.0
            - r * (1.0 / 120.0
                - r * (1.0 / 252.0
                    - r * (1.0 / 240.0 - r * (1.0 / 132.0 - r * (691.0 / 32760.0 - r / 12.0))))));
    shift + x.ln() - 0.5 / x - series
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digamma_known_values() {
        let gamma = 0.577_215_664_901_532_9;
        assert!((digamma(1.0) + gamma).abs() < 1e-14);
        assert!((digamma(0.5) + gamma + 2.0 * std::f64::consts::LN_2).abs() < 1e-14);
        // ψ(n) = −γ + H_{n−1}
        let mut h = 0.0;
        for n in 1..200 {
            assert!((digamma(n as f64) - (-gamma + h)).abs() < 1e-12, "n = {n}");
            h += 1.0 / n as f64;
        }
    }

    #[test]
    fn kth_distance_matches_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 300;
        let x: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let y: Vec<f64> = x.iter().map(|v| v * v + 0.1 * rng.random_range(-1.0..1.0)).collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let xs: Vec<f64> = order.iter().map(|&i| x[i]).collect();
        let ys: Vec<f64> = order.iter().map(|&i| y[i]).collect();
        let mut ys_sorted = y.clone();
        ys_sorted.sort_by(f64::total_cmp);
        for k in [1, 3, 7] {
            let mut best = vec![0.0; k];
            for p in 0..n {
                let mut d: Vec<f64> = (0..n)
                    .filter(|&j| j != p)
                    .map(|j| (xs[j] - xs[p]).abs().max((ys[j] - ys[p]).abs()))
                    .collect();
                d.sort_by(f64::total_cmp);
                let eps = kth_distance(&xs, &ys, p, k, &mut best);
                assert_eq!(eps, d[k - 1]);
                let nx = (0..n).filter(|&j| j != p && (xs[j] - xs[p]).abs() < eps).count();
                let ny = (0..n).filter(|&j| j != p && (ys[j] - ys[p]).abs() < eps).count();
                assert_eq!(count_within(&xs, xs[p], eps), nx);
                assert_eq!(count_within(&ys_sorted, ys[p], eps), ny);
            }
        }
    }

    #[test]
    fn duplicates_without_jitter_count_nothing() {
        assert_eq!(count_within(&[1.0, 1.0, 1.0], 1.0, 0.0), 0);
        assert_eq!(count_within(&[0.0, 1.0, 2.0], 1.0, 1.0), 0);
        assert_eq!(count_within(&[0.0, 1.0, 2.0], 1.0, 1.0 + 1e-12), 2);
    }
}

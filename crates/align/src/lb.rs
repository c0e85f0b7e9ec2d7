//! LB_Keogh, the envelope lower bound of banded DTW (Keogh & Ratanamahatana 2005).

use std::collections::VecDeque;

use crate::dtw::DtwOptions;
use crate::error::{Error, Result};
use crate::kernel::Band;
use crate::series::{check_series, prepare, weight_scales};

/// LB_Keogh of `a` against the envelope of `b` (both n × c, row-major, equal lengths).
///
/// After the normalization and weights of `opts` (the same preparation as [`crate::dtw`]),
/// the envelope of `b` is, per channel k, `U[i,k] = max b[j,k]` and `L[i,k] = min b[j,k]`
/// over |j − i| ≤ r; the bound is `sqrt(Σ_i Σ_k e[i,k]²)` with `e` the amount by which
/// `a[i,k]` lies above U or below L. It never exceeds the DTW distance with band
/// w = r under the same options, so it can skip DTW computations in a
/// nearest-neighbour search. `opts.band` and `opts.upper_bound` are not used.
///
/// Errors: [`Error::UnequalLengths`] when n ≠ m (it is not a bound for unequal
/// lengths), and the input errors of [`crate::dtw`].
///
/// ```
/// let a = [0.0, 0.0, 5.0, 0.0];
/// let b = [0.0, 1.0, 0.0, 0.0];
/// let lb = forcegen::align::lb_keogh(&a, &b, 1, 1, &Default::default())?;
/// assert_eq!(lb, 4.0);
/// let d = forcegen::align::dtw_distance(&a, &b, 1, &forcegen::align::DtwOptions { band: Some(1), ..Default::default() })?;
/// assert!(lb <= d.unwrap());
/// # Ok::<(), forcegen::align::Error>(())
/// ```
pub fn lb_keogh(a: &[f64], b: &[f64], channels: usize, r: usize, opts: &DtwOptions) -> Result<f64> {
    let n = check_series("a", a, channels)?;
    let m = check_series("b", b, channels)?;
    if n != m {
        return Err(Error::UnequalLengths { n, m });
    }
    let scales = weight_scales(opts.weights.as_deref(), channels)?;
    let p = prepare(&[a, b], channels, opts.normalization, scales.as_deref());
    let (pa, pb) = (&p[0], &p[1]);
    let mut sum = 0.0;
    let mut upper = vec![0.0; n];
    let mut lower = vec![0.0; n];
    for k in 0..channels {
        let col: Vec<f64> = pb.iter().skip(k).step_by(channels).copied().collect();
        envelope(&col, r, &mut upper, &mut lower);
        for i in 0..n {
            let x = pa[i * channels + k];
            let e = if x > upper[i] {
                x - upper[i]
            } else if x < lower[i] {
                lower[i] - x
            } else {
                0.0
            };
            sum += e * e;
        }
    }
    Ok(sum.sqrt())
}

/// A lower bound of the banded DTW cost (the squared distance) of prepared series of any
/// lengths: every warping path visits each row i of `a` at some column j of its band
/// `lo(i) ..= hi(i)`, and that cell costs at least the squared amount by which `a[i]`
/// lies outside the per-channel envelope of `b` over the band. This is LB_Keogh with the
/// band of [`crate::dtw`] (widened by |n − m|); for equal lengths it is LB_Keogh itself.
/// The larger of the bounds in both directions is returned.
pub(crate) fn lb_band_prepared(a: &[f64], b: &[f64], c: usize, band: Option<usize>) -> f64 {
    let one_way = |a: &[f64], b: &[f64]| {
        let (n, m) = (a.len() / c, b.len() / c);
        let bd = Band::new(n, m, band);
        let mut col = vec![0.0; m];
        let (mut upper, mut lower) = (vec![0.0; n], vec![0.0; n]);
        let mut sum = 0.0;
        for k in 0..c {
            col.iter_mut().zip(b.iter().skip(k).step_by(c)).for_each(|(o, v)| *o = *v);
            window_envelope(&col, n, |i| (bd.lo(i), bd.hi(i)), &mut upper, &mut lower);
            for i in 0..n {
                let x = a[i * c + k];
                let e = if x > upper[i] {
                    x - upper[i]
                } else if x < lower[i] {
                    lower[i] - x
                } else {
                    0.0
                };
                sum += e * e;
            }
        }
        sum
    };
    one_way(a, b).max(one_way(b, a))
}

/// Running max and min of `x` over the windows `window(i) = (lo, hi)`, i < n, whose ends
/// never decrease with i, in O(n + len) with monotone deques.
fn window_envelope(
    x: &[f64],
    n: usize,
    window: impl Fn(usize) -> (usize, usize),
    upper: &mut [f64],
    lower: &mut [f64],
) {
    let mut maxq: VecDeque<usize> = VecDeque::new();
    let mut minq: VecDeque<usize> = VecDeque::new();
    let mut next = 0;
    for i in 0..n {
        let (start, end) = window(i);
        while next <= end {
            while maxq.back().is_some_and(|&j| x[j] <= x[next]) {
                maxq.pop_back();
            }
            maxq.push_back(next);
            while minq.back().is_some_and(|&j| x[j] >= x[next]) {
                minq.pop_back();
            }
            minq.push_back(next);
            next += 1;
        }
        while maxq.front().is_some_and(|&j| j < start) {
            maxq.pop_front();
        }
        while minq.front().is_some_and(|&j| j < start) {
            minq.pop_front();
        }
        upper[i] = maxq.front().map_or(f64::INFINITY, |&j| x[j]);
        lower[i] = minq.front().map_or(f64::NEG_INFINITY, |&j| x[j]);
    }
}

/// Running max and min of `x` over windows |j − i| ≤ r, in O(n) with monotone deques.
fn envelope(x: &[f64], r: usize, upper: &mut [f64], lower: &mut [f64]) {
    let n = x.len();
    let mut maxq: VecDeque<usize> = VecDeque::new();
    let mut minq: VecDeque<usize> = VecDeque::new();
    let mut next = 0;
    for i in 0..n {
        let end = i.saturating_add(r).min(n - 1);
        while next <= end {
            while maxq.back().is_some_and(|&j| x[j] <= x[next]) {
                maxq.pop_back();
            }
            maxq.push_back(next);
            while minq.back().is_some_and(|&j| x[j] >= x[next]) {
                minq.pop_back();
            }
            minq.push_back(next);
            next += 1;
        }
        let start = i.saturating_sub(r);
        while maxq.front().is_some_and(|&j| j < start) {
            maxq.pop_front();
        }
        while minq.front().is_some_and(|&j| j < start) {
            minq.pop_front();
        }
        upper[i] = maxq.front().map_or(x[i], |&j| x[j]);
        lower[i] = minq.front().map_or(x[i], |&j| x[j]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_matches_naive() {
        let x = [3.0, -1.0, 4.0, 1.0, -5.0, 9.0, 2.0, 6.0];
        for r in 0..10 {
            let (mut u, mut l) = (vec![0.0; 8], vec![0.0; 8]);
            envelope(&x, r, &mut u, &mut l);
            for i in 0..8usize {
                let w = &x[i.saturating_sub(r)..=(i + r).min(7)];
                assert_eq!(u[i], w.iter().copied().fold(f64::MIN, f64::max));
                assert_eq!(l[i], w.iter().copied().fold(f64::MAX, f64::min));
            }
        }
    }

    /// The banded bound never exceeds the banded DTW cost, for equal and unequal lengths.
    #[test]
    fn band_bound_is_below_dtw() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for trial in 0..300 {
            let c = 1 + trial % 3;
            let (n, m) = (rng.random_range(1..40), rng.random_range(1..40));
            let a: Vec<f64> = (0..n * c).map(|_| rng.random_range(-2.0..2.0)).collect();
            let b: Vec<f64> = (0..m * c).map(|_| rng.random_range(-2.0..2.0)).collect();
            let band = if trial % 4 == 0 { None } else { Some(rng.random_range(0..10)) };
            let lb = lb_band_prepared(&a, &b, c, band);
            let d = crate::dtw::distance_prepared(&a, &b, c, band, None, &|_| {}).unwrap().unwrap();
            assert!(lb <= d * d * (1.0 + 1e-12) + 1e-12, "trial {trial}: {lb} > {}", d * d);
        }
    }

    #[test]
    fn unequal_lengths_are_a_typed_error() {
        let e = lb_keogh(&[1.0, 2.0], &[1.0], 1, 1, &Default::default()).unwrap_err();
        assert!(matches!(e, Error::UnequalLengths { n: 2, m: 1 }));
        assert!(e.to_string().contains("2 samples") && e.to_string().contains("1"));
    }
}

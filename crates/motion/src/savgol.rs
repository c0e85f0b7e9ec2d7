//! Savitzky–Golay smoothing and differentiation.
//!
//! A polynomial of degree `order` is fitted by least squares to every window of `W`
//! samples and evaluated (or differentiated) at the window's centre. The first and last
//! `W/2` samples use the first and last full window, evaluated at their own positions in
//! it, so the output has the input's length and the filter is exact on every polynomial
//! of degree ≤ `order`, ends included.

use crate::error::{Error, Result};

/// The most multiply-adds one filtering of one channel may take ((series samples +
/// (order + 1) × window samples) × window samples, see [`SavitzkyGolay::check_cost`]):
/// 10¹⁰, some seconds. The default 0.051 s window is 51 samples at 1 kHz and
/// 5 101 at 100 kHz (a 6.5 s recording takes 3.3·10⁹); at 1 MHz it is 51 001 samples, and
/// the same recording (3.3·10¹¹) is refused with a message naming the rate and the window.
pub const MAX_FILTER_WORK: f64 = 1e10;

/// Savitzky–Golay filter parameters.
///
/// ```
/// use forcegen::motion::SavitzkyGolay;
/// let sg = SavitzkyGolay::default(); // 0.051 s, order 3: 51 samples at 1 kHz
/// let dt = 1e-3;
/// let x: Vec<f64> = (0..200).map(|k| (k as f64 * dt).powi(3)).collect();
/// let v = sg.derivative(&x, dt, 1).unwrap();
/// let t = 100.0 * dt;
/// assert!((v[100] - 3.0 * t * t).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavitzkyGolay {
    /// Window length in seconds; the window in samples is `round(window / dt)`, made odd.
    pub window: f64,
    /// Polynomial order.
    pub order: usize,
}

impl Default for SavitzkyGolay {
    fn default() -> Self {
        Self { window: 0.051, order: 3 }
    }
}

impl SavitzkyGolay {
    /// The window in samples at step `dt`: `round(window/dt)`, plus one when even.
    pub fn window_samples(&self, dt: f64) -> Result<usize> {
        if !(self.window.is_finite() && self.window > 0.0) {
            return Err(Error::InvalidParameter {
                name: "window",
                value: self.window.to_string(),
                reason: "must be a positive number of seconds".into(),
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidParameter {
                name: "dt",
                value: dt.to_string(),
                reason: "must be positive".into(),
            });
        }
        let mut w = (self.window / dt).round() as usize;
        if w.is_multiple_of(2) {
            w += 1;
        }
        if w <= self.order {
            return Err(Error::WindowTooShort {
                window: self.window,
                dt,
                samples: w,
                order: self.order,
            });
        }
        Ok(w)
    }

    /// Checks that filtering `samples` samples at step `dt` stays within
    /// [`MAX_FILTER_WORK`] multiply-adds ((samples + (order + 1) × window) × window): an
    /// error naming the
    /// rate and the window otherwise, before anything is allocated.
    pub fn check_cost(&self, dt: f64, samples: usize) -> Result<()> {
        let w = self.window_samples(dt)?;
        // One multiply-add per window sample and output sample, and (order + 1) more per
        // window sample for each of the W − 1 edge rows, whose weights are computed
        // where they are used.
        let work = (samples as f64 + (self.order + 1) as f64 * w as f64) * w as f64;
        if work > MAX_FILTER_WORK {
            return Err(Error::FilterTooCostly {
                window: self.window,
                rate: 1.0 / dt,
                dt,
                samples: w,
                series: samples,
                work,
                limit: MAX_FILTER_WORK,
            });
        }
        Ok(())
    }

    /// The smoothed series (`deriv = 0`) or its `deriv`-th time derivative, at step `dt`.
    ///
    /// Errors when `deriv > order`, when the window holds no more samples than the
    /// order, when the series is shorter than the window, or when the filter would take
    /// more than [`MAX_FILTER_WORK`] multiply-adds ([`Self::check_cost`]). Memory: the
    /// output and O(window) weights.
    pub fn derivative(&self, y: &[f64], dt: f64, deriv: usize) -> Result<Vec<f64>> {
        let w = self.window_samples(dt)?;
        if deriv > self.order {
            return Err(Error::InvalidParameter {
                name: "deriv",
                value: deriv.to_string(),
                reason: "a Savitzky-Golay derivative cannot exceed the polynomial order".into(),
            });
        }
        if y.len() < w {
            return Err(Error::SeriesShorterThanWindow {
                found: y.len(),
                required: w,
                window: self.window,
                dt,
            });
        }
        self.check_cost(dt, y.len())?;
        let h = w / 2;
        let n = y.len();
        let weights = WindowWeights::new(w, self.order, deriv, dt);
        let mut out = vec![0.0; n];
        let mut row = vec![0.0; w];
        weights.row_into(h, &mut row);
        convolve(&row, y, &mut out[h..n - h]);
        for q in 0..h {
            weights.row_into(q, &mut row);
            out[q] = dot(&row, &y[..w]);
            weights.row_into(h + 1 + q, &mut row);
            out[n - h + q] = dot(&row, &y[n - w..]);
        }
        Ok(out)
    }

    /// Smoothed series (derivative 0).
    pub fn smooth(&self, y: &[f64], dt: f64) -> Result<Vec<f64>> {
        self.derivative(y, dt, 0)
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// `out[i] = dot(c, &y[i..i + c.len()])` for every `i < out.len()`, each sum taken in the
/// same order as [`dot`] (so the values are the same bits), several outputs at a time so
/// that the additions of different outputs overlap.
fn convolve(c: &[f64], y: &[f64], out: &mut [f64]) {
    const LANES: usize = 8;
    let mut blocks = out.chunks_exact_mut(LANES);
    let mut i = 0;
    for block in &mut blocks {
        // `f64`'s `Sum` starts from −0.0, the identity of addition.
        let mut acc = [-0.0f64; LANES];
        for (j, &cj) in c.iter().enumerate() {
            let ys = &y[i + j..i + j + LANES];
            for (a, &v) in acc.iter_mut().zip(ys) {
                *a += cj * v;
            }
        }
        block.copy_from_slice(&acc);
        i += LANES;
    }
    for (k, o) in blocks.into_remainder().iter_mut().enumerate() {
        *o = dot(c, &y[i + k..i + k + c.len()]);
    }
}

/// The least-squares fit of a polynomial to a window of W samples, from which the weights
/// that map the window's samples to the `deriv`-th derivative of the fitted polynomial at
/// any position q of the window are computed one row at a time ([`Self::row_into`]):
/// O(W · order) memory, where a table of every row would take W².
pub(crate) struct WindowWeights {
    w: usize,
    p: usize,
    deriv: usize,
    factor: f64,
    /// Scaled abscissae, `(j − W/2) / scale`.
    u: Vec<f64>,
    /// `u[j]^k`, `vander[j * p + k]`.
    vander: Vec<f64>,
    /// (VᵀV)⁻¹, p × p.
    ginv: Vec<f64>,
}

impl WindowWeights {
    pub(crate) fn new(w: usize, order: usize, deriv: usize, dt: f64) -> Self {
        let p = order + 1;
        let h = (w / 2) as f64;
        // Abscissae scaled to [-1, 1] keep the normal matrix well conditioned.
        let scale = if h > 0.0 { h } else { 1.0 };
        let u: Vec<f64> = (0..w).map(|j| (j as f64 - h) / scale).collect();
        let vander: Vec<f64> = (0..w)
            .flat_map(|j| (0..p).map(move |k| (j, k)))
            .map(|(j, k)| u[j].powi(k as i32))
            .collect();
        let v = |j: usize, k: usize| vander[j * p + k];
        // G = VᵀV (p × p), then G⁻¹ by Gauss–Jordan with partial pivoting.
        let mut g = vec![0.0; p * p];
        for a in 0..p {
            for b in 0..p {
                g[a * p + b] = (0..w).map(|j| v(j, a) * v(j, b)).sum();
            }
        }
        let ginv = invert(&g, p);
        // d^deriv/dt^deriv of Σ c_k u^k with u = (t − t_c)/(scale·dt).
        let factor = (scale * dt).powi(-(deriv as i32));
        Self { w, p, deriv, factor, u, vander, ginv }
    }

    /// The weights of position `q` (0 ≤ q < W) into `row` (W long): `factor · eᵀ G⁻¹ Vᵀ`.
    pub(crate) fn row_into(&self, q: usize, row: &mut [f64]) {
        let (p, deriv) = (self.p, self.deriv);
        // e_k = d^deriv/du^deriv u^k at u_q.
        let e: Vec<f64> = (0..p)
            .map(|k| {
                if k < deriv {
                    0.0
                } else {
                    let falling: f64 = ((k - deriv + 1)..=k).map(|m| m as f64).product();
                    falling * self.u[q].powi((k - deriv) as i32)
                }
            })
            .collect();
        let eg: Vec<f64> =
            (0..p).map(|b| (0..p).map(|a| e[a] * self.ginv[a * p + b]).sum()).collect();
        for (j, r) in row.iter_mut().enumerate().take(self.w) {
            let v = &self.vander[j * p..(j + 1) * p];
            *r = self.factor * (0..p).map(|b| eg[b] * v[b]).sum::<f64>();
        }
    }

    /// The weights of position `q`, as a new vector.
    pub(crate) fn row(&self, q: usize) -> Vec<f64> {
        let mut row = vec![0.0; self.w];
        self.row_into(q, &mut row);
        row
    }
}

fn invert(a: &[f64], p: usize) -> Vec<f64> {
    let mut m = a.to_vec();
    let mut inv = vec![0.0; p * p];
    for i in 0..p {
        inv[i * p + i] = 1.0;
    }
    for col in 0..p {
        let pivot = (col..p)
            .max_by(|&r, &s| m[r * p + col].abs().total_cmp(&m[s * p + col].abs()))
            .unwrap_or(col);
        if pivot != col {
            for j in 0..p {
                m.swap(col * p + j, pivot * p + j);
                inv.swap(col * p + j, pivot * p + j);
            }
        }
        let d = m[col * p + col];
        for j in 0..p {
            m[col * p + j] /= d;
            inv[col * p + j] /= d;
        }
        for r in 0..p {
            if r != col {
                let f = m[r * p + col];
                if f != 0.0 {
                    for j in 0..p {
                        m[r * p + j] -= f * m[col * p + j];
                        inv[r * p + j] -= f * inv[col * p + j];
                    }
                }
            }
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cubic(c: [f64; 4], t: f64) -> (f64, f64, f64) {
        (
            c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t,
            c[1] + 2.0 * c[2] * t + 3.0 * c[3] * t * t,
            2.0 * c[2] + 6.0 * c[3] * t,
        )
    }

    #[test]
    fn window_of_default_at_1khz_is_51() {
        assert_eq!(SavitzkyGolay::default().window_samples(1e-3).unwrap(), 51);
        let sg = SavitzkyGolay { window: 0.05, order: 3 };
        assert_eq!(sg.window_samples(1e-3).unwrap(), 51);
    }

    #[test]
    fn smoothing_removes_noise_but_keeps_length() {
        let dt = 1e-3;
        let y: Vec<f64> = (0..500).map(|k| if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let s = SavitzkyGolay::default().smooth(&y, dt).unwrap();
        assert_eq!(s.len(), y.len());
        assert!(s[250].abs() < 0.1, "{}", s[250]);
    }

    #[test]
    fn errors_on_short_series_and_high_derivative() {
        let sg = SavitzkyGolay::default();
        assert!(matches!(
            sg.derivative(&[0.0; 10], 1e-3, 1),
            Err(Error::SeriesShorterThanWindow { .. })
        ));
        assert!(matches!(
            sg.derivative(&[0.0; 100], 1e-3, 4),
            Err(Error::InvalidParameter { name: "deriv", .. })
        ));
    }

    #[test]
    fn the_blocked_convolution_is_the_dot_product_bit_for_bit() {
        let c: Vec<f64> = (0..51).map(|j| ((j * 37 % 17) as f64 - 8.0) * 0.013).collect();
        let y: Vec<f64> = (0..300).map(|k| ((k * 7919 % 101) as f64).sin() * 1e3).collect();
        for len in [0, 1, 7, 8, 9, 250] {
            let mut out = vec![f64::NAN; len];
            convolve(&c, &y, &mut out);
            for (i, o) in out.iter().enumerate() {
                assert_eq!(o.to_bits(), dot(&c, &y[i..i + c.len()]).to_bits(), "len {len}, i {i}");
            }
        }
    }

    #[test]
    fn a_wide_window_is_exact_on_a_cubic_without_a_square_table() {
        // 20 001 samples per window: a table of every row would hold 4·10⁸ weights.
        let dt = 0.051 / 20_001.0;
        let n = 20_500;
        let c = [0.3, -1.0, 2.0, 0.5];
        let x: Vec<f64> = (0..n).map(|k| cubic(c, k as f64 / n as f64).0).collect();
        let sg = SavitzkyGolay::default();
        assert_eq!(sg.window_samples(dt).unwrap(), 20_001);
        let s = sg.smooth(&x, dt).unwrap();
        for k in [0, 1, 5000, 10_250, 20_499] {
            assert!((s[k] - x[k]).abs() < 1e-9, "{k}: {} vs {}", s[k], x[k]);
        }
    }

    #[test]
    fn work_beyond_the_limit_is_refused_naming_the_rate_and_the_window() {
        let sg = SavitzkyGolay::default();
        sg.check_cost(1e-5, 650_000).unwrap();
        let e = sg.check_cost(1e-6, 6_500_000).unwrap_err();
        assert!(matches!(e, Error::FilterTooCostly { samples: 51_001, .. }), "{e}");
        let m = e.to_string();
        assert!(m.contains("51001 samples at 1000000 Hz") && m.contains("0.051 s"), "{m}");
        // The filter itself refuses before it allocates its output.
        let e = sg.derivative(&vec![0.0; 200_001], 1e-6, 1).unwrap_err();
        assert!(matches!(e, Error::FilterTooCostly { .. }), "{e}");
    }

    proptest! {
        #[test]
        fn exact_on_random_cubics(c0 in -5.0..5.0f64, c1 in -5.0..5.0f64, c2 in -5.0..5.0f64,
                                  c3 in -5.0..5.0f64, n in 51usize..400) {
            let dt = 1e-3;
            let c = [c0, c1, c2, c3];
            let x: Vec<f64> = (0..n).map(|k| cubic(c, k as f64 * dt).0).collect();
            let sg = SavitzkyGolay::default();
            let s = sg.smooth(&x, dt).unwrap();
            let v = sg.derivative(&x, dt, 1).unwrap();
            let a = sg.derivative(&x, dt, 2).unwrap();
            for k in 0..n {
                let (x0, v0, a0) = cubic(c, k as f64 * dt);
                prop_assert!((s[k] - x0).abs() < 1e-9, "x at {}: {} vs {}", k, s[k], x0);
                prop_assert!((v[k] - v0).abs() < 1e-9 * (1.0 + v0.abs()), "v at {}: {} vs {}", k, v[k], v0);
                prop_assert!((a[k] - a0).abs() < 1e-6 * (1.0 + a0.abs()), "a at {}: {} vs {}", k, a[k], a0);
            }
        }
    }
}

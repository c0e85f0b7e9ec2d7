//! Savitzky–Golay smoothing and differentiation.
//!
//! A polynomial of degree `order` is fitted by least squares to every window of `W`
//! samples and evaluated (or differentiated) at the window's centre. The first and last
//! `W/2` samples use the first and last full window, evaluated at their own positions in
//! it, so the output has the input's length and the filter is exact on every polynomial
//! of degree ≤ `order`, ends included.

use crate::error::{Error, Result};

/// Savitzky–Golay filter parameters.
///
/// ```
/// use forcegen_motion::SavitzkyGolay;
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
                reason: "must be a positive number of seconds",
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidParameter {
                name: "dt",
                value: dt.to_string(),
                reason: "must be positive",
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

    /// The smoothed series (`deriv = 0`) or its `deriv`-th time derivative, at step `dt`.
    ///
    /// Errors when `deriv > order`, when the window holds no more samples than the
    /// order, or when the series is shorter than the window.
    pub fn derivative(&self, y: &[f64], dt: f64, deriv: usize) -> Result<Vec<f64>> {
        let w = self.window_samples(dt)?;
        if deriv > self.order {
            return Err(Error::InvalidParameter {
                name: "deriv",
                value: deriv.to_string(),
                reason: "a Savitzky-Golay derivative cannot exceed the polynomial order",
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
        let h = w / 2;
        let n = y.len();
        let weights = WindowWeights::new(w, self.order, deriv, dt);
        let mut out = vec![0.0; n];
        let centre = weights.row(h);
        for (k, o) in out.iter_mut().enumerate().take(n - h).skip(h) {
            *o = dot(centre, &y[k - h..=k + h]);
        }
        for q in 0..h {
            out[q] = dot(weights.row(q), &y[..w]);
            out[n - h + q] = dot(weights.row(h + 1 + q), &y[n - w..]);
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

/// For every position q of a window of W samples, the weights that map the window's
/// samples to the `deriv`-th derivative of the fitted polynomial at q.
pub(crate) struct WindowWeights {
    w: usize,
    rows: Vec<f64>,
}

impl WindowWeights {
    pub(crate) fn new(w: usize, order: usize, deriv: usize, dt: f64) -> Self {
        let p = order + 1;
        let h = (w / 2) as f64;
        // Abscissae scaled to [-1, 1] keep the normal matrix well conditioned.
        let scale = if h > 0.0 { h } else { 1.0 };
        let u: Vec<f64> = (0..w).map(|j| (j as f64 - h) / scale).collect();
        let vander = |j: usize, k: usize| u[j].powi(k as i32);
        // G = VᵀV (p × p), then G⁻¹ by Gauss–Jordan with partial pivoting.
        let mut g = vec![0.0; p * p];
        for a in 0..p {
            for b in 0..p {
                g[a * p + b] = (0..w).map(|j| vander(j, a) * vander(j, b)).sum();
            }
        }
        let ginv = invert(&g, p);
        // d^deriv/dt^deriv of Σ c_k u^k with u = (t − t_c)/(scale·dt).
        let factor = (scale * dt).powi(-(deriv as i32));
        let mut rows = vec![0.0; w * w];
        for q in 0..w {
            // e_k = d^deriv/du^deriv u^k at u_q.
            let e: Vec<f64> = (0..p)
                .map(|k| {
                    if k < deriv {
                        0.0
                    } else {
                        let falling: f64 = ((k - deriv + 1)..=k).map(|m| m as f64).product();
                        falling * u[q].powi((k - deriv) as i32)
                    }
                })
                .collect();
            // row = eᵀ G⁻¹ Vᵀ
            let eg: Vec<f64> =
                (0..p).map(|b| (0..p).map(|a| e[a] * ginv[a * p + b]).sum()).collect();
            for j in 0..w {
                rows[q * w + j] = factor * (0..p).map(|b| eg[b] * vander(j, b)).sum::<f64>();
            }
        }
        Self { w, rows }
    }

    pub(crate) fn row(&self, q: usize) -> &[f64] {
        &self.rows[q * self.w..(q + 1) * self.w]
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

//! Velocities and accelerations from measured positions, one sample at a time, using only
//! the past: what a control loop can compute, unlike the centred Savitzky–Golay estimate
//! used on recorded demonstrations.

use crate::error::{Error, Result};
use crate::savgol::{SavitzkyGolay, WindowWeights};

/// Streaming, causal Savitzky–Golay derivatives of A axes: a polynomial of the filter's
/// order fitted to the last W positions and differentiated at the newest one.
///
/// The centred estimate (used in training, [`SavitzkyGolay::derivative`]) looks W/2
/// samples ahead; this one does not, so it is available at once but noisier and, on
/// motion that is not polynomial over the window, biased. With a window-end fit the
/// estimate is exact on polynomials of degree ≤ `order`. A lower order than the centred
/// filter's (for example 2 over the same 51 ms) keeps the noise down. On the fixtures the
/// causal velocity is within 2 % (RMS) of the centred one, the acceleration only within
/// 34–84 % (docs/methods.md, "Inside a control loop").
///
/// Until W samples have been seen, [`CausalDerivatives::update`] fits the samples it has
/// with backward differences and says it is not ready.
///
/// ```
/// use forcegen::motion::{CausalDerivatives, SavitzkyGolay};
/// let dt = 1e-3;
/// let sg = SavitzkyGolay { window: 0.021, order: 2 };
/// let mut est = CausalDerivatives::new(1, dt, &sg)?;
/// let (mut v, mut a) = ([0.0], [0.0]);
/// let mut ready = false;
/// for k in 0..100 {
///     let t = k as f64 * dt;
///     ready = est.update(&[0.5 * t * t], &mut v, &mut a)?;
/// }
/// assert!(ready);
/// assert!((v[0] - 0.099).abs() < 1e-9 && (a[0] - 1.0).abs() < 1e-6);
/// # Ok::<(), forcegen::motion::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct CausalDerivatives {
    axes: usize,
    dt: f64,
    w: usize,
    vel: Vec<f64>,
    acc: Vec<f64>,
    /// Per axis, the last W positions in a ring: `history[axis * w + slot]`.
    history: Vec<f64>,
    /// Ring slot of the next sample.
    head: usize,
    seen: usize,
}

impl CausalDerivatives {
    /// An estimator for `axes` axes sampled every `dt` s with the window and order of
    /// `filter` (order ≥ 2, for an acceleration).
    pub fn new(axes: usize, dt: f64, filter: &SavitzkyGolay) -> Result<Self> {
        let w = filter.window_samples(dt)?;
        if filter.order < 2 {
            return Err(Error::InvalidParameter {
                name: "order",
                value: filter.order.to_string(),
                reason: "a causal estimate of accelerations needs a polynomial order of at least 2"
                    .into(),
            });
        }
        let last = w - 1;
        Ok(Self {
            axes,
            dt,
            w,
            vel: WindowWeights::new(w, filter.order, 1, dt).row(last),
            acc: WindowWeights::new(w, filter.order, 2, dt).row(last),
            history: vec![0.0; axes * w],
            head: 0,
            seen: 0,
        })
    }

    /// The window in samples.
    pub fn window(&self) -> usize {
        self.w
    }

    /// Forgets every sample seen.
    pub fn reset(&mut self) {
        self.head = 0;
        self.seen = 0;
    }

    /// Takes the newest positions (one per axis) and writes the velocities and
    /// accelerations at that sample; `true` once a full window has been seen (before, the
    /// estimates are backward differences of the samples so far, zero for the first).
    /// Allocation-free. A non-finite position is an error, and the sample is not taken.
    pub fn update(&mut self, x: &[f64], v: &mut [f64], a: &mut [f64]) -> Result<bool> {
        for (what, len) in
            [("positions", x.len()), ("velocities", v.len()), ("accelerations", a.len())]
        {
            if len != self.axes {
                return Err(Error::LengthMismatch {
                    what: what.into(),
                    expected: self.axes,
                    found: len,
                });
            }
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                channel: format!("position of axis {k}"),
                index: self.seen,
                value: x[k],
            });
        }
        let w = self.w;
        for (i, &xi) in x.iter().enumerate() {
            self.history[i * w + self.head] = xi;
        }
        self.head = (self.head + 1) % w;
        self.seen = self.seen.saturating_add(1);
        // Oldest to newest: slot (head + j) mod w for j = 0..w.
        let at = |h: &[f64], back: usize| h[(self.head + w - 1 - back) % w];
        for i in 0..self.axes {
            let h = &self.history[i * w..(i + 1) * w];
            if self.seen >= w {
                let (mut dv, mut da) = (0.0, 0.0);
                for j in 0..w {
                    let xj = h[(self.head + j) % w];
                    dv += self.vel[j] * xj;
                    da += self.acc[j] * xj;
                }
                v[i] = dv;
                a[i] = da;
            } else {
                v[i] = if self.seen >= 2 { (at(h, 0) - at(h, 1)) / self.dt } else { 0.0 };
                a[i] = if self.seen >= 3 {
                    (at(h, 0) - 2.0 * at(h, 1) + at(h, 2)) / (self.dt * self.dt)
                } else {
                    0.0
                };
            }
        }
        Ok(self.seen >= w)
    }
}

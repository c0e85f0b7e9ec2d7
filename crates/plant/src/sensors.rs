//! Encoders and the JR3 force sensor (docs/plant.md#the-model, Sensors).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::error::{Result, non_negative, positive};

/// Sensor parameters, SI units. `Default` is docs/plant.md#the-model (Sensors).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorParams {
    /// Encoder quantum q_x (m), 1 µm.
    pub position_quantum: f64,
    /// Cut-off (Hz) of the low-pass on the encoder difference quotient, 20 Hz.
    pub velocity_cutoff: f64,
    /// Cut-off (Hz) of the JR3 low-pass, 125 Hz.
    pub force_cutoff: f64,
    /// Standard deviation (N) of the JR3 bias, drawn once per run and axis, 0.05 N.
    pub force_bias_sd: f64,
    /// Standard deviation (N) of the JR3 white noise, 0.03 N.
    pub force_noise_sd: f64,
    /// JR3 quanta (N) per axis: [n (Fz) 200/16384, p (Fx) 100/16384].
    pub force_quantum: [f64; 2],
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            position_quantum: 1e-6,
            velocity_cutoff: 20.0,
            force_cutoff: 125.0,
            force_bias_sd: 0.05,
            force_noise_sd: 0.03,
            force_quantum: [200.0 / 16384.0, 100.0 / 16384.0],
        }
    }
}

impl SensorParams {
    /// Checks every parameter; the error names the first bad one and its value.
    pub fn check(&self) -> Result<()> {
        positive("sensors.position_quantum", self.position_quantum)?;
        positive("sensors.velocity_cutoff", self.velocity_cutoff)?;
        positive("sensors.force_cutoff", self.force_cutoff)?;
        non_negative("sensors.force_bias_sd", self.force_bias_sd)?;
        non_negative("sensors.force_noise_sd", self.force_noise_sd)?;
        positive("sensors.force_quantum[0]", self.force_quantum[0])?;
        positive("sensors.force_quantum[1]", self.force_quantum[1])?;
        Ok(())
    }
}

/// The gain α = 1 − exp(−2π·f_c·Δt) of the first-order low-pass at cut-off `fc` (Hz).
pub(crate) fn lowpass_gain(fc: f64, dt: f64) -> f64 {
    1.0 - libm::exp(-2.0 * std::f64::consts::PI * fc * dt)
}

/// First-order low-pass `y[k] = y[k−1] + α·(u[k] − y[k−1])`, `y[−1] = 0`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LowPass {
    alpha: f64,
    y: f64,
}

impl LowPass {
    pub(crate) fn new(alpha: f64) -> Self {
        Self { alpha, y: 0.0 }
    }
    pub(crate) fn step(&mut self, u: f64) -> f64 {
        self.y += self.alpha * (u - self.y);
        self.y
    }
}

/// `q·round(x/q)`; adding 0 turns −0 into +0 so logs never print `-0`.
fn quantize(x: f64, q: f64) -> f64 {
    let counts = round(x / q);
    let per_unit = 1.0 / q;
    // A step such as 1 µm is not a double but its inverse is an integer: dividing by it
    // gives the double nearest to counts·q, which prints as the short decimal an encoder
    // log holds (0.003703, not 0.0037029999999999997).
    let value = if per_unit == round(per_unit) { counts / per_unit } else { counts * q };
    value + 0.0
}

/// `f64::round` (halves away from 0), bit for bit. On x86-64 without SSE4.1 `f64::round`
/// is a call into the C library, and every sensor reading rounds twice; a truncating
/// conversion and one comparison do the same here for every |x| < 2⁵², where the
/// difference from the truncation is exact.
#[inline]
fn round(x: f64) -> f64 {
    const INTEGRAL: f64 = 4_503_599_627_370_496.0; // 2⁵²: every double at or above is an integer
    if x.abs() < INTEGRAL {
        let t = x as i64 as f64;
        let d = x - t;
        let r = if d >= 0.5 {
            t + 1.0
        } else if d <= -0.5 {
            t - 1.0
        } else {
            t
        };
        r.copysign(x)
    } else {
        x.round()
    }
}

/// One axis of an encoder: quantized position and the filtered difference quotient.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Encoder {
    q: f64,
    dt: f64,
    filter: LowPass,
    prev: Option<f64>,
}

impl Encoder {
    pub(crate) fn new(p: &SensorParams, dt: f64) -> Self {
        Self {
            q: p.position_quantum,
            dt,
            filter: LowPass::new(lowpass_gain(p.velocity_cutoff, dt)),
            prev: None,
        }
    }
    /// Measured (x̃, ṽ) for true position `x`.
    pub(crate) fn measure(&mut self, x: f64) -> (f64, f64) {
        let xq = quantize(x, self.q);
        let prev = self.prev.unwrap_or(xq);
        self.prev = Some(xq);
        (xq, self.filter.step((xq - prev) / self.dt))
    }
}

/// One axis of a JR3 instance: low-pass, bias, white noise, quantization.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Jr3Axis {
    filter: LowPass,
    bias: f64,
    noise_sd: f64,
    q: f64,
}

impl Jr3Axis {
    /// `bias` is already drawn (N).
    pub(crate) fn new(p: &SensorParams, axis: usize, dt: f64, bias: f64) -> Self {
        Self {
            filter: LowPass::new(lowpass_gain(p.force_cutoff, dt)),
            bias,
            noise_sd: p.force_noise_sd,
            q: p.force_quantum[axis],
        }
    }
    /// The measured force for true force `f`; one standard normal draw from `rng`.
    pub(crate) fn measure(&mut self, f: f64, rng: &mut ChaCha8Rng) -> f64 {
        let eta: f64 = rng.sample(StandardNormal);
        let y = self.filter.step(f);
        quantize(y + self.bias + self.noise_sd * eta, self.q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn lowpass_steps_towards_the_input() {
        let a = lowpass_gain(20.0, 1e-3);
        assert!((a - (1.0 - (-0.04 * std::f64::consts::PI).exp())).abs() < 1e-15);
        let mut lp = LowPass::new(a);
        assert!((lp.step(1.0) - a).abs() < 1e-15);
        for _ in 0..2000 {
            lp.step(1.0);
        }
        assert!((lp.step(1.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn round_is_the_standard_library_round() {
        let mut special = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4503599627370495.5,
            -4503599627370495.5,
            4503599627370496.0,
            9007199254740993.0,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -5e-324,
        ];
        let mut state = 3u64;
        for _ in 0..100_000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let bits = state >> 1;
            // Uniform bit patterns (every exponent) and values near halves of small integers.
            special.push(f64::from_bits(bits ^ (state << 63)));
            special.push(((bits % 20_000) as f64 - 10_000.0) * 0.5 + (bits % 3) as f64 * 1e-13);
        }
        for x in special {
            let (got, want) = (round(x), x.round());
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "round({x:e}) = {got:e}, std gives {want:e}"
            );
        }
        assert!(round(f64::NAN).is_nan());
    }

    #[test]
    fn encoder_quantizes_and_starts_at_zero_velocity() {
        let p = SensorParams::default();
        let mut e = Encoder::new(&p, 1e-3);
        let (x, v) = e.measure(1.2345678e-3);
        assert_eq!(v, 0.0);
        assert!((x - 1.235e-3).abs() < 1e-12);
        let (_, v) = e.measure(1.2455e-3);
        assert!(v > 0.0);
    }

    #[test]
    fn jr3_is_quantized_and_noisy() {
        let p = SensorParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut s = Jr3Axis::new(&p, 1, 1e-3, 0.0);
        let ys: Vec<f64> = (0..500).map(|_| s.measure(2.0, &mut rng)).collect();
        let q = p.force_quantum[1];
        assert!(ys.iter().all(|y| ((y / q).round() * q - y).abs() < 1e-12));
        let tail = &ys[100..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let sd = (tail.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / tail.len() as f64).sqrt();
        assert!((mean - 2.0).abs() < 0.01 && (sd - 0.03).abs() < 0.01, "{mean} {sd}");
    }
}

//! The human demonstrator (docs/plant.md#the-model, Demonstrator): a minimum-jerk plan, an imperfect internal
//! model, intrinsic impedance, a delayed correction and signal-dependent motor noise.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::device::DeviceParams;
use crate::error::{Result, non_negative, positive};
use crate::medium::{Medium, Plasticine};
use crate::streams::{STREAM_INTERNAL_MODEL, STREAM_MOTOR_NOISE, normal, stream};

/// One demonstration's plan: hold at the origin for `t_start`; plunge in n to `depth`
/// over `t_plunge`; dwell `t_dwell`; stroke in p to `length` over `t_stroke` holding the
/// depth; hold `t_hold`. Lengths in m, times in s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoSpec {
    /// 1-based number of the demonstration (its seed depends on it).
    pub index: u32,
    /// Plunge depth d (m).
    pub depth: f64,
    /// Stroke length L (m).
    pub length: f64,
    /// Plunge duration T₁ (s).
    pub t_plunge: f64,
    /// Dwell T_w (s) between plunge and stroke.
    pub t_dwell: f64,
    /// Stroke duration T₂ (s).
    pub t_stroke: f64,
    /// Initial hold t₀ (s) at the origin.
    pub t_start: f64,
    /// Final hold T_h (s).
    pub t_hold: f64,
}

/// The three demonstrations of docs/plant.md#the-model (Demonstrator; A, B, C).
pub fn standard_demonstrations() -> [DemoSpec; 3] {
    let spec = |index, depth_mm: f64, length_mm: f64, t_plunge, t_dwell, t_stroke| DemoSpec {
        index,
        depth: depth_mm * 1e-3,
        length: length_mm * 1e-3,
        t_plunge,
        t_dwell,
        t_stroke,
        t_start: 0.5,
        t_hold: 0.8,
    };
    [
        spec(1, 8.0, 50.0, 1.4, 0.4, 3.4),
        spec(2, 10.5, 60.0, 1.6, 0.3, 4.0),
        spec(3, 13.0, 70.0, 1.8, 0.5, 4.8),
    ]
}

/// The seed of demonstration `index` in demonstration set `set`: set 0 → 20150 + index
/// (the fixtures); set j ≥ 1 → 20150 + 100·j + index.
pub fn demo_seed(index: u32, set: u32) -> u64 {
    20150 + 100 * u64::from(set) + u64::from(index)
}

/// Minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives in τ.
fn min_jerk(tau: f64) -> (f64, f64, f64) {
    if tau <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if tau >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let t2 = tau * tau;
    let t3 = t2 * tau;
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau - 180.0 * t2 + 120.0 * t3,
    )
}

impl DemoSpec {
    /// Checks every field; the error names the first bad one and its value.
    pub fn check(&self) -> Result<()> {
        non_negative("demo.depth", self.depth)?;
        non_negative("demo.length", self.length)?;
        positive("demo.t_plunge", self.t_plunge)?;
        non_negative("demo.t_dwell", self.t_dwell)?;
        positive("demo.t_stroke", self.t_stroke)?;
        non_negative("demo.t_start", self.t_start)?;
        non_negative("demo.t_hold", self.t_hold)?;
        Ok(())
    }

    /// Total duration T (s).
    pub fn duration(&self) -> f64 {
        self.t_start + self.t_plunge + self.t_dwell + self.t_stroke + self.t_hold
    }

    /// Number of samples N = round(T/Δt).
    pub fn samples(&self, dt: f64) -> usize {
        (self.duration() / dt).round() as usize
    }

    /// Start and end (s) of the stroke segment of the plan.
    pub fn stroke_window(&self) -> (f64, f64) {
        let a = self.t_start + self.t_plunge + self.t_dwell;
        (a, a + self.t_stroke)
    }

    /// The reference (x_r, v_r, a_r) at time `t` (s), per axis [n, p]; the origin for t < 0.
    pub fn reference(&self, t: f64) -> ([f64; 2], [f64; 2], [f64; 2]) {
        let seg = |start: f64, dur: f64, amp: f64| {
            let (s, ds, dds) = min_jerk((t - start) / dur);
            (amp * s, amp * ds / dur, amp * dds / (dur * dur))
        };
        let (xn, vn, an) = seg(self.t_start, self.t_plunge, self.depth);
        let (xp, vp, ap) = seg(self.stroke_window().0, self.t_stroke, self.length);
        ([xn, xp], [vn, vp], [an, ap])
    }
}

/// The demonstrator's own parameters. `Default` is docs/plant.md#the-model (Demonstrator).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemonstratorParams {
    /// Half-width of the uniform relative mass error ε_M, 0.2.
    pub mass_error: f64,
    /// Standard deviation of the medium-model gain γ_i around 1, 0.1.
    pub medium_gain_sd: f64,
    /// Intrinsic stiffness K_h = stiffness + stiffness_per_newton·|f_ff| (N/m): 200.
    pub stiffness: f64,
    /// Force-dependent stiffness (1/m): 20.
    pub stiffness_per_newton: f64,
    /// B_h = damping_time·K_h (s): 0.05.
    pub damping_time: f64,
    /// Delay of the correction (s): 0.12.
    pub delay: f64,
    /// Gain of the delayed position correction (N/m): 300.
    pub delayed_gain: f64,
    /// Relative motor noise: 0.03 of |u|.
    pub noise_relative: f64,
    /// Constant motor noise (N): 0.05.
    pub noise_floor: f64,
    /// Correlation time of the AR(1) motor noise (s): 0.04.
    pub noise_time: f64,
}

impl Default for DemonstratorParams {
    fn default() -> Self {
        Self {
            mass_error: 0.2,
            medium_gain_sd: 0.1,
            stiffness: 200.0,
            stiffness_per_newton: 20.0,
            damping_time: 0.05,
            delay: 0.12,
            delayed_gain: 300.0,
            noise_relative: 0.03,
            noise_floor: 0.05,
            noise_time: 0.04,
        }
    }
}

impl DemonstratorParams {
    /// Checks every parameter; the error names the first bad one and its value.
    pub fn check(&self) -> Result<()> {
        positive("demonstrator.mass_error", self.mass_error)?;
        non_negative("demonstrator.medium_gain_sd", self.medium_gain_sd)?;
        non_negative("demonstrator.stiffness", self.stiffness)?;
        non_negative("demonstrator.stiffness_per_newton", self.stiffness_per_newton)?;
        non_negative("demonstrator.damping_time", self.damping_time)?;
        non_negative("demonstrator.delay", self.delay)?;
        non_negative("demonstrator.delayed_gain", self.delayed_gain)?;
        non_negative("demonstrator.noise_relative", self.noise_relative)?;
        non_negative("demonstrator.noise_floor", self.noise_floor)?;
        positive("demonstrator.noise_time", self.noise_time)?;
        Ok(())
    }
}

/// The demonstrator's control law during one demonstration. Per axis i, with the
/// reference (x_r, v_r, a_r) of the plan at step k:
///
/// `f_ff = M(1 + ε_M)·a_r + D·v_r + K·x_r + γ_i·f_env(x_r, v_r)` (the internal model),
/// `u = f_ff + K_h·(x_r − x) + B_h·(v_r − v) + K_d·(x_r(k − d) − x(k − d))` (impedance and
/// the correction delayed by d steps), `f_a = u + (c_rel·|u| + c_0)·ξ` with ξ an AR(1)
/// process of unit variance, started stationary.
///
/// The random draws happen in a fixed order (ε_M, γ_n, γ_p from the internal-model
/// stream at construction; ξ's start, then one innovation per step and axis from the
/// motor-noise streams), which the fixtures pin.
pub(crate) struct Demonstrator<'a> {
    spec: &'a DemoSpec,
    params: &'a DemonstratorParams,
    device: &'a DeviceParams,
    medium: &'a Plasticine,
    /// The mass of the internal model, M(1 + ε_M).
    mass: f64,
    /// The gains γ_n, γ_p of the internal medium model.
    gamma: [f64; 2],
    motor: [ChaCha8Rng; 2],
    /// The AR(1) motor-noise state ξ per axis.
    xi: [f64; 2],
    /// AR(1) coefficient φ = exp(−Δt/τ) and innovation scale √(1 − φ²).
    phi: f64,
    innovation: f64,
    /// The correction's delay in steps.
    delay: usize,
}

impl<'a> Demonstrator<'a> {
    /// Draws the demonstrator's internal-model errors and starts its motor noise from
    /// `seed`. The parameters must have been checked.
    pub(crate) fn new(
        spec: &'a DemoSpec,
        params: &'a DemonstratorParams,
        device: &'a DeviceParams,
        medium: &'a Plasticine,
        seed: u64,
    ) -> Self {
        let dt = device.dt;
        let mut model_rng = stream(seed, STREAM_INTERNAL_MODEL);
        let eps_m: f64 = model_rng.random_range(-params.mass_error..params.mass_error);
        let gamma = [
            1.0 + params.medium_gain_sd * normal(&mut model_rng),
            1.0 + params.medium_gain_sd * normal(&mut model_rng),
        ];
        let mut motor = STREAM_MOTOR_NOISE.map(|s| stream(seed, s));
        let xi = [normal(&mut motor[0]), normal(&mut motor[1])];
        let phi = libm::exp(-dt / params.noise_time);
        let innovation = libm::sqrt(1.0 - phi * phi);
        let delay = (params.delay / dt).round() as usize;
        let mass = device.mass * (1.0 + eps_m);
        Self { spec, params, device, medium, mass, gamma, motor, xi, phi, innovation, delay }
    }

    /// The actor force f_a[k] from the true state (`x`, `v`) at step `k`; `history[i]`
    /// holds x_i[0..=k]. Advances the motor noise by one step.
    pub(crate) fn actor_force(
        &mut self,
        k: usize,
        x: [f64; 2],
        v: [f64; 2],
        history: &[Vec<f64>; 2],
    ) -> [f64; 2] {
        let (dev, demo) = (self.device, self.params);
        let dt = dev.dt;
        let delay = self.delay;
        let (xr, vr, ar) = self.spec.reference(k as f64 * dt);
        let fe_r = self.medium.force(xr, vr);
        let delayed_ref = self.spec.reference((k as f64 - delay as f64) * dt).0;
        let mut fa = [0.0; 2];
        for i in 0..2 {
            let f_ff = self.mass * ar[i]
                + dev.damping * vr[i]
                + dev.stiffness * xr[i]
                + self.gamma[i] * fe_r[i];
            let k_h = demo.stiffness + demo.stiffness_per_newton * f_ff.abs();
            let b_h = demo.damping_time * k_h;
            let x_delayed = if k >= delay { history[i][k - delay] } else { 0.0 };
            let u = f_ff
                + k_h * (xr[i] - x[i])
                + b_h * (vr[i] - v[i])
                + demo.delayed_gain * (delayed_ref[i] - x_delayed);
            fa[i] = u + (demo.noise_relative * u.abs() + demo.noise_floor) * self.xi[i];
            self.xi[i] = self.phi * self.xi[i] + self.innovation * normal(&mut self.motor[i]);
        }
        fa
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_and_samples_match_the_table() {
        let n: Vec<usize> = standard_demonstrations().iter().map(|s| s.samples(1e-3)).collect();
        assert_eq!(n, [6500, 7200, 8400]);
        assert_eq!(demo_seed(2, 0), 20152);
        assert_eq!(demo_seed(3, 4), 20553);
    }

    #[test]
    fn reference_is_a_smooth_plunge_then_stroke() {
        let s = &standard_demonstrations()[2];
        let (x, v, _) = s.reference(0.3);
        assert_eq!((x, v), ([0.0; 2], [0.0; 2]));
        let (x, _, _) = s.reference(s.stroke_window().0);
        assert!((x[0] - s.depth).abs() < 1e-15 && x[1] == 0.0);
        let (x, v, a) = s.reference(s.duration());
        assert!((x[1] - s.length).abs() < 1e-15 && v == [0.0; 2] && a == [0.0; 2]);
        // Peak speed of a minimum-jerk segment is 1.875·amplitude/duration.
        let mid = s.stroke_window().0 + 0.5 * s.t_stroke;
        assert!((s.reference(mid).1[1] - 1.875 * s.length / s.t_stroke).abs() < 1e-12);
    }
}

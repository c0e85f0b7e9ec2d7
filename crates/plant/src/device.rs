//! The ThrustTube admittance (docs/plant.md#the-model, Device): parameters and the stability check of its
//! linearized sampled loop.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, non_negative, positive};
use crate::medium::Plasticine;
use crate::sensors::{SensorParams, lowpass_gain};

/// The admittance `M·ẍ + D·ẋ + K·x = f_net`, sampled at `dt`. `Default`: 40 kg,
/// 30 N·s/m, 10 N/m, 1 ms, actor force limit 100 N.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DeviceParams {
    /// Virtual mass M (kg).
    pub mass: f64,
    /// Virtual damping D (N·s/m).
    pub damping: f64,
    /// Virtual stiffness K (N/m), rest point x = 0.
    pub stiffness: f64,
    /// Sample time Δt (s) of the device loop and of every log.
    pub dt: f64,
    /// Saturation |f_a| ≤ force_limit (N), a safeguard only.
    pub force_limit: f64,
}

impl Default for DeviceParams {
    fn default() -> Self {
        Self { mass: 40.0, damping: 30.0, stiffness: 10.0, dt: 1e-3, force_limit: 100.0 }
    }
}

impl DeviceParams {
    /// Checks every parameter; the error names the first bad one and its value.
    pub fn check(&self) -> Result<()> {
        positive("device.mass", self.mass)?;
        non_negative("device.damping", self.damping)?;
        non_negative("device.stiffness", self.stiffness)?;
        positive("device.dt", self.dt)?;
        positive("device.force_limit", self.force_limit)?;
        Ok(())
    }
}

/// Deepest depth (m) of the stability check at construction.
pub const STABILITY_MAX_DEPTH: f64 = 25e-3;
/// Depth step (m) of the stability check.
pub const STABILITY_DEPTH_STEP: f64 = 0.5e-3;

/// The linearized sampled loop at one depth and axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopPoint {
    /// Depth (m).
    pub depth: f64,
    /// Creep slope c₀ = ∂f_env/∂v at v = 0 (N·s/m).
    pub creep_slope: f64,
    /// λ = Δt·c₀/M; above 1 the velocity may flip sign in one step (not an error).
    pub lambda: f64,
    /// Spectral radius of the loop with the JR3_net filter in it.
    pub spectral_radius_filtered: f64,
    /// Spectral radius of the loop with ideal sensors.
    pub spectral_radius_ideal: f64,
}

/// What the plant found about its sampled loop at construction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopDiagnostics {
    /// Per axis (`[n, p]`), the loop at depths 0, 0.5 mm, …, 25 mm.
    pub points: [Vec<LoopPoint>; 2],
    /// Human-readable notes, e.g. where λ > 1.
    pub notes: Vec<String>,
}

/// Spectral radius of a 3 × 3 matrix: ρ = lim ‖A^(2^m)‖^(1/2^m), by repeated squaring
/// with normalization (robust for complex pairs and repeated eigenvalues).
pub(crate) fn spectral_radius(a: [[f64; 3]; 3]) -> f64 {
    let norm = |m: &[[f64; 3]; 3]| m.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    let mut m = a;
    let n0 = norm(&m);
    if n0 == 0.0 {
        return 0.0;
    }
    let mut log_norm = libm::log(n0);
    m.iter_mut().flatten().for_each(|v| *v /= n0);
    let mut power = 1.0;
    for _ in 0..60 {
        let mut sq = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                sq[i][j] = (0..3).map(|k| m[i][k] * m[k][j]).sum();
            }
        }
        let n = norm(&sq);
        if n == 0.0 {
            return 0.0;
        }
        sq.iter_mut().flatten().for_each(|v| *v /= n);
        log_norm = 2.0 * log_norm + libm::log(n);
        power *= 2.0;
        m = sq;
    }
    libm::exp(log_norm / power)
}

/// The transition matrix of state (x[k], v[k], y[k−1]) of one axis with creep slope `c`,
/// step `h` and JR3_net gain `alpha` (α = 1 means no filter).
fn loop_matrix(dev: &DeviceParams, c: f64, h: f64, alpha: f64) -> [[f64; 3]; 3] {
    let g = h / dev.mass;
    // y[k] = (1−α)·y[k−1] − α·c·v[k]; v[k+1] = v[k] + g·(y[k] − D·v[k] − K·x[k]).
    let vv = 1.0 - g * dev.damping - g * alpha * c;
    let vx = -g * dev.stiffness;
    let vy = g * (1.0 - alpha);
    [[1.0 + h * vx, h * vv, h * vy], [vx, vv, vy], [0.0, -alpha * c, 1.0 - alpha]]
}

/// Checks the linearized sampled loop at depths 0…25 mm on both axes, at step
/// `dt / substeps`; errors when a spectral radius reaches 1.
pub(crate) fn check_stability(
    dev: &DeviceParams,
    medium: &Plasticine,
    sensors: &SensorParams,
    substeps: u32,
) -> Result<LoopDiagnostics> {
    let h = dev.dt / f64::from(substeps.max(1));
    let alpha = lowpass_gain(sensors.force_cutoff, h);
    let mut points: [Vec<LoopPoint>; 2] = [Vec::new(), Vec::new()];
    let mut notes = Vec::new();
    let steps = (STABILITY_MAX_DEPTH / STABILITY_DEPTH_STEP).round() as usize;
    for k in 0..=steps {
        let depth = k as f64 * STABILITY_DEPTH_STEP;
        let slopes = medium.creep_slopes(depth);
        for (axis, &c) in slopes.iter().enumerate() {
            let rho_f = spectral_radius(loop_matrix(dev, c, h, alpha));
            let rho_i = spectral_radius(loop_matrix(dev, c, h, 1.0));
            let name = if axis == 0 { "n" } else { "p" };
            for (rho, sensors) in [(rho_f, "JR3_net filter in the loop"), (rho_i, "ideal sensors")]
            {
                if rho.is_nan() || rho >= 1.0 {
                    return Err(Error::Unstable {
                        axis: name,
                        depth_mm: depth * 1e3,
                        spectral_radius: rho,
                        sensors,
                        mass: dev.mass,
                        damping: dev.damping,
                        stiffness: dev.stiffness,
                        dt: dev.dt,
                    });
                }
            }
            points[axis].push(LoopPoint {
                depth,
                creep_slope: c,
                lambda: h * c / dev.mass,
                spectral_radius_filtered: rho_f,
                spectral_radius_ideal: rho_i,
            });
        }
    }
    for (axis, pts) in points.iter().enumerate() {
        if let Some(first) = pts.iter().find(|p| p.lambda > 1.0) {
            notes.push(format!(
                "axis {}: λ = Δt·c₀/M exceeds 1 from depth {:.1} mm (λ = {:.3}); the velocity \
                 can change sign within one step in the creep regime, the loop stays stable",
                if axis == 0 { "n" } else { "p" },
                first.depth * 1e3,
                first.lambda
            ));
        }
    }
    Ok(LoopDiagnostics { points, notes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::medium::PlasticineParams;

    #[test]
    fn spectral_radius_of_known_matrices() {
        let rot = |r: f64, th: f64| {
            [[r * th.cos(), -r * th.sin(), 0.0], [r * th.sin(), r * th.cos(), 0.0], [0.0, 0.0, 0.3]]
        };
        assert!((spectral_radius(rot(0.9, 0.7)) - 0.9).abs() < 1e-6);
        let jordan = [[0.5, 1.0, 0.0], [0.0, 0.5, 1.0], [0.0, 0.0, 0.5]];
        assert!((spectral_radius(jordan) - 0.5).abs() < 1e-3);
        assert!(
            (spectral_radius([[-1.2, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.0]]) - 1.2).abs()
                < 1e-9
        );
    }

    #[test]
    fn default_loop_is_stable_and_reports_lambda() {
        let m = Plasticine::new(PlasticineParams::default()).unwrap();
        let d = check_stability(&DeviceParams::default(), &m, &SensorParams::default(), 1).unwrap();
        assert_eq!(d.points[1].len(), 51);
        let at16 = &d.points[1][32];
        assert!((at16.depth - 16e-3).abs() < 1e-12 && (at16.lambda - 0.85).abs() < 0.02);
        assert!(d.notes.iter().any(|n| n.contains("axis p")), "{:?}", d.notes);
    }

    #[test]
    fn light_mass_is_an_error_that_names_it() {
        let m = Plasticine::new(PlasticineParams::default()).unwrap();
        let dev = DeviceParams { mass: 10.0, ..Default::default() };
        let e = check_stability(&dev, &m, &SensorParams::default(), 1).unwrap_err();
        assert!(matches!(e, Error::Unstable { .. }));
        assert!(e.to_string().contains("device.mass = 10"), "{e}");
    }
}

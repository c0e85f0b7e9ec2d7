//! Closed-loop execution (docs/plant.md#closed-loop-execution): a feedforward force
//! profile plus PD feedback on the measured state, at the device's rate,
//! `f[k] = f_ff[k] + K_p (x_r[k] − x̃[k]) + K_d (v_r[k] − ṽ[k])`, saturated as the plant
//! saturates every actor force.

// Per-axis loops index several arrays in step; iterators would hide that.
#![allow(clippy::needless_range_loop)]

use serde::{Deserialize, Serialize};

use crate::device::DeviceParams;
use crate::error::{Error, Result, invalid, positive};
use crate::plant::{ActuatorForces, ExecOptions, Measured, Plant, Recording};
use crate::{AXIS_N, AXIS_P};

/// Closed-loop bandwidth of the standard gains (Hz): a tenth of the encoder velocity
/// filter's 20 Hz cutoff, so the filter's phase lag at the crossover stays near 6°.
pub const FEEDBACK_BANDWIDTH_HZ: f64 = 2.0;
/// Damping ratio of the standard gains: critical, so a step in the depth reference does
/// not overshoot into the material.
pub const FEEDBACK_DAMPING_RATIO: f64 = 1.0;

/// PD gains per axis ([`AXIS_N`], [`AXIS_P`]): `K_p` in N/m, `K_d` in N·s/m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PdGains {
    /// Position gains K_p (N/m).
    pub kp: [f64; 2],
    /// Velocity gains K_d (N·s/m).
    pub kd: [f64; 2],
}

impl PdGains {
    /// No feedback: closed-loop execution with these gains is open-loop execution, bit for
    /// bit.
    pub const ZERO: Self = Self { kp: [0.0; 2], kd: [0.0; 2] };

    /// The gains that place the free device's closed loop
    /// `M ẍ + (D + K_d) ẋ + (K + K_p) x` at natural frequency ω = 2π·`bandwidth_hz` with
    /// damping ratio `damping_ratio`: `K_p = M ω² − K`, `K_d = 2 ζ M ω − D`, the same on
    /// both axes. Errors when a gain would be negative (the device alone is already
    /// faster or more damped than asked) or a parameter is not positive and finite.
    pub fn from_bandwidth(
        device: &DeviceParams,
        bandwidth_hz: f64,
        damping_ratio: f64,
    ) -> Result<Self> {
        device.check()?;
        positive("feedback.bandwidth_hz", bandwidth_hz)?;
        positive("feedback.damping_ratio", damping_ratio)?;
        let omega = 2.0 * std::f64::consts::PI * bandwidth_hz;
        let kp = device.mass * omega * omega - device.stiffness;
        let kd = 2.0 * damping_ratio * device.mass * omega - device.damping;
        if kp < 0.0 {
            return Err(invalid(
                "feedback.bandwidth_hz",
                bandwidth_hz,
                "below the device's own natural frequency √(K/M): K_p would be negative",
            ));
        }
        if kd < 0.0 {
            return Err(invalid(
                "feedback.damping_ratio",
                damping_ratio,
                "below the device's own damping D/(2Mω): K_d would be negative",
            ));
        }
        Ok(Self { kp: [kp; 2], kd: [kd; 2] })
    }

    /// The standard gains: [`PdGains::from_bandwidth`] at [`FEEDBACK_BANDWIDTH_HZ`] and
    /// [`FEEDBACK_DAMPING_RATIO`] (on the default device, K_p = 6306.5 N/m and
    /// K_d = 975.3 N·s/m).
    pub fn standard(device: &DeviceParams) -> Result<Self> {
        Self::from_bandwidth(device, FEEDBACK_BANDWIDTH_HZ, FEEDBACK_DAMPING_RATIO)
    }

    /// Checks every gain: finite and ≥ 0; the error names the gain and its axis.
    pub fn check(&self) -> Result<()> {
        const NAMES: [[&str; 2]; 2] = [["kp_n", "kp_p"], ["kd_n", "kd_p"]];
        for (g, names) in [self.kp, self.kd].iter().zip(NAMES) {
            for axis in [AXIS_N, AXIS_P] {
                if !(g[axis].is_finite() && g[axis] >= 0.0) {
                    return Err(invalid(names[axis], g[axis], "a gain must be finite and >= 0"));
                }
            }
        }
        Ok(())
    }
}

/// The reference states the feedback compares the measurement with: positions x_r (m)
/// and velocities v_r (m/s) per axis, one per force sample.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackReference {
    /// Reference positions per axis.
    pub x: [Vec<f64>; 2],
    /// Reference velocities per axis.
    pub v: [Vec<f64>; 2],
}

impl FeedbackReference {
    /// A checked reference: four series of one non-zero length, every value finite.
    pub fn new(x: [Vec<f64>; 2], v: [Vec<f64>; 2]) -> Result<Self> {
        let len = x[0].len();
        if len == 0 {
            return Err(Error::Input("a feedback reference needs at least one sample".into()));
        }
        for (name, s) in [("x_r_n", &x[0]), ("x_r_p", &x[1]), ("v_r_n", &v[0]), ("v_r_p", &v[1])] {
            if s.len() != len {
                return Err(Error::LengthMismatch {
                    what: name.into(),
                    expected: len,
                    found: s.len(),
                });
            }
            if let Some(index) = s.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: name.into(), index, value: s[index] });
            }
        }
        Ok(Self { x, v })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.x[0].len()
    }

    /// True when there are no samples (never for a checked reference).
    pub fn is_empty(&self) -> bool {
        self.x[0].is_empty()
    }
}

/// A closed-loop run: the log, and the two parts of every commanded force (N) per axis.
/// `recording.truth.f_a[i][k]` is `feedforward[i][k] + feedback[i][k]` saturated at the
/// device's force limit.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopRecording {
    /// The log, as open-loop execution writes it.
    pub recording: Recording,
    /// The feedforward force f_ff per axis.
    pub feedforward: [Vec<f64>; 2],
    /// The PD feedback force per axis, before the saturation.
    pub feedback: [Vec<f64>; 2],
}

impl ClosedLoopRecording {
    /// The measured channels as `t,x_n,x_p,v_n,v_p,f_n,f_p` (as [`Recording::to_csv_table`])
    /// followed by the feedback force `fb_n,fb_p`.
    pub fn to_csv_table(&self) -> motion::Table {
        let base = self.recording.to_csv_table();
        let mut headers = base.headers().to_vec();
        let mut columns = base.columns().to_vec();
        headers.extend(["fb_n", "fb_p"].map(String::from));
        columns.extend(self.feedback.iter().cloned());
        motion::Table::new(headers, columns).expect("nine columns of equal length")
    }
}

impl Plant {
    /// The reference the feedback follows along `desired` (axes `n`, `p`): the positions
    /// x_d with sample 0 replaced by the start state of execution, rest at x = 0, and their
    /// backward differences `v_r[k] = (x_r[k] − x_r[k−1])/Δt`, `v_r[0] = 0` — the states the
    /// discrete-exact oracle ([`Plant::oracle_discrete`]) drives the device through, so that
    /// its execution needs no feedback with ideal sensors.
    pub fn feedback_reference(&self, desired: &motion::Trajectory) -> Result<FeedbackReference> {
        let ax = self.desired_axes(desired)?;
        let dt = self.params().device.dt;
        let x: [Vec<f64>; 2] = std::array::from_fn(|i| {
            let mut x = desired.position(ax[i]).to_vec();
            x[0] = 0.0;
            x
        });
        let v: [Vec<f64>; 2] = std::array::from_fn(|i| {
            let xi = &x[i];
            (0..xi.len()).map(|k| if k == 0 { 0.0 } else { (xi[k] - xi[k - 1]) / dt }).collect()
        });
        FeedbackReference::new(x, v)
    }

    /// Applies `feedforward` from rest at the surface with PD feedback on the measured
    /// state (encoder positions x̃ and filtered velocities ṽ, or the true state with ideal
    /// sensors), one row per force sample: `f[k] = f_ff[k] + K_p (x_r[k] − x̃[k]) +
    /// K_d (v_r[k] − ṽ[k])`, saturated at ±`device.force_limit` and held over the
    /// substeps. With [`PdGains::ZERO`] the recording equals [`Plant::execute`]'s bit for
    /// bit.
    pub fn execute_closed_loop(
        &self,
        feedforward: &ActuatorForces,
        reference: &FeedbackReference,
        gains: &PdGains,
        opts: &ExecOptions,
    ) -> Result<ClosedLoopRecording> {
        let profile = ActuatorForces::new(feedforward.dt, feedforward.f.clone())?;
        self.check_exec(&profile, opts)?;
        gains.check()?;
        let reference = FeedbackReference::new(reference.x.clone(), reference.v.clone())?;
        if reference.len() != profile.len() {
            return Err(Error::LengthMismatch {
                what: "feedback reference".into(),
                expected: profile.len(),
                found: reference.len(),
            });
        }
        let f = &profile.f;
        let mut feedback = [Vec::with_capacity(f[0].len()), Vec::with_capacity(f[0].len())];
        let recording = self.run(
            profile.len(),
            opts.ideal_sensors,
            opts.substeps,
            opts.seed,
            |k, _, _, _, m: Measured| {
                std::array::from_fn(|i| {
                    let fb = gains.kp[i] * (reference.x[i][k] - m.x[i])
                        + gains.kd[i] * (reference.v[i][k] - m.v[i]);
                    feedback[i].push(fb);
                    f[i][k] + fb
                })
            },
        );
        Ok(ClosedLoopRecording { recording, feedforward: profile.f, feedback })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_gains_follow_the_rule() {
        let d = DeviceParams::default();
        let g = PdGains::standard(&d).unwrap();
        let w = 2.0 * std::f64::consts::PI * FEEDBACK_BANDWIDTH_HZ;
        assert!((g.kp[0] - (40.0 * w * w - 10.0)).abs() < 1e-9);
        assert!((g.kd[1] - (2.0 * 40.0 * w - 30.0)).abs() < 1e-9);
        assert!((g.kp[0] - 6306.5).abs() < 0.1 && (g.kd[0] - 975.3).abs() < 0.1, "{g:?}");
        // The closed loop of the free device has the asked frequency and damping.
        let wn = ((d.stiffness + g.kp[0]) / d.mass).sqrt();
        let zeta = (d.damping + g.kd[0]) / (2.0 * d.mass * wn);
        assert!((wn - w).abs() < 1e-9 && (zeta - FEEDBACK_DAMPING_RATIO).abs() < 1e-9);
    }

    #[test]
    fn bad_gains_are_errors_that_name_them() {
        let d = DeviceParams::default();
        let e = PdGains::from_bandwidth(&d, 0.01, 1.0).unwrap_err();
        assert!(e.to_string().contains("feedback.bandwidth_hz"), "{e}");
        let e = PdGains::from_bandwidth(&d, 2.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("feedback.damping_ratio"), "{e}");
        let g = PdGains { kp: [1.0, f64::NAN], kd: [0.0; 2] };
        assert!(g.check().unwrap_err().to_string().contains("kp_p"));
        let g = PdGains { kp: [1.0, 1.0], kd: [-1.0, 0.0] };
        assert!(g.check().unwrap_err().to_string().contains("kd_n"));
    }

    #[test]
    fn reference_is_checked() {
        assert!(FeedbackReference::new([vec![], vec![]], [vec![], vec![]]).is_err());
        let e = FeedbackReference::new([vec![0.0; 3], vec![0.0; 3]], [vec![0.0; 3], vec![0.0; 2]])
            .unwrap_err();
        assert!(e.to_string().contains("v_r_p"), "{e}");
        let e = FeedbackReference::new(
            [vec![0.0, f64::INFINITY], vec![0.0; 2]],
            [vec![0.0; 2], vec![0.0; 2]],
        )
        .unwrap_err();
        assert!(e.to_string().contains("x_r_n") && e.to_string().contains("sample 1"), "{e}");
    }
}

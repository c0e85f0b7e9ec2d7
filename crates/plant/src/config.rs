//! Plant families: a named configuration of device, medium, sensors and demonstrator,
//! with presets that vary the physics the paper leaves open (decision 0060).

use serde::{Deserialize, Serialize};

use crate::demonstrator::DemonstratorParams;
use crate::device::DeviceParams;
use crate::error::{Error, Result};
use crate::medium::{DepthCoupling, PlasticineParams, RateLaw};
use crate::plant::{Plant, PlantParams};
use crate::sensors::SensorParams;

/// One plant of a family: everything that makes its demonstrations and executions.
/// `Default` is today's plant, named `default`. Every field may be overridden; a JSON
/// object may give only the fields it changes (the rest are the defaults), and a field
/// that is not one of these is an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// The configuration's name (a preset's name, or the caller's).
    pub name: String,
    /// The admittance (its damping D and stiffness K among them).
    pub device: DeviceParams,
    /// The medium (its rate laws and depth coupling among them).
    pub medium: PlasticineParams,
    /// Encoders and JR3.
    pub sensors: SensorParams,
    /// The demonstrator who records the demonstrations.
    pub demonstrator: DemonstratorParams,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            name: "default".into(),
            device: DeviceParams::default(),
            medium: PlasticineParams::default(),
            sensors: SensorParams::default(),
            demonstrator: DemonstratorParams::default(),
        }
    }
}

/// The names of the presets, in the order of [`PlantConfig::presets`].
pub const PRESETS: [&str; 9] = [
    "default",
    "rate-dependent",
    "near-newtonian",
    "rate-dependent-cutting",
    "rate-dependent-bearing",
    "rate-independent",
    "weak-depth-coupling",
    "strong-depth-coupling",
    "damped-device",
];

impl PlantConfig {
    /// The preset `name` (one of [`PRESETS`]):
    ///
    /// | name | what differs from `default` |
    /// |---|---|
    /// | `default` | nothing: today's plant (n_s = 7 for both laws) |
    /// | `rate-dependent` | cutting and bearing exponents 2 |
    /// | `near-newtonian` | cutting and bearing exponents 1.2 (force nearly ∝ speed) |
    /// | `rate-dependent-cutting` | cutting exponent 2, bearing 7 |
    /// | `rate-dependent-bearing` | bearing exponent 2, cutting 7 |
    /// | `rate-independent` | cutting and bearing exponents 9 |
    /// | `weak-depth-coupling` | ∂f_p/∂x_n at 10.5 mm a quarter of today's |
    /// | `strong-depth-coupling` | ∂f_p/∂x_n at 10.5 mm 1.25 times today's (above about 1.3 the 1 kHz loop is unstable before 25 mm) |
    /// | `damped-device` | device damping D = 120 N·s/m (today 30) |
    ///
    /// Changed exponents are matched at the demonstrations' speeds (cutting 20 mm/s,
    /// bearing 10 mm/s) and changed couplings at 10.5 mm, so the demonstrations' forces stay
    /// in today's range; the device's damping is not rescaled (decision 0060).
    pub fn preset(name: &str) -> Result<Self> {
        let mut c = Self { name: name.to_string(), ..Self::default() };
        let laws = |cut: Option<f64>, bear: Option<f64>, m: &mut PlasticineParams| {
            m.cutting_law = cut.map(RateLaw::cutting);
            m.bearing_law = bear.map(RateLaw::bearing);
        };
        match name {
            "default" => {}
            "rate-dependent" => laws(Some(2.0), Some(2.0), &mut c.medium),
            "near-newtonian" => laws(Some(1.2), Some(1.2), &mut c.medium),
            "rate-dependent-cutting" => laws(Some(2.0), None, &mut c.medium),
            "rate-dependent-bearing" => laws(None, Some(2.0), &mut c.medium),
            "rate-independent" => laws(Some(9.0), Some(9.0), &mut c.medium),
            "weak-depth-coupling" => c.medium.depth_coupling = Some(DepthCoupling::gain(0.25)),
            "strong-depth-coupling" => c.medium.depth_coupling = Some(DepthCoupling::gain(1.25)),
            "damped-device" => c.device.damping = 120.0,
            other => {
                return Err(Error::Input(format!(
                    "no plant preset named `{other}` (presets: {})",
                    PRESETS.join(", ")
                )));
            }
        }
        Ok(c)
    }

    /// Every preset, in [`PRESETS`] order.
    pub fn presets() -> Vec<Self> {
        PRESETS.iter().filter_map(|n| Self::preset(n).ok()).collect()
    }

    /// Checks every parameter (the error names the first bad one, with its struct, and
    /// its range) and the stability of the device's sampled loop in this medium.
    pub fn check(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(Error::InvalidParameter {
                name: "name",
                value: format!("{:?}", self.name),
                reason: "a configuration needs a name".into(),
            });
        }
        self.device.check()?;
        self.medium.check()?;
        self.sensors.check()?;
        self.demonstrator.check()?;
        Plant::new(self.plant_params()).map(|_| ())
    }

    /// The plant's own parameters (device, medium, sensors).
    pub fn plant_params(&self) -> PlantParams {
        PlantParams {
            device: self.device.clone(),
            medium: self.medium.clone(),
            sensors: self.sensors.clone(),
        }
    }

    /// The plant, checked.
    pub fn plant(&self) -> Result<Plant> {
        self.check()?;
        Plant::new(self.plant_params())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_preset_names_the_presets() {
        let e = PlantConfig::preset("honey").unwrap_err().to_string();
        assert!(e.contains("honey") && e.contains("near-newtonian"), "{e}");
    }

    #[test]
    fn a_bad_exponent_is_named_with_its_range() {
        let mut c = PlantConfig::preset("rate-dependent").unwrap();
        c.medium.cutting_law = Some(RateLaw::cutting(0.5));
        let e = c.check().unwrap_err().to_string();
        assert!(e.contains("medium.cutting_law.exponent") && e.contains("[1, 9]"), "{e}");
        c.medium.cutting_law = None;
        c.medium.bearing_law = Some(RateLaw { exponent: 3.0, match_speed: f64::NAN });
        let e = c.check().unwrap_err().to_string();
        assert!(e.contains("medium.bearing_law.match_speed"), "{e}");
        c.medium.bearing_law = None;
        c.medium.depth_coupling = Some(DepthCoupling::gain(3.0));
        let e = c.check().unwrap_err().to_string();
        assert!(e.contains("medium.depth_coupling.gain") && e.contains("[0.25, 2]"), "{e}");
    }

    #[test]
    fn a_partial_json_object_overrides_only_what_it_names() {
        let c: PlantConfig = serde_json::from_str(
            r#"{"name": "mine", "device": {"damping": 60.0},
                "medium": {"cutting_law": {"exponent": 3.0, "match_speed": 0.02}}}"#,
        )
        .unwrap();
        assert_eq!(c.device.damping, 60.0);
        assert_eq!(c.device.mass, DeviceParams::default().mass);
        assert_eq!(c.medium.cutting_law, Some(RateLaw::cutting(3.0)));
        assert_eq!(c.medium.n_s, 7.0);
        let bad = serde_json::from_str::<PlantConfig>(r#"{"medium": {"n_cut": 2.0}}"#);
        assert!(bad.unwrap_err().to_string().contains("n_cut"));
    }
}

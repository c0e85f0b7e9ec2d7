//! The environment model: the [`Medium`] trait and its first implementation, the
//! power-law viscoplastic [`Plasticine`] block (docs/plant.md#the-model, Medium).

use serde::{Deserialize, Serialize};

use crate::error::{Result, non_negative, positive, within};
use crate::{AXIS_N, AXIS_P};

/// A model of the environment: the force it exerts on the tool.
///
/// `x`, `v`: position (m) and velocity (m/s) of the tool tip, indexed by [`AXIS_N`]
/// (depth, positive into the block, 0 at the surface) and [`AXIS_P`] (along the
/// groove). Returns `f_env` (N) per axis; a positive component opposes positive motion.
pub trait Medium: Send + Sync {
    /// The environment force at state (`x`, `v`).
    fn force(&self, x: [f64; 2], v: [f64; 2]) -> [f64; 2];
}

/// Parameters of the plasticine model, SI units. `Default` is the parameter table of the specification (docs/plant.md#the-model, Medium).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlasticineParams {
    /// Stress exponent n_s (stress ∝ rate^(1/n_s)); the difficulty setting, 7.
    pub n_s: f64,
    /// Reference flow stress k_ref (Pa) at strain rate 1 s⁻¹, 35 kPa.
    pub k_ref: f64,
    /// Reference speed v_ref (m/s) at which the rate factor is 1, 8 mm/s.
    pub v_ref: f64,
    /// Tool width w (m), 8 mm.
    pub w: f64,
    /// Tool thickness t (m), 4 mm.
    pub t: f64,
    /// Linear lateral factor N0 of the leading face, 3.0.
    pub n0: f64,
    /// Quadratic lateral factor N1 of the leading face, 0.5.
    pub n1: f64,
    /// Adhesion ratio α_a (adhesion / cohesion), 0.4.
    pub alpha_a: f64,
    /// Thrust-to-cut ratio κ_t, 0.35.
    pub kappa_t: f64,
    /// Prow gain η_h: the cut deepens by this fraction when the prow is fully built, 0.4.
    pub eta_h: f64,
    /// Prow length scale ℓ_p (m), 16 mm.
    pub l_p: f64,
    /// Regularization speed v_ε (m/s), 0.5 mm/s: the creep regime below it.
    pub v_eps: f64,
    /// Softplus width δ (m) of the contact, 0.05 mm.
    pub delta: f64,
    /// The cutting law's own rate exponent (leading face, flanks and thrust, all at v_p),
    /// or `None`: n_s, today's plasticine bit for bit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutting_law: Option<RateLaw>,
    /// The bearing law's own rate exponent (the normal capacities, at v_n), or `None`: n_s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bearing_law: Option<RateLaw>,
    /// How the cutting resistances grow with depth, or `None`: today's law (the leading
    /// face's N0·d + N1·d²/2w and the flanks' 2·t·d).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_coupling: Option<DepthCoupling>,
}

/// Smallest rate exponent of a [`RateLaw`]: 1, a Newtonian (linear viscous) medium.
pub const RATE_EXPONENT_MIN: f64 = 1.0;
/// Largest rate exponent of a [`RateLaw`]: 9, nearer rate-independent than today's 7.
pub const RATE_EXPONENT_MAX: f64 = 9.0;
/// Smallest depth-coupling gain of a [`DepthCoupling`].
pub const DEPTH_GAIN_MIN: f64 = 0.25;
/// Largest depth-coupling gain of a [`DepthCoupling`].
pub const DEPTH_GAIN_MAX: f64 = 2.0;

/// A resistance's rate law with its own exponent n: the rate factor is
/// `(v_m/v_ref)^(1/n_s) · (|v|ε/v_m)^(1/n)`, which equals today's factor
/// `(|v|ε/v_ref)^(1/n_s)` at the match speed v_m. A changed exponent then changes how the
/// force varies with speed, not its size at the demonstrations' speed (decision 0060).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateLaw {
    /// The exponent n (stress ∝ rate^(1/n)), within 1 (Newtonian) to 9.
    pub exponent: f64,
    /// The match speed v_m (m/s) at which the force is today's.
    pub match_speed: f64,
}

impl RateLaw {
    /// The cutting law with exponent `n`, matched at 20 mm/s (the stroke's speed).
    pub fn cutting(exponent: f64) -> Self {
        Self { exponent, match_speed: 20e-3 }
    }

    /// The bearing law with exponent `n`, matched at 10 mm/s (the plunge's speed).
    pub fn bearing(exponent: f64) -> Self {
        Self { exponent, match_speed: 10e-3 }
    }

    fn check(&self, exponent: &'static str, match_speed: &'static str) -> Result<()> {
        within(exponent, self.exponent, RATE_EXPONENT_MIN, RATE_EXPONENT_MAX)?;
        positive(match_speed, self.match_speed)
    }
}

/// The cutting resistances' growth with depth: the depth d they are computed at becomes
/// `gate · d_c · (d/d_c)^g` (gate = d/(d + δ), the contact's), so at the coupling depth
/// d_c the force is today's and its slope ∂f/∂x_n is g times today's (decision 0060).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthCoupling {
    /// The gain g on ∂f_p/∂x_n at the coupling depth, within 0.25 to 2.
    pub gain: f64,
    /// The coupling depth d_c (m) at which the force is unchanged.
    pub depth: f64,
}

impl DepthCoupling {
    /// Gain `g` at 10.5 mm, demonstration 2's depth (the middle of the three).
    pub fn gain(gain: f64) -> Self {
        Self { gain, depth: 10.5e-3 }
    }
}

impl Default for PlasticineParams {
    fn default() -> Self {
        Self {
            n_s: 7.0,
            k_ref: 35e3,
            v_ref: 8e-3,
            w: 8e-3,
            t: 4e-3,
            n0: 3.0,
            n1: 0.5,
            alpha_a: 0.4,
            kappa_t: 0.35,
            eta_h: 0.4,
            l_p: 16e-3,
            v_eps: 0.5e-3,
            delta: 0.05e-3,
            cutting_law: None,
            bearing_law: None,
            depth_coupling: None,
        }
    }
}

impl PlasticineParams {
    /// Checks every parameter; the error names the first bad one and its value.
    pub fn check(&self) -> Result<()> {
        positive("medium.n_s", self.n_s)?;
        positive("medium.k_ref", self.k_ref)?;
        positive("medium.v_ref", self.v_ref)?;
        positive("medium.w", self.w)?;
        positive("medium.t", self.t)?;
        non_negative("medium.n0", self.n0)?;
        non_negative("medium.n1", self.n1)?;
        non_negative("medium.alpha_a", self.alpha_a)?;
        non_negative("medium.kappa_t", self.kappa_t)?;
        non_negative("medium.eta_h", self.eta_h)?;
        positive("medium.l_p", self.l_p)?;
        positive("medium.v_eps", self.v_eps)?;
        positive("medium.delta", self.delta)?;
        if let Some(law) = &self.cutting_law {
            law.check("medium.cutting_law.exponent", "medium.cutting_law.match_speed")?;
        }
        if let Some(law) = &self.bearing_law {
            law.check("medium.bearing_law.exponent", "medium.bearing_law.match_speed")?;
        }
        if let Some(c) = &self.depth_coupling {
            within("medium.depth_coupling.gain", c.gain, DEPTH_GAIN_MIN, DEPTH_GAIN_MAX)?;
            positive("medium.depth_coupling.depth", c.depth)?;
        }
        Ok(())
    }
}

/// Index of the cutting law in `Plasticine::laws`.
const CUTTING: usize = 0;
/// Index of the bearing law in `Plasticine::laws`.
const BEARING: usize = 1;

/// The plasticine block of docs/plant.md#the-model (Medium): bearing under the tip (loading and withdrawal
/// capacities), cutting on the leading face with a prow, adhesion on the flanks, and a
/// cutting thrust; each resistance yields at its own rate (normal ↔ v_n, cutting ↔ v_p).
#[derive(Clone, Debug, PartialEq)]
pub struct Plasticine {
    p: PlasticineParams,
    inv_n_s: f64,
    /// Per law (cutting, bearing) with an exponent of its own: (1/n, (v_m/v_ref)^(1/n_s), v_m).
    laws: [Option<(f64, f64, f64)>; 2],
    area: f64,
    perimeter: f64,
    bearing_shape: f64,
}

impl Plasticine {
    /// The model with checked parameters.
    pub fn new(p: PlasticineParams) -> Result<Self> {
        p.check()?;
        let inv_n_s = 1.0 / p.n_s;
        let law = |l: &Option<RateLaw>| {
            l.as_ref().map(|l| {
                (1.0 / l.exponent, libm::pow(l.match_speed / p.v_ref, inv_n_s), l.match_speed)
            })
        };
        Ok(Self {
            laws: [law(&p.cutting_law), law(&p.bearing_law)],
            inv_n_s,
            area: p.w * p.t,
            perimeter: 2.0 * (p.w + p.t),
            bearing_shape: 5.14 * (1.0 + 0.2 * p.t / p.w),
            p,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PlasticineParams {
        &self.p
    }

    /// Smooth max(u, 0): δ·ln(1 + exp(u/δ)), and u itself once u/δ > 30.
    fn softplus(&self, u: f64) -> f64 {
        let r = u / self.p.delta;
        if r > 30.0 { u } else { self.p.delta * libm::log1p(libm::exp(r)) }
    }

    /// Rate factor (|v|ε / v_ref)^(1/n_s) and |v|ε of law `law` ([`CUTTING`] or
    /// [`BEARING`]), or [`RateLaw`]'s factor when the law has an exponent of its own.
    fn rate(&self, v: f64, law: usize) -> (f64, f64) {
        let speed = libm::sqrt(v * v + self.p.v_eps * self.p.v_eps);
        match self.laws[law] {
            None => (libm::pow(speed / self.p.v_ref, self.inv_n_s), speed),
            Some((inv_n, at_match, v_m)) => (at_match * libm::pow(speed / v_m, inv_n), speed),
        }
    }

    /// The cutting resistances at immersed depth `d` and groove distance `s`:
    /// (leading face F_L, flanks F_F), in N.
    fn cutting(&self, d: f64, s: f64, gate: f64) -> (f64, f64) {
        let p = &self.p;
        let d = match &p.depth_coupling {
            None => d,
            Some(c) => gate * c.depth * libm::pow(d / c.depth, c.gain),
        };
        let d_e = d * (1.0 + p.eta_h * (1.0 - libm::exp(-s / p.l_p)));
        let f_l = p.k_ref * p.w * (p.n0 * d_e + p.n1 * d_e * d_e / (2.0 * p.w));
        let f_f = gate * p.k_ref * p.alpha_a * (self.area + 2.0 * p.t * d);
        (f_l, f_f)
    }

    /// The normal capacities at immersed depth `d`: (loading C⁺, withdrawal C⁻), in N.
    fn bearing(&self, d: f64, gate: f64) -> (f64, f64) {
        let p = &self.p;
        let n_b = self.bearing_shape * (1.0 + 0.5 * libm::tanh(d / (2.5 * p.t)));
        let c_plus = gate * p.k_ref * (n_b * self.area + p.alpha_a * self.perimeter * d);
        let c_minus = gate * p.k_ref * p.alpha_a * (self.area + self.perimeter * d);
        (c_plus, c_minus)
    }

    /// The creep-regime slopes ∂f_env,i/∂v_i at v = 0 (N·s/m) at depth `depth` (m), axis n
    /// and axis p; axis p with the prow fully built (the largest slope over x_p).
    pub fn creep_slopes(&self, depth: f64) -> [f64; 2] {
        let d = self.softplus(depth);
        let gate = d / (d + self.p.delta);
        let (c_plus, c_minus) = self.bearing(d, gate);
        let (r0_n, _) = self.rate(0.0, BEARING);
        let (r0_p, _) = self.rate(0.0, CUTTING);
        let (f_l, f_f) = self.cutting(d, f64::INFINITY, gate);
        [0.5 * (c_plus + c_minus) * (r0_n / self.p.v_eps), (f_l + f_f) * (r0_p / self.p.v_eps)]
    }
}

impl Medium for Plasticine {
    fn force(&self, x: [f64; 2], v: [f64; 2]) -> [f64; 2] {
        let p = &self.p;
        let d = self.softplus(x[AXIS_N]);
        let s = self.softplus(x[AXIS_P]);
        let gate = d / (d + p.delta);
        let (c_plus, c_minus) = self.bearing(d, gate);
        let (vn, vp) = (v[AXIS_N], v[AXIS_P]);
        let c_n = c_minus + (c_plus - c_minus) * 0.5 * (1.0 + libm::tanh(vn / p.v_eps));
        let (f_l, f_f) = self.cutting(d, s, gate);
        let (r_n, speed_n) = self.rate(vn, BEARING);
        let (r_p, speed_p) = self.rate(vp, CUTTING);
        let f_n = c_n * r_n * vn / speed_n + p.kappa_t * f_l * r_p * (speed_p - p.v_eps) / speed_p;
        let f_p = (f_l + f_f) * r_p * vp / speed_p;
        let mut f = [0.0; 2];
        f[AXIS_N] = f_n;
        f[AXIS_P] = f_p;
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Plasticine {
        Plasticine::new(PlasticineParams::default()).unwrap()
    }

    /// State in mm and mm/s, (x_n, v_n, x_p, v_p) → (x, v) in SI.
    fn state(s: [f64; 4]) -> ([f64; 2], [f64; 2]) {
        ([s[0] * 1e-3, s[2] * 1e-3], [s[1] * 1e-3, s[3] * 1e-3])
    }

    #[test]
    fn golden_values() {
        let golden: [([f64; 4], [f64; 2]); 11] = [
            ([-1.0, 10.0, 0.0, 0.0], [0.0, 0.0]),
            ([5.0, 10.0, 0.0, 0.0], [9.6754, 0.0]),
            ([10.0, 10.0, 0.0, 0.0], [12.4205, 0.0]),
            ([13.0, 13.0, 0.0, 0.0], [14.3291, 0.0]),
            ([10.0, -5.0, 0.0, 0.0], [-3.5279, 0.0]),
            ([8.0, 0.0, 5.0, 15.0], [3.0087, 10.3480]),
            ([10.5, 0.0, 30.0, 25.0], [5.4636, 17.8274]),
            ([13.0, 0.0, 60.0, 30.0], [7.5013, 24.0830]),
            ([15.0, 0.0, 80.0, 30.0], [8.9168, 28.4661]),
            ([10.0, 2.0, 40.0, 20.0], [14.7277, 16.7284]),
            ([12.0, -3.0, 20.0, -10.0], [1.3307, -17.3496]),
        ];
        let m = model();
        for (s, want) in golden {
            let (x, v) = state(s);
            let f = m.force(x, v);
            for i in 0..2 {
                assert!(
                    (f[i] - want[i]).abs() < 1e-3,
                    "state {s:?} axis {i}: {} vs {}",
                    f[i],
                    want[i]
                );
            }
        }
    }

    #[test]
    fn jacobian_by_central_differences() {
        let m = model();
        let (x, v) = state([10.5, 0.0, 30.0, 25.0]);
        let base = [x[0], v[0], x[1], v[1]];
        let eval = |z: [f64; 4]| m.force([z[0], z[2]], [z[1], z[3]]);
        // Steps well below δ (positions) and v_ε (velocities).
        let steps = [1e-7, 1e-8, 1e-7, 1e-8];
        let want: [[f64; 4]; 2] = [[587.0, 10925.0, 17.6, 35.7], [1842.0, 0.0, 51.4, 102.0]];
        for j in 0..4 {
            let (mut up, mut dn) = (base, base);
            up[j] += steps[j];
            dn[j] -= steps[j];
            let (fu, fd) = (eval(up), eval(dn));
            for i in 0..2 {
                let g = (fu[i] - fd[i]) / (2.0 * steps[j]);
                let tol = if want[i][j] == 0.0 { 1e-6 } else { 0.01 * want[i][j].abs() };
                assert!((g - want[i][j]).abs() < tol, "∂f{i}/∂z{j} = {g}, want {}", want[i][j]);
            }
        }
    }

    #[test]
    fn contact_begins_smoothly() {
        let m = model();
        for xn_mm in [-1.0, -1.5, -3.0, -10.0] {
            for v in [[10e-3, 20e-3], [-10e-3, -30e-3], [0.0, 30e-3]] {
                let f = m.force([xn_mm * 1e-3, 0.05], v);
                assert!(f[0].abs() < 1e-6 && f[1].abs() < 1e-6, "x_n = {xn_mm} mm: {f:?}");
            }
        }
        let at_surface = m.force([0.0, 0.0], [10e-3, 0.0])[0];
        assert!((at_surface - 2.7).abs() < 0.1, "{at_surface}");
        let above = m.force([-0.2e-3, 0.0], [10e-3, 0.0])[0];
        assert!((above - 0.1).abs() < 0.05, "{above}");
    }

    #[test]
    fn withdrawal_is_weaker_than_loading() {
        let m = model();
        for depth in [2e-3, 8e-3, 13e-3, 20e-3] {
            for speed in [1e-3, 5e-3, 20e-3] {
                let load = m.force([depth, 0.0], [speed, 0.0])[0];
                let pull = -m.force([depth, 0.0], [-speed, 0.0])[0];
                assert!(pull > 0.0 && pull < load, "depth {depth} speed {speed}: {pull} vs {load}");
            }
        }
    }

    #[test]
    fn creep_slope_matches_the_stability_figures() {
        let m = model();
        let lambda = |d: f64| 1e-3 * m.creep_slopes(d)[1] / 40.0;
        assert!((m.creep_slopes(16e-3)[1] - 3.4e4).abs() < 0.1e4);
        assert!((lambda(16e-3) - 0.85).abs() < 0.02, "{}", lambda(16e-3));
        assert!((lambda(19e-3) - 1.05).abs() < 0.02, "{}", lambda(19e-3));
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = PlasticineParams { n_s: -1.0, ..Default::default() };
        let e = Plasticine::new(p).unwrap_err().to_string();
        assert!(e.contains("medium.n_s") && e.contains("-1"), "{e}");
    }
}

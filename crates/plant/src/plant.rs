//! The plant: device + medium + sensors, driven by the demonstrator or by a force
//! profile (docs/plant.md#the-model: Device, Sensors, Demonstrator, Oracle).

// Per-axis loops index several arrays in step; iterators would hide that.
#![allow(clippy::needless_range_loop)]

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::demonstrator::{DemoSpec, Demonstrator, DemonstratorParams};
use crate::device::{DeviceParams, LoopDiagnostics, check_stability};
use crate::error::{Error, Result};
use crate::medium::{Medium, Plasticine, PlasticineParams};
use crate::sensors::{Encoder, Jr3Axis, SensorParams};
use crate::streams::{
    EXECUTION_SEED_BASE, STREAM_SENSOR_BIAS, STREAM_SENSOR_NOISE, normal, stream,
};
use crate::{AXIS_N, AXIS_P};

/// Everything that defines the plant. `Default` is the specification of docs/plant.md#the-model.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct PlantParams {
    /// The admittance.
    pub device: DeviceParams,
    /// The plasticine block.
    pub medium: PlasticineParams,
    /// Encoders and JR3.
    pub sensors: SensorParams,
}

/// An actor force profile sampled at `dt`: `f[axis][k]` (N), applied with a zero-order hold.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorForces {
    /// Sample time (s).
    pub dt: f64,
    /// Forces per axis ([`AXIS_N`], [`AXIS_P`]), equal lengths.
    pub f: [Vec<f64>; 2],
}

impl ActuatorForces {
    /// A checked profile: `dt > 0`, both axes the same non-zero length, finite values.
    pub fn new(dt: f64, f: [Vec<f64>; 2]) -> Result<Self> {
        crate::error::positive("dt", dt)?;
        if f[0].len() != f[1].len() {
            return Err(Error::LengthMismatch {
                what: "f_p".into(),
                expected: f[0].len(),
                found: f[1].len(),
            });
        }
        if f[0].is_empty() {
            return Err(Error::Input("a force profile needs at least one sample".into()));
        }
        for (axis, name) in [(AXIS_N, "f_n"), (AXIS_P, "f_p")] {
            if let Some(index) = f[axis].iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite { what: name.into(), index, value: f[axis][index] });
            }
        }
        Ok(Self { dt, f })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.f[0].len()
    }

    /// True when there are no samples (never for a checked profile).
    pub fn is_empty(&self) -> bool {
        self.f[0].is_empty()
    }
}

/// Options of [`Plant::execute`]. `Default`: seed 30000, sensors in the loop, 1 substep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExecOptions {
    /// Seed of the sensor noise and biases (streams 3–5).
    pub seed: u64,
    /// Ideal sensors: x̃ = x, ṽ = v, f̃ = f (no filter, quantization, bias or noise).
    pub ideal_sensors: bool,
    /// Integration substeps per sample (≥ 1); the actor force is held over them.
    pub substeps: u32,
}

impl Default for ExecOptions {
    fn default() -> Self {
        Self { seed: EXECUTION_SEED_BASE, ideal_sensors: false, substeps: 1 }
    }
}

/// What a user would have: measured positions (m), velocities (m/s), actor forces (N),
/// per axis ([`AXIS_N`], [`AXIS_P`]).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Channels {
    /// Encoder positions x̃.
    pub x: [Vec<f64>; 2],
    /// Filtered encoder velocities ṽ.
    pub v: [Vec<f64>; 2],
    /// JR3_a readings f̃_a of the actor force.
    pub f_a: [Vec<f64>; 2],
}

/// The ground truth beside the measurements (for tests and the oracle).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TruthChannels {
    /// True positions x (m).
    pub x: [Vec<f64>; 2],
    /// True velocities v (m/s).
    pub v: [Vec<f64>; 2],
    /// True actor forces f_a (N), after the saturation.
    pub f_a: [Vec<f64>; 2],
    /// Medium forces f_env(x, v) (N) at the start of each step.
    pub f_env: [Vec<f64>; 2],
}

/// A 1 kHz log: row k holds the state at t_k and the force that acts on the next step.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Sample times t_k = k·Δt (s).
    pub t: Vec<f64>,
    /// Measured channels.
    pub measured: Channels,
    /// Ground truth.
    pub truth: TruthChannels,
}

fn axis_names() -> Vec<String> {
    vec!["n".into(), "p".into()]
}

impl Recording {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The measured t, x̃, ṽ, f̃_a as a demonstration (axes `n`, `p`); accelerations are
    /// the Savitzky–Golay derivative of ṽ (`motion::SavitzkyGolay::default()`).
    pub fn to_demonstration(&self) -> Result<motion::Demonstration> {
        let sg = motion::SavitzkyGolay::default();
        let dt = motion::check_uniform_time(&self.t)?;
        let a = self
            .measured
            .v
            .iter()
            .map(|v| sg.derivative(v, dt, 1))
            .collect::<motion::Result<Vec<_>>>()?;
        let traj = motion::Trajectory::new(
            axis_names(),
            self.t.clone(),
            self.measured.x.to_vec(),
            self.measured.v.to_vec(),
            a,
        )?;
        Ok(motion::Demonstration::new(traj, self.measured.f_a.to_vec())?)
    }

    /// The measured channels as the fixture table `t,x_n,x_p,v_n,v_p,f_n,f_p`.
    pub fn to_csv_table(&self) -> motion::Table {
        let m = &self.measured;
        let headers = ["t", "x_n", "x_p", "v_n", "v_p", "f_n", "f_p"].map(String::from).to_vec();
        let columns = vec![
            self.t.clone(),
            m.x[AXIS_N].clone(),
            m.x[AXIS_P].clone(),
            m.v[AXIS_N].clone(),
            m.v[AXIS_P].clone(),
            m.f_a[AXIS_N].clone(),
            m.f_a[AXIS_P].clone(),
        ];
        motion::Table::new(headers, columns).expect("seven columns of equal length")
    }
}

/// The simulated ThrustTube in plasticine, with its sensors.
#[derive(Clone, Debug)]
pub struct Plant {
    params: PlantParams,
    medium: Plasticine,
    diagnostics: LoopDiagnostics,
}

/// What the encoders read at one step: x̃ and ṽ per axis (the true state with ideal
/// sensors).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Measured {
    pub(crate) x: [f64; 2],
    pub(crate) v: [f64; 2],
}

/// The sensors of one run.
struct SensorSet {
    encoders: [Encoder; 2],
    net: [Jr3Axis; 2],
    actor: [Jr3Axis; 2],
    noise: [ChaCha8Rng; 2],
}

impl SensorSet {
    fn new(p: &SensorParams, dt: f64, substeps: u32, seed: u64) -> Self {
        let mut bias_rng = stream(seed, STREAM_SENSOR_BIAS);
        let mut bias = [0.0; 4];
        for b in &mut bias {
            *b = p.force_bias_sd * normal(&mut bias_rng);
        }
        let h = dt / f64::from(substeps);
        Self {
            encoders: [Encoder::new(p, dt), Encoder::new(p, dt)],
            net: [Jr3Axis::new(p, 0, h, bias[0]), Jr3Axis::new(p, 1, h, bias[1])],
            actor: [Jr3Axis::new(p, 0, dt, bias[2]), Jr3Axis::new(p, 1, dt, bias[3])],
            noise: STREAM_SENSOR_NOISE.map(|s| stream(seed, s)),
        }
    }
}

impl Plant {
    /// A plant with checked parameters; errors when the linearized sampled loop is
    /// unstable at some depth up to 25 mm (the error names the device parameters).
    pub fn new(params: PlantParams) -> Result<Self> {
        params.device.check()?;
        params.sensors.check()?;
        let medium = Plasticine::new(params.medium.clone())?;
        let diagnostics = check_stability(&params.device, &medium, &params.sensors, 1)?;
        Ok(Self { params, medium, diagnostics })
    }

    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// What the stability check found (spectral radius and λ per depth).
    pub fn diagnostics(&self) -> &LoopDiagnostics {
        &self.diagnostics
    }

    /// The medium.
    pub fn medium(&self) -> &Plasticine {
        &self.medium
    }

    /// Runs `samples` steps from rest at the surface. `actor(k, x, v, x_history, measured)`
    /// returns f_a[k] from the true state at step k; `x_history[i]` holds x_i[0..=k] and
    /// `measured` is the encoders' (x̃[k], ṽ[k]), read before the actor acts (the same
    /// reading the log holds; the encoders draw no random numbers, so reading them first
    /// changes nothing for an actor that ignores them).
    pub(crate) fn run<A>(
        &self,
        samples: usize,
        ideal: bool,
        substeps: u32,
        seed: u64,
        mut actor: A,
    ) -> Recording
    where
        A: FnMut(usize, [f64; 2], [f64; 2], &[Vec<f64>; 2], Measured) -> [f64; 2],
    {
        let dev = &self.params.device;
        let dt = dev.dt;
        let n_sub = substeps.max(1);
        let h = dt / f64::from(n_sub);
        let gain = h / dev.mass;
        let mut sensors = (!ideal).then(|| SensorSet::new(&self.params.sensors, dt, n_sub, seed));
        let with_cap = || [Vec::with_capacity(samples), Vec::with_capacity(samples)];
        let mut rec = Recording {
            t: Vec::with_capacity(samples),
            measured: Channels { x: with_cap(), v: with_cap(), f_a: with_cap() },
            truth: TruthChannels {
                x: with_cap(),
                v: with_cap(),
                f_a: with_cap(),
                f_env: with_cap(),
            },
        };
        let (mut x, mut v) = ([0.0; 2], [0.0; 2]);
        for k in 0..samples {
            rec.t.push(k as f64 * dt);
            for i in 0..2 {
                rec.truth.x[i].push(x[i]);
                rec.truth.v[i].push(v[i]);
            }
            let measured = match &mut sensors {
                Some(s) => {
                    let mut m = Measured { x: [0.0; 2], v: [0.0; 2] };
                    for i in 0..2 {
                        (m.x[i], m.v[i]) = s.encoders[i].measure(x[i]);
                    }
                    m
                }
                None => Measured { x, v },
            };
            let mut fa = actor(k, x, v, &rec.truth.x, measured);
            for f in &mut fa {
                *f = f.clamp(-dev.force_limit, dev.force_limit);
            }
            let fe0 = self.medium.force(x, v);
            for i in 0..2 {
                rec.truth.f_a[i].push(fa[i]);
                rec.truth.f_env[i].push(fe0[i]);
                rec.measured.x[i].push(measured.x[i]);
                rec.measured.v[i].push(measured.v[i]);
                if sensors.is_none() {
                    rec.measured.f_a[i].push(fa[i]);
                }
            }
            for sub in 0..n_sub {
                let fe = if sub == 0 { fe0 } else { self.medium.force(x, v) };
                for i in 0..2 {
                    let f_net = match &mut sensors {
                        Some(s) => {
                            let f_net = s.net[i].measure(fa[i] - fe[i], &mut s.noise[i]);
                            if sub == 0 {
                                let fm = s.actor[i].measure(fa[i], &mut s.noise[i]);
                                rec.measured.f_a[i].push(fm);
                            }
                            f_net
                        }
                        None => fa[i] - fe[i],
                    };
                    v[i] += gain * (f_net - dev.damping * v[i] - dev.stiffness * x[i]);
                    x[i] += h * v[i];
                }
            }
        }
        rec
    }

    /// One demonstration by the default demonstrator (docs/plant.md#the-model, Demonstrator) with `seed`
    /// (see [`crate::demo_seed`]); sensors in the loop.
    pub fn demonstrate(&self, spec: &DemoSpec, seed: u64) -> Result<Recording> {
        self.demonstrate_with(spec, &DemonstratorParams::default(), seed, false)
    }

    /// One demonstration with explicit demonstrator parameters, optionally ideal sensors.
    pub fn demonstrate_with(
        &self,
        spec: &DemoSpec,
        demo: &DemonstratorParams,
        seed: u64,
        ideal_sensors: bool,
    ) -> Result<Recording> {
        spec.check()?;
        demo.check()?;
        let dev = &self.params.device;
        let dt = dev.dt;
        let samples = spec.samples(dt);
        if samples < 2 {
            return Err(Error::Input(format!("a demonstration of {samples} samples is too short")));
        }
        let mut demonstrator = Demonstrator::new(spec, demo, dev, &self.medium, seed);
        let actor = |k: usize, x: [f64; 2], v: [f64; 2], hist: &[Vec<f64>; 2], _: Measured| {
            demonstrator.actor_force(k, x, v, hist)
        };
        Ok(self.run(samples, ideal_sensors, 1, seed, actor))
    }

    /// Applies `forces` open loop from rest at the surface (x = 0, v = 0), one row per
    /// force sample (docs/plant.md#the-model, Device).
    pub fn execute(&self, forces: &ActuatorForces, opts: &ExecOptions) -> Result<Recording> {
        let profile = ActuatorForces::new(forces.dt, forces.f.clone())?;
        self.check_exec(&profile, opts)?;
        let f = &profile.f;
        Ok(self.run(
            profile.len(),
            opts.ideal_sensors,
            opts.substeps,
            opts.seed,
            |k, _, _, _, _| [f[AXIS_N][k], f[AXIS_P][k]],
        ))
    }

    /// Checks the options shared by open- and closed-loop execution: the profile's step,
    /// at least one substep, and the loop's stability at that substep.
    pub(crate) fn check_exec(&self, profile: &ActuatorForces, opts: &ExecOptions) -> Result<()> {
        self.check_dt(profile.dt, "force profile")?;
        if opts.substeps == 0 {
            return Err(Error::InvalidParameter {
                name: "substeps",
                value: "0".into(),
                reason: "at least one integration step per sample".into(),
            });
        }
        if opts.substeps > 1 {
            check_stability(
                &self.params.device,
                &self.medium,
                &self.params.sensors,
                opts.substeps,
            )?;
        }
        Ok(())
    }

    pub(crate) fn check_dt(&self, dt: f64, what: &str) -> Result<()> {
        let want = self.params.device.dt;
        if (dt / want - 1.0).abs() > 1e-6 {
            return Err(Error::Input(format!(
                "the {what} is sampled at {dt} s, the plant at {want} s; resample it first"
            )));
        }
        Ok(())
    }

    /// The positions of axes `n` and `p` of a desired trajectory.
    pub(crate) fn desired_axes(&self, desired: &motion::Trajectory) -> Result<[usize; 2]> {
        self.check_dt(desired.dt(), "desired trajectory")?;
        let find = |name: &str| {
            desired.axis_index(name).ok_or_else(|| {
                Error::Input(format!(
                    "the desired trajectory has no axis `{name}` (axes: {})",
                    desired.axes().join(", ")
                ))
            })
        };
        Ok([find("n")?, find("p")?])
    }

    /// The discrete-exact inverse of the device along the positions x_d of `desired`
    /// (docs/plant.md#the-model, Oracle): with `v_d[k] = (x_d[k] − x_d[k−1])/Δt` (`x_d[−1] = x_d[0]`,
    /// `v_d[L] = v_d[L−1]`), `f*[k] = M·(v_d[k+1] − v_d[k])/Δt + D·v_d[k] + K·x_d[k] +
    /// f_env(x_d[k], v_d[k])`, where sample 0 is the state execution starts from — rest at
    /// the surface, x = v = 0 — instead of `x_d[0]`. Executed with ideal sensors and one
    /// substep it then reproduces `x_d[k]` for every k ≥ 1 to rounding, even when
    /// `x_d[0] ≠ 0` (a desired trajectory made from measured positions starts a micrometre
    /// or so off zero; the specification's formula taken literally would carry that offset to the
    /// end). When `x_d[0] = 0` this is the specification's formula exactly.
    pub fn oracle_discrete(&self, desired: &motion::Trajectory) -> Result<ActuatorForces> {
        let ax = self.desired_axes(desired)?;
        let dev = &self.params.device;
        let dt = dev.dt;
        let len = desired.len();
        let xd = [desired.position(ax[0]), desired.position(ax[1])];
        // Execution starts from rest at x = 0, whatever x_d[0] is.
        let pos = |i: usize, k: usize| if k == 0 { 0.0 } else { xd[i][k] };
        let vel = |i: usize, k: usize| {
            let k = k.min(len - 1);
            if k == 0 { 0.0 } else { (pos(i, k) - pos(i, k - 1)) / dt }
        };
        let mut f = [Vec::with_capacity(len), Vec::with_capacity(len)];
        for k in 0..len {
            let x = [pos(0, k), pos(1, k)];
            let v = [vel(0, k), vel(1, k)];
            let fe = self.medium.force(x, v);
            for i in 0..2 {
                let acc = (vel(i, k + 1) - v[i]) / dt;
                f[i].push(dev.mass * acc + dev.damping * v[i] + dev.stiffness * x[i] + fe[i]);
            }
        }
        ActuatorForces::new(dt, f)
    }

    /// The continuous inverse dynamics `f* = M·a_d + D·v_d + K·x_d + f_env(x_d, v_d)` along
    /// `desired` (its positions, velocities and accelerations): the reference of force RMSE.
    pub fn oracle_continuous(&self, desired: &motion::Trajectory) -> Result<ActuatorForces> {
        let ax = self.desired_axes(desired)?;
        let dev = &self.params.device;
        let mut f = [Vec::with_capacity(desired.len()), Vec::with_capacity(desired.len())];
        for k in 0..desired.len() {
            let x = [desired.position(ax[0])[k], desired.position(ax[1])[k]];
            let v = [desired.velocity(ax[0])[k], desired.velocity(ax[1])[k]];
            let a = [desired.acceleration(ax[0])[k], desired.acceleration(ax[1])[k]];
            let fe = self.medium.force(x, v);
            for i in 0..2 {
                f[i].push(dev.mass * a[i] + dev.damping * v[i] + dev.stiffness * x[i] + fe[i]);
            }
        }
        ActuatorForces::new(dev.dt, f)
    }
}

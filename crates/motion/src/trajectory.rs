//! [`Trajectory`] (kinematics of A named axes on a uniform time grid) and
//! [`Demonstration`] (a trajectory plus the force on each axis).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::savgol::SavitzkyGolay;

/// Relative tolerance on the uniformity of the time grid: max |Δt_k/Δt̄ − 1|.
pub const TIME_UNIFORMITY_TOLERANCE: f64 = 1e-3;

/// Where the velocities and accelerations of a policy's inputs come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum DerivativeMode {
    /// First and second Savitzky–Golay derivatives of the positions (the default).
    #[default]
    Recompute,
    /// The logged velocities and accelerations, as they are.
    Logged,
}

impl std::str::FromStr for DerivativeMode {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "recompute" => Ok(Self::Recompute),
            "logged" => Ok(Self::Logged),
            _ => Err(format!("unknown derivative mode `{s}` (expected recompute or logged)")),
        }
    }
}

impl std::fmt::Display for DerivativeMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Recompute => "recompute",
            Self::Logged => "logged",
        })
    }
}

/// Positions, velocities and accelerations of A named axes at uniformly spaced times.
///
/// Channels are stored per axis (`position(i)[k]` is axis i at sample k). Construction
/// validates: at least two samples, equal lengths, finite values, strictly increasing
/// and uniform time (see [`TIME_UNIFORMITY_TOLERANCE`]; use [`crate::resample`] first
/// for irregular data), distinct non-empty axis names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    axes: Vec<String>,
    t: Vec<f64>,
    x: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
}

/// A [`Trajectory`] with the force measured on each axis at each sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Demonstration {
    trajectory: Trajectory,
    f: Vec<Vec<f64>>,
}

/// The largest magnitude a sample may have. Far above any position, velocity,
/// acceleration, force or time in SI units, and far enough below `f64::MAX` that the sums
/// of squares every method computes stay finite (their square is 1e200, and no data set
/// holds 1e108 samples), so a value that is finite but absurd (a unit slip, a corrupt
/// cell) is refused where it is read instead of overflowing deep inside a fit.
pub const MAX_MAGNITUDE: f64 = 1e100;

fn check_finite(channel: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| v.is_nan() || v.abs() > MAX_MAGNITUDE) {
        Some(index) if values[index].is_finite() => {
            Err(Error::TooLarge { channel: channel.to_string(), index, value: values[index] })
        }
        Some(index) => {
            Err(Error::NonFinite { channel: channel.to_string(), index, value: values[index] })
        }
        None => Ok(()),
    }
}

/// Checks that `t` has at least two finite, strictly increasing samples.
fn check_increasing_time(what: &str, t: &[f64]) -> Result<()> {
    if t.len() < 2 {
        return Err(Error::TooFewSamples { what: what.into(), found: t.len(), required: 2 });
    }
    check_finite("t", t)?;
    for k in 1..t.len() {
        if t[k] <= t[k - 1] {
            return Err(Error::TimeNotIncreasing { index: k, t_prev: t[k - 1], t: t[k] });
        }
    }
    Ok(())
}

/// Checks that `t` is strictly increasing and uniform; returns the mean step.
pub fn check_uniform_time(t: &[f64]) -> Result<f64> {
    check_increasing_time("a trajectory", t)?;
    let mean_step = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    for k in 0..t.len() - 1 {
        let step = t[k + 1] - t[k];
        let deviation = (step / mean_step - 1.0).abs();
        if deviation > TIME_UNIFORMITY_TOLERANCE {
            return Err(Error::NonUniformTime { index: k, step, mean_step, deviation });
        }
    }
    Ok(mean_step)
}

fn check_axes(axes: &[String]) -> Result<()> {
    if axes.is_empty() {
        return Err(Error::Axes("at least one axis is needed".into()));
    }
    for (i, a) in axes.iter().enumerate() {
        if a.is_empty() {
            return Err(Error::Axes(format!("axis {i} has an empty name")));
        }
        if axes[..i].contains(a) {
            return Err(Error::Axes(format!("axis `{a}` appears twice")));
        }
    }
    Ok(())
}

fn check_channels(kind: &str, axes: &[String], n: usize, data: &[Vec<f64>]) -> Result<()> {
    if data.len() != axes.len() {
        return Err(Error::CountMismatch {
            what: format!("{kind}_<axis> channels (one per axis)"),
            expected: axes.len(),
            found: data.len(),
        });
    }
    for (name, ch) in axes.iter().zip(data) {
        let channel = format!("{kind}_{name}");
        if ch.len() != n {
            return Err(Error::LengthMismatch { what: channel, expected: n, found: ch.len() });
        }
        check_finite(&channel, ch)?;
    }
    Ok(())
}

impl Trajectory {
    /// A trajectory from its parts: `x[i]`, `v[i]`, `a[i]` are axis i's samples.
    pub fn new(
        axes: Vec<String>,
        t: Vec<f64>,
        x: Vec<Vec<f64>>,
        v: Vec<Vec<f64>>,
        a: Vec<Vec<f64>>,
    ) -> Result<Self> {
        check_axes(&axes)?;
        check_uniform_time(&t)?;
        let n = t.len();
        check_channels("x", &axes, n, &x)?;
        check_channels("v", &axes, n, &v)?;
        check_channels("a", &axes, n, &a)?;
        Ok(Self { axes, t, x, v, a })
    }

    /// A trajectory from positions only; velocities and accelerations are the first and
    /// second Savitzky–Golay derivatives of the positions.
    pub fn from_positions(
        axes: Vec<String>,
        t: Vec<f64>,
        x: Vec<Vec<f64>>,
        sg: &SavitzkyGolay,
    ) -> Result<Self> {
        check_axes(&axes)?;
        let dt = check_uniform_time(&t)?;
        check_channels("x", &axes, t.len(), &x)?;
        let v = x.iter().map(|xi| sg.derivative(xi, dt, 1)).collect::<Result<Vec<_>>>()?;
        let a = x.iter().map(|xi| sg.derivative(xi, dt, 2)).collect::<Result<Vec<_>>>()?;
        Self::new(axes, t, x, v, a)
    }

    /// Axis names, in order.
    pub fn axes(&self) -> &[String] {
        &self.axes
    }
    /// Index of the axis called `name`.
    pub fn axis_index(&self, name: &str) -> Option<usize> {
        self.axes.iter().position(|a| a == name)
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Always false: a trajectory has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Sample times (s).
    pub fn t(&self) -> &[f64] {
        &self.t
    }
    /// Mean sample step (s).
    pub fn dt(&self) -> f64 {
        (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64
    }
    /// Positions of axis `i`.
    pub fn position(&self, i: usize) -> &[f64] {
        &self.x[i]
    }
    /// Velocities of axis `i`.
    pub fn velocity(&self, i: usize) -> &[f64] {
        &self.v[i]
    }
    /// Accelerations of axis `i`.
    pub fn acceleration(&self, i: usize) -> &[f64] {
        &self.a[i]
    }

    /// The same positions with velocities and accelerations per `mode`: `Recompute`
    /// replaces them by Savitzky–Golay derivatives of the positions, `Logged` keeps them.
    pub fn with_derivatives(self, mode: DerivativeMode, sg: &SavitzkyGolay) -> Result<Self> {
        match mode {
            DerivativeMode::Logged => Ok(self),
            DerivativeMode::Recompute => Self::from_positions(self.axes, self.t, self.x, sg),
        }
    }

    /// Decomposes into `(axes, t, x, v, a)`.
    pub fn into_parts(self) -> TrajectoryParts {
        (self.axes, self.t, self.x, self.v, self.a)
    }
}

/// The parts of a trajectory: `(axes, t, x, v, a)`.
pub type TrajectoryParts = (Vec<String>, Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>);

impl Demonstration {
    /// A demonstration: a trajectory and `f[i]`, the force of axis i at every sample.
    pub fn new(trajectory: Trajectory, f: Vec<Vec<f64>>) -> Result<Self> {
        check_channels("f", &trajectory.axes, trajectory.len(), &f)?;
        Ok(Self { trajectory, f })
    }

    /// The kinematics.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    /// Axis names.
    pub fn axes(&self) -> &[String] {
        &self.trajectory.axes
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.trajectory.len()
    }
    /// Always false: a demonstration has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.trajectory.is_empty()
    }
    /// Sample times (s).
    pub fn t(&self) -> &[f64] {
        self.trajectory.t()
    }
    /// Mean sample step (s).
    pub fn dt(&self) -> f64 {
        self.trajectory.dt()
    }
    /// Forces of axis `i`.
    pub fn force(&self, i: usize) -> &[f64] {
        &self.f[i]
    }
    /// The same demonstration with derivatives per `mode` (see [`Trajectory::with_derivatives`]).
    pub fn with_derivatives(self, mode: DerivativeMode, sg: &SavitzkyGolay) -> Result<Self> {
        Ok(Self { trajectory: self.trajectory.with_derivatives(mode, sg)?, f: self.f })
    }
    /// Decomposes into the trajectory and the forces.
    pub fn into_parts(self) -> (Trajectory, Vec<Vec<f64>>) {
        (self.trajectory, self.f)
    }
}

/// Linear interpolation of `columns` (each sampled at the strictly increasing times `t`)
/// onto the uniform grid `t[0] + k·dt`, k = 0 … `⌊(t_last − t[0])/dt⌋`.
///
/// ```
/// let (t, c) = forcegen::motion::resample(&[0.0, 0.1, 0.3], &[vec![0.0, 1.0, 3.0]], 0.1).unwrap();
/// assert_eq!(t.len(), 4);
/// assert!((c[0][2] - 2.0).abs() < 1e-12);
/// ```
pub fn resample(t: &[f64], columns: &[Vec<f64>], dt: f64) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::InvalidParameter {
            name: "dt",
            value: dt.to_string(),
            reason: "must be positive".into(),
        });
    }
    check_increasing_time("resampling", t)?;
    for (c, col) in columns.iter().enumerate() {
        if col.len() != t.len() {
            return Err(Error::LengthMismatch {
                what: format!("column {c}"),
                expected: t.len(),
                found: col.len(),
            });
        }
        check_finite(&format!("column {c}"), col)?;
    }
    let t0 = t[0];
    let count = ((t[t.len() - 1] - t0) / dt + 1e-9).floor() as usize + 1;
    let grid: Vec<f64> = (0..count).map(|k| t0 + k as f64 * dt).collect();
    let mut out = vec![Vec::with_capacity(count); columns.len()];
    let mut seg = 0;
    for &tq in &grid {
        while seg + 2 < t.len() && t[seg + 1] < tq {
            seg += 1;
        }
        let u = ((tq - t[seg]) / (t[seg + 1] - t[seg])).clamp(0.0, 1.0);
        for (o, col) in out.iter_mut().zip(columns) {
            o.push(col[seg] + u * (col[seg + 1] - col[seg]));
        }
    }
    Ok((grid, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> Vec<String> {
        vec!["n".into(), "p".into()]
    }

    fn grid(n: usize) -> Vec<f64> {
        (0..n).map(|k| k as f64 * 1e-3).collect()
    }

    #[test]
    fn rejects_nan_with_its_place() {
        let mut x = vec![vec![0.0; 5], vec![0.0; 5]];
        x[1][3] = f64::NAN;
        let z = vec![vec![0.0; 5], vec![0.0; 5]];
        let e = Trajectory::new(axes(), grid(5), x, z.clone(), z).unwrap_err();
        assert!(e.to_string().contains("x_p") && e.to_string().contains("sample 3"), "{e}");
    }

    #[test]
    fn rejects_non_uniform_time_and_points_to_resample() {
        let mut t = grid(5);
        t[3] += 1e-5;
        let z = vec![vec![0.0; 5], vec![0.0; 5]];
        let e = Trajectory::new(axes(), t, z.clone(), z.clone(), z).unwrap_err();
        assert!(matches!(e, Error::NonUniformTime { index: 2, .. }), "{e}");
        assert!(e.to_string().contains("resample"));
    }

    #[test]
    fn rejects_decreasing_time_mismatch_and_too_few() {
        let z = vec![vec![0.0; 3], vec![0.0; 3]];
        let e = Trajectory::new(axes(), vec![0.0, 2e-3, 1e-3], z.clone(), z.clone(), z.clone())
            .unwrap_err();
        assert!(matches!(e, Error::TimeNotIncreasing { index: 2, .. }));
        let short = vec![vec![0.0; 2], vec![0.0; 3]];
        let e = Trajectory::new(axes(), grid(3), short, z.clone(), z.clone()).unwrap_err();
        assert!(matches!(e, Error::LengthMismatch { .. }), "{e}");
        let one = vec![vec![0.0; 1], vec![0.0; 1]];
        let e = Trajectory::new(axes(), grid(1), one.clone(), one.clone(), one).unwrap_err();
        assert!(matches!(e, Error::TooFewSamples { .. }));
        let t = Trajectory::new(axes(), grid(3), z.clone(), z.clone(), z.clone()).unwrap();
        let e = Demonstration::new(t, vec![vec![0.0; 3]]).unwrap_err();
        assert!(matches!(e, Error::CountMismatch { expected: 2, found: 1, .. }), "{e}");
        assert_eq!(e.to_string(), "1 f_<axis> channels (one per axis) given, 2 expected");
    }

    #[test]
    fn resample_is_linear_interpolation() {
        let t = vec![0.0, 0.0011, 0.0019, 0.0031];
        let c = vec![t.iter().map(|t| 2.0 * t + 1.0).collect::<Vec<_>>()];
        let (g, r) = resample(&t, &c, 1e-3).unwrap();
        assert_eq!(g.len(), 4);
        for (tq, v) in g.iter().zip(&r[0]) {
            assert!((v - (2.0 * tq + 1.0)).abs() < 1e-12);
        }
        assert!(check_uniform_time(&g).is_ok());
    }

    #[test]
    fn recompute_replaces_logged_derivatives() {
        let n = 200;
        let t = grid(n);
        let x: Vec<f64> = t.iter().map(|t| t * t).collect();
        let traj = Trajectory::new(
            vec!["n".into()],
            t.clone(),
            vec![x],
            vec![vec![9.0; n]],
            vec![vec![9.0; n]],
        )
        .unwrap();
        let logged = traj.clone().with_derivatives(DerivativeMode::Logged, &Default::default());
        assert_eq!(logged.unwrap().velocity(0)[10], 9.0);
        let re = traj.with_derivatives(DerivativeMode::Recompute, &Default::default()).unwrap();
        assert!((re.velocity(0)[100] - 2.0 * t[100]).abs() < 1e-9);
        assert!((re.acceleration(0)[5] - 2.0).abs() < 1e-6);
    }
}

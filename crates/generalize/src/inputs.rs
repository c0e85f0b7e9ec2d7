//! Policy inputs of Eq. 14: for axis i, `s_(i) = [x_i, ẋ_i, ẍ_i]` followed by the
//! coupling states of every other axis j (by default `[x_j, ẋ_j]`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::option_key::OptionKey;

/// A kinematic channel of one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Channel {
    /// Position x (m).
    Position,
    /// Velocity ẋ (m/s).
    Velocity,
    /// Acceleration ẍ (m/s²).
    Acceleration,
}

impl Channel {
    /// The column prefix of the demonstration schema (`x`, `v`, `a`).
    pub fn prefix(self) -> &'static str {
        match self {
            Self::Position => "x",
            Self::Velocity => "v",
            Self::Acceleration => "a",
        }
    }

    /// This channel's one of the three.
    #[inline]
    pub(crate) fn pick<T>(self, x: T, v: T, a: T) -> T {
        match self {
            Self::Position => x,
            Self::Velocity => v,
            Self::Acceleration => a,
        }
    }
}

/// Which states of the other axes enter an axis's input (Eq. 14's coupling states).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum Coupling {
    /// `x_j, ẋ_j` of every other axis j, as Eq. 14.
    #[default]
    Full,
    /// No coupling states: each axis sees only its own `[x_i, ẋ_i, ẍ_i]` (the
    /// "decoupled" ablation; Section 5.3.4 argues against it).
    None,
    /// The given channels of every other axis, in this order.
    Custom(Vec<Channel>),
}

impl Coupling {
    /// The channels taken from every other axis.
    pub fn channels(&self) -> Vec<Channel> {
        match self {
            Self::Full => vec![Channel::Position, Channel::Velocity],
            Self::None => Vec::new(),
            Self::Custom(c) => c.clone(),
        }
    }
}

impl std::str::FromStr for Coupling {
    type Err = Error;
    /// `full`, `none`, or a comma list of `x`, `v`, `a` (for example `x` or `x,v,a`).
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "full" => Ok(Self::Full),
            "none" => Ok(Self::None),
            _ => {
                let mut c = Vec::new();
                for part in s.split(',') {
                    let ch = match part.trim() {
                        "x" => Channel::Position,
                        "v" => Channel::Velocity,
                        "a" => Channel::Acceleration,
                        _ => {
                            return Err(Error::InvalidParameter {
                                name: OptionKey::Coupling.name(),
                                value: s.into(),
                                reason: "expected full, none, or a comma list of x, v, a".into(),
                            });
                        }
                    };
                    if c.contains(&ch) {
                        return Err(Error::InvalidParameter {
                            name: OptionKey::Coupling.name(),
                            value: s.into(),
                            reason: "a channel appears twice".into(),
                        });
                    }
                    c.push(ch);
                }
                Ok(Self::Custom(c))
            }
        }
    }
}

impl std::fmt::Display for Coupling {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Full => f.write_str("full"),
            Self::None => f.write_str("none"),
            Self::Custom(c) => {
                let names: Vec<&str> = c.iter().map(|c| c.prefix()).collect();
                f.write_str(&names.join(","))
            }
        }
    }
}

/// One entry of an input vector: a channel of an axis (axis index into the layout's axes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Slot {
    /// Axis index.
    pub axis: usize,
    /// Channel.
    pub channel: Channel,
}

/// The Eq. 14 input layout of every axis of a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputLayout {
    axes: Vec<String>,
    slots: Vec<Vec<Slot>>,
    coupling: Coupling,
}

/// Most inputs an axis policy may have (allocation-free prediction uses stack buffers).
pub const MAX_INPUTS: usize = 32;

impl InputLayout {
    /// The layout for `axes` with the given coupling: axis i's input is
    /// `[x_i, ẋ_i, ẍ_i]` then, for every other axis j in order, its coupling channels.
    pub fn new(axes: &[String], coupling: &Coupling) -> Result<Self> {
        let cc = coupling.channels();
        let mut slots = Vec::with_capacity(axes.len());
        for i in 0..axes.len() {
            let mut s = vec![
                Slot { axis: i, channel: Channel::Position },
                Slot { axis: i, channel: Channel::Velocity },
                Slot { axis: i, channel: Channel::Acceleration },
            ];
            for j in (0..axes.len()).filter(|&j| j != i) {
                s.extend(cc.iter().map(|&channel| Slot { axis: j, channel }));
            }
            if s.len() > MAX_INPUTS {
                return Err(Error::InvalidParameter {
                    name: OptionKey::Coupling.name(),
                    value: coupling.to_string(),
                    reason: format!(
                        "{} axes give {} inputs per axis, at most {MAX_INPUTS} are supported",
                        axes.len(),
                        s.len()
                    ),
                });
            }
            slots.push(s);
        }
        Ok(Self { axes: axes.to_vec(), slots, coupling: coupling.clone() })
    }

    /// Axis names.
    pub fn axes(&self) -> &[String] {
        &self.axes
    }
    /// The coupling the layout was built with.
    pub fn coupling(&self) -> &Coupling {
        &self.coupling
    }
    /// The slots of axis `i`'s input.
    pub fn slots(&self, i: usize) -> &[Slot] {
        &self.slots[i]
    }
    /// Number of inputs of axis `i`'s policy.
    pub fn n_inputs(&self, i: usize) -> usize {
        self.slots[i].len()
    }
    /// Input names of axis `i` (`x_n`, `v_n`, `a_n`, `x_p`, `v_p`, …).
    pub fn input_names(&self, i: usize) -> Vec<String> {
        self.slots[i]
            .iter()
            .map(|s| format!("{}_{}", s.channel.prefix(), self.axes[s.axis]))
            .collect()
    }

    /// Checks internal consistency (used on model files).
    pub(crate) fn validate(&self) -> std::result::Result<(), String> {
        if self.slots.len() != self.axes.len() || self.axes.is_empty() {
            return Err("layout: one slot list per axis is needed".into());
        }
        for s in &self.slots {
            if s.is_empty() || s.len() > MAX_INPUTS || s.iter().any(|s| s.axis >= self.axes.len()) {
                return Err("layout: slot out of range".into());
            }
        }
        Ok(())
    }

    /// Axis `i`'s inputs along a trajectory whose axis `k` is this layout's axis
    /// `map[k]`… given as `axis_of[layout axis] = trajectory axis index`. Row-major
    /// `len × n_inputs(i)`.
    pub(crate) fn rows_of(
        &self,
        i: usize,
        traj: &motion::Trajectory,
        axis_of: &[usize],
        out: &mut Vec<f64>,
    ) {
        let n = traj.len();
        let slots = &self.slots[i];
        out.reserve(n * slots.len());
        let cols: Vec<&[f64]> = slots
            .iter()
            .map(|s| {
                let a = axis_of[s.axis];
                s.channel.pick(traj.position(a), traj.velocity(a), traj.acceleration(a))
            })
            .collect();
        for k in 0..n {
            out.extend(cols.iter().map(|c| c[k]));
        }
    }

    /// Axis `i`'s input at one state (`x`, `v`, `a`: one value per layout axis) into `out`
    /// (`n_inputs(i)` values): the same slots as [`Self::inputs`] takes along a trajectory.
    #[inline]
    pub(crate) fn fill_state(&self, i: usize, x: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(&self.slots[i]) {
            *o = s.channel.pick(x, v, a)[s.axis];
        }
    }

    /// Maps this layout's axes onto `traj`'s axes by name; a missing axis is an error.
    pub fn axis_map(&self, traj_axes: &[String]) -> Result<Vec<usize>> {
        self.axes
            .iter()
            .map(|a| {
                traj_axes.iter().position(|b| b == a).ok_or_else(|| Error::MissingAxis {
                    axis: a.clone(),
                    needed: self.axes.join(", "),
                })
            })
            .collect()
    }

    /// Axis `i`'s Eq. 14 inputs along `traj` (row-major, `traj.len() × n_inputs(i)`).
    /// Axes are matched by name; extra axes of `traj` are ignored.
    pub fn inputs(&self, i: usize, traj: &motion::Trajectory) -> Result<InputMatrix> {
        let map = self.axis_map(traj.axes())?;
        let mut data = Vec::new();
        self.rows_of(i, traj, &map, &mut data);
        Ok(InputMatrix { rows: traj.len(), cols: self.n_inputs(i), data })
    }
}

/// A dense row-major matrix of policy inputs (one row per sample).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputMatrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns (inputs).
    pub cols: usize,
    /// `rows × cols` values, row-major.
    pub data: Vec<f64>,
}

impl InputMatrix {
    /// Row `k`.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.cols..(k + 1) * self.cols]
    }
    /// A faer view (row-major storage: row stride `cols`, column stride 1).
    pub fn as_mat(&self) -> faer::MatRef<'_, f64> {
        faer::MatRef::from_row_major_slice(&self.data, self.rows, self.cols)
    }
}

/// The Eq. 14 inputs of every axis of a desired trajectory, with its velocities and
/// accelerations as given (read it with the policy's derivative mode, see
/// [`crate::TaskPolicy::derivatives`]). `result[i]` is axis i's input matrix.
pub fn desired_inputs(
    layout: &InputLayout,
    desired: &motion::Trajectory,
) -> Result<Vec<InputMatrix>> {
    (0..layout.axes().len()).map(|i| layout.inputs(i, desired)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq14_layout_for_two_axes() {
        let axes = vec!["n".to_string(), "p".to_string()];
        let l = InputLayout::new(&axes, &Coupling::Full).unwrap();
        assert_eq!(l.input_names(0), ["x_n", "v_n", "a_n", "x_p", "v_p"]);
        assert_eq!(l.input_names(1), ["x_p", "v_p", "a_p", "x_n", "v_n"]);
        let d = InputLayout::new(&axes, &Coupling::None).unwrap();
        assert_eq!(d.input_names(1), ["x_p", "v_p", "a_p"]);
        let c: Coupling = "x".parse().unwrap();
        assert_eq!(
            InputLayout::new(&axes, &c).unwrap().input_names(0),
            ["x_n", "v_n", "a_n", "x_p"]
        );
        assert!("x,q".parse::<Coupling>().is_err());
        assert!("x,x".parse::<Coupling>().is_err());
    }

    #[test]
    fn inputs_follow_the_layout() {
        let axes = vec!["n".to_string(), "p".to_string()];
        let t: Vec<f64> = (0..4).map(|k| k as f64 * 1e-3).collect();
        let x = vec![vec![1.0, 2.0, 3.0, 4.0], vec![10.0, 20.0, 30.0, 40.0]];
        let v = vec![vec![0.1; 4], vec![0.2; 4]];
        let a = vec![vec![0.01; 4], vec![0.02; 4]];
        let traj = motion::Trajectory::new(axes.clone(), t, x, v, a).unwrap();
        let l = InputLayout::new(&axes, &Coupling::Full).unwrap();
        let m = l.inputs(1, &traj).unwrap();
        assert_eq!(m.row(2), [30.0, 0.2, 0.02, 3.0, 0.1]);
        let other = InputLayout::new(&["n".to_string(), "q".to_string()], &Coupling::Full).unwrap();
        assert!(matches!(other.inputs(0, &traj), Err(Error::MissingAxis { .. })));
    }
}

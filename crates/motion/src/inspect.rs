//! Checks of a set of demonstrations for data that are valid but suspicious: copies of
//! one recording, a robot that never moves, a force sensor that reads a constant, and
//! recordings at different sample rates.

use crate::trajectory::{Demonstration, TIME_UNIFORMITY_TOLERANCE};

/// A demonstration moves "not at all" when every axis's position range is at most this
/// fraction of the largest range of that axis over the set (or exactly zero when the set
/// has one demonstration).
pub const MOTIONLESS_FRACTION: f64 = 1e-3;

/// Something suspicious about a set of demonstrations. Demonstrations are counted from 1
/// in messages ("demonstration 2"), as every error of the workspace counts them.
#[derive(Clone, Debug, PartialEq)]
pub enum DataWarning {
    /// Two demonstrations hold the same positions and forces, sample for sample: the
    /// difference between them is zero, so they add nothing a method could learn from.
    Identical {
        /// 0-based index of the first.
        first: usize,
        /// 0-based index of the second.
        second: usize,
    },
    /// No axis moves (see [`MOTIONLESS_FRACTION`]).
    Motionless {
        /// 0-based index.
        demonstration: usize,
    },
    /// The force of one axis has the same value at every sample (a disconnected or
    /// saturated sensor, a column of zeros).
    ConstantForce {
        /// 0-based index.
        demonstration: usize,
        /// The axis.
        axis: String,
        /// The value.
        value: f64,
    },
    /// The sample step differs from the first demonstration's.
    MixedRates {
        /// 0-based index.
        demonstration: usize,
        /// Its step (s).
        dt: f64,
        /// The first demonstration's step (s).
        first_dt: f64,
    },
}

impl DataWarning {
    /// The warning in words, each demonstration called by `name(index)` (0-based): a
    /// program that read them from files passes their paths, so nothing has to rewrite the
    /// message. [`Display`](std::fmt::Display) calls them "demonstration 1", "demonstration 2", ….
    ///
    /// ```
    /// use forcegen_motion::DataWarning;
    /// let w = DataWarning::Motionless { demonstration: 1 };
    /// let files = ["a.csv", "b.csv"];
    /// assert!(w.describe(|k| files[k].to_string()).starts_with("b.csv: the robot does not move"));
    /// ```
    pub fn describe(&self, name: impl Fn(usize) -> String) -> String {
        match self {
            Self::Identical { first, second } => format!(
                "{} is identical to {} (same positions and forces at every sample): a copy \
                 adds no information, and the difference set of GWDL and DLWR is zero for the \
                 pair",
                name(*second),
                name(*first)
            ),
            Self::Motionless { demonstration } => format!(
                "{}: the robot does not move (every axis stays within {} of the range the \
                 others cover); the policy learns nothing about motion from it",
                name(*demonstration),
                MOTIONLESS_FRACTION
            ),
            Self::ConstantForce { demonstration, axis, value } => format!(
                "{}: the force of axis `{axis}` is {value} at every sample (is the sensor \
                 connected?)",
                name(*demonstration)
            ),
            Self::MixedRates { demonstration, dt, first_dt } => format!(
                "{}: sampled every {dt} s ({} Hz), {} every {first_dt} s ({} Hz); resample \
                 them onto one rate before aligning (`--rate {}` on the command line, \
                 `ReadOptions::resample` in the library)",
                name(*demonstration),
                rate_hz(*dt),
                name(0),
                rate_hz(*first_dt),
                rate_hz(*first_dt)
            ),
        }
    }
}

/// A sample step's rate in Hz to a millionth of a hertz: a mean step of 0.0010000000000000002
/// s is "1000 Hz", not "999.9999999999998 Hz".
fn rate_hz(dt: f64) -> f64 {
    (1e6 / dt).round() / 1e6
}

impl std::fmt::Display for DataWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.describe(|k| format!("demonstration {}", k + 1)))
    }
}

fn range(x: &[f64]) -> f64 {
    let (lo, hi) =
        x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    hi - lo
}

/// The suspicious things about `demos`, in a fixed order: identical pairs, motionless
/// demonstrations, constant forces, then sample rates. An empty list says nothing was
/// found. Demonstrations with different axes are compared on their positions only where
/// the axes agree (the alignment refuses different axes with its own error).
pub fn inspect_demonstrations(demos: &[Demonstration]) -> Vec<DataWarning> {
    let mut out = Vec::new();
    for (j, b) in demos.iter().enumerate() {
        if let Some(i) = demos[..j].iter().position(|a| same_recording(a, b)) {
            out.push(DataWarning::Identical { first: i, second: j });
        }
    }
    let axes = demos.first().map_or(0, |d| d.axes().len());
    let widest: Vec<f64> = (0..axes)
        .map(|i| {
            demos
                .iter()
                .filter(|d| d.axes().len() == axes)
                .map(|d| range(d.trajectory().position(i)))
                .fold(0.0, f64::max)
        })
        .collect();
    for (k, d) in demos.iter().enumerate() {
        let n_axes = d.axes().len();
        let still = (0..n_axes).all(|i| {
            let r = range(d.trajectory().position(i));
            let w = if n_axes == axes { widest[i] } else { r };
            r == 0.0 || (demos.len() > 1 && r <= MOTIONLESS_FRACTION * w)
        });
        if still {
            out.push(DataWarning::Motionless { demonstration: k });
        }
    }
    for (k, d) in demos.iter().enumerate() {
        for (i, axis) in d.axes().iter().enumerate() {
            let f = d.force(i);
            if range(f) == 0.0 {
                out.push(DataWarning::ConstantForce {
                    demonstration: k,
                    axis: axis.clone(),
                    value: f[0],
                });
            }
        }
    }
    if let Some(first) = demos.first() {
        let first_dt = first.dt();
        for (k, d) in demos.iter().enumerate().skip(1) {
            if (d.dt() / first_dt - 1.0).abs() > TIME_UNIFORMITY_TOLERANCE {
                out.push(DataWarning::MixedRates { demonstration: k, dt: d.dt(), first_dt });
            }
        }
    }
    out
}

fn same_recording(a: &Demonstration, b: &Demonstration) -> bool {
    a.len() == b.len()
        && a.axes() == b.axes()
        && (0..a.axes().len()).all(|i| {
            a.trajectory().position(i) == b.trajectory().position(i) && a.force(i) == b.force(i)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trajectory;

    fn demo(n: usize, dt: f64, scale: f64, force: impl Fn(f64) -> f64) -> Demonstration {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let x: Vec<f64> = t.iter().map(|t| scale * t.sin()).collect();
        let f: Vec<f64> = t.iter().map(|&t| force(t)).collect();
        let z = vec![0.0; n];
        let tr = Trajectory::new(vec!["n".into()], t, vec![x], vec![z.clone()], vec![z]).unwrap();
        Demonstration::new(tr, vec![f]).unwrap()
    }

    #[test]
    fn a_clean_set_has_no_warnings() {
        let demos = [demo(100, 1e-3, 1.0, |t| t), demo(120, 1e-3, 1.1, |t| 2.0 * t)];
        assert!(inspect_demonstrations(&demos).is_empty());
    }

    #[test]
    fn each_suspicious_case_is_named() {
        let demos = [
            demo(100, 1e-3, 1.0, |t| t),
            demo(100, 1e-3, 1.0, |t| t),
            demo(100, 1e-3, 1e-5, |t| t),
            demo(100, 1e-3, 1.0, |_| 0.0),
            demo(50, 2e-3, 1.0, |t| t),
        ];
        let w = inspect_demonstrations(&demos);
        assert_eq!(
            w,
            [
                DataWarning::Identical { first: 0, second: 1 },
                DataWarning::Motionless { demonstration: 2 },
                DataWarning::ConstantForce { demonstration: 3, axis: "n".into(), value: 0.0 },
                DataWarning::MixedRates { demonstration: 4, dt: 2e-3, first_dt: 1e-3 },
            ]
        );
        let text: Vec<String> = w.iter().map(ToString::to_string).collect();
        assert!(text[0].contains("demonstration 2 is identical to demonstration 1"), "{}", text[0]);
        assert!(text[1].contains("demonstration 3") && text[1].contains("does not move"));
        assert!(text[2].contains("axis `n`") && text[2].contains("every sample"));
        assert!(text[3].contains("(500 Hz)") && text[3].contains("`--rate 1000`"), "{}", text[3]);
    }

    #[test]
    fn one_still_demonstration_alone_is_motionless_only_when_exactly_still() {
        assert!(inspect_demonstrations(&[demo(100, 1e-3, 1e-5, |t| t)]).is_empty());
        assert_eq!(
            inspect_demonstrations(&[demo(100, 1e-3, 0.0, |t| t)]),
            [DataWarning::Motionless { demonstration: 0 }]
        );
    }
}

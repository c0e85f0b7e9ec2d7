//! The test cases of the paper's Section 5.3 as data, and their desired trajectories.

use motion::{SavitzkyGolay, Trajectory};
use serde::Serialize;

use crate::error::{Error, Result};

/// A test case: per-axis scale factors applied to the reference demonstration's measured
/// positions (axis order n, p).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestCase {
    /// Name in the tables (`TC1`, `M3`, …).
    pub name: &'static str,
    /// Other names under which the same trajectory is reported (M1 is TC1).
    pub aliases: &'static [&'static str],
    /// Scale of the normal (depth) positions.
    pub scale_n: f64,
    /// Scale of the parallel (stroke) positions.
    pub scale_p: f64,
    /// What the case tests.
    pub purpose: &'static str,
}

/// TC0–TC3 (Sections 5.3.1–5.3.3, TC0 a sanity case) and M2–M4 (Section 5.3.5);
/// M1 is TC1's trajectory, computed once and reported under both names.
pub const CASES: &[TestCase] = &[
    TestCase {
        name: "TC0",
        aliases: &[],
        scale_n: 1.0,
        scale_p: 1.0,
        purpose: "demonstration 3 itself (no generalization needed)",
    },
    TestCase {
        name: "TC1",
        aliases: &["M1"],
        scale_n: 0.8,
        scale_p: 1.0,
        purpose: "interpolation to a new normal motion",
    },
    TestCase {
        name: "TC2",
        aliases: &[],
        scale_n: 1.3,
        scale_p: 1.0,
        purpose: "extrapolation to a new normal motion",
    },
    TestCase {
        name: "TC3",
        aliases: &[],
        scale_n: 0.8,
        scale_p: 1.2,
        purpose: "interpolation in n, extrapolation in p",
    },
    TestCase {
        name: "M2",
        aliases: &[],
        scale_n: 0.9,
        scale_p: 1.0,
        purpose: "interpolation (Fig. 7)",
    },
    TestCase {
        name: "M3",
        aliases: &[],
        scale_n: 1.1,
        scale_p: 1.0,
        purpose: "extrapolation (Fig. 7)",
    },
    TestCase {
        name: "M4",
        aliases: &[],
        scale_n: 1.4,
        scale_p: 1.0,
        purpose: "extrapolation (Fig. 7)",
    },
];

/// The case called `name`, looking through aliases too.
pub fn case(name: &str) -> Option<&'static TestCase> {
    CASES.iter().find(|c| c.name == name || c.aliases.contains(&name))
}

/// The desired trajectory of `case`: the reference's positions scaled per axis, then
/// smoothed by the Savitzky–Golay fit that also gives their velocities and
/// accelerations. `reference_t` and `reference_x[axis]` are the reference
/// demonstration's sample times and measured positions (axes n, p).
pub fn desired_trajectory(
    case: &TestCase,
    axes: &[String],
    reference_t: &[f64],
    reference_x: &[Vec<f64>],
    sg: &SavitzkyGolay,
) -> Result<Trajectory> {
    if reference_x.len() != 2 || axes.len() != 2 {
        return Err(Error::AxisCount { found: reference_x.len() });
    }
    let dt = motion::check_uniform_time(reference_t)?;
    let scales = [case.scale_n, case.scale_p];
    let mut x = Vec::with_capacity(2);
    let mut v = Vec::with_capacity(2);
    let mut a = Vec::with_capacity(2);
    for (xi, s) in reference_x.iter().zip(scales) {
        let scaled: Vec<f64> = xi.iter().map(|p| s * p).collect();
        x.push(sg.derivative(&scaled, dt, 0)?);
        v.push(sg.derivative(&scaled, dt, 1)?);
        a.push(sg.derivative(&scaled, dt, 2)?);
    }
    Ok(Trajectory::new(axes.to_vec(), reference_t.to_vec(), x, v, a)?)
}

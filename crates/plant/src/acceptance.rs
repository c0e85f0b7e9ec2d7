//! The acceptance checks of a set of three demonstrations (docs/plant.md#measured-on-our-code, Acceptance).

use serde::{Deserialize, Serialize};

use crate::demonstrator::DemoSpec;
use crate::plant::Recording;
use crate::{AXIS_N, AXIS_P};

/// What one demonstration realized (true state and actor force).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoSummary {
    /// 1-based demonstration number.
    pub index: u32,
    /// Mean true x_n (m) over the stroke segment of the plan.
    pub stroke_depth: f64,
    /// True x_p (m) at the last sample.
    pub stroke_length: f64,
    /// Peak |f_a| (N) per axis [n, p].
    pub peak_force: [f64; 2],
    /// Peak speed ‖v‖ (m/s) over both axes.
    pub peak_speed: f64,
}

/// One named check with its outcome and the numbers behind it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// What is checked.
    pub name: String,
    /// Whether it holds.
    pub passed: bool,
    /// The numbers.
    pub detail: String,
}

/// The acceptance of a demonstration set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AcceptanceReport {
    /// Per demonstration.
    pub demos: Vec<DemoSummary>,
    /// Every check.
    pub checks: Vec<Check>,
}

impl AcceptanceReport {
    /// True when every check holds.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }
}

impl std::fmt::Display for AcceptanceReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for d in &self.demos {
            writeln!(
                f,
                "demo {}: depth {:.2} mm, length {:.2} mm, peak |f_a| {:.2} N (n) {:.2} N (p), \
                 peak speed {:.2} mm/s",
                d.index,
                d.stroke_depth * 1e3,
                d.stroke_length * 1e3,
                d.peak_force[0],
                d.peak_force[1],
                d.peak_speed * 1e3
            )?;
        }
        for c in &self.checks {
            writeln!(f, "[{}] {}: {}", if c.passed { "ok" } else { "FAIL" }, c.name, c.detail)?;
        }
        Ok(())
    }
}

fn summarize(rec: &Recording, spec: &DemoSpec) -> DemoSummary {
    let (a, b) = spec.stroke_window();
    let x = &rec.truth.x;
    let (mut sum, mut count) = (0.0, 0usize);
    for (k, &t) in rec.t.iter().enumerate() {
        if t >= a - 1e-9 && t <= b + 1e-9 {
            sum += x[AXIS_N][k];
            count += 1;
        }
    }
    let peak = |c: &[f64]| c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let peak_speed = rec.truth.v[AXIS_N]
        .iter()
        .zip(&rec.truth.v[AXIS_P])
        .fold(0.0f64, |m, (a, b)| m.max((a * a + b * b).sqrt()));
    DemoSummary {
        index: spec.index,
        stroke_depth: if count > 0 { sum / count as f64 } else { f64::NAN },
        stroke_length: x[AXIS_P].last().copied().unwrap_or(f64::NAN),
        peak_force: [peak(&rec.truth.f_a[AXIS_N]), peak(&rec.truth.f_a[AXIS_P])],
        peak_speed,
    }
}

/// The acceptance checks of docs/plant.md#measured-on-our-code on three demonstrations: stroke depths ordered 1 < 2 < 3,
/// (max − min)/max ≥ 25 %, 0.8·max ≥ min, peak |f_a| within 2–40 N on each axis, peak
/// speed ≤ 33 mm/s.
pub fn acceptance(recordings: &[Recording; 3], specs: &[DemoSpec; 3]) -> AcceptanceReport {
    let demos: Vec<DemoSummary> =
        recordings.iter().zip(specs).map(|(r, s)| summarize(r, s)).collect();
    let d: Vec<f64> = demos.iter().map(|s| s.stroke_depth).collect();
    let (lo, hi) = (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]));
    let mm = |v: f64| format!("{:.3} mm", v * 1e3);
    let mut checks = vec![
        Check {
            name: "stroke depths ordered 1 < 2 < 3".into(),
            passed: d[0] < d[1] && d[1] < d[2],
            detail: format!("{}, {}, {}", mm(d[0]), mm(d[1]), mm(d[2])),
        },
        Check {
            name: "depth spread (max - min)/max >= 25 %".into(),
            passed: (hi - lo) / hi >= 0.25,
            detail: format!("{:.1} %", 100.0 * (hi - lo) / hi),
        },
        Check {
            name: "0.8 max >= min (test case 1 interpolates)".into(),
            passed: 0.8 * hi >= lo,
            detail: format!("0.8 max = {}, min = {}", mm(0.8 * hi), mm(lo)),
        },
    ];
    for s in &demos {
        for (axis, name) in [(AXIS_N, "n"), (AXIS_P, "p")] {
            let f = s.peak_force[axis];
            checks.push(Check {
                name: format!("demo {}: peak |f_a| on axis {name} within 2-40 N", s.index),
                passed: (2.0..=40.0).contains(&f),
                detail: format!("{f:.3} N"),
            });
        }
        checks.push(Check {
            name: format!("demo {}: peak speed <= 33 mm/s", s.index),
            passed: s.peak_speed <= 33e-3,
            detail: format!("{:.3} mm/s", s.peak_speed * 1e3),
        });
    }
    AcceptanceReport { demos, checks }
}

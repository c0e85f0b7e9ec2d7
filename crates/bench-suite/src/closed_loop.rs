//! The closed-loop table: every learned row's force profile, and the ORACLE's, used as the
//! feedforward of a PD loop on the measured state (`plant::Plant::execute_closed_loop`,
//! the standard gains of `plant::PdGains::standard`), beside PD feedback alone. Per case
//! and row: Eq. 16, the RMS and peak feedback force per axis and the feedforward's share
//! of the total force, with ideal sensors and with the noisy runs of Table 1's seeds.

use plant::{ActuatorForces, ExecOptions, FeedbackReference, PdGains, Plant};
use rayon::prelude::*;
use serde::Serialize;

use crate::cases::TestCase;
use crate::error::Result;
use crate::report::Summary;
use crate::rows::Row;
use crate::run::SetResult;
use crate::score::tracking_error;
use crate::text::{csv_number as num, sci};

/// The feedforward rows of the closed-loop table, in order; PD alone comes first.
pub const FEEDFORWARD_ROWS: [Row; 6] =
    [Row::Lwr, Row::Dlwr, Row::Lwpr, Row::Gwdl, Row::Lr, Row::Oracle];

/// A row of the closed-loop table: PD alone, or a Table 1 row's profile plus PD.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ClosedLoopRow {
    /// PD feedback with no feedforward.
    PdOnly,
    /// The row's open-loop profile as feedforward, plus PD.
    WithPd(Row),
}

impl ClosedLoopRow {
    /// The name in the tables (`PD`, `LWR + PD`, …).
    pub fn name(self) -> String {
        match self {
            Self::PdOnly => "PD".into(),
            Self::WithPd(r) => format!("{} + PD", r.name()),
        }
    }
}

/// Figures of one closed-loop execution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClosedLoopScores {
    /// Eq. 16 on axis n (m²), on the measured positions.
    pub e_n: f64,
    /// Eq. 16 on axis p (m²).
    pub e_p: f64,
    /// RMS of the feedback force per axis (N).
    pub feedback_rms: [f64; 2],
    /// Peak |feedback force| per axis (N).
    pub feedback_peak: [f64; 2],
    /// The feedforward's share of the total force per axis,
    /// `Σ|f_ff| / (Σ|f_ff| + Σ|f_fb|)`: 0 for PD alone, 1 when no feedback acted.
    pub feedforward_share: [f64; 2],
}

/// Median, min and max over the noisy runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosedLoopNoisy {
    /// Number of runs.
    pub runs: usize,
    /// E_n (m²).
    pub e_n: Summary,
    /// E_p (m²).
    pub e_p: Summary,
    /// RMS feedback force on n, p (N).
    pub feedback_rms: [Summary; 2],
    /// Peak feedback force on n, p (N).
    pub feedback_peak: [Summary; 2],
    /// Feedforward share on n, p.
    pub feedforward_share: [Summary; 2],
}

impl ClosedLoopScores {
    /// E_n, E_p, then the feedback RMS, the feedback peak and the feedforward share of
    /// each axis: the order of the tables' columns.
    fn columns(&self) -> [f64; 8] {
        [
            self.e_n,
            self.e_p,
            self.feedback_rms[0],
            self.feedback_rms[1],
            self.feedback_peak[0],
            self.feedback_peak[1],
            self.feedforward_share[0],
            self.feedforward_share[1],
        ]
    }
}

/// The Markdown cells of [`ClosedLoopScores::columns`]: E in scientific notation, the
/// forces and shares with three decimals.
fn markdown_columns(v: [f64; 8]) -> String {
    format!(
        "{} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3}",
        sci(v[0]),
        sci(v[1]),
        v[2],
        v[3],
        v[4],
        v[5],
        v[6],
        v[7]
    )
}

impl ClosedLoopNoisy {
    /// The medians, in the order of [`ClosedLoopScores::columns`].
    fn median_columns(&self) -> [f64; 8] {
        [
            self.e_n.median,
            self.e_p.median,
            self.feedback_rms[0].median,
            self.feedback_rms[1].median,
            self.feedback_peak[0].median,
            self.feedback_peak[1].median,
            self.feedforward_share[0].median,
            self.feedforward_share[1].median,
        ]
    }

    fn of(runs: &[ClosedLoopScores]) -> Option<Self> {
        let pick = |f: &dyn Fn(&ClosedLoopScores) -> f64| {
            Summary::of(&runs.iter().map(f).collect::<Vec<_>>())
        };
        let pair = |f: &dyn Fn(&ClosedLoopScores, usize) -> f64| -> Option<[Summary; 2]> {
            Some([pick(&|s| f(s, 0))?, pick(&|s| f(s, 1))?])
        };
        Some(Self {
            runs: runs.len(),
            e_n: pick(&|s| s.e_n)?,
            e_p: pick(&|s| s.e_p)?,
            feedback_rms: pair(&|s, a| s.feedback_rms[a])?,
            feedback_peak: pair(&|s, a| s.feedback_peak[a])?,
            feedforward_share: pair(&|s, a| s.feedforward_share[a])?,
        })
    }
}

/// One case × row of the closed-loop table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosedLoopRecord {
    /// Test case name.
    pub case: &'static str,
    /// Row name.
    pub row: String,
    /// Ideal sensors.
    pub ideal: ClosedLoopScores,
    /// The noisy runs (seeds 30000 + r), when any were made.
    pub noisy: Option<ClosedLoopNoisy>,
    /// The same feedforward open loop with ideal sensors (Table 1's E_n, E_p); absent for
    /// PD alone.
    pub open_loop: Option<[f64; 2]>,
}

/// The closed-loop table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosedLoopTable {
    /// The gain rule's closed-loop bandwidth (Hz).
    pub bandwidth_hz: f64,
    /// The gain rule's damping ratio.
    pub damping_ratio: f64,
    /// The gains used on every row.
    pub gains: PdGains,
    /// Noisy runs per case and row.
    pub noisy_runs: u32,
    /// Every case × row, cases in Table 1's order, rows PD first.
    pub records: Vec<ClosedLoopRecord>,
    /// Per case the ideal executions, for the figures (not serialized).
    #[serde(skip)]
    pub traces: Vec<CaseTraces>,
}

/// One row's ideal execution: the row, measured positions (m) and feedback force (N) per
/// axis.
pub type RowTrace = (ClosedLoopRow, [Vec<f64>; 2], [Vec<f64>; 2]);

/// The ideal-sensor executions of one case, for its figure.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseTraces {
    /// The case.
    pub case: TestCase,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Desired positions per axis (m).
    pub desired: [Vec<f64>; 2],
    /// Per row: its name, measured positions (m) and feedback force (N) per axis.
    pub rows: Vec<RowTrace>,
}

fn rms(f: &[f64]) -> f64 {
    if f.is_empty() {
        return 0.0;
    }
    (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt()
}

fn share(ff: &[f64], fb: &[f64]) -> f64 {
    let a: f64 = ff.iter().map(|v| v.abs()).sum();
    let b: f64 = fb.iter().map(|v| v.abs()).sum();
    if a + b == 0.0 { 1.0 } else { a / (a + b) }
}

/// Runs the closed-loop table on `set` (its desired trajectories and open-loop profiles):
/// every case × [`ClosedLoopRow`] with ideal sensors and `noisy_runs` noisy runs, the
/// gains [`PdGains::standard`] of the plant's device.
pub fn closed_loop_table(
    plant: &Plant,
    set: &SetResult,
    noisy_runs: u32,
) -> Result<ClosedLoopTable> {
    let device = &plant.params().device;
    let gains = PdGains::standard(device)?;
    let dt = device.dt;
    let rows: Vec<ClosedLoopRow> = std::iter::once(ClosedLoopRow::PdOnly)
        .chain(FEEDFORWARD_ROWS.iter().map(|r| ClosedLoopRow::WithPd(*r)))
        .collect();
    let references: Vec<FeedbackReference> =
        set.desired.iter().map(|d| plant.feedback_reference(d)).collect::<Result<_, _>>()?;
    let feedforward =
        |c: usize, row: ClosedLoopRow| -> Result<(ActuatorForces, Option<[f64; 2]>)> {
            let len = set.desired[c].len();
            match row {
                ClosedLoopRow::PdOnly => {
                    Ok((ActuatorForces::new(dt, [vec![0.0; len], vec![0.0; len]])?, None))
                }
                ClosedLoopRow::WithPd(r) => {
                    let cell = set.cell(c, r)?;
                    Ok((
                        ActuatorForces::new(dt, cell.profile.force.clone())?,
                        Some([cell.ideal.e_n, cell.ideal.e_p]),
                    ))
                }
            }
        };
    // One execution of (case, row): its scores, and the measured positions and feedback.
    let execute = |c: usize, ff: &ActuatorForces, run: Option<u32>| -> Result<Kept> {
        let opts = match run {
            None => ExecOptions { ideal_sensors: true, ..Default::default() },
            Some(r) => ExecOptions {
                seed: plant::EXECUTION_SEED_BASE + u64::from(r),
                ..Default::default()
            },
        };
        let out = plant.execute_closed_loop(ff, &references[c], &gains, &opts)?;
        let d = &set.desired[c];
        let x = out.recording.measured.x;
        let fb = out.feedback;
        let scores = ClosedLoopScores {
            e_n: tracking_error(d.position(0), &x[0])?,
            e_p: tracking_error(d.position(1), &x[1])?,
            feedback_rms: [rms(&fb[0]), rms(&fb[1])],
            feedback_peak: std::array::from_fn(|a| {
                fb[a].iter().fold(0.0f64, |m, v| m.max(v.abs()))
            }),
            feedforward_share: std::array::from_fn(|a| share(&ff.f[a], &fb[a])),
        };
        Ok((scores, x, fb))
    };
    type Kept = (ClosedLoopScores, [Vec<f64>; 2], [Vec<f64>; 2]);
    let jobs: Vec<(usize, ClosedLoopRow)> =
        (0..set.desired.len()).flat_map(|c| rows.iter().map(move |r| (c, *r))).collect();
    // Per job: the ideal execution (kept for the figures) and the noisy runs' scores.
    let done: Vec<(Kept, Vec<ClosedLoopScores>)> = jobs
        .par_iter()
        .map(|&(c, row)| {
            let (ff, _) = feedforward(c, row)?;
            let (ideal, noisy) = rayon::join(
                || execute(c, &ff, None),
                || {
                    (0..noisy_runs)
                        .into_par_iter()
                        .map(|r| execute(c, &ff, Some(r)).map(|(s, _, _)| s))
                        .collect::<Result<Vec<_>>>()
                },
            );
            Ok((ideal?, noisy?))
        })
        .collect::<Result<_>>()?;

    let mut done = done.into_iter();
    let mut records = Vec::with_capacity(set.desired.len() * rows.len());
    let mut traces = Vec::with_capacity(set.desired.len());
    for (c, case) in set.cases.iter().enumerate() {
        let d = &set.desired[c];
        let mut trace = CaseTraces {
            case: case.clone(),
            t: d.t().to_vec(),
            desired: [d.position(0).to_vec(), d.position(1).to_vec()],
            rows: Vec::with_capacity(rows.len()),
        };
        for (&row, ((ideal, x, fb), noisy)) in rows.iter().zip(done.by_ref()) {
            trace.rows.push((row, x, fb));
            records.push(ClosedLoopRecord {
                case: case.name,
                row: row.name(),
                ideal,
                noisy: ClosedLoopNoisy::of(&noisy),
                open_loop: feedforward(c, row)?.1,
            });
        }
        traces.push(trace);
    }
    Ok(ClosedLoopTable {
        bandwidth_hz: plant::FEEDBACK_BANDWIDTH_HZ,
        damping_ratio: plant::FEEDBACK_DAMPING_RATIO,
        gains,
        noisy_runs,
        records,
        traces,
    })
}

impl ClosedLoopTable {
    /// The JSON form (pretty-printed, fixed field order).
    pub fn to_json(&self) -> String {
        crate::text::pretty_json(self)
    }

    /// The CSV form: one line per case × row, ideal figures then the noisy medians.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "case,row,e_n,e_p,feedback_rms_n,feedback_rms_p,feedback_peak_n,feedback_peak_p,\
             feedforward_share_n,feedforward_share_p,open_loop_e_n,open_loop_e_p,noisy_runs,\
             noisy_e_n_median,noisy_e_p_median,noisy_feedback_rms_n_median,\
             noisy_feedback_rms_p_median,noisy_feedback_peak_n_median,\
             noisy_feedback_peak_p_median,noisy_feedforward_share_n_median,\
             noisy_feedforward_share_p_median\n",
        );
        for r in &self.records {
            let s = &r.ideal;
            let (ol_n, ol_p) = r.open_loop.map_or((f64::NAN, f64::NAN), |e| (e[0], e[1]));
            let noisy = r.noisy.as_ref().map_or([f64::NAN; 8], ClosedLoopNoisy::median_columns);
            let mut fields = vec![r.case.to_string(), r.row.clone()];
            fields.extend(s.columns().map(num));
            fields.extend([ol_n, ol_p].map(num));
            fields.push(r.noisy.as_ref().map_or(0, |n| n.runs).to_string());
            fields.extend(noisy.into_iter().map(num));
            out.push_str(&fields.join(","));
            out.push('\n');
        }
        out
    }

    /// The Markdown form: the gains, then one table with ideal sensors and one with the
    /// noisy runs' medians.
    pub fn to_markdown(&self) -> String {
        let g = &self.gains;
        let mut out = format!(
            "# Closed loop: feedforward + PD on the measured state\n\n\
             Gains (the same for every row and axis): closed-loop bandwidth {} Hz, damping \
             ratio {} on the device's mass: K_p = M·ω² − K = {:.1} N/m, K_d = 2ζ·M·ω − D = \
             {:.1} N·s/m. E is Eq. 16 on the measured positions (m²); feedback RMS and peak \
             in N; share = Σ|f_ff| / (Σ|f_ff| + Σ|f_fb|) per axis; open-loop E is Table 1's \
             (the same feedforward without feedback, ideal sensors).\n\n",
            self.bandwidth_hz, self.damping_ratio, g.kp[0], g.kd[0]
        );
        out.push_str("## Ideal sensors\n\n");
        out.push_str(&self.ideal_markdown());
        if self.noisy_runs > 0 {
            out.push_str(&format!(
                "\n## Sensors in the loop ({} runs, seeds 30000 + r; medians)\n\n",
                self.noisy_runs
            ));
            out.push_str(
                "| Case | Row | E_n | E_p | fb RMS n | fb RMS p | fb peak n | fb peak p | share n | share p |\n\
                 |---|---|---|---|---|---|---|---|---|---|\n",
            );
            for r in &self.records {
                if let Some(n) = &r.noisy {
                    out.push_str(&format!(
                        "| {} | {} | {} |\n",
                        r.case,
                        r.row,
                        markdown_columns(n.median_columns())
                    ));
                }
            }
        }
        out
    }

    /// The ideal-sensor table alone (Markdown).
    pub fn ideal_markdown(&self) -> String {
        let mut out = String::from(
            "| Case | Row | E_n | E_p | fb RMS n | fb RMS p | fb peak n | fb peak p | share n | share p | open-loop E_n | open-loop E_p |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &self.records {
            let s = &r.ideal;
            let (ol_n, ol_p) =
                r.open_loop.map_or(("–".into(), "–".into()), |e| (sci(e[0]), sci(e[1])));
            out.push_str(&format!(
                "| {} | {} | {} | {ol_n} | {ol_p} |\n",
                r.case,
                r.row,
                markdown_columns(s.columns())
            ));
        }
        out
    }
}

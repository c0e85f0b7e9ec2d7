//! The benchmark's report as data: records per case × row with their diagnostics, the
//! recorded choices, the claims on the paper's table and on ours, the Eq. 15 table, a
//! demonstration-set sweep and provenance. `crate::render` writes it as Markdown, CSV and
//! JSON.

use serde::Serialize;

use crate::cases::CASES;
use crate::claims::{
    CLAIMS, ClaimQuantity, ClaimResult, ClaimTable, ErrorTable, Evidence, evaluate_claims,
};
use crate::diagnostics::Diagnostics;
use crate::paper::{PAPER_TABLE1, PaperEntry, paper_value};
use crate::rows::{ROWS, Row};
use crate::run::{SetResult, SuiteConfig};
use crate::score::{Scores, tracking_error};

/// Median, minimum and maximum of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl Summary {
    /// The summary of `values`; `None` when empty.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Some(Self { median, min: v[0], max: v[n - 1] })
    }
}

/// Summaries of the noisy runs of one cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoisySummary {
    /// Number of runs.
    pub runs: usize,
    /// E_n (m²).
    pub e_n: Summary,
    /// E_p (m²).
    pub e_p: Summary,
    /// Force RMSE on n (N).
    pub force_rmse_n: Summary,
    /// Force RMSE on p (N).
    pub force_rmse_p: Summary,
    /// Final depth error (mm).
    pub final_depth_error_mm: Summary,
    /// Final stroke error (mm).
    pub final_stroke_error_mm: Summary,
}

impl NoisySummary {
    fn of(runs: &[Scores]) -> Option<Self> {
        let pick = |f: fn(&Scores) -> f64| Summary::of(&runs.iter().map(f).collect::<Vec<_>>());
        Some(Self {
            runs: runs.len(),
            e_n: pick(|s| s.e_n)?,
            e_p: pick(|s| s.e_p)?,
            force_rmse_n: pick(|s| s.force_rmse_n)?,
            force_rmse_p: pick(|s| s.force_rmse_p)?,
            final_depth_error_mm: pick(|s| s.final_depth_error_mm)?,
            final_stroke_error_mm: pick(|s| s.final_stroke_error_mm)?,
        })
    }
}

/// The paper's values for a cell, when Table 1 has them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperCell {
    /// E_n as printed.
    pub e_n: f64,
    /// E_p as printed.
    pub e_p: f64,
}

/// One case × row of the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Record {
    /// Test case name.
    pub case: &'static str,
    /// Other names of the case.
    pub aliases: &'static [&'static str],
    /// Row name.
    pub row: &'static str,
    /// Whether the row is one of the paper's four methods.
    pub paper_method: bool,
    /// Scores with ideal sensors.
    pub ideal: Scores,
    /// Noisy runs, when any were made.
    pub noisy: Option<NoisySummary>,
    /// Queries flagged as far from the demonstrations (n, p).
    pub flagged: [usize; 2],
    /// Samples clamped to the force limit (n, p).
    pub clamped: [usize; 2],
    /// The paper's values.
    pub paper: Option<PaperCell>,
    /// For a sensitivity row, the paper column it varies.
    pub sensitivity_of: Option<&'static str>,
    /// Diagnostics of the ideal execution.
    pub diagnostics: Diagnostics,
}

/// The sweep over demonstration sets: distributions of the ideal-sensor figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// Sets generated (1 … N; set 0, the fixtures, is the main table).
    pub sets: u32,
    /// Sets that failed the plant's acceptance checks (reported, still scored).
    pub rejected: Vec<u32>,
    /// Per case × row, the distributions over the fixtures and every set.
    pub cells: Vec<SweepCell>,
    /// Per claim, in how many sets (fixtures included) it held on the primary rows.
    pub claims: Vec<SweepClaim>,
}

/// One case × row of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepCell {
    /// Test case.
    pub case: &'static str,
    /// Row.
    pub row: &'static str,
    /// E_n over the sets (m²).
    pub e_n: Summary,
    /// E_p over the sets (m²).
    pub e_p: Summary,
}

/// How often a claim held over the sets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepClaim {
    /// Claim identifier.
    pub id: &'static str,
    /// Sets in which it held.
    pub held: u32,
    /// Sets evaluated.
    pub of: u32,
}

/// Where the numbers come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    /// Version of the bench-suite crate.
    pub crate_version: &'static str,
    /// `git rev-parse HEAD` of the checkout, as given by the caller.
    pub git_commit: String,
    /// `rustc --version`, as given by the caller.
    pub rustc: String,
    /// Target architecture and OS.
    pub target: String,
    /// Fixture files and their SHA-256.
    pub fixtures: Vec<(String, String)>,
    /// Seeds of the demonstrations and executions.
    pub seeds: Seeds,
    /// The full configuration: plant parameters and every method's hyperparameters.
    pub config: SuiteConfig,
}

/// Every seed the run used.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Seeds {
    /// Seeds of demonstrations 1–3 of the fixtures.
    pub demonstrations: [u64; 3],
    /// Seeds of the noisy execution runs.
    pub executions: Vec<u64>,
    /// Seeds of the swept demonstration sets, per set.
    pub demo_sets: Vec<[u64; 3]>,
}

/// The choices the paper leaves open that move Table 1, as run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Choices {
    /// LWPR's prediction cutoff in the LWPR column (decision 0020).
    pub lwpr_cutoff: f64,
    /// The cutoff of the LWPR sensitivity row.
    pub lwpr_sensitivity_cutoff: f64,
    /// Where DLWR's first term takes its weights in the DLWR column (decision 0021).
    pub eq12_weights: &'static str,
    /// The reading of the DLWR sensitivity row.
    pub eq12_sensitivity_weights: &'static str,
    /// The units of Eq. 9's distance in the DLWR and GWDL columns (decision 0076).
    pub eq9_distance: String,
    /// The units in their Eq. 9 sensitivity rows.
    pub eq9_sensitivity_distance: String,
}

/// The phases of one case's desired trajectory.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CasePhases {
    /// Test case.
    pub case: &'static str,
    /// Start times of rest, plunge, dwell, stroke, hold (s).
    pub start_s: [f64; 5],
    /// First samples of the same.
    pub start_sample: [usize; 5],
}

/// A claim's verdict on a sensitivity row in place of its paper column.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityVerdict {
    /// The sensitivity row.
    pub row: &'static str,
    /// The paper column it replaces.
    pub replaces: &'static str,
    /// The verdict with the replacement.
    pub holds: Option<bool>,
    /// Whether that verdict differs from the one on the primary rows.
    pub flips: bool,
}

/// One claim: its words, its verdict on the paper's table, on ours, with each
/// sensitivity row in place of its column, and over the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimReport {
    /// Identifier.
    pub id: &'static str,
    /// Section of the paper.
    pub section: &'static str,
    /// The paper's words.
    pub quote: &'static str,
    /// The predicate.
    pub predicate: &'static str,
    /// Verdict on the paper's Table 1 (null: Table 1 lacks a value it needs).
    pub on_paper: Option<bool>,
    /// The paper's values it read.
    pub paper_evidence: Vec<Evidence>,
    /// Verdict on our fixtures (primary rows, ideal sensors).
    pub ours: Option<bool>,
    /// Our values it read.
    pub evidence: Vec<Evidence>,
    /// Verdicts with each sensitivity row in place of its column.
    pub sensitivity: Vec<SensitivityVerdict>,
}

/// One Pearson coefficient of Eq. 15 in both orientations, beside the paper's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RelevanceEntry {
    /// The input (`x_p`, …).
    pub input: String,
    /// The force (`f_n`, …).
    pub force: String,
    /// Ours: n positive into the material.
    pub ours: f64,
    /// Ours with n positive out of the material (every n quantity negated).
    pub n_out_of_material: f64,
    /// The paper's value (Section 5.2.1).
    pub paper: Option<f64>,
}

/// The paper's Eq. 15 coefficients (Section 5.2.1), as `(input, force, P)`.
pub const PAPER_RELEVANCE: [(&str, &str, f64); 4] = [
    ("x_p", "f_n", 0.4113),
    ("v_p", "f_n", -0.1322),
    ("x_n", "f_p", -0.3931),
    ("v_n", "f_p", -0.6310),
];

/// The Eq. 15 table from a relevance analysis of the fixtures, both orientations.
pub fn relevance_entries(rel: &generalize::Relevance) -> Vec<RelevanceEntry> {
    let on_n = |name: &str| name.ends_with("_n");
    rel.rows
        .iter()
        .map(|r| {
            // Reversing n negates x_n, v_n and f_n: a coefficient between an n quantity
            // and a p quantity changes sign, one between two n quantities does not.
            let sign = if on_n(&r.input) != on_n(&r.force) { -1.0 } else { 1.0 };
            RelevanceEntry {
                input: r.input.clone(),
                force: r.force.clone(),
                ours: r.pearson,
                n_out_of_material: sign * r.pearson,
                paper: PAPER_RELEVANCE
                    .iter()
                    .find(|(i, f, _)| *i == r.input && *f == r.force)
                    .map(|e| e.2),
            }
        })
        .collect()
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Schema identifier of the JSON form.
    pub schema: &'static str,
    /// The recorded choices.
    pub choices: Choices,
    /// Phases of every case's desired trajectory.
    pub phases: Vec<CasePhases>,
    /// One record per case × row, cases in table order, rows in table order.
    pub records: Vec<Record>,
    /// The paper's Table 1 as printed.
    pub paper_table1: Vec<PaperEntry>,
    /// Every claim, judged on the paper's table and on ours.
    pub claims: Vec<ClaimReport>,
    /// Eq. 15 on the fixtures beside the paper's coefficients.
    pub relevance: Vec<RelevanceEntry>,
    /// The demonstration-set sweep, when requested.
    pub sweep: Option<Sweep>,
    /// Provenance.
    pub provenance: Provenance,
}

/// The JSON schema identifier.
pub const SCHEMA: &str = "forcegen-table1/3";

/// A set's ideal-sensor figures as a claim table, optionally with a sensitivity row in
/// place of the paper column it varies.
pub struct SetTable<'a> {
    set: &'a SetResult,
    substitute: Option<Row>,
}

impl<'a> SetTable<'a> {
    /// The primary rows of `set`.
    pub fn primary(set: &'a SetResult) -> Self {
        Self { set, substitute: None }
    }

    /// `set` with `row` (a sensitivity row) in place of its paper column.
    pub fn with(set: &'a SetResult, row: Row) -> Self {
        Self { set, substitute: Some(row) }
    }

    fn case_index(&self, case: &str) -> Option<usize> {
        self.set.cases.iter().position(|c| c.name == case || c.aliases.contains(&case))
    }
}

impl ClaimTable for SetTable<'_> {
    fn value(&self, case: &str, method: &str, quantity: ClaimQuantity) -> Option<f64> {
        let mut row = *ROWS.iter().find(|r| r.is_paper_method() && r.name() == method)?;
        if let Some(s) = self.substitute.filter(|s| s.sensitivity_of() == Some(row)) {
            row = s;
        }
        let c = self.case_index(case)?;
        let cell = self.set.cells[c].iter().find(|cell| cell.row == row)?;
        match quantity {
            ClaimQuantity::En => Some(cell.ideal.e_n),
            ClaimQuantity::Ep => Some(cell.ideal.e_p),
            ClaimQuantity::EnToDemo3 => {
                let tc0 = self.case_index("TC0")?;
                tracking_error(self.set.desired[tc0].position(0), &cell.ideal_positions[0]).ok()
            }
            ClaimQuantity::DesiredToDemo3 => {
                let tc0 = self.case_index("TC0")?;
                tracking_error(self.set.desired[tc0].position(0), self.set.desired[c].position(0))
                    .ok()
            }
        }
    }
}

/// The claims judged on a set's primary rows.
pub fn claims_of(set: &SetResult) -> Vec<ClaimResult> {
    evaluate_claims(&SetTable::primary(set))
}

/// Builds the report from the fixtures' set, the swept sets and the Eq. 15 table.
pub fn build_report(
    main: &SetResult,
    sweep_sets: &[SetResult],
    relevance: Vec<RelevanceEntry>,
    provenance: Provenance,
) -> Report {
    let mut records = Vec::new();
    for (c, case) in main.cases.iter().enumerate() {
        for cell in &main.cells[c] {
            records.push(Record {
                case: case.name,
                aliases: case.aliases,
                row: cell.row.name(),
                paper_method: cell.row.is_paper_method(),
                ideal: cell.ideal,
                noisy: NoisySummary::of(&cell.noisy),
                flagged: cell.profile.flagged,
                clamped: cell.profile.clamped,
                paper: paper_value(case.name, cell.row.name())
                    .map(|(e_n, e_p)| PaperCell { e_n, e_p }),
                sensitivity_of: cell.row.sensitivity_of().map(Row::name),
                diagnostics: cell.diagnostics.clone(),
            });
        }
    }
    let all: Vec<&SetResult> = std::iter::once(main).chain(sweep_sets).collect();
    let sweep = (!sweep_sets.is_empty()).then(|| {
        let mut cells = Vec::new();
        for (c, case) in CASES.iter().enumerate() {
            for (r, row) in ROWS.iter().enumerate() {
                let e_n: Vec<f64> = all.iter().map(|s| s.cells[c][r].ideal.e_n).collect();
                let e_p: Vec<f64> = all.iter().map(|s| s.cells[c][r].ideal.e_p).collect();
                if let (Some(e_n), Some(e_p)) = (Summary::of(&e_n), Summary::of(&e_p)) {
                    cells.push(SweepCell { case: case.name, row: row.name(), e_n, e_p });
                }
            }
        }
        let verdicts: Vec<Vec<ClaimResult>> = all.iter().map(|s| claims_of(s)).collect();
        let claims = CLAIMS
            .iter()
            .enumerate()
            .map(|(k, c)| SweepClaim {
                id: c.id,
                held: verdicts.iter().filter(|v| v[k].holds == Some(true)).count() as u32,
                of: verdicts.iter().filter(|v| v[k].holds.is_some()).count() as u32,
            })
            .collect();
        Sweep {
            sets: sweep_sets.len() as u32,
            rejected: sweep_sets.iter().filter(|s| !s.accepted).map(|s| s.set).collect(),
            cells,
            claims,
        }
    });
    let on_paper = evaluate_claims(&ErrorTable(paper_value));
    let ours = claims_of(main);
    let sensitivity_rows: Vec<Row> =
        ROWS.iter().copied().filter(|r| r.sensitivity_of().is_some()).collect();
    let with: Vec<Vec<ClaimResult>> =
        sensitivity_rows.iter().map(|r| evaluate_claims(&SetTable::with(main, *r))).collect();
    let claims = CLAIMS
        .iter()
        .enumerate()
        .map(|(k, c)| ClaimReport {
            id: c.id,
            section: c.section,
            quote: c.quote,
            predicate: c.predicate,
            on_paper: on_paper[k].holds,
            paper_evidence: on_paper[k].evidence.clone(),
            ours: ours[k].holds,
            evidence: ours[k].evidence.clone(),
            sensitivity: sensitivity_rows
                .iter()
                .zip(&with)
                .map(|(row, results)| SensitivityVerdict {
                    row: row.name(),
                    replaces: row.sensitivity_of().map_or("", Row::name),
                    holds: results[k].holds,
                    flips: results[k].holds != ours[k].holds,
                })
                .collect(),
        })
        .collect();
    let config = &provenance.config;
    Report {
        schema: SCHEMA,
        choices: Choices {
            lwpr_cutoff: config.lwpr_cutoff(Row::Lwpr).unwrap_or(f64::NAN),
            lwpr_sensitivity_cutoff: config.lwpr_cutoff(Row::LwprOtherCutoff).unwrap_or(f64::NAN),
            eq12_weights: config.eq12.name(),
            eq12_sensitivity_weights: config.eq12_sensitivity.name(),
            eq9_distance: config
                .nearest_metric(Row::Dlwr)
                .map_or_else(String::new, |m| m.to_string()),
            eq9_sensitivity_distance: config
                .nearest_metric(Row::DlwrStandardizedEq9)
                .map_or_else(String::new, |m| m.to_string()),
        },
        phases: main
            .cases
            .iter()
            .zip(&main.phases)
            .zip(&main.desired)
            .map(|((c, p), d)| CasePhases {
                case: c.name,
                start_s: p.start_times(d.t()),
                start_sample: p.start,
            })
            .collect(),
        records,
        paper_table1: PAPER_TABLE1.to_vec(),
        claims,
        relevance,
        sweep,
        provenance,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_odd_and_even_samples() {
        let s = Summary::of(&[3.0, 1.0, 2.0]).unwrap();
        assert_eq!((s.median, s.min, s.max), (2.0, 1.0, 3.0));
        assert_eq!(Summary::of(&[4.0, 1.0, 2.0, 3.0]).unwrap().median, 2.5);
        assert!(Summary::of(&[]).is_none());
    }
}

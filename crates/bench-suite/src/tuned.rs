//! The tuned variant of Table 1: LWR's and DLWR's hyperparameters chosen by
//! leave-one-demonstration-out validation on the fixtures (`generalize::tune`), refitted on
//! all three demonstrations and scored on every test case beside the defaults, which stay
//! the primary figures (fixed before any evaluation). LWPR, GWDL and LR are left at their
//! defaults here: GWDL and LR have no hyperparameters, and LWPR's grid retrains it per
//! candidate and fold, which costs more than the whole benchmark (`forcegen tune --method
//! lwpr` runs it).

use generalize::{Eq12Weights, MethodParams, TuneGrid, TuneReport};
use motion::{Demonstration, Trajectory};
use plant::{ActuatorForces, ExecOptions, Plant};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::report::Summary;
use crate::rows::Row;
use crate::run::{REFERENCE_DEMO, SetResult, SuiteConfig};
use crate::score::tracking_error;
use crate::text::{csv_number as num, sci};

/// The rows tuned in the benchmark.
pub const TUNED_ROWS: [Row; 2] = [Row::Lwr, Row::Dlwr];

/// The benchmark's grid for LWR and DLWR: M ∈ {15, 30, 60} × σ ∈ {0.25, 0.5, 1, 2, 4}, the
/// ridge at its default (`generalize::LWR_RIDGE_GRID` is the command line's wider grid).
pub fn bench_grid(method: generalize::Method) -> TuneGrid {
    let mut g = TuneGrid::default_for(method);
    g.ridge = Vec::new();
    g
}

/// One tuned row's validation and its chosen options.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TunedRow {
    /// The row.
    pub row: &'static str,
    /// The defaults.
    pub default: MethodParams,
    /// What the validation chose.
    pub chosen: MethodParams,
    /// Every candidate's scores.
    pub validation: TuneReport,
}

/// One case × tuned row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TunedRecord {
    /// Test case.
    pub case: &'static str,
    /// Row.
    pub row: &'static str,
    /// E_n, E_p with the defaults, ideal sensors (Table 1's).
    pub default_e: [f64; 2],
    /// E_n, E_p with the chosen options, ideal sensors.
    pub tuned_e: [f64; 2],
    /// Medians of E_n, E_p over the noisy runs with the chosen options.
    pub tuned_noisy_e: Option<[Summary; 2]>,
}

/// The tuned table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TunedTable {
    /// Demonstrations per validation fit (every fit sees all but the held-out one).
    pub demonstrations_per_fit: usize,
    /// The tuned rows.
    pub rows: Vec<TunedRow>,
    /// Every case × tuned row.
    pub records: Vec<TunedRecord>,
}

/// Tunes [`TUNED_ROWS`] on `raw` (the fixtures; both rows on the same folds), refits them
/// with the chosen options on `set`'s demonstrations (`raw` aligned onto demonstration 3),
/// and executes every case of `set` with ideal sensors and `noisy_runs` noisy runs.
pub fn tuned_table(
    plant: &Plant,
    config: &SuiteConfig,
    raw: &[Demonstration],
    set: &SetResult,
    noisy_runs: u32,
) -> Result<TunedTable> {
    let runs = tune_and_execute(plant, config, raw, &set.aligned, &set.desired, noisy_runs)?;
    runs.beside(set)
}

/// The tuned rows and their executions, before they are set beside Table 1's defaults.
pub(crate) struct TunedRuns {
    demonstrations_per_fit: usize,
    rows: Vec<TunedRow>,
    /// Per (case, row) job, the ideal run then the noisy ones: E_n, E_p.
    scores: Vec<[f64; 2]>,
    runs_per_job: usize,
}

/// Everything of [`tuned_table`] that does not read Table 1's scores: the validation, the
/// refits on `aligned` and the executions of every case in `desired`. It can therefore run
/// beside Table 1.
pub(crate) fn tune_and_execute(
    plant: &Plant,
    config: &SuiteConfig,
    raw: &[Demonstration],
    aligned: &align::Aligned,
    desired: &[Trajectory],
    noisy_runs: u32,
) -> Result<TunedRuns> {
    let training = |row: Row| {
        config
            .fits
            .iter()
            .find(|(r, _)| *r == row)
            .map(|(_, t)| t.clone())
            .ok_or(Error::NoFit { row, needed_by: row })
    };
    let fold_params = generalize::PolicyParams::from(training(TUNED_ROWS[0])?)
        .reference(align::Reference::Index(REFERENCE_DEMO))
        .check()?;
    // The folds that keep demonstration 3 are Table 1's alignment without the held-out one.
    let folds = generalize::LeaveOneOut::with_alignment(&fold_params, raw, aligned)?;
    // Both rows are tuned in one pass, so that an LWR and a DLWR candidate with the same
    // options fit their π once.
    let requests: Vec<(generalize::CheckedPolicyParams, TuneGrid)> = TUNED_ROWS
        .iter()
        .map(|&row| {
            let training = training(row)?;
            let method = training.method.method();
            let params = generalize::PolicyParams::from(training)
                .reference(align::Reference::Index(REFERENCE_DEMO))
                .check()?;
            Ok((params, bench_grid(method)))
        })
        .collect::<Result<_>>()?;
    let validations = folds.tune_each(&requests, config.limits);
    let rows: Vec<(TunedRow, generalize::TaskPolicy)> = TUNED_ROWS
        .par_iter()
        .zip(validations)
        .map(|(&row, validation)| {
            let validation = validation?;
            let training = training(row)?;
            let chosen = validation.chosen().method.clone();
            let mut policy = generalize::PolicyParams::from(training.clone())
                .method(chosen.clone())
                .check()?
                .fit_aligned(&aligned.demonstrations)?;
            policy.set_limits(config.limits)?;
            Ok((TunedRow { row: row.name(), default: training.method, chosen, validation }, policy))
        })
        .collect::<Result<_>>()?;

    let dt = plant.params().device.dt;
    let runs: Vec<Option<u32>> = std::iter::once(None).chain((0..noisy_runs).map(Some)).collect();
    let jobs: Vec<(usize, usize)> =
        (0..desired.len()).flat_map(|c| (0..rows.len()).map(move |r| (c, r))).collect();
    let profiles: Vec<ActuatorForces> = jobs
        .par_iter()
        .map(|&(c, r)| {
            let weights =
                if TUNED_ROWS[r] == Row::Dlwr { config.eq12 } else { Eq12Weights::AtNearest };
            let fp = generalize::force_profile_eq12(&rows[r].1, &desired[c], weights)?;
            let mut f = fp.force.into_iter();
            let f = [f.next().unwrap_or_default(), f.next().unwrap_or_default()];
            Ok(ActuatorForces::new(dt, f)?)
        })
        .collect::<Result<_>>()?;
    let exec: Vec<(usize, Option<u32>)> =
        (0..jobs.len()).flat_map(|j| runs.iter().map(move |r| (j, *r))).collect();
    let scores: Vec<[f64; 2]> = exec
        .par_iter()
        .map(|&(j, run)| {
            let opts = match run {
                None => ExecOptions { ideal_sensors: true, ..Default::default() },
                Some(r) => ExecOptions {
                    seed: plant::EXECUTION_SEED_BASE + u64::from(r),
                    ..Default::default()
                },
            };
            let rec = plant.execute(&profiles[j], &opts)?;
            let d = &desired[jobs[j].0];
            Ok([
                tracking_error(d.position(0), &rec.measured.x[0])?,
                tracking_error(d.position(1), &rec.measured.x[1])?,
            ])
        })
        .collect::<Result<_>>()?;

    Ok(TunedRuns {
        demonstrations_per_fit: raw.len().saturating_sub(1),
        rows: rows.into_iter().map(|(r, _)| r).collect(),
        scores,
        runs_per_job: runs.len(),
    })
}

impl TunedRuns {
    /// The tuned table: these runs beside `set`'s default rows, case by case.
    pub(crate) fn beside(self, set: &SetResult) -> Result<TunedTable> {
        let jobs: Vec<(usize, usize)> = (0..set.desired.len())
            .flat_map(|c| (0..self.rows.len()).map(move |r| (c, r)))
            .collect();
        if self.scores.len() != jobs.len() * self.runs_per_job {
            return Err(Error::TunedRunCount {
                expected: jobs.len() * self.runs_per_job,
                found: self.scores.len(),
            });
        }
        let mut records = Vec::with_capacity(jobs.len());
        for (j, &(c, r)) in jobs.iter().enumerate() {
            let mine = &self.scores[j * self.runs_per_job..(j + 1) * self.runs_per_job];
            let row = TUNED_ROWS[r];
            let cell = set.cell(c, row)?;
            let noisy = &mine[1..];
            let pick = |a: usize| Summary::of(&noisy.iter().map(|e| e[a]).collect::<Vec<_>>());
            records.push(TunedRecord {
                case: set.cases[c].name,
                row: row.name(),
                default_e: [cell.ideal.e_n, cell.ideal.e_p],
                tuned_e: mine[0],
                tuned_noisy_e: pick(0).zip(pick(1)).map(|(a, b)| [a, b]),
            });
        }
        Ok(TunedTable {
            demonstrations_per_fit: self.demonstrations_per_fit,
            rows: self.rows,
            records,
        })
    }
}

fn describe(m: &MethodParams) -> String {
    let opts = generalize::method_options(m);
    if opts.is_empty() {
        return "no options".into();
    }
    opts.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", ")
}

impl TunedTable {
    /// The JSON form (pretty-printed, fixed field order).
    pub fn to_json(&self) -> String {
        crate::text::pretty_json(self)
    }

    /// The CSV form: one line per case × tuned row.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "case,row,default_e_n,default_e_p,tuned_e_n,tuned_e_p,tuned_noisy_e_n_median,\
             tuned_noisy_e_p_median\n",
        );
        for r in &self.records {
            let (nn, np) = r
                .tuned_noisy_e
                .as_ref()
                .map_or((f64::NAN, f64::NAN), |s| (s[0].median, s[1].median));
            let fields = [
                r.case.to_string(),
                r.row.to_string(),
                num(r.default_e[0]),
                num(r.default_e[1]),
                num(r.tuned_e[0]),
                num(r.tuned_e[1]),
                num(nn),
                num(np),
            ];
            out.push_str(&fields.join(","));
            out.push('\n');
        }
        out
    }

    /// The Markdown form: the chosen options with their validation scores, the table of
    /// every candidate, and E beside the defaults' per case.
    pub fn to_markdown(&self) -> String {
        let mut out = format!(
            "# Table 1, tuned variant (the defaults stay the primary figures)\n\n\
             Hyperparameters chosen by leave-one-demonstration-out validation on the fixtures: \
             each fit sees {} of the 3 demonstrations and is scored by the force RMSE along the \
             held-out one (criterion: the mean over folds and axes, N). Holding out \
             demonstration 1 or 3 scores extrapolation to a shallower or deeper cut.\n\n",
            self.demonstrations_per_fit
        );
        out.push_str("| Row | defaults | chosen | score defaults (N) | score chosen (N) |\n|---|---|---|---|---|\n");
        for r in &self.rows {
            let default_score = r
                .validation
                .candidates
                .iter()
                .find(|c| c.method == r.default)
                .map_or("not on the grid".to_string(), |c| format!("{:.4}", c.score));
            out.push_str(&format!(
                "| {} | {} | {} | {} | {:.4} |\n",
                r.row,
                describe(&r.default),
                describe(&r.chosen),
                default_score,
                r.validation.chosen().score
            ));
        }
        out.push_str("\n## E with ideal sensors (m²)\n\n| Case | Row | E_n defaults | E_n tuned | E_p defaults | E_p tuned | E_n tuned, noisy median | E_p tuned, noisy median |\n|---|---|---|---|---|---|---|---|\n");
        for r in &self.records {
            let (nn, np) = r
                .tuned_noisy_e
                .as_ref()
                .map_or((f64::NAN, f64::NAN), |s| (s[0].median, s[1].median));
            out.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.case,
                r.row,
                sci(r.default_e[0]),
                sci(r.tuned_e[0]),
                sci(r.default_e[1]),
                sci(r.tuned_e[1]),
                sci(nn),
                sci(np)
            ));
        }
        for r in &self.rows {
            out.push_str(&format!(
                "\n## Validation of {} (force RMSE, N; folds = held-out demonstration 1, 2, 3)\n\n",
                r.row
            ));
            let axes = &r.validation.axes;
            let mut head = String::from("| options |");
            for a in axes {
                head.push_str(&format!(" mean RMSE {a} |"));
            }
            for k in 1..=r.validation.demonstrations {
                head.push_str(&format!(" fold {k} |"));
            }
            head.push_str(" score |\n");
            out.push_str(&head);
            out.push_str(&format!(
                "|{}\n",
                "---|".repeat(2 + axes.len() + r.validation.demonstrations)
            ));
            for (i, c) in r.validation.candidates.iter().enumerate() {
                let mut line = format!(
                    "| {}{} |",
                    describe(&c.method),
                    if i == r.validation.best { " (chosen)" } else { "" }
                );
                if let Some(why) = &c.failure {
                    let cells = axes.len() + r.validation.demonstrations;
                    line.push_str(&format!(" not scored: {why} |{}\n", " |".repeat(cells)));
                    out.push_str(&line);
                    continue;
                }
                for v in &c.mean_rmse {
                    line.push_str(&format!(" {v:.4} |"));
                }
                for f in &c.rmse {
                    let parts: Vec<String> = f.iter().map(|v| format!("{v:.3}")).collect();
                    line.push_str(&format!(" {} |", parts.join(" / ")));
                }
                line.push_str(&format!(" {:.4} |\n", c.score));
                out.push_str(&line);
            }
        }
        out
    }
}

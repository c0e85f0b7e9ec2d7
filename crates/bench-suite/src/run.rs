//! "Learn, then execute": fit every row on a demonstration set, generate the force
//! profile of every test case, execute it open loop on the plant, and score it.

use std::path::{Path, PathBuf};

use generalize::{Eq12Weights, Status};
use motion::{Demonstration, DerivativeMode, ReadOptions, SavitzkyGolay, Table, Trajectory};
use plant::{ExecOptions, Plant, PlantParams, Recording};
use rayon::prelude::*;
use serde::Serialize;

use crate::cases::{CASES, TestCase, desired_trajectory};
use crate::diagnostics::{AxisDiagnostics, Diagnostics, Excursion, Phases, phase_errors, spans};
use crate::difference_span::{DifferenceSpan, difference_span};
use crate::error::{Error, Result};
use crate::rows::{ROWS, Row};
use crate::score::{Forces, Scores, score};

/// Index (0-based) of the reference demonstration: demonstration 3, as in the paper.
pub const REFERENCE_DEMO: usize = 2;

/// How the benchmark runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SuiteConfig {
    /// Folder with `demo1.csv`, `demo2.csv`, `demo3.csv`. Not part of the report: the
    /// fixtures are identified by their SHA-256, so reports from different checkouts of
    /// the same data are byte-identical.
    #[serde(skip)]
    pub fixtures_dir: PathBuf,
    /// Noisy executions per case and row (run r uses seed 30000 + r).
    pub noisy_runs: u32,
    /// Extra demonstration sets to sweep (set j uses seeds 20150 + 100·j + index).
    pub demo_sets: u32,
    /// The plant.
    pub plant: PlantParams,
    /// The training parameters of every row with a fit of its own, in [`ROWS`] order;
    /// LWPR's rows carry their cutoffs (below).
    pub fits: Vec<(Row, generalize::TrainingParams)>,
    /// The run-time limits of every learned policy: the forces clamped at the plant's
    /// actuator limit (±100 N, docs/plant.md), which the paper's setup also has; the
    /// library's default, a margin over the demonstrated forces, would be a choice the
    /// paper does not make.
    pub limits: generalize::Limits,
    /// Where DLWR's first term takes its weights in the DLWR column (decision 0021).
    pub eq12: Eq12Weights,
    /// The other reading, in DLWR's sensitivity row.
    pub eq12_sensitivity: Eq12Weights,
    /// The Savitzky–Golay fit of the desired trajectories.
    pub savgol: SavitzkyGolay,
    /// The rows to run (every one of [`ROWS`] by default; always run in [`ROWS`] order).
    /// The paper-nearest search runs only the rows it scores. Not part of the report:
    /// the report's rows are its records.
    #[serde(skip)]
    pub rows: Vec<Row>,
    /// Whether each (case, row) is also executed with the ORACLE's force until the stroke
    /// starts (`Diagnostics::oracle_until_stroke`; NaN when off). Needs the ORACLE row.
    #[serde(skip)]
    pub oracle_until_stroke: bool,
}

impl SuiteConfig {
    /// The LWPR prediction cutoff of `row`'s fit (the LWPR column: decision 0020; its
    /// sensitivity row: the C interface's), if the row is fitted with LWPR.
    pub fn lwpr_cutoff(&self, row: Row) -> Option<f64> {
        self.fits.iter().find(|(r, _)| *r == row).and_then(|(_, t)| match &t.method {
            generalize::MethodParams::Lwpr(o) => Some(o.cutoff),
            _ => None,
        })
    }

    /// The units of Eq. 9's distance in `row`'s fit, if the row is fitted.
    pub fn nearest_metric(&self, row: Row) -> Option<generalize::NearestMetric> {
        self.fits.iter().find(|(r, _)| *r == row).map(|(_, t)| t.nearest)
    }

    /// The documented defaults: 5 noisy runs, no demonstration sweep, default plant and
    /// the documented defaults of every method.
    pub fn new(fixtures_dir: impl Into<PathBuf>) -> Self {
        let fits = ROWS
            .iter()
            .filter(|r| r.has_own_fit())
            .filter_map(|r| {
                let cutoff = match r {
                    Row::LwprOtherCutoff => generalize::LWPR_C_CUTOFF,
                    _ => generalize::LWPR_INTERFACE_CUTOFF,
                };
                let method = match r.method()? {
                    generalize::Method::Lwpr => generalize::MethodParams::Lwpr(
                        generalize::LwprOptions::default().cutoff(cutoff),
                    ),
                    m => m.into(),
                };
                let params = generalize::PolicyParams::new(method).nearest(r.nearest_metric());
                Some((*r, params.training().clone()))
            })
            .collect();
        let plant = PlantParams::default();
        let limits = generalize::Limits::default()
            .force(generalize::ForceLimit::Absolute(plant.device.force_limit));
        Self {
            fixtures_dir: fixtures_dir.into(),
            noisy_runs: 5,
            demo_sets: 0,
            plant,
            fits,
            limits,
            eq12: Eq12Weights::AtNearest,
            eq12_sensitivity: Eq12Weights::AtQuery,
            savgol: SavitzkyGolay::default(),
            rows: ROWS.to_vec(),
            oracle_until_stroke: true,
        }
    }

    /// The same configuration running only `rows` (in [`ROWS`] order) and without the
    /// ORACLE-until-stroke executions: what scoring the paper's cells needs.
    pub fn only(&self, rows: &[Row]) -> Self {
        Self { rows: rows.to_vec(), oracle_until_stroke: false, ..self.clone() }
    }

    /// Whether the configuration runs `row`.
    pub fn runs(&self, row: Row) -> bool {
        self.rows.contains(&row)
    }
}

/// A fixture file as read: its name, SHA-256 and the demonstration.
#[derive(Debug, Clone)]
pub struct Fixture {
    /// File name (`demo1.csv`, …).
    pub name: String,
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
    /// The demonstration, velocities and accelerations recomputed from positions.
    pub demonstration: Demonstration,
}

/// Reads `demo1.csv` … `demo3.csv` from `dir` (the bytes a user gets).
pub fn load_fixtures(dir: &Path) -> Result<Vec<Fixture>> {
    (1..=3)
        .map(|k| {
            let name = format!("demo{k}.csv");
            let path = dir.join(&name);
            let bytes = std::fs::read(&path).map_err(|e| {
                Error::Setup(format!(
                    "{}: {e} (regenerate the fixtures with `cargo xtask fixtures`)",
                    path.display()
                ))
            })?;
            Ok(Fixture {
                sha256: sha256_hex(&bytes),
                demonstration: demonstration_from_csv(&bytes, &path)?,
                name,
            })
        })
        .collect()
}

pub(crate) fn demonstration_from_csv(bytes: &[u8], source: &Path) -> Result<Demonstration> {
    let table = Table::from_reader(bytes, source, true)?;
    let opts = ReadOptions { derivatives: DerivativeMode::Recompute, ..Default::default() };
    Ok(motion::demonstration_from_table(&table, &opts)?)
}

/// Hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Demonstration set `set` (≥ 1) generated on the plant and read back through the same
/// CSV text a fixture file would hold.
pub fn generate_demo_set(plant: &Plant, set: u32) -> Result<(Vec<Demonstration>, bool)> {
    let specs = plant::standard_demonstrations();
    let recordings: Vec<Recording> = specs
        .par_iter()
        .map(|spec| plant.demonstrate(spec, plant::demo_seed(spec.index, set)))
        .collect::<std::result::Result<_, _>>()?;
    let recordings: [Recording; 3] =
        recordings.try_into().map_err(|_| Error::Setup("three demonstrations expected".into()))?;
    let accepted = plant::acceptance(&recordings, &specs).passed();
    let demos = recordings
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let text = r.to_csv_table().to_csv_string()?;
            demonstration_from_csv(
                text.as_bytes(),
                Path::new(&format!("set{set}/demo{}.csv", k + 1)),
            )
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((demos, accepted))
}

/// One execution of a row's profile for a case: ideal sensors or noisy run r.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Run {
    /// Ideal sensors (the primary, deterministic figures).
    Ideal,
    /// Sensors in the loop, seed 30000 + r.
    Noisy(u32),
}

/// The force profile of one (case, row), with what the policy reported.
#[derive(Debug, Clone)]
pub struct Profile {
    /// Applied force per axis (N).
    pub force: [Vec<f64>; 2],
    /// Queries flagged as far from the demonstrations, per axis (learned rows).
    pub flagged: [usize; 2],
    /// Samples clamped to the force limit, per axis (learned rows).
    pub clamped: [usize; 2],
    /// Per axis and sample: the force was clamped (learned rows).
    pub clamped_mask: [Vec<bool>; 2],
    /// Per axis and sample: no receptive field supported the query (LWR, LWPR rows).
    pub no_support_mask: [Vec<bool>; 2],
    /// Per axis: the inputs that left the demonstrated range.
    pub out_of_range: [Vec<Excursion>; 2],
}

impl Profile {
    fn given(force: [Vec<f64>; 2]) -> Self {
        let n = force[0].len();
        Self {
            force,
            flagged: [0; 2],
            clamped: [0; 2],
            clamped_mask: [vec![false; n], vec![false; n]],
            no_support_mask: [vec![false; n], vec![false; n]],
            out_of_range: [Vec::new(), Vec::new()],
        }
    }
}

/// Everything measured for one demonstration set.
#[derive(Debug, Clone)]
pub struct SetResult {
    /// The set (0 = the fixtures).
    pub set: u32,
    /// Whether the set passed the plant's acceptance checks (always true for fixtures).
    pub accepted: bool,
    /// The cases, in the order of the per-case vectors.
    pub cases: Vec<TestCase>,
    /// Per case the desired trajectory.
    pub desired: Vec<Trajectory>,
    /// Per case the phases of the desired trajectory.
    pub phases: Vec<Phases>,
    /// The continuous-oracle force per case (the force-RMSE reference).
    pub reference_force: Vec<[Vec<f64>; 2]>,
    /// `cells[case][row]`.
    pub cells: Vec<Vec<Cell>>,
    /// The demonstrations aligned onto demonstration 3, as every row learned from them,
    /// with their warping paths.
    pub aligned: align::Aligned,
}

/// One (case, row): its profile, its ideal execution and its noisy scores.
#[derive(Debug, Clone)]
pub struct Cell {
    /// The row.
    pub row: Row,
    /// The applied profile.
    pub profile: Profile,
    /// Scores with ideal sensors.
    pub ideal: Scores,
    /// Measured positions of the ideal execution, per axis (for the figures).
    pub ideal_positions: [Vec<f64>; 2],
    /// Scores of the noisy runs, in run order.
    pub noisy: Vec<Scores>,
    /// Diagnostics of the ideal execution.
    pub diagnostics: Diagnostics,
}

/// Runs one demonstration set: fit, profile, execute (ideal and `noisy_runs` noisy), score,
/// on every case of [`CASES`].
pub fn run_set(
    plant: &Plant,
    config: &SuiteConfig,
    set: u32,
    raw: &[Demonstration],
    accepted: bool,
    noisy_runs: u32,
) -> Result<SetResult> {
    run_cases(plant, config, set, raw, accepted, noisy_runs, CASES)
}

/// One execution to make: a job's profile (or its counterfactual) with some sensors.
#[derive(Debug, Clone, Copy)]
enum Exec {
    Run(Run),
    OracleUntilStroke,
}

/// [`run_set`] on the given cases only; the result's per-case vectors follow `cases`.
pub fn run_cases(
    plant: &Plant,
    config: &SuiteConfig,
    set: u32,
    raw: &[Demonstration],
    accepted: bool,
    noisy_runs: u32,
    cases: &[TestCase],
) -> Result<SetResult> {
    let prepared = Prepared::new(config, raw, cases)?;
    run_prepared(plant, config, set, raw, accepted, noisy_runs, prepared)
}

/// What every computation on a demonstration set starts from: the desired trajectory of
/// every case (read along the reference demonstration) and the demonstrations aligned
/// onto it. Table 1, the tuned table's folds and its executions all read these, so they
/// are made once and shared.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    pub(crate) cases: Vec<TestCase>,
    pub(crate) desired: Vec<Trajectory>,
    pub(crate) phases: Vec<Phases>,
    pub(crate) aligned: align::Aligned,
}

impl Prepared {
    pub(crate) fn new(
        config: &SuiteConfig,
        raw: &[Demonstration],
        cases: &[TestCase],
    ) -> Result<Self> {
        if raw.len() != 3 {
            return Err(Error::Setup(format!("three demonstrations expected, got {}", raw.len())));
        }
        let reference = &raw[REFERENCE_DEMO];
        let axes = reference.axes().to_vec();
        let reference_x: Vec<Vec<f64>> =
            (0..axes.len()).map(|i| reference.trajectory().position(i).to_vec()).collect();
        let desired: Vec<Trajectory> = cases
            .iter()
            .map(|c| desired_trajectory(c, &axes, reference.t(), &reference_x, &config.savgol))
            .collect::<Result<_>>()?;
        let phases: Vec<Phases> = desired
            .iter()
            .map(|d| Phases::detect(d.position(0), d.position(1)))
            .collect::<Result<_>>()?;
        // The demonstrations were read with their derivatives recomputed (`read_set`):
        // the recipe's alignment step recomputes them bit for bit before aligning.
        let aligned =
            generalize::AlignmentChoice::dtw(align::Reference::Index(REFERENCE_DEMO), None)
                .align(raw, motion::DerivativeMode::Recompute)?
                .ok_or_else(|| Error::Setup("the demonstrations were not aligned".into()))?;
        Ok(Self { cases: cases.to_vec(), desired, phases, aligned })
    }
}

/// [`run_cases`] from its [`Prepared`] start.
pub(crate) fn run_prepared(
    plant: &Plant,
    config: &SuiteConfig,
    set: u32,
    raw: &[Demonstration],
    accepted: bool,
    noisy_runs: u32,
    prepared: Prepared,
) -> Result<SetResult> {
    let Prepared { cases, desired, phases, aligned } = prepared;
    let rows: Vec<Row> = ROWS.iter().copied().filter(|r| config.runs(*r)).collect();
    if config.oracle_until_stroke && !config.runs(Row::Oracle) {
        return Err(Error::Setup(
            "the ORACLE-until-stroke executions need the ORACLE row to be run".into(),
        ));
    }
    // The fits the rows read: their own, or for a sensitivity row without one its column's.
    let fit_row =
        |row: Row| if row.has_own_fit() { row } else { row.sensitivity_of().unwrap_or(row) };
    let fits: Vec<&(Row, generalize::TrainingParams)> =
        config.fits.iter().filter(|(r, _)| rows.iter().any(|w| fit_row(*w) == *r)).collect();
    let reference = raw
        .get(REFERENCE_DEMO)
        .ok_or_else(|| Error::Setup(format!("three demonstrations expected, got {}", raw.len())))?;
    // LWPR rows that differ only in their prediction cutoff share one training (the
    // cutoff acts on predictions only): the first of them is fitted, the others read that
    // fit with their own cutoff.
    let without_cutoff = |t: &generalize::TrainingParams| {
        let mut t = t.clone();
        if let generalize::MethodParams::Lwpr(o) = &mut t.method {
            o.cutoff = 0.0;
        }
        t
    };
    let trained_by: Vec<Option<usize>> = fits
        .iter()
        .enumerate()
        .map(|(i, (_, t))| {
            let generalize::MethodParams::Lwpr(_) = t.method else { return None };
            fits[..i].iter().position(|(_, u)| {
                matches!(u.method, generalize::MethodParams::Lwpr(_))
                    && without_cutoff(u) == without_cutoff(t)
            })
        })
        .collect();
    let lwpr_coupling = match config.runs(Row::Rfwr) {
        true => Some(
            config
                .fits
                .iter()
                .find(|(r, _)| *r == Row::Lwpr)
                .map(|(_, t)| t.coupling.clone())
                .ok_or_else(|| {
                    Error::Setup("the RFWR row needs the LWPR column's inputs".into())
                })?,
        ),
        false => None,
    };
    // The RFWR row trains beside the policies: it needs only their inputs.
    let (fitted, rfwr) = rayon::join(
        || {
            fits.par_iter()
                .zip(&trained_by)
                .map(|((_, training), shared)| match shared {
                    Some(_) => Ok(None),
                    None => {
                        let params = generalize::PolicyParams::from(training.clone()).check()?;
                        Ok(Some(params.fit_aligned(&aligned.demonstrations)?))
                    }
                })
                .collect::<Result<Vec<Option<generalize::TaskPolicy>>>>()
        },
        || {
            lwpr_coupling
                .as_ref()
                .map(|c| crate::rfwr_row::RfwrPolicy::fit(&aligned.demonstrations, c))
                .transpose()
        },
    );
    let (fitted, rfwr) = (fitted?, rfwr?);
    let policies: Vec<(Row, generalize::TaskPolicy)> = fits
        .iter()
        .enumerate()
        .map(|(i, (row, training))| {
            let mut policy = match (trained_by[i], &training.method) {
                (Some(j), generalize::MethodParams::Lwpr(o)) => {
                    let mut shared = fitted[j].clone().ok_or_else(|| {
                        Error::Setup(format!("row {} shares a fit that was not made", row.name()))
                    })?;
                    shared.set_lwpr_cutoff(o.cutoff)?;
                    shared
                }
                _ => fitted[i]
                    .clone()
                    .ok_or_else(|| Error::Setup(format!("row {} was not fitted", row.name())))?,
            };
            policy.set_limits(config.limits)?;
            Ok((*row, policy))
        })
        .collect::<Result<_>>()?;

    let reference_force: Vec<[Vec<f64>; 2]> =
        desired.par_iter().map(|d| Ok(plant.oracle_continuous(d)?.f)).collect::<Result<_>>()?;

    let jobs: Vec<(usize, Row)> =
        (0..cases.len()).flat_map(|c| rows.iter().map(move |r| (c, *r))).collect();
    // The learned rows of a case are profiled in one call, which runs Eq. 9's search once
    // for the rows whose policies share average paths (all of them at the defaults).
    let learned: Vec<Row> = rows.iter().copied().filter(|r| r.method().is_some()).collect();
    let mut learned_profiles = desired
        .par_iter()
        .map(|d| {
            let requests = learned
                .iter()
                .map(|&row| Ok((policy_of(&policies, row)?, eq12_weights(config, row))))
                .collect::<Result<Vec<_>>>()?;
            Ok(generalize::force_profiles_eq12(&requests, d).into_iter())
        })
        .collect::<Result<Vec<_>>>()?;
    let pending: Vec<Option<generalize::Result<generalize::ForceProfile>>> = jobs
        .iter()
        .map(|&(c, row)| if learned.contains(&row) { learned_profiles[c].next() } else { None })
        .collect();
    let profiles: Vec<Profile> = jobs
        .par_iter()
        .zip(pending)
        .map(|(&(c, row), fp)| match row {
            Row::Rfwr => {
                let rfwr = rfwr
                    .as_ref()
                    .ok_or_else(|| Error::Setup("the RFWR row was not fitted".into()))?;
                let f = rfwr.forces(&desired[c], plant.params().device.force_limit)?;
                let count = |m: &[bool]| m.iter().filter(|b| **b).count();
                Ok(Profile {
                    clamped: [count(&f.clamped_mask[0]), count(&f.clamped_mask[1])],
                    force: f.force,
                    flagged: [0; 2],
                    clamped_mask: f.clamped_mask,
                    no_support_mask: f.no_support_mask,
                    out_of_range: [Vec::new(), Vec::new()],
                })
            }
            Row::Oracle => Ok(Profile::given(plant.oracle_discrete(&desired[c])?.f)),
            Row::Replay => replay_profile(reference, &desired[c]),
            learned => {
                let fp = fp.ok_or_else(|| {
                    Error::Setup(format!("row {} was not profiled", learned.name()))
                })??;
                learned_profile(policy_of(&policies, learned)?, fp, &desired[c])
            }
        })
        .collect::<Result<_>>()?;
    // DLWR rows: what Δπ was asked along each case (docs/results.md, the diagnostics).
    // Each DLWR row's training set is built once, for all its cases.
    let dlwr_sets: Vec<(Row, generalize::TrainingSet)> = rows
        .iter()
        .filter(|r| r.method() == Some(generalize::Method::Dlwr))
        .map(|&row| {
            let coupling = &policy_of(&policies, row)?.training().coupling;
            Ok((row, generalize::TrainingSet::new(&aligned.demonstrations, coupling)?))
        })
        .collect::<Result<_>>()?;
    let difference_spans: Vec<[Option<DifferenceSpan>; 2]> = jobs
        .par_iter()
        .map(|&(c, row)| {
            let Some((_, set)) = dlwr_sets.iter().find(|(r, _)| *r == row) else {
                return Ok([None, None]);
            };
            let policy = policy_of(&policies, row)?;
            Ok([
                difference_span(policy, set, 0, &desired[c])?,
                difference_span(policy, set, 1, &desired[c])?,
            ])
        })
        .collect::<Result<_>>()?;
    let oracle_job = |c: usize| {
        jobs.iter()
            .position(|&(cc, r)| cc == c && r == Row::Oracle)
            .ok_or_else(|| Error::Setup("the ORACLE row is missing from ROWS".into()))
    };

    let runs: Vec<Exec> = std::iter::once(Exec::Run(Run::Ideal))
        .chain((0..noisy_runs).map(|r| Exec::Run(Run::Noisy(r))))
        .chain(config.oracle_until_stroke.then_some(Exec::OracleUntilStroke))
        .collect();
    let dt = plant.params().device.dt;
    // One plant-side profile per job, shared by its ideal and noisy runs.
    let applied: Vec<plant::ActuatorForces> = profiles
        .iter()
        .map(|pr| plant::ActuatorForces::new(dt, pr.force.clone()))
        .collect::<std::result::Result<_, _>>()?;
    let exec_jobs: Vec<(usize, Exec)> =
        (0..jobs.len()).flat_map(|j| runs.iter().map(move |r| (j, *r))).collect();
    let executed: Vec<(Scores, Option<[Vec<f64>; 2]>)> = exec_jobs
        .par_iter()
        .map(|&(j, exec)| {
            let (c, _) = jobs[j];
            let ideal =
                ExecOptions { seed: plant::EXECUTION_SEED_BASE, ideal_sensors: true, substeps: 1 };
            let d = &desired[c];
            let (rec, force) = match exec {
                Exec::Run(Run::Ideal) => (plant.execute(&applied[j], &ideal)?, None),
                Exec::Run(Run::Noisy(r)) => {
                    let opts = ExecOptions {
                        seed: plant::EXECUTION_SEED_BASE + u64::from(r),
                        ideal_sensors: false,
                        substeps: 1,
                    };
                    (plant.execute(&applied[j], &opts)?, None)
                }
                Exec::OracleUntilStroke => {
                    let until = phases[c].stroke_start();
                    let oracle = &profiles[oracle_job(c)?].force;
                    let spliced: [Vec<f64>; 2] = std::array::from_fn(|axis| {
                        let own = &profiles[j].force[axis];
                        oracle[axis][..until].iter().chain(&own[until..]).copied().collect()
                    });
                    let p = plant::ActuatorForces::new(dt, spliced.clone())?;
                    (plant.execute(&p, &ideal)?, Some(spliced))
                }
            };
            let force = force.as_ref().unwrap_or(&profiles[j].force);
            let s = score(
                [d.position(0), d.position(1)],
                [&rec.measured.x[0], &rec.measured.x[1]],
                Some(Forces {
                    applied: [&force[0], &force[1]],
                    reference: [&reference_force[c][0], &reference_force[c][1]],
                }),
            )?;
            let keep = matches!(exec, Exec::Run(Run::Ideal)).then(|| rec.measured.x.clone());
            Ok((s, keep))
        })
        .collect::<Result<_>>()?;

    let per_job = runs.len();
    let mut executed = executed.into_iter();
    let mut cells: Vec<Vec<Cell>> =
        (0..cases.len()).map(|_| Vec::with_capacity(ROWS.len())).collect();
    for (j, profile) in profiles.into_iter().enumerate() {
        let (c, row) = jobs[j];
        let mut results: Vec<_> = executed.by_ref().take(per_job).collect();
        let oracle_until_stroke = match config.oracle_until_stroke {
            true => {
                let (c, _) = results
                    .pop()
                    .ok_or_else(|| Error::Setup("missing counterfactual run".into()))?;
                [c.e_n, c.e_p]
            }
            false => [f64::NAN; 2],
        };
        let (ideal, positions) = results.remove(0);
        let positions = positions
            .ok_or_else(|| Error::Setup("the first run of every job is the ideal one".into()))?;
        let d = &desired[c];
        let axis = |a: usize| -> Result<AxisDiagnostics> {
            let k = phases[c].stroke_start().min(d.len() - 1);
            Ok(AxisDiagnostics {
                phase_errors: phase_errors(d.position(a), &positions[a], &phases[c])?,
                error_at_stroke_start_mm: 1e3 * (positions[a][k] - d.position(a)[k]),
                no_support: spans(&profile.no_support_mask[a], d.t(), d.position(0)),
                clamped: spans(&profile.clamped_mask[a], d.t(), d.position(0)),
                out_of_range: profile.out_of_range[a].clone(),
                difference_span: difference_spans[j][a].clone(),
            })
        };
        let diagnostics = Diagnostics { axes: [axis(0)?, axis(1)?], oracle_until_stroke };
        cells[c].push(Cell {
            row,
            profile,
            ideal,
            ideal_positions: positions,
            noisy: results.into_iter().map(|(s, _)| s).collect(),
            diagnostics,
        });
    }
    Ok(SetResult { set, accepted, cases, desired, phases, reference_force, cells, aligned })
}

/// The policy behind a learned row: its own fit, or for a sensitivity row without one the
/// fit of the row it varies.
fn policy_of(
    policies: &[(Row, generalize::TaskPolicy)],
    row: Row,
) -> Result<&generalize::TaskPolicy> {
    let fitted = if row.has_own_fit() { row } else { row.sensitivity_of().unwrap_or(row) };
    policies
        .iter()
        .find(|(r, _)| *r == fitted)
        .map(|(_, p)| p)
        .ok_or_else(|| Error::Setup(format!("no fit options for row {}", fitted.name())))
}

/// The reading of Eq. 12 a learned row uses.
fn eq12_weights(config: &SuiteConfig, row: Row) -> Eq12Weights {
    match row {
        Row::Dlwr => config.eq12,
        Row::DlwrOtherEq12 => config.eq12_sensitivity,
        _ => Eq12Weights::AtNearest,
    }
}

/// The REPLAY row: the reference demonstration's logged force, sample for sample.
fn replay_profile(reference_demo: &Demonstration, desired: &Trajectory) -> Result<Profile> {
    if reference_demo.len() != desired.len() {
        return Err(Error::Setup(format!(
            "REPLAY needs the reference demonstration ({} samples) to be as long as the \
             desired trajectory ({})",
            reference_demo.len(),
            desired.len()
        )));
    }
    Ok(Profile::given([reference_demo.force(0).to_vec(), reference_demo.force(1).to_vec()]))
}

/// A learned row's [`Profile`] from the policy's force profile `fp` along `desired`.
fn learned_profile(
    policy: &generalize::TaskPolicy,
    fp: generalize::ForceProfile,
    desired: &Trajectory,
) -> Result<Profile> {
    let two = |v: &[usize]| [v.first().copied().unwrap_or(0), v.get(1).copied().unwrap_or(0)];
    let (flagged, clamped) = (two(&fp.count(Status::FAR)), two(&fp.count(Status::CLAMPED)));
    let mask = |axis: usize, flag: Status| -> Vec<bool> {
        fp.status.get(axis).map_or(Vec::new(), |s| s.iter().map(|s| s.contains(flag)).collect())
    };
    let clamped_mask = [mask(0, Status::CLAMPED), mask(1, Status::CLAMPED)];
    let no_support_mask = [mask(0, Status::NO_SUPPORT), mask(1, Status::NO_SUPPORT)];
    let mut force = fp.force.into_iter();
    let force = [force.next().unwrap_or_default(), force.next().unwrap_or_default()];
    let inputs = generalize::desired_inputs(policy.layout(), desired)?;
    let out_of_range = |axis: usize| -> Vec<Excursion> {
        let (Some(rows), Some(ranges)) = (inputs.get(axis), policy.training_ranges().get(axis))
        else {
            return Vec::new();
        };
        let names = policy.layout().input_names(axis);
        let mut out = Vec::new();
        for (j, &(lo, hi)) in ranges.iter().enumerate().take(rows.cols) {
            let mut found: Option<Excursion> = None;
            for k in 0..rows.rows {
                let v = rows.row(k)[j];
                if v >= lo && v <= hi {
                    continue;
                }
                let beyond = |x: f64| if x > hi { x - hi } else { lo - x };
                match found.as_mut() {
                    None => {
                        found = Some(Excursion {
                            input: names.get(j).cloned().unwrap_or_default(),
                            first_s: desired.t()[k],
                            depth_mm: 1e3 * desired.position(0)[k],
                            extreme: v,
                            range: (lo, hi),
                            samples: 1,
                        })
                    }
                    Some(e) => {
                        e.samples += 1;
                        if beyond(v) > beyond(e.extreme) {
                            e.extreme = v;
                        }
                    }
                }
            }
            out.extend(found);
        }
        out
    };
    Ok(Profile {
        force,
        flagged,
        clamped,
        clamped_mask,
        no_support_mask,
        out_of_range: [out_of_range(0), out_of_range(1)],
    })
}

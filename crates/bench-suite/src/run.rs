//! "Learn, then execute": fit every row on a demonstration set, generate the force
//! profile of every test case, execute it open loop on the plant, and score it.

use std::path::PathBuf;

use generalize::{Eq12Weights, Status};
use motion::{Demonstration, SavitzkyGolay, Trajectory};
use plant::{ExecOptions, Plant, PlantParams};
use rayon::prelude::*;
use serde::Serialize;

use crate::cases::{CASES, TestCase, desired_trajectory};
pub(crate) use crate::demo_sets::record_demo_set;
pub use crate::demo_sets::{Fixture, generate_demo_set, load_fixtures, sha256_hex};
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

impl SetResult {
    /// The place of the case named `case` in the per-case vectors.
    pub fn case_index(&self, case: &'static str) -> Result<usize> {
        self.cases.iter().position(|c| c.name == case).ok_or(Error::CaseNotRun { case })
    }

    /// Case `case`'s cell of `row` ([`Error::RowNotRun`] if the set did not run the row).
    pub fn cell(&self, case: usize, row: Row) -> Result<&Cell> {
        self.cells
            .get(case)
            .and_then(|cells| cells.iter().find(|cell| cell.row == row))
            .ok_or(Error::RowNotRun { row })
    }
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
    /// The ORACLE's force until the stroke starts, the job's after; `oracle_job` is the
    /// job of the same case's ORACLE row.
    OracleUntilStroke {
        oracle_job: usize,
    },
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
    run_prepared(plant, config, set, accepted, noisy_runs, prepared)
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
    /// The reference demonstration, as read (the REPLAY row's force).
    pub(crate) reference: Demonstration,
}

impl Prepared {
    pub(crate) fn new(
        config: &SuiteConfig,
        raw: &[Demonstration],
        cases: &[TestCase],
    ) -> Result<Self> {
        let reference = match raw {
            [_, _, _] => &raw[REFERENCE_DEMO],
            _ => return Err(Error::DemonstrationCount { found: raw.len() }),
        };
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
                .ok_or(Error::NotAligned)?;
        Ok(Self { cases: cases.to_vec(), desired, phases, aligned, reference: reference.clone() })
    }
}

/// How one row's force profile is made on a set, resolved once for all its cases.
enum Source {
    /// The plant's discrete-exact inverse dynamics.
    Oracle,
    /// The reference demonstration's logged force.
    Replay,
    /// The RFWR row's models.
    Rfwr(Box<crate::rfwr_row::RfwrPolicy>),
    /// A learned policy: `policies[fit]`, profiled as the `slot`-th request of the case's
    /// call, with its reading of Eq. 12.
    Learned { fit: usize, slot: usize, eq12: Eq12Weights },
}

/// The ideal execution of one job, its noisy runs and its ORACLE-until-stroke
/// counterfactual (NaN when off).
struct Executed {
    ideal: Scores,
    positions: [Vec<f64>; 2],
    noisy: Vec<Scores>,
    oracle_until_stroke: [f64; 2],
}

/// [`run_cases`] from its [`Prepared`] start.
pub(crate) fn run_prepared(
    plant: &Plant,
    config: &SuiteConfig,
    set: u32,
    accepted: bool,
    noisy_runs: u32,
    prepared: Prepared,
) -> Result<SetResult> {
    let Prepared { cases, desired, phases, aligned, reference } = prepared;
    let rows: Vec<Row> = ROWS.iter().copied().filter(|r| config.runs(*r)).collect();
    // Where the ORACLE-until-stroke executions find the ORACLE's force among the rows.
    let oracle_row = match config.oracle_until_stroke {
        true => Some(
            rows.iter()
                .position(|r| *r == Row::Oracle)
                .ok_or(Error::OracleUntilStrokeWithoutOracle)?,
        ),
        false => None,
    };
    // The fits the rows read: their own, or for a sensitivity row without one its column's.
    let fit_row =
        |row: Row| if row.has_own_fit() { row } else { row.sensitivity_of().unwrap_or(row) };
    let fits: Vec<&(Row, generalize::TrainingParams)> =
        config.fits.iter().filter(|(r, _)| rows.iter().any(|w| fit_row(*w) == *r)).collect();
    let fit_of = |row: Row| -> Result<usize> {
        let fitted = fit_row(row);
        fits.iter()
            .position(|(r, _)| *r == fitted)
            .ok_or(Error::NoFit { row: fitted, needed_by: row })
    };
    // LWPR rows that differ only in their prediction cutoff share one training (the
    // cutoff acts on predictions only): the first of them is fitted, the others read that
    // fit with their own cutoff. `owners` are the fits trained; `trained_by[i]` is the
    // place in `owners` of the training fit `i` reads.
    let without_cutoff = |t: &generalize::TrainingParams| {
        let mut t = t.clone();
        if let generalize::MethodParams::Lwpr(o) = &mut t.method {
            o.cutoff = 0.0;
        }
        t
    };
    let is_lwpr =
        |t: &generalize::TrainingParams| matches!(t.method, generalize::MethodParams::Lwpr(_));
    let mut owners: Vec<usize> = Vec::new();
    let mut trained_by: Vec<usize> = Vec::with_capacity(fits.len());
    for (i, (_, t)) in fits.iter().enumerate() {
        let shared = owners.iter().position(|&o| {
            is_lwpr(t) && is_lwpr(&fits[o].1) && without_cutoff(&fits[o].1) == without_cutoff(t)
        });
        trained_by.push(shared.unwrap_or_else(|| {
            owners.push(i);
            owners.len() - 1
        }));
    }
    let lwpr_coupling = || -> Result<&generalize::Coupling> {
        config
            .fits
            .iter()
            .find(|(r, _)| *r == Row::Lwpr)
            .map(|(_, t)| &t.coupling)
            .ok_or(Error::NoFit { row: Row::Lwpr, needed_by: Row::Rfwr })
    };
    // The RFWR row trains beside the policies: it needs only their inputs.
    let (fitted, sources) = rayon::join(
        || -> Result<Vec<generalize::TaskPolicy>> {
            // The fits of one coupling share a training set, on which they are fitted
            // together: each average path, its distance threshold and each π shared by
            // LWR and DLWR are then computed once (`fit_set_each`, bit for bit each fit
            // alone).
            let params = owners
                .iter()
                .map(|&o| Ok(generalize::PolicyParams::from(fits[o].1.clone()).check()?))
                .collect::<Result<Vec<generalize::CheckedPolicyParams>>>()?;
            let mut couplings: Vec<&generalize::Coupling> = Vec::new();
            for p in &params {
                if !couplings.contains(&&p.training().coupling) {
                    couplings.push(&p.training().coupling);
                }
            }
            let mut fitted: Vec<Option<generalize::TaskPolicy>> = vec![None; params.len()];
            for coupling in couplings {
                let group: Vec<usize> = (0..params.len())
                    .filter(|&k| &params[k].training().coupling == coupling)
                    .collect();
                let set = generalize::TrainingSet::new(&aligned.demonstrations, coupling)?;
                let each: Vec<generalize::CheckedPolicyParams> =
                    group.iter().map(|&k| params[k].clone()).collect();
                for (&k, policy) in
                    group.iter().zip(generalize::CheckedPolicyParams::fit_set_each(&each, &set))
                {
                    fitted[k] = Some(policy?);
                }
            }
            Ok(fitted.into_iter().flatten().collect())
        },
        || {
            rows.par_iter()
                .map(|&row| {
                    Ok(match row {
                        Row::Oracle => Source::Oracle,
                        Row::Replay => Source::Replay,
                        Row::Rfwr => Source::Rfwr(Box::new(crate::rfwr_row::RfwrPolicy::fit(
                            &aligned.demonstrations,
                            lwpr_coupling()?,
                        )?)),
                        learned => Source::Learned {
                            fit: fit_of(learned)?,
                            slot: 0,
                            eq12: eq12_weights(config, learned),
                        },
                    })
                })
                .collect::<Result<Vec<Source>>>()
        },
    );
    let (fitted, mut sources) = (fitted?, sources?);
    let mut learned = 0;
    for source in &mut sources {
        if let Source::Learned { slot, .. } = source {
            *slot = learned;
            learned += 1;
        }
    }
    let policies: Vec<generalize::TaskPolicy> = fits
        .iter()
        .zip(&trained_by)
        .enumerate()
        .map(|(i, ((_, training), &k))| {
            let mut policy = fitted[k].clone();
            if let (true, generalize::MethodParams::Lwpr(o)) = (owners[k] != i, &training.method) {
                policy.set_lwpr_cutoff(o.cutoff)?;
            }
            policy.set_limits(config.limits)?;
            Ok(policy)
        })
        .collect::<Result<_>>()?;

    let reference_force: Vec<[Vec<f64>; 2]> =
        desired.par_iter().map(|d| Ok(plant.oracle_continuous(d)?.f)).collect::<Result<_>>()?;

    // Job `c · rows.len() + k` is case `c` × row `rows[k]`.
    let jobs: Vec<(usize, usize)> =
        (0..cases.len()).flat_map(|c| (0..rows.len()).map(move |k| (c, k))).collect();
    // The learned rows of a case are profiled in one call, which runs Eq. 9's search once
    // for the rows whose policies share average paths (all of them at the defaults).
    let requests: Vec<(&generalize::TaskPolicy, Eq12Weights)> = sources
        .iter()
        .filter_map(|s| match s {
            Source::Learned { fit, eq12, .. } => Some((&policies[*fit], *eq12)),
            _ => None,
        })
        .collect();
    let learned_profiles: Vec<Vec<generalize::ForceProfile>> = desired
        .par_iter()
        .map(|d| generalize::force_profiles_eq12(&requests, d).into_iter().collect())
        .collect::<generalize::Result<_>>()?;
    let profiles: Vec<Profile> = jobs
        .par_iter()
        .map(|&(c, k)| match &sources[k] {
            Source::Rfwr(rfwr) => {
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
            Source::Oracle => Ok(Profile::given(plant.oracle_discrete(&desired[c])?.f)),
            Source::Replay => replay_profile(&reference, &desired[c]),
            Source::Learned { fit, slot, .. } => {
                learned_profile(&policies[*fit], &learned_profiles[c][*slot], &desired[c])
            }
        })
        .collect::<Result<_>>()?;
    // Rows that read one fit (DLWR and its Eq. 12 sensitivity row) ask Δπ the same
    // queries: their spans are computed once, from the Eq. 9 answers their profile found.
    let span_owner: Vec<usize> = (0..rows.len())
        .map(|k| match &sources[k] {
            Source::Learned { fit, .. } => (0..k)
                .find(|&o| matches!(&sources[o], Source::Learned { fit: f, .. } if f == fit))
                .unwrap_or(k),
            _ => k,
        })
        .collect();
    // DLWR rows: what Δπ was asked along each case (docs/results.md, the diagnostics).
    // Each DLWR row's training set is built once, for all its cases.
    let dlwr_sets: Vec<Option<(&generalize::TaskPolicy, generalize::TrainingSet)>> = rows
        .iter()
        .zip(&sources)
        .enumerate()
        .map(|(k, (row, source))| match source {
            Source::Learned { fit, .. }
                if row.method() == Some(generalize::Method::Dlwr) && span_owner[k] == k =>
            {
                let policy = &policies[*fit];
                let coupling = &policy.training().coupling;
                Ok(Some((policy, generalize::TrainingSet::new(&aligned.demonstrations, coupling)?)))
            }
            _ => Ok(None),
        })
        .collect::<Result<_>>()?;
    let owned_spans: Vec<Option<[Option<DifferenceSpan>; 2]>> = jobs
        .par_iter()
        .map(|&(c, k)| {
            let Some((policy, set)) = &dlwr_sets[k] else { return Ok(None) };
            let Source::Learned { slot, .. } = &sources[k] else { return Ok(None) };
            let nearest = &learned_profiles[c][*slot].nearest;
            let span = |axis: usize| -> Result<Option<DifferenceSpan>> {
                let answers = nearest.get(axis).map_or(&[][..], Vec::as_slice);
                difference_span(policy, set, axis, &desired[c], answers)
            };
            Ok(Some([span(0)?, span(1)?]))
        })
        .collect::<Result<_>>()?;
    let difference_spans: Vec<[Option<DifferenceSpan>; 2]> = jobs
        .iter()
        .map(|&(c, k)| owned_spans[c * rows.len() + span_owner[k]].clone().unwrap_or([None, None]))
        .collect();

    let dt = plant.params().device.dt;
    // One plant-side profile per job, shared by its ideal and noisy runs.
    let applied: Vec<plant::ActuatorForces> = profiles
        .iter()
        .map(|pr| plant::ActuatorForces::new(dt, pr.force.clone()))
        .collect::<std::result::Result<_, _>>()?;
    // One execution of job `j`: its score and the measured positions.
    let execute = |j: usize, exec: Exec| -> Result<(Scores, [Vec<f64>; 2])> {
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
            Exec::OracleUntilStroke { oracle_job } => {
                let until = phases[c].stroke_start();
                let oracle = &profiles[oracle_job].force;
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
        Ok((s, rec.measured.x))
    };
    let executed: Vec<Executed> = (0..jobs.len())
        .into_par_iter()
        .map(|j| {
            let ((ideal, noisy), counterfactual) = rayon::join(
                || {
                    rayon::join(
                        || execute(j, Exec::Run(Run::Ideal)),
                        || {
                            (0..noisy_runs)
                                .into_par_iter()
                                .map(|r| execute(j, Exec::Run(Run::Noisy(r))).map(|(s, _)| s))
                                .collect::<Result<Vec<Scores>>>()
                        },
                    )
                },
                || {
                    oracle_row
                        .map(|k| {
                            let oracle_job = jobs[j].0 * rows.len() + k;
                            execute(j, Exec::OracleUntilStroke { oracle_job }).map(|(s, _)| s)
                        })
                        .transpose()
                },
            );
            let (ideal, positions) = ideal?;
            let oracle_until_stroke = counterfactual?.map_or([f64::NAN; 2], |s| [s.e_n, s.e_p]);
            Ok(Executed { ideal, positions, noisy: noisy?, oracle_until_stroke })
        })
        .collect::<Result<_>>()?;

    let mut cells: Vec<Vec<Cell>> =
        (0..cases.len()).map(|_| Vec::with_capacity(rows.len())).collect();
    for ((profile, executed), (&(c, k), difference_spans)) in
        profiles.into_iter().zip(executed).zip(jobs.iter().zip(difference_spans))
    {
        let Executed { ideal, positions, noisy, oracle_until_stroke } = executed;
        let d = &desired[c];
        let [span_n, span_p] = difference_spans;
        let axis = |a: usize, difference_span: Option<DifferenceSpan>| -> Result<AxisDiagnostics> {
            let k = phases[c].stroke_start().min(d.len() - 1);
            Ok(AxisDiagnostics {
                phase_errors: phase_errors(d.position(a), &positions[a], &phases[c])?,
                error_at_stroke_start_mm: 1e3 * (positions[a][k] - d.position(a)[k]),
                no_support: spans(&profile.no_support_mask[a], d.t(), d.position(0)),
                clamped: spans(&profile.clamped_mask[a], d.t(), d.position(0)),
                out_of_range: profile.out_of_range[a].clone(),
                difference_span,
            })
        };
        let diagnostics =
            Diagnostics { axes: [axis(0, span_n)?, axis(1, span_p)?], oracle_until_stroke };
        cells[c].push(Cell {
            row: rows[k],
            profile,
            ideal,
            ideal_positions: positions,
            noisy,
            diagnostics,
        });
    }
    Ok(SetResult { set, accepted, cases, desired, phases, reference_force, cells, aligned })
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
        return Err(Error::ReplayLength {
            demonstration: reference_demo.len(),
            desired: desired.len(),
        });
    }
    Ok(Profile::given([reference_demo.force(0).to_vec(), reference_demo.force(1).to_vec()]))
}

/// A learned row's [`Profile`] from the policy's force profile `fp` along `desired`.
fn learned_profile(
    policy: &generalize::TaskPolicy,
    fp: &generalize::ForceProfile,
    desired: &Trajectory,
) -> Result<Profile> {
    let two = |v: &[usize]| [v.first().copied().unwrap_or(0), v.get(1).copied().unwrap_or(0)];
    let (flagged, clamped) = (two(&fp.count(Status::FAR)), two(&fp.count(Status::CLAMPED)));
    let mask = |axis: usize, flag: Status| -> Vec<bool> {
        fp.status.get(axis).map_or(Vec::new(), |s| s.iter().map(|s| s.contains(flag)).collect())
    };
    let clamped_mask = [mask(0, Status::CLAMPED), mask(1, Status::CLAMPED)];
    let no_support_mask = [mask(0, Status::NO_SUPPORT), mask(1, Status::NO_SUPPORT)];
    let force = [0, 1].map(|axis| fp.force.get(axis).cloned().unwrap_or_default());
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

//! "Learn, then execute": fit every row on a demonstration set, generate the force
//! profile of every test case, execute it open loop on the plant, and score it.

use std::path::{Path, PathBuf};

use motion::{Demonstration, DerivativeMode, ReadOptions, SavitzkyGolay, Table, Trajectory};
use plant::{ExecOptions, Plant, PlantParams, Recording};
use rayon::prelude::*;
use serde::Serialize;

use crate::cases::{CASES, TestCase, desired_trajectory};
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
    /// The fit options of every learned row, in [`ROWS`] order (learned rows only).
    pub fits: Vec<(Row, generalize::FitOptions)>,
    /// The Savitzky–Golay fit of the desired trajectories.
    pub savgol: SavitzkyGolay,
}

impl SuiteConfig {
    /// The documented defaults: 5 noisy runs, no demonstration sweep, default plant and
    /// the documented defaults of every method.
    pub fn new(fixtures_dir: impl Into<PathBuf>) -> Self {
        let fits = ROWS
            .iter()
            .filter_map(|r| r.method().map(|m| (*r, generalize::FitOptions::new(m))))
            .collect();
        Self {
            fixtures_dir: fixtures_dir.into(),
            noisy_runs: 5,
            demo_sets: 0,
            plant: PlantParams::default(),
            fits,
            savgol: SavitzkyGolay::default(),
        }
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

fn demonstration_from_csv(bytes: &[u8], source: &Path) -> Result<Demonstration> {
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
}

/// Everything measured for one demonstration set.
#[derive(Debug, Clone)]
pub struct SetResult {
    /// The set (0 = the fixtures).
    pub set: u32,
    /// Whether the set passed the plant's acceptance checks (always true for fixtures).
    pub accepted: bool,
    /// Per case (in [`CASES`] order) the desired trajectory.
    pub desired: Vec<Trajectory>,
    /// The continuous-oracle force per case (the force-RMSE reference).
    pub reference_force: Vec<[Vec<f64>; 2]>,
    /// `cells[case][row]`.
    pub cells: Vec<Vec<Cell>>,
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

    let aligned = align::align_demonstrations(
        raw,
        align::Reference::Index(REFERENCE_DEMO),
        &align::AlignOptions::default(),
    )
    .map_err(|e| Error::Setup(format!("aligning the demonstrations: {e}")))?;
    let policies: Vec<(Row, generalize::TaskPolicy)> = config
        .fits
        .par_iter()
        .map(|(row, opts)| Ok((*row, generalize::fit(&aligned.demonstrations, opts)?)))
        .collect::<Result<_>>()?;

    let reference_force: Vec<[Vec<f64>; 2]> =
        desired.par_iter().map(|d| Ok(plant.oracle_continuous(d)?.f)).collect::<Result<_>>()?;

    let jobs: Vec<(usize, Row)> =
        (0..cases.len()).flat_map(|c| ROWS.iter().map(move |r| (c, *r))).collect();
    let profiles: Vec<Profile> = jobs
        .par_iter()
        .map(|&(c, row)| profile_for(plant, row, &policies, &desired[c], reference))
        .collect::<Result<_>>()?;

    let runs: Vec<Run> =
        std::iter::once(Run::Ideal).chain((0..noisy_runs).map(Run::Noisy)).collect();
    // One plant-side profile per job, shared by its ideal and noisy runs.
    let applied: Vec<plant::ForceProfile> = profiles
        .iter()
        .map(|pr| plant::ForceProfile::new(plant.params().device.dt, pr.force.clone()))
        .collect::<std::result::Result<_, _>>()?;
    let exec_jobs: Vec<(usize, Run)> =
        (0..jobs.len()).flat_map(|j| runs.iter().map(move |r| (j, *r))).collect();
    let executed: Vec<(Scores, Option<[Vec<f64>; 2]>)> = exec_jobs
        .par_iter()
        .map(|&(j, run)| {
            let (c, _) = jobs[j];
            let opts = match run {
                Run::Ideal => ExecOptions {
                    seed: plant::EXECUTION_SEED_BASE,
                    ideal_sensors: true,
                    substeps: 1,
                },
                Run::Noisy(r) => ExecOptions {
                    seed: plant::EXECUTION_SEED_BASE + u64::from(r),
                    ideal_sensors: false,
                    substeps: 1,
                },
            };
            let force = &profiles[j].force;
            let rec = plant.execute(&applied[j], &opts)?;
            let d = &desired[c];
            let s = score(
                [d.position(0), d.position(1)],
                [&rec.measured.x[0], &rec.measured.x[1]],
                Some(Forces {
                    applied: [&force[0], &force[1]],
                    reference: [&reference_force[c][0], &reference_force[c][1]],
                }),
            )?;
            let keep = matches!(run, Run::Ideal).then(|| rec.measured.x.clone());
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
        let (ideal, positions) = results.remove(0);
        cells[c].push(Cell {
            row,
            profile,
            ideal,
            ideal_positions: positions.expect("the first run of every job is the ideal one"),
            noisy: results.into_iter().map(|(s, _)| s).collect(),
        });
    }
    Ok(SetResult { set, accepted, desired, reference_force, cells })
}

fn profile_for(
    plant: &Plant,
    row: Row,
    policies: &[(Row, generalize::TaskPolicy)],
    desired: &Trajectory,
    reference_demo: &Demonstration,
) -> Result<Profile> {
    match row {
        Row::Oracle => Ok(Profile {
            force: plant.oracle_discrete(desired)?.f,
            flagged: [0; 2],
            clamped: [0; 2],
        }),
        Row::Replay => {
            if reference_demo.len() != desired.len() {
                return Err(Error::Setup(format!(
                    "REPLAY needs the reference demonstration ({} samples) to be as long as the \
                     desired trajectory ({})",
                    reference_demo.len(),
                    desired.len()
                )));
            }
            Ok(Profile {
                force: [reference_demo.force(0).to_vec(), reference_demo.force(1).to_vec()],
                flagged: [0; 2],
                clamped: [0; 2],
            })
        }
        learned => {
            let policy =
                policies.iter().find(|(r, _)| *r == learned).map(|(_, p)| p).ok_or_else(|| {
                    Error::Setup(format!("no fit options for row {}", learned.name()))
                })?;
            let fp = policy.force_profile(desired)?;
            let two =
                |v: &[usize]| [v.first().copied().unwrap_or(0), v.get(1).copied().unwrap_or(0)];
            let mut force = fp.force.into_iter();
            Ok(Profile {
                force: [force.next().unwrap_or_default(), force.next().unwrap_or_default()],
                flagged: two(&fp.flagged),
                clamped: two(&fp.clamped),
            })
        }
    }
}

//! The paper's claims as a map over the plant's physics: Table 1 and every claim on each
//! configuration of a plant family × K demonstration sets, which method has the lowest
//! median error per configuration and axis, and the configuration whose Table 1 is
//! closest to the paper's (decisions 0060, 0061).

use std::collections::BTreeMap;

use motion::Demonstration;
use plant::{AcceptanceReport, Plant, PlantConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cases::{CASES, TestCase, case};
use crate::claims::{CLAIMS, ClaimResult, evaluate_claims};
use crate::error::Result;
use crate::paper::PAPER_TABLE1;
use crate::report::{SetTable, Summary};
use crate::rows::{ROWS, Row};
use crate::run::{SetResult, SuiteConfig, run_cases};

pub use crate::map_tasks::{MapPlan, PointScore, SuiteName};

/// The JSON schema identifier of `map.json`.
pub const MAP_SCHEMA: &str = "forcegen-claims-map/1";

/// The rows whose lowest median error `methods.svg` reports: the paper's four methods and
/// LR, the learned rows a user can pick.
pub const PICKABLE: [Row; 5] = [Row::Lwr, Row::Dlwr, Row::Lwpr, Row::Gwdl, Row::Lr];

/// What to map.
#[derive(Debug, Clone)]
pub struct MapConfig {
    /// The plants, in column order (names unique).
    pub configurations: Vec<PlantConfig>,
    /// Demonstration sets per configuration, K: set j uses seeds 20150 + 100·j + index, so
    /// set 0 of the default configuration is `fixtures/`.
    pub sets: u32,
    /// The methods' settings (every row's training parameters, limits, Eq. 12 readings);
    /// its `plant` is not used, each configuration brings its own.
    pub suite: SuiteConfig,
    /// The paper-nearest search, or none.
    pub search: Option<SearchConfig>,
}

impl MapConfig {
    /// Every preset × `sets` sets with the documented method defaults and the default
    /// search.
    pub fn presets(sets: u32) -> Self {
        Self {
            configurations: PlantConfig::presets(),
            sets,
            suite: SuiteConfig::new(""),
            search: Some(SearchConfig::default()),
        }
    }
}

/// One demonstration set of one configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSet {
    /// Set index j.
    pub set: u32,
    /// Seeds of demonstrations 1–3.
    pub seeds: [u64; 3],
    /// Whether the set passed the plant's acceptance checks (a set that fails is scored
    /// and counted all the same).
    pub accepted: bool,
    /// The checks it failed, with their numbers.
    pub failed_checks: Vec<String>,
}

/// One configuration of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapConfiguration {
    /// Its name.
    pub name: String,
    /// Every parameter.
    pub params: PlantConfig,
    /// What differs from the default plant, as `path = value`.
    pub differs: Vec<String>,
    /// Its demonstration sets.
    pub sets: Vec<MapSet>,
    /// How many of them failed the acceptance checks.
    pub rejected: u32,
}

/// One case × row of one set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapCell {
    /// Configuration name.
    pub configuration: String,
    /// Set index.
    pub set: u32,
    /// Test case.
    #[serde(deserialize_with = "crate::map_tasks::known_name")]
    pub case: crate::map_tasks::SuiteName,
    /// Row.
    #[serde(deserialize_with = "crate::map_tasks::known_name")]
    pub row: crate::map_tasks::SuiteName,
    /// Eq. 16 on n (m²), ideal sensors.
    pub e_n: f64,
    /// Eq. 16 on p (m²), ideal sensors.
    pub e_p: f64,
    /// Eq. 16 on n with the ORACLE's force until the stroke starts (m²).
    pub e_n_oracle_until_stroke: f64,
    /// Eq. 16 on p with the ORACLE's force until the stroke starts (m²).
    pub e_p_oracle_until_stroke: f64,
}

/// How often a claim held in one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapClaim {
    /// Claim identifier.
    pub id: &'static str,
    /// Configuration name.
    pub configuration: String,
    /// Sets in which it held (primary rows).
    pub held: u32,
    /// Sets in which it could be evaluated.
    pub of: u32,
    /// Per sensitivity row, the sets in which it held with that row in its column's place.
    pub sensitivity: Vec<MapSensitivity>,
}

/// A claim's count with a sensitivity row in place of its paper column.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSensitivity {
    /// The sensitivity row.
    pub row: &'static str,
    /// Sets in which the claim held with it.
    pub held: u32,
    /// Sets evaluated.
    pub of: u32,
}

/// The learned row with the lowest median error on one axis of one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodPick {
    /// Configuration name.
    pub configuration: String,
    /// `n` or `p`.
    pub axis: &'static str,
    /// The row with the lowest median.
    pub method: &'static str,
    /// Every pickable row's median E on this axis (m²) over the sets and the cases TC1–TC3,
    /// M2–M4, in [`PICKABLE`] order.
    pub medians: Vec<(&'static str, f64)>,
}

/// One of the paper's 24 cells beside ours.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NearestCell {
    /// Test case.
    #[serde(deserialize_with = "crate::map_tasks::known_name")]
    pub case: crate::map_tasks::SuiteName,
    /// Method.
    #[serde(deserialize_with = "crate::map_tasks::known_name")]
    pub method: crate::map_tasks::SuiteName,
    /// Ours, E_n (m²).
    pub e_n: f64,
    /// Ours, E_p (m²).
    pub e_p: f64,
    /// The paper's E_n.
    pub paper_e_n: f64,
    /// The paper's E_p.
    pub paper_e_p: f64,
}

/// One configuration the search evaluated.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchPoint {
    /// Cutting-law exponent.
    pub cutting_exponent: f64,
    /// Bearing-law exponent.
    pub bearing_exponent: f64,
    /// Depth-coupling gain.
    pub coupling_gain: f64,
    /// Device damping D (N·s/m).
    pub damping: f64,
    /// Mean |log10(ours/paper)| over the 24 cells; `None` when the plant was refused
    /// (unstable) or a run failed, with the reason.
    pub score: Option<f64>,
    /// Why there is no score.
    pub refused: Option<String>,
}

/// The paper-nearest plant: a finding beside the default, never a new default.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperNearest {
    /// How it was found (decision 0061).
    pub method: &'static str,
    /// Configurations evaluated.
    pub budget: usize,
    /// The demonstration set every candidate is scored on.
    pub set: u32,
    /// The configuration found.
    pub params: PlantConfig,
    /// Its score, mean |log10(ours/paper)| over the paper's 24 cells.
    pub score: f64,
    /// The default plant's score on the same set.
    pub default_score: f64,
    /// Its Table 1 beside the paper's.
    pub table1: Vec<NearestCell>,
    /// The default plant's Table 1 on the same set.
    pub default_table1: Vec<NearestCell>,
    /// Every point evaluated, in order.
    pub evaluated: Vec<SearchPoint>,
}

/// Where the map's numbers come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapProvenance {
    /// Version of the bench-suite crate.
    pub crate_version: &'static str,
    /// `git rev-parse HEAD` of the checkout, as given by the caller.
    pub git_commit: String,
    /// `rustc --version`, as given by the caller.
    pub rustc: String,
    /// Target architecture and OS.
    pub target: String,
    /// K, the demonstration sets per configuration.
    pub sets: u32,
    /// Seeds of demonstrations 1–3 per set index (the same in every configuration).
    pub demo_seeds: Vec<[u64; 3]>,
    /// The methods' settings.
    pub suite: SuiteConfig,
}

/// The whole map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimsMap {
    /// Schema identifier.
    pub schema: &'static str,
    /// The configurations, in column order.
    pub configurations: Vec<MapConfiguration>,
    /// Every configuration × set × case × row.
    pub cells: Vec<MapCell>,
    /// Every claim × configuration.
    pub claims: Vec<MapClaim>,
    /// Per configuration and axis, the learned row with the lowest median E.
    pub methods: Vec<MethodPick>,
    /// The paper-nearest plant, when searched.
    pub paper_nearest: Option<PaperNearest>,
    /// Provenance.
    pub provenance: MapProvenance,
}

/// Progress of [`claims_map`]: units of work done of those to do (a unit is one set of
/// one configuration, or one point of the search).
#[derive(Debug, Clone, Copy)]
pub struct MapProgress {
    /// Done.
    pub done: usize,
    /// In all.
    pub total: usize,
}

/// The seeds of demonstrations 1–3 of set `set`.
pub fn set_seeds(set: u32) -> [u64; 3] {
    let specs = plant::standard_demonstrations();
    [0, 1, 2].map(|k| plant::demo_seed(specs[k].index, set))
}

/// Demonstration set `set` of configuration `config` on its plant, by its demonstrator,
/// read back through the CSV text a fixture file would hold, with its acceptance report.
/// For the default configuration, set 0 is `fixtures/` bit for bit.
pub fn demonstration_set(
    plant: &Plant,
    config: &PlantConfig,
    set: u32,
) -> Result<(Vec<Demonstration>, AcceptanceReport)> {
    let specs = plant::standard_demonstrations();
    let folder = format!("{}/set{set}", config.name);
    let (recordings, demos) = crate::run::record_demo_set(&specs, &folder, |spec| {
        plant.demonstrate_with(spec, &config.demonstrator, plant::demo_seed(spec.index, set), false)
    })?;
    Ok((demos, plant::acceptance(&recordings, &specs)))
}

/// What one set of one configuration gave, kept small (the set's profiles are dropped).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetOutcome {
    /// The set.
    pub set: MapSet,
    /// Its cells.
    pub cells: Vec<MapCell>,
    /// The claims on its primary rows, in [`CLAIMS`] order.
    pub claims: Vec<ClaimResult>,
    /// Per sensitivity row (in [`ROWS`] order), the claims with it in its column's place.
    pub sensitivity: Vec<(Row, Vec<ClaimResult>)>,
}

/// One map cell: Table 1 and its claims on set `set` of `config` (every case, ideal
/// sensors).
pub fn map_cell(suite: &SuiteConfig, config: &PlantConfig, set: u32) -> Result<SetOutcome> {
    let plant = config.plant()?;
    let (demos, report) = demonstration_set(&plant, config, set)?;
    let result = run_cases(&plant, suite, set, &demos, report.passed(), 0, CASES)?;
    Ok(outcome_of(config, set, &report, &result))
}

fn outcome_of(
    config: &PlantConfig,
    set: u32,
    report: &AcceptanceReport,
    result: &SetResult,
) -> SetOutcome {
    let mut cells = Vec::new();
    for (c, case) in result.cases.iter().enumerate() {
        for cell in &result.cells[c] {
            cells.push(MapCell {
                configuration: config.name.clone(),
                set,
                case: case.name,
                row: cell.row.name(),
                e_n: cell.ideal.e_n,
                e_p: cell.ideal.e_p,
                e_n_oracle_until_stroke: cell.diagnostics.oracle_until_stroke[0],
                e_p_oracle_until_stroke: cell.diagnostics.oracle_until_stroke[1],
            });
        }
    }
    let sensitivity = ROWS
        .iter()
        .filter(|r| r.sensitivity_of().is_some())
        .map(|r| (*r, evaluate_claims(&SetTable::with(result, *r))))
        .collect();
    SetOutcome {
        set: MapSet {
            set,
            seeds: set_seeds(set),
            accepted: report.passed(),
            failed_checks: report
                .checks
                .iter()
                .filter(|c| !c.passed)
                .map(|c| format!("{}: {}", c.name, c.detail))
                .collect(),
        },
        cells,
        claims: evaluate_claims(&SetTable::primary(result)),
        sensitivity,
    }
}

/// `path = value` for every leaf of `config` that differs from the default plant's.
pub fn differences(config: &PlantConfig) -> Vec<String> {
    fn flatten(prefix: &str, v: &serde_json::Value, out: &mut BTreeMap<String, String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    flatten(&p, v, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.to_string());
            }
        }
    }
    let (mut ours, mut base) = (BTreeMap::new(), BTreeMap::new());
    let value = |c: &PlantConfig| serde_json::to_value(c).unwrap_or(serde_json::Value::Null);
    flatten("", &value(config), &mut ours);
    flatten("", &value(&PlantConfig::default()), &mut base);
    ours.iter()
        .filter(|(k, v)| k.as_str() != "name" && base.get(*k) != Some(*v))
        .map(|(k, v)| format!("{k} = {v}"))
        .collect()
}

/// The paper's 24 cells and ours from `cells` (one set; TC1–TC3, the four methods).
fn nearest_cells(cells: &[MapCell]) -> Vec<NearestCell> {
    PAPER_TABLE1
        .iter()
        .map(|p| {
            let ours = cells.iter().find(|c| c.case == p.case && c.row == p.method);
            NearestCell {
                case: p.case,
                method: p.method,
                e_n: ours.map_or(f64::NAN, |c| c.e_n),
                e_p: ours.map_or(f64::NAN, |c| c.e_p),
                paper_e_n: p.e_n,
                paper_e_p: p.e_p,
            }
        })
        .collect()
}

/// Mean |log10(ours / paper)| over the paper's 24 cells (NaN when one is missing or not
/// positive).
pub fn paper_score(cells: &[NearestCell]) -> f64 {
    let terms: Vec<f64> = cells
        .iter()
        .flat_map(|c| [(c.e_n, c.paper_e_n), (c.e_p, c.paper_e_p)])
        .map(|(ours, paper)| if ours > 0.0 { (ours / paper).log10().abs() } else { f64::NAN })
        .collect();
    terms.iter().sum::<f64>() / terms.len() as f64
}

/// The paper-nearest search: a grid over the cutting and bearing exponents, the depth
/// coupling and the device damping, every point scored on one demonstration set's TC1–TC3
/// (decision 0061).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchConfig {
    /// The set every point is scored on (0: the fixtures' seeds).
    pub set: u32,
    /// Cutting-law exponents (7 with the bearing's 7 is today's law, as `None`).
    pub cutting_exponents: Vec<f64>,
    /// Bearing-law exponents.
    pub bearing_exponents: Vec<f64>,
    /// Depth-coupling gains (1 is today's law).
    pub coupling_gains: Vec<f64>,
    /// Device dampings (N·s/m).
    pub dampings: Vec<f64>,
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            set: 0,
            cutting_exponents: vec![1.2, 2.0, 4.0, 7.0],
            bearing_exponents: vec![2.0, 7.0],
            coupling_gains: vec![0.25, 0.5, 1.0],
            dampings: vec![30.0, 120.0],
        }
    }
}

impl SearchConfig {
    /// Every grid point, in a fixed order.
    pub fn points(&self) -> Vec<[f64; 4]> {
        let mut out = Vec::new();
        for &c in &self.cutting_exponents {
            for &b in &self.bearing_exponents {
                for &g in &self.coupling_gains {
                    for &d in &self.dampings {
                        out.push([c, b, g, d]);
                    }
                }
            }
        }
        out
    }

    /// The configuration of grid point `p` (today's law wherever the point has today's
    /// value, so the default point is the default plant).
    pub fn configuration(p: [f64; 4]) -> PlantConfig {
        let mut c = PlantConfig::default();
        let n_s = c.medium.n_s;
        if p[0] != n_s {
            c.medium.cutting_law = Some(plant::RateLaw::cutting(p[0]));
        }
        if p[1] != n_s {
            c.medium.bearing_law = Some(plant::RateLaw::bearing(p[1]));
        }
        if p[2] != 1.0 {
            c.medium.depth_coupling = Some(plant::DepthCoupling::gain(p[2]));
        }
        c.device.damping = p[3];
        c.name = format!("cut{}-bear{}-coupling{}-D{}", p[0], p[1], p[2], p[3]);
        c
    }
}

/// Scores `config` on `set` (TC1–TC3 only).
pub(crate) fn score_point(
    suite: &SuiteConfig,
    config: &PlantConfig,
    set: u32,
) -> Result<(f64, Vec<NearestCell>)> {
    let plant = config.plant()?;
    let (demos, report) = demonstration_set(&plant, config, set)?;
    let cases: Vec<TestCase> =
        ["TC1", "TC2", "TC3"].iter().filter_map(|n| case(n)).cloned().collect();
    // The score reads the paper's four columns only: the other rows and the
    // ORACLE-until-stroke executions would not change it.
    let scored = suite.only(&[Row::Lwr, Row::Dlwr, Row::Lwpr, Row::Gwdl]);
    let result = run_cases(&plant, &scored, set, &demos, report.passed(), 0, &cases)?;
    let outcome = outcome_of(config, set, &report, &result);
    let cells = nearest_cells(&outcome.cells);
    Ok((paper_score(&cells), cells))
}

/// How many cells or points run side by side between two progress reports: enough to
/// keep every thread busy while one cell's serial parts run.
fn batch_size() -> usize {
    2 * rayon::current_num_threads()
}

/// Runs the map: every configuration × set, then the search (whose winner is mapped as a
/// configuration of its own, `paper-nearest`, after the given ones).
pub fn claims_map(
    map: &MapConfig,
    git_commit: String,
    rustc: String,
    mut progress: impl FnMut(MapProgress),
) -> Result<ClaimsMap> {
    let plan = MapPlan::new(map.clone())?;
    let k = map.sets as usize;
    let points = plan.point_tasks();
    let total = (map.configurations.len() + usize::from(map.search.is_some())) * k + points;
    let mut done = 0;
    let mut tick = || {
        done += 1;
        progress(MapProgress { done, total });
    };
    // Tasks run side by side, a batch at a time so that progress is reported from this
    // thread; results are kept in task order, as if run one by one.
    let mut scores = Vec::with_capacity(points);
    let point_tasks: Vec<usize> = (0..points).collect();
    for batch in point_tasks.chunks(batch_size()) {
        let results: Vec<PointScore> = batch.par_iter().map(|&i| plan.score_point(i)).collect();
        for r in results {
            scores.push(r);
            tick();
        }
    }
    let configurations = plan.configurations(&scores)?;
    let jobs = plan.cell_tasks(configurations.len());
    let mut outcomes = Vec::with_capacity(jobs.len());
    for batch in jobs.chunks(batch_size()) {
        let results: Vec<Result<SetOutcome>> =
            batch.par_iter().map(|&(c, set)| plan.run_cell(&configurations[c], set)).collect();
        for r in results {
            outcomes.push(r?);
            tick();
        }
    }
    plan.assemble(&scores, outcomes, git_commit, rustc)
}

/// The map from every configuration's outcomes (set after set, configuration after
/// configuration) and the search's result.
pub(crate) fn assemble_map(
    map: &MapConfig,
    configurations_run: &[PlantConfig],
    outcomes: Vec<SetOutcome>,
    paper_nearest: Option<PaperNearest>,
    git_commit: String,
    rustc: String,
) -> ClaimsMap {
    let k = map.sets as usize;
    let mut outcomes = outcomes.into_iter();
    let outcomes_of: Vec<Vec<SetOutcome>> =
        configurations_run.iter().map(|_| outcomes.by_ref().take(k).collect()).collect();
    let mut configurations = Vec::new();
    let mut cells = Vec::new();
    let mut claims = Vec::new();
    let mut methods = Vec::new();
    for (config, outcomes) in configurations_run.iter().zip(outcomes_of) {
        let sets: Vec<MapSet> = outcomes.iter().map(|o| o.set.clone()).collect();
        configurations.push(MapConfiguration {
            name: config.name.clone(),
            params: config.clone(),
            differs: differences(config),
            rejected: sets.iter().filter(|s| !s.accepted).count() as u32,
            sets,
        });
        for (i, claim) in CLAIMS.iter().enumerate() {
            let count = |results: &mut dyn Iterator<Item = &ClaimResult>| {
                let v: Vec<Option<bool>> = results.map(|r| r.holds).collect();
                (
                    v.iter().filter(|h| **h == Some(true)).count() as u32,
                    v.iter().filter(|h| h.is_some()).count() as u32,
                )
            };
            let (held, of) = count(&mut outcomes.iter().map(|o| &o.claims[i]));
            let sensitivity = ROWS
                .iter()
                .filter(|r| r.sensitivity_of().is_some())
                .map(|row| {
                    let (held, of) = count(&mut outcomes.iter().filter_map(|o| {
                        o.sensitivity.iter().find(|(r, _)| r == row).map(|(_, v)| &v[i])
                    }));
                    MapSensitivity { row: row.name(), held, of }
                })
                .collect();
            claims.push(MapClaim {
                id: claim.id,
                configuration: config.name.clone(),
                held,
                of,
                sensitivity,
            });
        }
        let config_cells: Vec<MapCell> = outcomes.into_iter().flat_map(|o| o.cells).collect();
        for (axis, name) in [(0, "n"), (1, "p")] {
            let medians: Vec<(&'static str, f64)> = PICKABLE
                .iter()
                .map(|row| {
                    let v: Vec<f64> = config_cells
                        .iter()
                        .filter(|c| c.row == row.name() && c.case != "TC0")
                        .map(|c| if axis == 0 { c.e_n } else { c.e_p })
                        .collect();
                    (row.name(), Summary::of(&v).map_or(f64::NAN, |s| s.median))
                })
                .collect();
            let best = medians
                .iter()
                .filter(|(_, m)| m.is_finite())
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or("", |(r, _)| *r);
            methods.push(MethodPick {
                configuration: config.name.clone(),
                axis: name,
                method: best,
                medians,
            });
        }
        cells.extend(config_cells);
    }
    ClaimsMap {
        schema: MAP_SCHEMA,
        configurations,
        cells,
        claims,
        methods,
        paper_nearest,
        provenance: MapProvenance {
            crate_version: env!("CARGO_PKG_VERSION"),
            git_commit,
            rustc,
            target: format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS),
            sets: map.sets,
            demo_seeds: (0..map.sets).map(set_seeds).collect(),
            suite: map.suite.clone(),
        },
    }
}

//! The benchmark suite: learn from the three demonstrations in `fixtures/`, generalize
//! to the test cases of the paper's Section 5.3 (TC1–TC3, M1–M4, and TC0 as a sanity
//! case), execute every force profile open loop on the simulated plant and score it with
//! Eq. 16. This is the only library crate that sees both the learning methods and the
//! plant.
//!
//! ```no_run
//! use forcegen_bench_suite::{SuiteConfig, reproduce};
//! let config = SuiteConfig::new("fixtures");
//! let outcome = reproduce(&config, "unknown".into(), "unknown".into(), |_| {})?;
//! println!("{}", outcome.report.table1_markdown());
//! # Ok::<(), forcegen_bench_suite::Error>(())
//! ```

pub mod cases;
pub mod claims;
pub mod closed_loop;
pub mod demo_sets;
pub mod diagnostics;
pub mod difference_span;
mod error;
pub mod figures;
pub mod map;
mod map_render;
mod map_tasks;
pub mod paper;
pub mod render;
pub mod report;
mod rfwr_row;
pub mod rows;
pub mod run;
pub mod score;
mod text;
pub mod tuned;

pub use cases::{CASES, TestCase, case, desired_trajectory};
pub use claims::{CLAIMS, Claim, ClaimResult, ClaimTable, ErrorTable, evaluate_claims};
pub use diagnostics::{Diagnostics, PHASES, Phases};
pub use error::{Error, Result};
pub use report::{Provenance, Report, Seeds, build_report, relevance_entries};
pub use rows::{ROWS, Row};
pub use run::{SetResult, SuiteConfig, load_fixtures, run_set};
pub use score::{Scores, score};

use plant::Plant;

/// What [`reproduce`] produced: the report and the fixtures' set (for the figures).
pub struct Outcome {
    /// The report.
    pub report: Report,
    /// The fixtures' set, with profiles and ideal executions.
    pub main: SetResult,
}

/// Progress of [`reproduce`]: sets done of sets to do.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Sets finished.
    pub done: u32,
    /// Sets in all (1 + demonstration sets).
    pub total: u32,
}

/// Runs the whole benchmark: the fixtures' set with `config.noisy_runs` noisy runs, then
/// `config.demo_sets` generated sets (ideal sensors only), and builds the report.
pub fn reproduce(
    config: &SuiteConfig,
    git_commit: String,
    rustc: String,
    progress: impl FnMut(Progress),
) -> Result<Outcome> {
    let (plant, fixtures, raw) = plant_and_fixtures(config)?;
    let main = run_set(&plant, config, 0, &raw, true, config.noisy_runs)?;
    finish(&plant, config, &fixtures, &raw, main, git_commit, rustc, progress)
}

/// What [`reproduce_all`] produced: Table 1's outcome, the closed-loop table and the
/// tuned variant of Table 1.
pub struct FullOutcome {
    /// The report and the fixtures' set.
    pub outcome: Outcome,
    /// Every case × feedforward row under PD feedback.
    pub closed_loop: closed_loop::ClosedLoopTable,
    /// LWR and DLWR with hyperparameters chosen by leave-one-demonstration-out validation.
    pub tuned: tuned::TunedTable,
}

/// [`reproduce`], the closed-loop table ([`closed_loop::closed_loop_table`]) and the tuned
/// table ([`tuned::tuned_table`]) on the fixtures' set, each the same, bit for bit, as
/// computed on its own. The tuned table's validation and executions do not read Table 1,
/// so they run beside it and fill the cores Table 1's longest fits leave idle; the closed
/// loop, which executes Table 1's profiles, runs after it.
pub fn reproduce_all(
    config: &SuiteConfig,
    git_commit: String,
    rustc: String,
    progress: impl FnMut(Progress),
) -> Result<FullOutcome> {
    let (plant, fixtures, raw) = plant_and_fixtures(config)?;
    let prepared = run::Prepared::new(config, &raw, CASES)?;
    let (main, tuned_runs) = rayon::join(
        || run::run_prepared(&plant, config, 0, true, config.noisy_runs, prepared.clone()),
        || {
            tuned::tune_and_execute(
                &plant,
                config,
                &raw,
                &prepared.aligned,
                &prepared.desired,
                config.noisy_runs,
            )
        },
    );
    let main = main?;
    let (closed_loop, tuned) = rayon::join(
        || closed_loop::closed_loop_table(&plant, &main, config.noisy_runs),
        || tuned_runs.and_then(|runs| runs.beside(&main)),
    );
    let (closed_loop, tuned) = (closed_loop?, tuned?);
    let outcome = finish(&plant, config, &fixtures, &raw, main, git_commit, rustc, progress)?;
    Ok(FullOutcome { outcome, closed_loop, tuned })
}

/// The plant of `config` and its fixtures, as read and as demonstrations.
fn plant_and_fixtures(
    config: &SuiteConfig,
) -> Result<(Plant, Vec<run::Fixture>, Vec<motion::Demonstration>)> {
    let plant = Plant::new(config.plant.clone())?;
    let fixtures = load_fixtures(&config.fixtures_dir)?;
    let raw = fixtures.iter().map(|f| f.demonstration.clone()).collect();
    Ok((plant, fixtures, raw))
}

/// The rest of [`reproduce`] once the fixtures' set has run: the relevance, the generated
/// demonstration sets and the report.
#[allow(clippy::too_many_arguments)]
fn finish(
    plant: &Plant,
    config: &SuiteConfig,
    fixtures: &[run::Fixture],
    raw: &[motion::Demonstration],
    main: SetResult,
    git_commit: String,
    rustc: String,
    mut progress: impl FnMut(Progress),
) -> Result<Outcome> {
    let total = 1 + config.demo_sets;
    let relevance = relevance_entries(&generalize::relevance(raw)?);
    progress(Progress { done: 1, total });
    let mut sweep = Vec::with_capacity(config.demo_sets as usize);
    for set in 1..=config.demo_sets {
        let (demos, accepted) = run::generate_demo_set(plant, set)?;
        sweep.push(run_set(plant, config, set, &demos, accepted, 0)?);
        progress(Progress { done: 1 + set, total });
    }
    let specs = plant::standard_demonstrations();
    let seeds_of =
        |set: u32| -> [u64; 3] { [0, 1, 2].map(|k| plant::demo_seed(specs[k].index, set)) };
    let provenance = Provenance {
        crate_version: env!("CARGO_PKG_VERSION"),
        git_commit,
        rustc,
        target: format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS),
        fixtures: fixtures.iter().map(|f| (f.name.clone(), f.sha256.clone())).collect(),
        seeds: Seeds {
            demonstrations: seeds_of(0),
            executions: (0..config.noisy_runs)
                .map(|r| plant::EXECUTION_SEED_BASE + u64::from(r))
                .collect(),
            demo_sets: (1..=config.demo_sets).map(seeds_of).collect(),
        },
        config: config.clone(),
    };
    Ok(Outcome { report: build_report(&main, &sweep, relevance, provenance), main })
}

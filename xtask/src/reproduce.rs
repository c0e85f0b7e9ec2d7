//! `cargo xtask reproduce-table1`: the paper's Table 1 and M1–M4 on the simulated plant.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::Command;

use std::time::Instant;

use bench_suite::{CASES, FullOutcome, Outcome, SuiteConfig, figures, reproduce, reproduce_all};

/// Arguments of `reproduce-table1`.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder for table1.{md,csv,json} and the figures (nothing else is written).
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Noisy execution runs per case and row (run r uses seed 30000 + r).
    #[arg(long, default_value_t = 5)]
    pub seeds: u32,
    /// Generated demonstration sets to sweep besides the fixtures (ideal sensors).
    #[arg(long, default_value_t = 0)]
    pub demo_seeds: u32,
    /// Folder with demo1.csv … demo3.csv.
    #[arg(long)]
    pub fixtures: Option<PathBuf>,
}

fn command_output(cmd: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(cmd).args(args).current_dir(crate::root()).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The checkout's commit (with `-dirty` when tracked files changed) and `rustc --version`.
pub fn commit_and_rustc() -> (String, String) {
    let commit = command_output("git", &["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = command_output("git", &["status", "--porcelain", "--untracked-files=no"])
        .is_some_and(|s| !s.is_empty());
    let commit = if dirty { format!("{commit}-dirty") } else { commit };
    let rustc = command_output("rustc", &["--version"]).unwrap_or_else(|| "unknown".into());
    (commit, rustc)
}

/// Writes Table 1 as Markdown, CSV and JSON, and the figures (one SVG per case, the
/// movements, the phases) in a `figures` folder, under `out` (created if missing), and
/// nothing else.
fn write_outputs(outcome: &Outcome, out: &Path) -> crate::TaskResult {
    let figures_dir = out.join("figures");
    std::fs::create_dir_all(&figures_dir)?;
    let report = &outcome.report;
    for (name, text) in [
        ("table1.md", report.to_markdown()),
        ("table1.csv", report.to_csv()),
        ("table1.json", report.to_json()),
    ] {
        motion::write_atomic(&out.join(name), text.as_bytes())?;
    }
    for (c, case) in CASES.iter().enumerate() {
        let svg = figures::case_figure(&outcome.main, c)?;
        motion::write_atomic(&figures_dir.join(format!("{}.svg", case.name)), svg.as_bytes())?;
    }
    let svg = figures::movements_figure(&outcome.main)?;
    motion::write_atomic(&figures_dir.join("movements.svg"), svg.as_bytes())?;
    let svg = figures::phases_figure(&outcome.main)?;
    motion::write_atomic(&figures_dir.join("phases.svg"), svg.as_bytes())?;
    Ok(())
}

/// Runs the benchmark and writes its outputs under `args.out` only.
pub fn run(args: Args) -> crate::TaskResult {
    let root = crate::root();
    let mut config =
        SuiteConfig::new(args.fixtures.clone().unwrap_or_else(|| root.join("fixtures")));
    config.noisy_runs = args.seeds;
    config.demo_sets = args.demo_seeds;
    let (commit, rustc) = commit_and_rustc();

    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(u64::from(1 + args.demo_seeds));
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:30}] {pos}/{len} sets ({elapsed})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message("learning, executing, scoring");
        b
    });
    let started = Instant::now();
    let full = reproduce_all(&config, commit, rustc, |p| {
        if let Some(b) = &bar {
            b.set_position(u64::from(p.done));
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let outcome = &full.outcome;
    let report = &outcome.report;

    println!("Choices behind the LWPR and DLWR columns:\n");
    println!("{}", report.choices_markdown());
    println!(
        "Table 1 (ideal sensors; E in m², Eq. 16), ours beside the paper's and the sensitivity rows:\n"
    );
    println!("{}", report.table1_markdown());
    println!("The paper's claims, on the paper's own Table 1 and on ours (primary rows):\n");
    println!("{}", report.claims_text());
    println!("Eq. 15 on the fixtures:\n");
    println!("{}", report.relevance_markdown());

    write_outputs(outcome, &args.out)?;
    println!(
        "Wrote {0}/table1.md, {0}/table1.csv, {0}/table1.json and {0}/figures/*.svg",
        args.out.display()
    );
    write_beyond_table1(&full, &args.out)?;
    eprintln!(
        "wall time: {:.2} s (Table 1 with the tuned table beside it, then the closed loop)",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Writes the closed-loop table and the tuned variant of Table 1 beside Table 1
/// (closed-loop.{md,csv,json}, tuned.{md,csv,json}, `figures/closed-loop-<case>.svg`,
/// and the figure tuning.svg).
fn write_beyond_table1(full: &FullOutcome, out: &Path) -> crate::TaskResult {
    let figures_dir = out.join("figures");
    let (closed, tuned) = (&full.closed_loop, &full.tuned);
    for (name, text) in [
        ("closed-loop.md", closed.to_markdown()),
        ("closed-loop.csv", closed.to_csv()),
        ("closed-loop.json", closed.to_json()),
    ] {
        motion::write_atomic(&out.join(name), text.as_bytes())?;
    }
    for (c, case) in full.outcome.main.cases.iter().enumerate() {
        let svg = closed.case_figure(c)?;
        let path = figures_dir.join(format!("closed-loop-{}.svg", case.name));
        motion::write_atomic(&path, svg.as_bytes())?;
    }
    println!("\nClosed loop, feedforward + PD (ideal sensors):\n");
    println!("{}", closed.ideal_markdown());
    for (name, text) in [
        ("tuned.md", tuned.to_markdown()),
        ("tuned.csv", tuned.to_csv()),
        ("tuned.json", tuned.to_json()),
    ] {
        motion::write_atomic(&out.join(name), text.as_bytes())?;
    }
    motion::write_atomic(&figures_dir.join("tuning.svg"), tuned.figure()?.as_bytes())?;
    println!(
        "Wrote {0}/closed-loop.{{md,csv,json}}, {0}/tuned.{{md,csv,json}}, \
         {0}/figures/closed-loop-*.svg and {0}/figures/tuning.svg",
        out.display()
    );
    Ok(())
}

/// `cargo xtask refresh-docs-figures`: runs the benchmark on the fixtures (ideal sensors)
/// and rewrites the figure `docs/results.md` shows, `docs/figures/table1-TC1.svg`.
pub fn refresh_docs_figures() -> crate::TaskResult {
    let root = crate::root();
    let mut config = SuiteConfig::new(root.join("fixtures"));
    config.noisy_runs = 0;
    let outcome = reproduce(&config, "docs".into(), "docs".into(), |_| {})?;
    let c = CASES.iter().position(|c| c.name == "TC1").ok_or("TC1 is missing from CASES")?;
    let path = root.join("docs/figures/table1-TC1.svg");
    std::fs::create_dir_all(root.join("docs/figures"))?;
    motion::write_atomic(&path, figures::case_figure(&outcome.main, c)?.as_bytes())?;
    println!("wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status() -> String {
        command_output("git", &["status", "--porcelain", "--untracked-files=all", "--ignored=no"])
            .expect("git status runs in the checkout")
    }

    #[test]
    fn the_main_job_leaves_the_repository_alone() {
        let out = tempfile::tempdir().unwrap();
        let before = status();
        run(Args { out: out.path().to_path_buf(), seeds: 0, demo_seeds: 0, fixtures: None })
            .unwrap();
        assert_eq!(status(), before, "reproduce-table1 changed the checkout");
        assert!(out.path().join("table1.json").is_file());
        assert!(out.path().join("figures/TC1.svg").is_file());
    }
}

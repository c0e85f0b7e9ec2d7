//! Project tasks: `cargo xtask reproduce-table1`, `cargo xtask claims-map`, `cargo xtask refresh-docs-figures`,
//! `cargo xtask fixtures [--check]`, `cargo xtask conditioning`, `cargo xtask plot-demos`,
//! `cargo xtask bench-peers`, `cargo xtask capi`.

mod bench_peers;
mod capi;
mod claims_map;
mod conditioning;
mod fixtures;
mod plot;
mod reproduce;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// forcegen project tasks.
#[derive(Parser)]
#[command(name = "xtask", about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper's Table 1 and M1–M4 on the simulated plant (writes only under --out).
    ReproduceTable1(reproduce::Args),
    /// Table 1 and every claim over a family of plants × K demonstration sets, and the
    /// paper-nearest plant (writes only under --out).
    ClaimsMap(claims_map::Args),
    /// Rewrite docs/figures/table1-TC1.svg, the figure docs/results.md shows.
    RefreshDocsFigures,
    /// Regenerate fixtures/ (the three demonstrations), or check them byte for byte.
    Fixtures {
        /// Regenerate in memory and fail if the committed files differ.
        #[arg(long)]
        check: bool,
    },
    /// Measure how oracle force errors become motion errors on test case 1 (the table in docs/plant.md).
    Conditioning,
    /// Plot the three fixture demonstrations to docs/figures/demonstrations.svg.
    PlotDemos,
    /// Time our DTW and LWPR beside dtaidistance and the reference LWPR library, side by side,
    /// and the policy step on the fixtures.
    BenchPeers(bench_peers::Args),
    /// Build libforcegen (the C ABI) and write its pkg-config file, or install it under --prefix.
    Capi(capi::Args),
}

/// The workspace root (the parent of this crate's directory).
pub fn root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().map(PathBuf::from).unwrap_or(here)
}

/// What a task returns.
pub type TaskResult = Result<(), Box<dyn std::error::Error>>;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::ReproduceTable1(args) => reproduce::run(args),
        Command::ClaimsMap(args) => claims_map::run(args),
        Command::RefreshDocsFigures => reproduce::refresh_docs_figures(),
        Command::Fixtures { check } => fixtures::run(check),
        Command::Conditioning => conditioning::run(),
        Command::PlotDemos => plot::run(),
        Command::BenchPeers(args) => bench_peers::run(args),
        Command::Capi(args) => capi::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}

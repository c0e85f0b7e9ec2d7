//! `forcegen.reproduce_table1`: the benchmark of `cargo xtask reproduce-table1`, its
//! report as JSON (the Python package returns it as a dict) and, on request, the same
//! files under a folder.

use std::path::{Path, PathBuf};

use bench_suite::{CASES, Outcome, SuiteConfig, figures, reproduce};
use forcegen::motion;
use pyo3::prelude::*;

use crate::errors::{OrRaise, invalid};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(reproduce_table1, m)?)?;
    m.add_function(wrap_pyfunction!(write_fixtures, m)?)?;
    Ok(())
}

/// Writes `table1.{md,csv,json}` and the figures under `out`, as the xtask does.
fn write_outputs(outcome: &Outcome, out: &Path) -> PyResult<()> {
    let figures_dir = out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|e| {
        pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", figures_dir.display()))
    })?;
    let report = &outcome.report;
    for (name, text) in [
        ("table1.md", report.to_markdown()),
        ("table1.csv", report.to_csv()),
        ("table1.json", report.to_json()),
    ] {
        motion::write_atomic(&out.join(name), text.as_bytes()).or_raise()?;
    }
    let mut svgs = Vec::new();
    for (c, case) in CASES.iter().enumerate() {
        svgs.push((
            format!("{}.svg", case.name),
            figures::case_figure(&outcome.main, c).or_raise()?,
        ));
    }
    svgs.push(("movements.svg".into(), figures::movements_figure(&outcome.main).or_raise()?));
    svgs.push(("phases.svg".into(), figures::phases_figure(&outcome.main).or_raise()?));
    for (name, svg) in svgs {
        motion::write_atomic(&figures_dir.join(name), svg.as_bytes()).or_raise()?;
    }
    Ok(())
}

/// Writes the three fixture demonstrations (`demo1.csv` … `demo3.csv`, byte for byte
/// the repository's `fixtures/`) into `dir`.
#[pyfunction]
fn write_fixtures(py: Python<'_>, dir: PathBuf) -> PyResult<()> {
    let files = py.detach(forcegen::plant::fixture_files).or_raise()?;
    std::fs::create_dir_all(&dir)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", dir.display())))?;
    for (name, text) in files.iter().filter(|(n, _)| n.ends_with(".csv")) {
        motion::write_atomic(&dir.join(name), text.as_bytes()).or_raise()?;
    }
    Ok(())
}

/// Runs the benchmark on the fixtures in `fixtures` and returns the report's JSON;
/// with `out`, also writes the files there.
#[pyfunction]
#[pyo3(signature = (fixtures, out, seeds, demo_sets))]
fn reproduce_table1(
    py: Python<'_>,
    fixtures: PathBuf,
    out: Option<PathBuf>,
    seeds: u32,
    demo_sets: u32,
) -> PyResult<String> {
    let mut config = SuiteConfig::new(fixtures);
    config.noisy_runs = seeds;
    config.demo_sets = demo_sets;
    let version = format!("forcegen-python {}", env!("CARGO_PKG_VERSION"));
    let outcome = py.detach(|| reproduce(&config, version, "unknown".into(), |_| {})).or_raise()?;
    if let Some(out) = &out {
        if out.as_os_str().is_empty() {
            return Err(invalid("`out` is an empty path"));
        }
        write_outputs(&outcome, out)?;
    }
    Ok(outcome.report.to_json())
}

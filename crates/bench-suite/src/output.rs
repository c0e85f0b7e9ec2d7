//! Writing a run's outputs: everything goes under one folder chosen by the caller, so a
//! run never touches the source tree unless asked to.

use std::path::{Path, PathBuf};

use crate::Outcome;
use crate::cases::CASES;
use crate::error::{Error, Result};
use crate::figures;

fn write(path: &Path, text: &str) -> Result<()> {
    motion::write_atomic(path, text.as_bytes())
        .map_err(|e| Error::Output { path: path.display().to_string(), message: e.to_string() })
}

/// Writes `table1.md`, `table1.csv`, `table1.json` and `figures/<case>.svg`,
/// `figures/movements.svg` under `out` (created if missing); returns the files written.
pub fn write_outputs(outcome: &Outcome, out: &Path) -> Result<Vec<PathBuf>> {
    let figures_dir = out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|e| Error::Output {
        path: figures_dir.display().to_string(),
        message: e.to_string(),
    })?;
    let report = &outcome.report;
    let mut written = Vec::new();
    for (name, text) in [
        ("table1.md", report.to_markdown()),
        ("table1.csv", report.to_csv()),
        ("table1.json", report.to_json()),
    ] {
        let path = out.join(name);
        write(&path, &text)?;
        written.push(path);
    }
    for (c, case) in CASES.iter().enumerate() {
        let path = figures_dir.join(format!("{}.svg", case.name));
        write(&path, &figures::case_figure(&outcome.main, c)?)?;
        written.push(path);
    }
    let path = figures_dir.join("movements.svg");
    write(&path, &figures::movements_figure(&outcome.main)?)?;
    written.push(path);
    Ok(written)
}

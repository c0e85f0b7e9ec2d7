//! Small demonstrations for tests that run the command line: 400 rows from the middle of
//! each fixture (short enough for a debug build's LWPR fits and for a fast fuzzer seed).

use std::path::{Path, PathBuf};

/// Writes `demo1.csv` … `demo3.csv` under `dir`, each the header and rows 1501–1900 of
/// the fixture of that name, and gives their paths.
pub fn fixture_slices(dir: &Path) -> Vec<PathBuf> {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    ["demo1.csv", "demo2.csv", "demo3.csv"]
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(fixtures.join(f)).unwrap();
            let mut lines = text.lines();
            let header = lines.next().unwrap();
            let rows: Vec<&str> = lines.skip(1500).take(400).collect();
            let path = dir.join(f);
            std::fs::write(&path, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
            path
        })
        .collect()
}

//! The demonstration sets a run learns from: the fixture files as a user gets them, and sets
//! generated on a plant, read back through the same CSV text a fixture file would hold.

use std::path::Path;

use motion::{Demonstration, DerivativeMode, ReadOptions, Table};
use plant::{Plant, Recording};

use crate::error::{Error, Result};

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
            let bytes = std::fs::read(&path)
                .map_err(|source| Error::Fixture { path: path.clone(), source })?;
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
    let (recordings, demos) = record_demo_set(&specs, &format!("set{set}"), |spec| {
        plant.demonstrate(spec, plant::demo_seed(spec.index, set))
    })?;
    Ok((demos, plant::acceptance(&recordings, &specs).passed()))
}

/// The three demonstrations of `specs` recorded by `record` (side by side), and each read
/// back through the CSV text a fixture file would hold, named after `folder` and the
/// demonstration's number as the fixture files are (`demo1.csv` to `demo3.csv`).
pub(crate) fn record_demo_set(
    specs: &[plant::DemoSpec; 3],
    folder: &str,
    record: impl Fn(&plant::DemoSpec) -> plant::Result<Recording> + Sync,
) -> Result<([Recording; 3], Vec<Demonstration>)> {
    let [a, b, c] = specs;
    let (a, (b, c)) = rayon::join(|| record(a), || rayon::join(|| record(b), || record(c)));
    let recordings = [a?, b?, c?];
    let demos = recordings
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let text = r.to_csv_table().to_csv_string()?;
            let name = format!("{folder}/demo{}.csv", k + 1);
            demonstration_from_csv(text.as_bytes(), Path::new(&name))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((recordings, demos))
}

//! One full case (fit every row, predict, execute), the fixtures set, one cell of the
//! claims map and the whole table.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use forcegen_bench_suite::run::run_cases;
use forcegen_bench_suite::{SuiteConfig, case, load_fixtures, reproduce, run_set};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("table1");
    group.sample_size(10);
    let config = SuiteConfig::new(fixtures());
    let plant = plant::Plant::new(config.plant.clone()).unwrap();
    let raw: Vec<_> =
        load_fixtures(&fixtures()).unwrap().into_iter().map(|f| f.demonstration).collect();
    let tc1 = [case("TC1").unwrap().clone()];
    group.bench_function("one case: TC1, fit all rows, predict, execute (ideal + 5 noisy)", |b| {
        b.iter(|| run_cases(&plant, &config, 0, &raw, true, 5, &tc1).unwrap())
    });
    group.bench_function("fixtures set, ideal sensors only (fit all rows, 7 cases)", |b| {
        b.iter(|| run_set(&plant, &config, 0, &raw, true, 0).unwrap())
    });
    let near_newtonian = plant::PlantConfig::preset("near-newtonian").unwrap();
    group.bench_function(
        "one map cell: near-newtonian, set 1 (demonstrate, Table 1, claims)",
        |b| b.iter(|| forcegen_bench_suite::map::map_cell(&config, &near_newtonian, 1).unwrap()),
    );
    group.bench_function("whole table, 5 noisy runs", |b| {
        b.iter(|| reproduce(&config, "bench".into(), "bench".into(), |_| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The claims map: its default column is reproduce-table1's, it is deterministic, and the
//! ORACLE row stays at rounding level in every configuration, and its tasks run apart and
//! merged give the local map. The map runs with K ≤ 2, few configurations and rows here; the
//! full map is `cargo xtask claims-map`.

use std::path::PathBuf;

use forcegen_bench_suite::map::{
    MapConfig, MapPlan, PointScore, SearchConfig, SetOutcome, claims_map, demonstration_set,
    map_cell, paper_score,
};
use forcegen_bench_suite::score::tracking_error;
use forcegen_bench_suite::{CASES, Row, SuiteConfig, desired_trajectory, reproduce};
use plant::{ExecOptions, PlantConfig};

fn suite() -> SuiteConfig {
    SuiteConfig::new(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures"))
}

#[test]
fn the_default_column_is_reproduce_table1s_table_and_verdicts() {
    let mut config = suite();
    config.noisy_runs = 0;
    let outcome = reproduce(&config, "test".into(), "test".into(), |_| {}).unwrap();
    let cell = map_cell(&suite(), &PlantConfig::default(), 0).unwrap();
    assert!(cell.set.accepted);
    let ours: Vec<_> = cell.claims.iter().map(|c| (c.id, c.holds)).collect();
    let table1: Vec<_> = outcome.report.claims.iter().map(|c| (c.id, c.ours)).collect();
    assert_eq!(ours, table1);
    assert_eq!(cell.cells.len(), outcome.report.records.len());
    for (m, r) in cell.cells.iter().zip(&outcome.report.records) {
        assert_eq!((m.case, m.row), (r.case, r.row));
        assert_eq!((m.e_n, m.e_p), (r.ideal.e_n, r.ideal.e_p), "{} {}", m.case, m.row);
    }
    // The sensitivity rows' verdicts are the report's too.
    for (k, c) in outcome.report.claims.iter().enumerate() {
        for s in &c.sensitivity {
            let (_, mine) = cell.sensitivity.iter().find(|(r, _)| r.name() == s.row).unwrap();
            assert_eq!(mine[k].holds, s.holds, "{} with {}", c.id, s.row);
        }
    }
}

#[test]
fn the_map_is_deterministic() {
    let map = MapConfig {
        configurations: vec![PlantConfig::preset("near-newtonian").unwrap()],
        sets: 1,
        suite: suite(),
        search: None,
    };
    let a = claims_map(&map, "test".into(), "test".into(), |_| {}).unwrap();
    let b = claims_map(&map, "test".into(), "test".into(), |_| {}).unwrap();
    assert_eq!(a.to_json(), b.to_json());
    assert_eq!(a.to_markdown(), b.to_markdown());
    assert_eq!(a.map_svg(), b.map_svg());
    assert_eq!(a.methods_svg(), b.methods_svg());
    assert_eq!(a.claims.len(), forcegen_bench_suite::CLAIMS.len());
    assert_eq!(a.cells.len(), CASES.len() * forcegen_bench_suite::ROWS.len());
    assert_eq!(a.methods.len(), 2);
    let json: serde_json::Value = serde_json::from_str(&a.to_json()).unwrap();
    for key in ["schema", "configurations", "cells", "claims", "paper_nearest", "provenance"] {
        assert!(json.get(key).is_some(), "map.json lacks {key}");
    }
    assert_eq!(json["configurations"][0]["name"], "near-newtonian");
    assert_eq!(json["provenance"]["demo_seeds"][0], serde_json::json!([20151, 20152, 20153]));
}

#[test]
fn the_oracle_stays_at_rounding_level_in_every_configuration() {
    let ideal = ExecOptions { ideal_sensors: true, ..Default::default() };
    let savgol = suite().savgol;
    for config in PlantConfig::presets() {
        let plant = config.plant().unwrap();
        let (demos, _) = demonstration_set(&plant, &config, 0).unwrap();
        let reference = &demos[2];
        let x: Vec<Vec<f64>> =
            (0..2).map(|i| reference.trajectory().position(i).to_vec()).collect();
        for case in CASES {
            let d = desired_trajectory(case, reference.axes(), reference.t(), &x, &savgol).unwrap();
            let run = plant.execute(&plant.oracle_discrete(&d).unwrap(), &ideal).unwrap();
            for axis in 0..2 {
                let e = tracking_error(d.position(axis), &run.measured.x[axis]).unwrap();
                assert!(e < 1e-10, "{} {} axis {axis}: E = {e}", config.name, case.name);
            }
        }
    }
}

#[test]
fn the_search_grid_holds_the_default_plant_and_the_papers_table_scores_zero() {
    let c = SearchConfig::configuration([7.0, 7.0, 1.0, 30.0]);
    assert_eq!(PlantConfig { name: "default".into(), ..c.clone() }, PlantConfig::default());
    assert!(SearchConfig::default().points().contains(&[7.0, 7.0, 1.0, 30.0]));
    let paper: Vec<_> = forcegen_bench_suite::paper::PAPER_TABLE1
        .iter()
        .map(|p| forcegen_bench_suite::map::NearestCell {
            case: p.case,
            method: p.method,
            e_n: p.e_n,
            e_p: p.e_p,
            paper_e_n: p.e_n,
            paper_e_p: p.e_p,
        })
        .collect();
    assert_eq!(paper_score(&paper), 0.0);
    let mut tenfold = paper.clone();
    tenfold.iter_mut().for_each(|c| c.e_p *= 10.0);
    assert!((paper_score(&tenfold) - 0.5).abs() < 1e-12);
}

/// A map cheap enough for a test: two sets, two configurations, three rows.
fn small_map(search: Option<SearchConfig>) -> MapConfig {
    MapConfig {
        configurations: vec![
            PlantConfig::default(),
            PlantConfig::preset("near-newtonian").unwrap(),
        ],
        sets: 2,
        suite: suite().only(&[Row::Oracle, Row::Lr, Row::Lwr]),
        search,
    }
}

#[test]
fn tasks_run_apart_and_merged_give_the_local_map_with_several_sets() {
    let map = small_map(None);
    let local = claims_map(&map, "c".into(), "r".into(), |_| {}).unwrap();
    let again = claims_map(&map, "c".into(), "r".into(), |_| {}).unwrap();
    assert_eq!(local.to_json(), again.to_json(), "two local runs with K = 2 differ");
    let plan = MapPlan::new(map).unwrap();
    assert_eq!(plan.point_tasks(), 0);
    let configurations = plan.configurations(&[]).unwrap();
    let tasks = plan.cell_tasks(configurations.len());
    assert_eq!(tasks.len(), 4);
    // In reverse order, as a scheduler might finish them, each through its bytes.
    let mut outcomes: Vec<(usize, SetOutcome)> = tasks
        .iter()
        .enumerate()
        .rev()
        .map(|(i, &(c, set))| {
            let bytes = plan.run_cell(&configurations[c], set).unwrap().to_bytes();
            (i, SetOutcome::from_bytes(&bytes).unwrap())
        })
        .collect();
    outcomes.sort_by_key(|(i, _)| *i);
    let merged = plan
        .assemble(&[], outcomes.into_iter().map(|(_, o)| o).collect(), "c".into(), "r".into())
        .unwrap();
    assert_eq!(merged.to_json(), local.to_json());
    assert_eq!(merged.to_markdown(), local.to_markdown());
    assert_eq!(merged.map_svg(), local.map_svg());
}

#[test]
fn a_search_run_as_tasks_picks_the_local_searchs_plant() {
    let search = SearchConfig {
        set: 0,
        cutting_exponents: vec![2.0],
        bearing_exponents: vec![7.0],
        coupling_gains: vec![1.0],
        dampings: vec![120.0],
    };
    let map = MapConfig { sets: 1, configurations: vec![], ..small_map(Some(search)) };
    let plan = MapPlan::new(map.clone()).unwrap();
    assert_eq!(plan.point_tasks(), 2);
    let scores: Vec<PointScore> = (0..plan.point_tasks())
        .map(|i| PointScore::from_bytes(&plan.score_point(i).to_bytes()).unwrap())
        .collect();
    assert_eq!(scores[0], plan.score_point(0), "a point's score changed through its bytes");
    let configurations = plan.configurations(&scores).unwrap();
    assert_eq!(configurations.len(), 1);
    assert_eq!(configurations[0].name, "paper-nearest");
    let outcomes = plan
        .cell_tasks(configurations.len())
        .into_iter()
        .map(|(c, set)| plan.run_cell(&configurations[c], set).unwrap())
        .collect();
    let merged = plan.assemble(&scores, outcomes, "c".into(), "r".into()).unwrap();
    let local = claims_map(&map, "c".into(), "r".into(), |_| {}).unwrap();
    assert_eq!(merged.to_json(), local.to_json());
    // Too few results, or bytes of another kind, are refused with a message.
    assert!(plan.assemble(&scores[..1], vec![], "c".into(), "r".into()).is_err());
    let err = SetOutcome::from_bytes(b"forcegen-map-task/0\n").unwrap_err().to_string();
    assert!(err.contains("not a forcegen map task result"), "{err}");
}

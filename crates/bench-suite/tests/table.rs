//! The benchmark end to end on the committed fixtures.

use std::path::PathBuf;
use std::sync::OnceLock;

use forcegen_bench_suite::{CASES, Outcome, ROWS, Row, SuiteConfig, reproduce};

fn config(noisy_runs: u32) -> SuiteConfig {
    let fixtures = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let mut c = SuiteConfig::new(fixtures);
    c.noisy_runs = noisy_runs;
    c
}

fn outcome() -> &'static Outcome {
    static OUTCOME: OnceLock<Outcome> = OnceLock::new();
    OUTCOME.get_or_init(|| {
        reproduce(&config(1), "test".into(), "test".into(), |_| {}).expect("the benchmark runs")
    })
}

#[test]
fn two_runs_give_byte_identical_json() {
    let again = reproduce(&config(1), "test".into(), "test".into(), |_| {}).unwrap();
    assert_eq!(outcome().report.to_json(), again.report.to_json());
    assert_eq!(outcome().report.to_csv(), again.report.to_csv());
}

#[test]
fn every_case_and_row_has_a_record() {
    let report = &outcome().report;
    assert_eq!(report.records.len(), CASES.len() * ROWS.len());
    for r in &report.records {
        assert!(r.ideal.e_n.is_finite() && r.ideal.e_p.is_finite(), "{} {}", r.case, r.row);
        assert_eq!(r.noisy.as_ref().map(|n| n.runs), Some(1));
    }
    assert_eq!(report.claims.len(), 5);
}

#[test]
fn oracle_is_the_floor_with_ideal_sensors() {
    let main = &outcome().main;
    for (c, case) in CASES.iter().enumerate() {
        let oracle = main.cells[c].iter().find(|cell| cell.row == Row::Oracle).unwrap();
        // Execution starts from rest at 0, so sample 0 carries the desired trajectory's
        // initial offset (about a micrometre); every later sample must be exact to rounding.
        let d = &main.desired[c];
        let floor = [d.position(0)[0].powi(2), d.position(1)[0].powi(2)];
        for (e, f, axis) in [(oracle.ideal.e_n, floor[0], "n"), (oracle.ideal.e_p, floor[1], "p")] {
            assert!(
                e <= f + 1e-16,
                "{}: ORACLE E_{axis} = {e:e} exceeds the initial-offset floor {f:e}",
                case.name
            );
        }
        // The force RMSE is taken against the continuous oracle (Savitzky-Golay v_d, a_d),
        // which differs from the discrete-exact force by 0.3-0.5 N RMS (finite-difference
        // velocities in the medium's steep creep regime). On TC0, demonstration 3 itself,
        // LWPR regresses onto that demonstration's own smooth force and lands closer to the
        // continuous oracle (0.28 vs 0.38 N on n) than the discrete ORACLE does, although it
        // tracks far worse; docs/results.md reports this. On every generalization case the
        // ORACLE's force must be the closest.
        if case.name == "TC0" {
            continue;
        }
        for cell in main.cells[c].iter().filter(|cell| cell.row.method().is_some()) {
            for (o, l) in [
                (oracle.ideal.force_rmse_n, cell.ideal.force_rmse_n),
                (oracle.ideal.force_rmse_p, cell.ideal.force_rmse_p),
            ] {
                assert!(
                    o < l,
                    "{}: ORACLE force RMSE {o} not below {} {l}",
                    case.name,
                    cell.row.name()
                );
            }
        }
    }
}

#[test]
fn desired_trajectories_have_the_documented_length_and_scale() {
    let main = &outcome().main;
    let tc0 = &main.desired[0];
    for (c, case) in CASES.iter().enumerate() {
        let d = &main.desired[c];
        assert_eq!(d.len(), 8400, "{}", case.name);
        // Savitzky-Golay smoothing is linear, so a scaled case is the scaled TC0.
        for k in (0..d.len()).step_by(97) {
            assert!((d.position(0)[k] - case.scale_n * tc0.position(0)[k]).abs() < 1e-12);
            assert!((d.position(1)[k] - case.scale_p * tc0.position(1)[k]).abs() < 1e-12);
        }
    }
    assert!(forcegen_bench_suite::case("M1").is_some_and(|c| c.name == "TC1"));
}

#[test]
fn replay_of_demonstration_3_tracks_it() {
    let main = &outcome().main;
    let replay = main.cells[0].iter().find(|cell| cell.row == Row::Replay).unwrap();
    // Replaying the logged actor force open loop, without the demonstrator's feedback,
    // drifts; it must still end near demonstration 3's depth and stroke.
    assert!(replay.ideal.final_depth_error_mm.abs() < 2.0, "{:?}", replay.ideal);
    assert!(replay.ideal.final_stroke_error_mm.abs() < 20.0, "{:?}", replay.ideal);
}

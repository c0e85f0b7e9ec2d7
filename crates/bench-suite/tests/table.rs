//! The benchmark end to end on the committed fixtures.

use std::path::PathBuf;
use std::sync::OnceLock;

use forcegen_bench_suite::{CASES, Outcome, PHASES, ROWS, Row, SuiteConfig, reproduce};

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
    assert_eq!(report.claims.len(), forcegen_bench_suite::CLAIMS.len());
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

#[test]
fn phase_parts_sum_to_each_total() {
    let main = &outcome().main;
    for (c, case) in CASES.iter().enumerate() {
        for cell in &main.cells[c] {
            for (axis, total) in [(0, cell.ideal.e_n), (1, cell.ideal.e_p)] {
                let parts = cell.diagnostics.axes[axis].phase_errors;
                let sum: f64 = parts.iter().sum();
                assert!(
                    (sum - total).abs() <= 1e-12 * total.abs(),
                    "{} {} axis {axis}: parts sum to {sum:e}, E = {total:e}",
                    case.name,
                    cell.row.name()
                );
            }
        }
    }
}

#[test]
fn the_oracle_phase_parts_are_rounding() {
    let main = &outcome().main;
    for (c, case) in CASES.iter().enumerate() {
        let oracle = main.cells[c].iter().find(|cell| cell.row == Row::Oracle).unwrap();
        let d = &main.desired[c];
        for axis in 0..2 {
            let parts = oracle.diagnostics.axes[axis].phase_errors;
            // Rest carries the initial offset of the desired trajectory (execution starts
            // from rest at 0); every later phase is exact to rounding.
            assert!(parts[0] <= d.position(axis)[0].powi(2) + 1e-16, "{}: {parts:?}", case.name);
            for (name, e) in PHASES.iter().zip(parts).skip(1) {
                assert!(e < 1e-20, "{} axis {axis}: ORACLE {name} part {e:e}", case.name);
            }
            assert!(oracle.diagnostics.axes[axis].error_at_stroke_start_mm.abs() < 1e-6);
        }
        // Its counterfactual is itself.
        assert_eq!(oracle.diagnostics.oracle_until_stroke, [oracle.ideal.e_n, oracle.ideal.e_p]);
    }
}

#[test]
fn the_phases_follow_the_plan_of_demonstration_3() {
    // Demonstration 3: hold 0.5 s, plunge 1.8 s, dwell 0.5 s, stroke 4.8 s, hold 0.8 s.
    // A motion phase starts once 0.5 % of the axis's range is covered (after the plan's
    // start) and ends within 0.5 % of its target (before the plan's end); the measured
    // positions also lag the plan.
    let main = &outcome().main;
    let tc1 = CASES.iter().position(|c| c.name == "TC1").unwrap();
    let start = main.phases[tc1].start_times(main.desired[tc1].t());
    let plan = [0.0, 0.5, 2.3, 2.8, 7.6];
    for (k, (s, p)) in start.iter().zip(plan).enumerate() {
        let ok =
            if k == 2 || k == 4 { *s > p - 0.6 && *s < p + 0.2 } else { *s >= p && *s < p + 0.6 };
        assert!(ok, "{}: starts at {s} s, plan {p} s", PHASES[k]);
    }
}

#[test]
fn the_cutoff_decides_where_lwpr_has_no_support() {
    let main = &outcome().main;
    let unsupported = |case: &str, row: Row| -> usize {
        let c = CASES.iter().position(|c| c.name == case).unwrap();
        let cell = main.cells[c].iter().find(|cell| cell.row == row).unwrap();
        cell.diagnostics.axes.iter().flat_map(|a| &a.no_support).map(|s| s.samples).sum()
    };
    // With cutoff 0 a receptive field is active wherever its activation is not 0; with
    // the C interface's 0.001 the TC2 plunge leaves every field behind.
    assert!(unsupported("TC2", Row::LwprOtherCutoff) > 100);
    for case in CASES {
        assert!(
            unsupported(case.name, Row::Lwpr) <= unsupported(case.name, Row::LwprOtherCutoff),
            "{}",
            case.name
        );
    }
    let report = &outcome().report;
    assert_eq!(report.choices.lwpr_cutoff, 0.0);
    assert_eq!(report.provenance.config.lwpr_cutoff(Row::Lwpr), Some(0.0));
    assert_eq!(report.provenance.config.lwpr_cutoff(Row::LwprOtherCutoff), Some(0.001));
    assert!(report.to_markdown().contains("LWPR prediction cutoff 0 "));
}

#[test]
fn every_claim_is_judged_on_the_papers_table_and_ours_with_its_quotation() {
    let report = &outcome().report;
    let text = report.to_markdown();
    for c in &report.claims {
        assert!(!c.quote.is_empty() && !c.section.is_empty(), "{}", c.id);
        assert!(text.contains(c.id), "{} missing from the Markdown", c.id);
        // One verdict per sensitivity row: LWPR at cutoff 0.001, DLWR with Eq. 12 at the
        // query, RFWR in LWPR's place, DLWR and GWDL with Eq. 9 in z-units.
        assert_eq!(c.sensitivity.len(), 5, "{}", c.id);
        for v in &c.sensitivity {
            assert_eq!(v.flips, v.holds != c.ours, "{} {}", c.id, v.row);
        }
    }
}

#[test]
fn dlwr_rows_report_what_their_second_term_was_asked() {
    let main = &outcome().main;
    for (c, case) in CASES.iter().enumerate() {
        for cell in &main.cells[c] {
            let is_dlwr = cell.row.method() == Some(generalize::Method::Dlwr);
            for (axis, d) in cell.diagnostics.axes.iter().enumerate() {
                let Some(span) = &d.difference_span else {
                    assert!(
                        !is_dlwr,
                        "{} {} axis {axis}: no difference span",
                        case.name,
                        cell.row.name()
                    );
                    continue;
                };
                assert!(
                    is_dlwr,
                    "{} {}: a difference span on a non-DLWR row",
                    case.name,
                    cell.row.name()
                );
                let desired = main.desired[c].len();
                assert_eq!(span.queries, desired);
                // Three demonstrations differ in at most two independent directions.
                assert_eq!(span.rank_counts.len(), 3);
                assert_eq!(span.rank_counts.iter().sum::<usize>(), desired);
                assert!(span.inputs > 2, "{} inputs", span.inputs);
                assert!((0.0..=1.0).contains(&span.median_share_outside));
                assert!(span.mostly_outside <= desired && span.dpi_no_support <= desired);
            }
        }
    }
}

#[test]
fn the_eq9_rows_search_in_z_units_and_vary_their_column_only() {
    let config = config(0);
    for (row, column) in
        [(Row::DlwrStandardizedEq9, Row::Dlwr), (Row::GwdlStandardizedEq9, Row::Gwdl)]
    {
        assert_eq!(row.sensitivity_of(), Some(column));
        assert_eq!(config.nearest_metric(row), Some(generalize::NearestMetric::Standardized));
        assert_eq!(config.nearest_metric(column), Some(generalize::NearestMetric::Raw));
        let fit = |r: Row| config.fits.iter().find(|(f, _)| *f == r).unwrap().1.clone();
        let (mut a, b) = (fit(row), fit(column));
        a.nearest = b.nearest;
        assert_eq!(a, b, "{} differs from {} beyond Eq. 9's units", row.name(), column.name());
    }
    // The metric moves DLWR's TC3 figures (docs/decisions/0076-eq9-distance-units.md).
    let main = &outcome().main;
    let tc3 = CASES.iter().position(|c| c.name == "TC3").unwrap();
    let e = |r: Row| main.cells[tc3].iter().find(|c| c.row == r).unwrap().ideal.e_n;
    assert_ne!(e(Row::Dlwr), e(Row::DlwrStandardizedEq9));
}

//! `forcegen regress` end to end with the two incremental learners, `--method lwpr` and
//! `--method rfwr`: one body per behaviour, run over both.

mod common;
use common::forcegen;

use std::path::Path;

/// One incremental learner as the command line is given it.
struct Learner {
    /// The `--method` value.
    method: &'static str,
    /// The query rows (columns in another order than the training file's).
    query: &'static str,
    /// The `--set` options of the deterministic run.
    sets: &'static [&'static str],
    /// `--set` values it refuses, each with a word its message must hold.
    bad_sets: &'static [(&'static str, &'static str)],
    /// Other flags it refuses, each with the flag its message must name.
    bad_flags: &'static [(&'static [&'static str], &'static str)],
}

const LEARNERS: [Learner; 2] = [
    Learner {
        method: "lwpr",
        // The query names the columns in another order and carries an extra column.
        query: "b,extra,a\n0.2,9,0.3\n-0.5,9,-1.1\n0.9,9,1.2\n",
        sets: &["norm_in=1,1", "init_d=4"],
        bad_sets: &[
            ("init_d=0", "init_d"),
            ("w_gen=1.5", "w_gen"),
            ("diag_only=maybe", "diag_only"),
            ("bandwidth=1", "bandwidth"),
            ("norm_in=1,2,3", "norm_in"),
        ],
        bad_flags: &[(&["--order", "random"], "--order")],
    },
    Learner {
        method: "rfwr",
        query: "b,a\n0.2,0.3\n-0.5,-1.1\n0.9,1.2\n",
        // init_d = 25 (kernel σ = 0.2 at the start) follows sin(2a); the metric then adapts.
        sets: &["init_d=25"],
        bad_sets: &[
            ("init_d=0", "init_d"),
            ("update_d=maybe", "update_d"),
            ("init_alpha=0", "init_alpha"),
            ("penalty=-1", "penalty"),
            ("w_gen=1.5", "w_gen"),
            ("add_threshold=0.5", "add_threshold"),
            ("norm_in=1,2,3", "norm_in"),
            ("init_p=-1", "init_p"),
        ],
        bad_flags: &[(&["--epochs", "0"], "--epochs")],
    },
];

/// The training file (`common::sine_plane_csv`) and `learner`'s query in `dir`.
fn write_inputs(dir: &Path, learner: &Learner) -> (String, String) {
    let (t, q) = (dir.join("train.csv"), dir.join("query.csv"));
    std::fs::write(&t, common::sine_plane_csv()).unwrap();
    std::fs::write(&q, learner.query).unwrap();
    (t.to_str().unwrap().to_string(), q.to_str().unwrap().to_string())
}

#[test]
fn incremental_learners_predict_with_confidence_and_are_deterministic() {
    for learner in &LEARNERS {
        let m = learner.method;
        let dir = tempfile::tempdir().unwrap();
        let (t, q) = write_inputs(dir.path(), learner);
        let mut args = vec![
            "regress", "--method", m, "--train", &t, "--query", &q, "--epochs", "30", "--order",
            "shuffle", "--seed", "3",
        ];
        for &set in learner.sets {
            args.extend(["--set", set]);
        }
        let out = forcegen(&args);
        assert!(out.status.success(), "{m}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("y_pred,confidence,supported"), "{m}");
        let rows: Vec<(f64, f64)> = lines
            .map(|l| {
                let (a, rest) = l.split_once(',').unwrap();
                let (b, supported) = rest.split_once(',').unwrap();
                assert_eq!(supported, "1", "{m}: {l}");
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
        let truth = [(0.6f64).sin() + 0.1, (-2.2f64).sin() - 0.25, (2.4f64).sin() + 0.45];
        assert_eq!(rows.len(), 3, "{m}");
        for ((p, c), t) in rows.iter().zip(truth) {
            assert!((p - t).abs() < 0.1, "{m}: prediction {p}, truth {t}");
            assert!(c.is_finite() && *c >= 0.0, "{m}: confidence {c}");
        }
        let again = forcegen(&args);
        assert_eq!(text.as_bytes(), again.stdout.as_slice(), "{m}: same seed, same output");

        // File order (the default) with an output file.
        let p = dir.path().join("pred.csv");
        let out = forcegen(&[
            "regress",
            "--method",
            m,
            "--train",
            &t,
            "--query",
            &q,
            "--out",
            p.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{m}: {}", String::from_utf8_lossy(&out.stderr));
        let written = std::fs::read_to_string(&p).unwrap();
        assert!(written.starts_with("y_pred,confidence,supported\n"), "{m}: {written}");
        assert_eq!(written.lines().count(), 4, "{m}: {written}");
    }
}

#[test]
fn incremental_learners_reject_bad_parameters() {
    for learner in &LEARNERS {
        let m = learner.method;
        let dir = tempfile::tempdir().unwrap();
        let (t, q) = write_inputs(dir.path(), learner);
        for &(set, needle) in learner.bad_sets {
            let out =
                forcegen(&["regress", "--method", m, "--train", &t, "--query", &q, "--set", set]);
            assert!(!out.status.success(), "{m}: --set {set} was accepted");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(needle), "{m}: --set {set}: {err}");
        }
        // Every refused flag of either learner is refused by both.
        for &(flags, needle) in LEARNERS.iter().flat_map(|l| l.bad_flags) {
            let mut args = vec!["regress", "--method", m, "--train", &t, "--query", &q];
            args.extend(flags);
            let out = forcegen(&args);
            assert!(!out.status.success(), "{m}: {flags:?} was accepted");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(needle), "{m}: {flags:?}: {err}");
        }
    }
}

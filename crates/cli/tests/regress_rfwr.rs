//! `forcegen regress --method rfwr` end to end, with the flags of `--method lwpr`.

mod common;
use common::forcegen;

use std::path::Path;

/// Training rows of y = sin(2 a) + 0.5 b on a 25 × 8 grid, columns a, b, y.
fn write_inputs(dir: &Path) -> (String, String) {
    let mut train = String::from("a,b,y\n");
    for i in 0..25 {
        for k in 0..8 {
            let a = -1.5 + 3.0 * i as f64 / 24.0;
            let b = -1.0 + 2.0 * k as f64 / 7.0;
            train.push_str(&format!("{a},{b},{}\n", (2.0 * a).sin() + 0.5 * b));
        }
    }
    let query = "b,a\n0.2,0.3\n-0.5,-1.1\n0.9,1.2\n";
    let (t, q) = (dir.join("train.csv"), dir.join("query.csv"));
    std::fs::write(&t, train).unwrap();
    std::fs::write(&q, query).unwrap();
    (t.to_str().unwrap().to_string(), q.to_str().unwrap().to_string())
}

#[test]
fn rfwr_predicts_with_confidence_and_is_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let (t, q) = write_inputs(dir.path());
    // init_d = 25 (kernel σ = 0.2 at the start) follows sin(2a); the metric then adapts.
    let args = [
        "regress",
        "--method",
        "rfwr",
        "--train",
        &t,
        "--query",
        &q,
        "--epochs",
        "30",
        "--order",
        "shuffle",
        "--seed",
        "3",
        "--set",
        "init_d=25",
    ];
    let out = forcegen(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("y_pred,confidence,supported"));
    let rows: Vec<(f64, String)> = lines
        .map(|l| {
            let (a, rest) = l.split_once(',').unwrap();
            let (b, supported) = rest.split_once(',').unwrap();
            assert_eq!(supported, "1", "{l}");
            (a.parse().unwrap(), b.to_string())
        })
        .collect();
    let truth = [(0.6f64).sin() + 0.1, (-2.2f64).sin() - 0.25, (2.4f64).sin() + 0.45];
    assert_eq!(rows.len(), 3);
    for ((p, c), t) in rows.iter().zip(truth) {
        assert!((p - t).abs() < 0.1, "prediction {p}, truth {t}");
        let c: f64 = c.parse().unwrap();
        assert!(c.is_finite() && c >= 0.0, "confidence {c}");
    }
    let again = forcegen(&args);
    assert_eq!(text.as_bytes(), again.stdout.as_slice(), "same seed, same output");
}

#[test]
fn rfwr_rejects_bad_parameters_and_lwpr_only_keys() {
    let dir = tempfile::tempdir().unwrap();
    let (t, q) = write_inputs(dir.path());
    for (set, needle) in [
        ("init_d=0", "init_d"),
        ("update_d=maybe", "update_d"),
        ("init_alpha=0", "init_alpha"),
        ("penalty=-1", "penalty"),
        ("w_gen=1.5", "w_gen"),
        ("add_threshold=0.5", "add_threshold"),
        ("norm_in=1,2,3", "norm_in"),
        ("init_p=-1", "init_p"),
    ] {
        let out =
            forcegen(&["regress", "--method", "rfwr", "--train", &t, "--query", &q, "--set", set]);
        assert!(!out.status.success(), "--set {set} was accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "--set {set}: {err}");
    }
    let out =
        forcegen(&["regress", "--method", "rfwr", "--train", &t, "--query", &q, "--epochs", "0"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--epochs"));
}

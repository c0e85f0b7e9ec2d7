//! `forcegen regress`, run as a built binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use motion::push_number;

mod common;
use common::BIN;

/// The smooth 2-input function of the fixture: a force in N from a speed in m/s and a depth
/// in m. Only +, −, ×, ÷ so that every platform computes the same bits.
fn fixture_force(speed: f64, depth: f64) -> f64 {
    5.0 + 400.0 * depth + 4000.0 * speed * depth / (0.01 + depth) + 2000.0 * speed * speed
}

fn frac(v: f64) -> f64 {
    v - v.floor()
}

/// The committed `fixtures/regress/{train,query}.csv`: 200 training rows on a
/// low-discrepancy (golden-ratio) pattern, 40 query rows with the columns in another order
/// and an extra `id` column that the command must ignore.
fn fixture_text() -> (String, String) {
    let mut train = String::from("speed,depth,force\n");
    for i in 0..200 {
        let speed = 0.01 + 0.04 * frac(i as f64 * 0.618_033_988_749_894_9);
        let depth = 0.01 * frac(i as f64 * 0.754_877_666_246_692_7 + 0.5);
        for (k, v) in [speed, depth, fixture_force(speed, depth)].into_iter().enumerate() {
            if k > 0 {
                train.push(',');
            }
            push_number(&mut train, v);
        }
        train.push('\n');
    }
    let mut query = String::from("depth,id,speed\n");
    for i in 0..40 {
        let speed = 0.012 + 0.036 * (i % 8) as f64 / 7.0;
        let depth = 0.0005 + 0.009 * (i / 8) as f64 / 4.0;
        for (k, v) in [depth, i as f64, speed].into_iter().enumerate() {
            if k > 0 {
                query.push(',');
            }
            push_number(&mut query, v);
        }
        query.push('\n');
    }
    (train, query)
}

fn fixtures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/regress")
}

/// Regenerate with `FORCEGEN_WRITE_FIXTURES=1 cargo test -p forcegen-cli --test regress`.
#[test]
fn committed_fixture_matches_its_generator() {
    let (train, query) = fixture_text();
    let dir = fixtures_dir();
    if std::env::var_os("FORCEGEN_WRITE_FIXTURES").is_some() {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("train.csv"), &train).unwrap();
        std::fs::write(dir.join("query.csv"), &query).unwrap();
    }
    assert_eq!(std::fs::read_to_string(dir.join("train.csv")).unwrap(), train);
    assert_eq!(std::fs::read_to_string(dir.join("query.csv")).unwrap(), query);
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).arg("regress").args(args).output().expect("run forcegen")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn predictions(text: &str) -> Vec<f64> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("y_pred"), "{text}");
    lines.map(|l| l.parse().unwrap()).collect()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn lr_recovers_an_exact_plane_from_csv() {
    let dir = tempfile::tempdir().unwrap();
    let mut t = String::from("a,b,y\n");
    for i in 0..10 {
        let (a, b) = (i as f64, ((i * 7) % 5) as f64);
        t.push_str(&format!("{a},{b},{}\n", 2.0 * a - 3.0 * b + 1.0));
    }
    let train = write(dir.path(), "t.csv", &t);
    let query = write(dir.path(), "q.csv", "b,a\n1,1\n0,10\n");
    let o = run(&["--method", "lr", "--train", &train, "--query", &query]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = predictions(&String::from_utf8(o.stdout).unwrap());
    assert_eq!(p.len(), 2);
    assert!((p[0] - 0.0).abs() < 1e-10 && (p[1] - 21.0).abs() < 1e-10, "{p:?}");
}

#[test]
fn lwr_on_the_fixture_beats_lr_and_writes_out() {
    let dir = tempfile::tempdir().unwrap();
    let fx = fixtures_dir();
    let (train, query) = (fx.join("train.csv"), fx.join("query.csv"));
    let q = motion::Table::read(&query, true).unwrap();
    let truth: Vec<f64> = (0..q.rows())
        .map(|i| fixture_force(q.column("speed").unwrap()[i], q.column("depth").unwrap()[i]))
        .collect();
    let rmse = |p: &[f64]| {
        assert_eq!(p.len(), truth.len());
        (p.iter().zip(&truth).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / p.len() as f64).sqrt()
    };
    let mut errors = Vec::new();
    for (method, set) in [("lr", None), ("lwr", None), ("lwr", Some("bandwidth=0.3"))] {
        let out = dir.path().join(format!("{method}{}.csv", errors.len()));
        let mut args = vec![
            "--method",
            method,
            "--train",
            train.to_str().unwrap(),
            "--query",
            query.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(set) = set {
            args.extend(["--set", set]);
        }
        let o = run(&args);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
        assert!(o.stdout.is_empty());
        errors.push(rmse(&predictions(&std::fs::read_to_string(&out).unwrap())));
    }
    // The default σ = 1 z-unit blends wide local models; a narrower kernel follows the
    // speed × depth interaction closely.
    assert!(
        errors[1] < errors[0] && errors[2] < 0.2 * errors[0],
        "RMSE lr, lwr, lwr σ=0.3: {errors:?}"
    );
}

#[test]
fn lwr_settings_change_the_fit() {
    let fx = fixtures_dir();
    let (train, query) = (fx.join("train.csv"), fx.join("query.csv"));
    let (train, query) = (train.to_str().unwrap(), query.to_str().unwrap());
    let base = run(&["--method", "lwr", "--train", train, "--query", query]);
    let same = run(&["--method", "lwr", "--train", train, "--query", query, "--set", "seed=0"]);
    let other = run(&[
        "--method",
        "lwr",
        "--train",
        train,
        "--query",
        query,
        "--set",
        "fields=5",
        "--set",
        "bandwidth=2",
    ]);
    assert!(base.status.success() && same.status.success() && other.status.success());
    assert_eq!(base.stdout, same.stdout);
    assert_ne!(base.stdout, other.stdout);
}

#[test]
fn wls_uses_the_weight_column_and_ridge() {
    let dir = tempfile::tempdir().unwrap();
    // Rows with weight 0 lie on another line; WLS must ignore them.
    let mut t = String::from("x,w,y\n");
    for i in 0..8 {
        let x = i as f64;
        let (w, y) = if i % 2 == 0 { (1.0, 3.0 * x + 1.0) } else { (0.0, -50.0 * x) };
        t.push_str(&format!("{x},{w},{y}\n"));
    }
    let train = write(dir.path(), "t.csv", &t);
    let query = write(dir.path(), "q.csv", "x\n2\n");
    let o = run(&["--method", "wls", "--train", &train, "--query", &query, "--weights", "w"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = predictions(&String::from_utf8(o.stdout).unwrap());
    assert!((p[0] - 7.0).abs() < 1e-10, "{p:?}");
    let o = run(&[
        "--method",
        "wls",
        "--train",
        &train,
        "--query",
        &query,
        "--weights",
        "w",
        "--set",
        "ridge=1e6",
    ]);
    let p = predictions(&String::from_utf8(o.stdout).unwrap());
    assert!((p[0] - 7.0).abs() > 1.0, "a huge ridge flattens the line: {p:?}");
}

/// Runs a failing command with `--out` pointing at an existing file and at a new one:
/// non-zero exit, a one-line message containing every `needle`, no output written.
fn assert_fails(args: &[&str], needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let existing = write(dir.path(), "existing.csv", "keep me\n");
    let fresh = dir.path().join("fresh.csv");
    for out in [existing.as_str(), fresh.to_str().unwrap()] {
        let mut all: Vec<&str> = args.to_vec();
        all.extend(["--out", out]);
        let o = run(&all);
        let e = stderr(&o);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e}");
        for n in needles {
            assert!(e.contains(n), "{args:?}: `{n}` not in: {e}");
        }
        assert!(o.stdout.is_empty());
    }
    assert_eq!(std::fs::read_to_string(&existing).unwrap(), "keep me\n");
    assert!(!fresh.exists());
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "stray files: {names:?}");
}

#[test]
fn bad_input_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = write(d, "good.csv", "a,b,y\n1,2,3\n2,1,4\n3,5,1\n4,4,4\n5,0,2\n");
    let q = write(d, "q.csv", "a,b\n1,1\n");
    let nan = write(d, "nan.csv", "a,b,y\n1,2,3\n2,NaN,4\n3,5,1\n4,4,4\n");
    let short = write(d, "short.csv", "a,b,y\n1,2,3\n2,4\n3,5,1\n");
    let few = write(d, "few.csv", "a,b,y\n1,2,3\n2,1,4\n");
    let negw = write(d, "negw.csv", "a,w,y\n1,1,3\n2,-1,4\n3,1,1\n4,1,0\n");
    let zerow = write(d, "zerow.csv", "a,w,y\n1,0,3\n2,0,4\n3,0,1\n");
    let q_missing = write(d, "qm.csv", "a,c\n1,1\n");
    let q_nan = write(d, "qn.csv", "a,b\n1,nan\n");
    let qa = write(d, "qa.csv", "a\n1\n");
    assert_fails(
        &["--method", "lr", "--train", &nan, "--query", &q],
        &["nan.csv", "line 3", "`b`"],
    );
    assert_fails(&["--method", "lr", "--train", &good, "--query", &q_nan], &["qn.csv", "line 2"]);
    assert_fails(&["--method", "lwr", "--train", &short, "--query", &q], &["short.csv", "line 3"]);
    assert_fails(&["--method", "lr", "--train", &few, "--query", &q], &["too few rows", "2 given"]);
    assert_fails(
        &["--method", "lr", "--train", &good, "--query", &q, "--target", "z"],
        &["good.csv", "`z`", "missing column"],
    );
    assert_fails(
        &["--method", "lr", "--train", &good, "--query", &q_missing],
        &["qm.csv", "`b`", "missing feature"],
    );
    assert_fails(
        &["--method", "wls", "--train", &negw, "--query", &qa, "--weights", "w"],
        &["negative weight", "row 1"],
    );
    assert_fails(
        &["--method", "wls", "--train", &zerow, "--query", &qa, "--weights", "w"],
        &["sum to zero"],
    );
    assert_fails(
        &["--method", "wls", "--train", &good, "--query", &q, "--weights", "nope"],
        &["`nope`"],
    );
    assert_fails(
        &["--method", "lwr", "--train", &good, "--query", &q, "--set", "width=3"],
        &["width", "fields, bandwidth, ridge, seed"],
    );
    assert_fails(
        &["--method", "lwr", "--train", &good, "--query", &q, "--set", "bandwidth=-1"],
        &["bandwidth", "-1"],
    );
    assert_fails(
        &["--method", "lwr", "--train", &good, "--query", &q, "--set", "fields=many"],
        &["fields=many"],
    );
    assert_fails(&["--method", "lr", "--train", &good, "--query", &q, "--set", "ridge=1"], &["lr"]);
    assert_fails(
        &["--method", "lr", "--train", &good, "--query", &q, "--epochs", "3"],
        &["--epochs", "lwpr"],
    );
    assert_fails(
        &["--method", "lwr", "--train", &good, "--query", &q, "--seed", "3"],
        &["--set seed"],
    );
    assert_fails(
        &["--method", "lr", "--train", &good, "--query", &q, "--weights", "b"],
        &["--weights", "wls"],
    );
    assert_fails(
        &["--method", "lr", "--train", &d.join("none.csv").display().to_string(), "--query", &q],
        &["none.csv"],
    );
}

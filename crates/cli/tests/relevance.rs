//! `forcegen relevance` prints the Eq. 15 table.

mod common;

use std::process::Command;

use motion::{Demonstration, Trajectory, WriteOptions};

#[test]
fn prints_one_coefficient_per_coupling_input() {
    let (dir, files) = write_demos(false);
    let out = relevance(&files);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "input,force,pearson");
    assert_eq!(lines.len(), 5, "{text}");
    assert_eq!(lines[1], "x_p,f_n,1.0000");
    assert_eq!(lines[3], "x_n,f_p,-1.0000");
    drop(dir);
}

/// A constant input has no Pearson coefficient: an error naming the row and the pair,
/// never a NaN in the output.
#[test]
fn an_undefined_coefficient_is_an_error_not_a_nan() {
    let (_dir, files) = write_demos(true);
    let out = relevance(&files);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(out.stdout.is_empty());
    assert!(stderr.contains("data row 4") && stderr.contains("`v_n` with `f_p`"), "{stderr}");
    assert!(stderr.contains("constant"), "{stderr}");
}

/// `--measure mi`: the same rows in the same order, in nats; a constant input has MI 0
/// (not an error, unlike its undefined Pearson coefficient), and `f_n = 2 x_p` exactly is
/// far above the rest.
#[test]
fn mutual_information_beside_pearson() {
    let (_dir, files) = write_demos(true);
    let out = relevance_with(&files, &["--measure", "mi", "--k", "3"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "input,force,mi");
    assert_eq!(lines.len(), 5, "{text}");
    let mi = |l: &str| -> f64 { l.rsplit(',').next().unwrap().parse().unwrap() };
    assert!(lines[1].starts_with("x_p,f_n,") && mi(lines[1]) > 2.0, "{text}");
    assert_eq!(lines[4], "v_n,f_p,0.0000");
    let json = relevance_with(&files, &["--measure", "mi", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(v["k"].as_u64(), Some(3));
    assert_eq!(v["rows"].as_array().unwrap().len(), 4);
    // --k belongs to --measure mi.
    let out = relevance_with(&files, &["--k", "3"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--measure mi"));
}

fn relevance(files: &[std::path::PathBuf]) -> std::process::Output {
    relevance_with(files, &[])
}

fn relevance_with(files: &[std::path::PathBuf], extra: &[&str]) -> std::process::Output {
    Command::new(common::BIN)
        .arg("relevance")
        .args(["--derivatives", "logged"])
        .args(extra)
        .args(files)
        .output()
        .unwrap()
}

/// Two demonstrations with f_n = 2 x_p and f_p = −x_n; `constant_vn` makes v_n constant.
fn write_demos(constant_vn: bool) -> (tempfile::TempDir, Vec<std::path::PathBuf>) {
    let dir = tempfile::tempdir().unwrap();
    let n = 100;
    let mut files = Vec::new();
    for k in 0..2 {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let xn: Vec<f64> = (0..n).map(|i| (i as f64 * 0.05 + k as f64).sin()).collect();
        let xp: Vec<f64> = (0..n).map(|i| (i as f64 * 0.03).cos() + k as f64).collect();
        let tr = Trajectory::new(
            vec!["n".into(), "p".into()],
            t,
            vec![xn.clone(), xp.clone()],
            vec![
                if constant_vn {
                    vec![1.0; n]
                } else {
                    (0..n).map(|i| (i * i % 7) as f64).collect()
                },
                (0..n).map(|i| i as f64).collect(),
            ],
            vec![vec![0.0; n], vec![0.0; n]],
        )
        .unwrap();
        // f_n = 2 x_p exactly: P(x_p, f_n) = 1. f_p = −x_n: P(x_n, f_p) = −1.
        let f = vec![xp.iter().map(|x| 2.0 * x).collect(), xn.iter().map(|x| -x).collect()];
        let d = Demonstration::new(tr, f).unwrap();
        let p = dir.path().join(format!("d{k}.csv"));
        motion::write_demonstration(&p, &d, &WriteOptions::default()).unwrap();
        files.push(p);
    }
    (dir, files)
}

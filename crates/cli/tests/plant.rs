//! `forcegen plant …` end to end.

mod common;
use common::forcegen;

use std::path::Path;

fn read(path: &Path) -> motion::Table {
    motion::Table::read(path, true).unwrap()
}

#[test]
fn demonstrate_matches_the_fixtures() {
    let dir = tempfile::tempdir().unwrap();
    let out = forcegen(&[
        "plant",
        "demonstrate",
        "--demo",
        "2",
        "--out-dir",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/demo2.csv");
    assert_eq!(
        std::fs::read(dir.path().join("demo2.csv")).unwrap(),
        std::fs::read(fixture).unwrap()
    );
    assert!(!dir.path().join("demo1.csv").exists());
    let bad = forcegen(&[
        "plant",
        "demonstrate",
        "--demo",
        "7",
        "--out-dir",
        dir.path().to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--demo"));
}

#[test]
fn oracle_then_execute_tracks_the_desired_positions() {
    let dir = tempfile::tempdir().unwrap();
    let desired = dir.path().join("desired.csv");
    let mut s = String::from("t,x_n,x_p\n");
    for k in 0..1500 {
        let t = k as f64 * 1e-3;
        let u = (t / 1.5).min(1.0);
        let mj = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        s.push_str(&format!("{t},{},{}\n", 5e-3 * mj, 10e-3 * mj));
    }
    std::fs::write(&desired, s).unwrap();
    let forces = dir.path().join("f.csv");
    let out = forcegen(&[
        "plant",
        "oracle",
        "--desired",
        desired.to_str().unwrap(),
        "--out",
        forces.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(read(&forces).headers(), ["t", "f_n", "f_p"]);
    let measured = dir.path().join("m.csv");
    let out = forcegen(&[
        "plant",
        "execute",
        "--forces",
        forces.to_str().unwrap(),
        "--ideal-sensors",
        "--out",
        measured.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let m = read(&measured);
    assert_eq!(m.headers(), ["t", "x_n", "x_p", "v_n", "v_p", "f_n", "f_p"]);
    assert_eq!(m.rows(), 1500);
    let d = read(&desired);
    let err = m
        .column("x_p")
        .unwrap()
        .iter()
        .zip(d.column("x_p").unwrap())
        .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
    assert!(err < 1e-9, "{err}");
    let cont = forcegen(&[
        "plant",
        "oracle",
        "--desired",
        desired.to_str().unwrap(),
        "--kind",
        "continuous",
    ]);
    assert!(cont.status.success());
    assert!(String::from_utf8_lossy(&cont.stdout).starts_with("t,f_n,f_p\n"));
}

#[test]
fn force_evaluates_the_medium_and_errors_name_the_column() {
    let dir = tempfile::tempdir().unwrap();
    let states = dir.path().join("s.csv");
    std::fs::write(&states, "x_n,v_n,x_p,v_p\n0.01,0.01,0,0\n-0.001,0.01,0,0\n").unwrap();
    let out = forcegen(&["plant", "force", "--states", states.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t = motion::Table::from_reader(&out.stdout[..], Path::new("out"), true).unwrap();
    assert!((t.column("f_n").unwrap()[0] - 12.4205).abs() < 1e-3);
    assert!(t.column("f_n").unwrap()[1].abs() < 1e-6);
    std::fs::write(&states, "x_n,v_n,x_p\n0.01,0.01,0\n").unwrap();
    let out = forcegen(&["plant", "force", "--states", states.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("v_p"));
    let forces = dir.path().join("f.csv");
    std::fs::write(&forces, "t,f_n,f_p\n0,1,1\n0.002,1,1\n0.004,1,1\n").unwrap();
    let out = forcegen(&["plant", "execute", "--forces", forces.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("0.002"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

//! `forcegen score` end to end.

mod common;
use common::forcegen;

#[test]
fn scores_eq16_final_errors_and_force_rmse() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    std::fs::write(p("d.csv"), "t,x_n,x_p\n0,0,0\n0.001,0.001,0.002\n0.002,0.002,0.004\n").unwrap();
    std::fs::write(
        p("m.csv"),
        "t,x_n,x_p,v_n,v_p,f_n,f_p\n0,0,0,0,0,1,2\n0.001,0.001,0.003,0,0,1,2\n0.002,0.004,0.004,0,0,1,2\n",
    )
    .unwrap();
    std::fs::write(p("o.csv"), "t,f_n,f_p\n0,1,2\n0.001,1,2\n0.002,4,2\n").unwrap();
    let out = forcegen(&[
        "score",
        "--desired",
        &p("d.csv"),
        "--measured",
        &p("m.csv"),
        "--oracle",
        &p("o.csv"),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(lines[0], ["axis", "E", "final_error_mm", "force_rmse"]);
    let num = |row: usize, col: usize| lines[row][col].parse::<f64>().unwrap();
    // n: errors 0, 0, 0.002 m → E = 4e-6 m², final error +2 mm, force RMSE sqrt(9/3) N.
    assert_eq!(lines[1][0], "n");
    assert!((num(1, 1) - 4e-6).abs() < 1e-18);
    assert!((num(1, 2) - 2.0).abs() < 1e-12);
    assert!((num(1, 3) - 3f64.sqrt()).abs() < 1e-12);
    // p: one error of 1 mm in the middle.
    assert_eq!(lines[2][0], "p");
    assert!((num(2, 1) - 1e-6).abs() < 1e-18);
    assert_eq!(num(2, 2), 0.0);
    assert_eq!(num(2, 3), 0.0);
}

#[test]
fn refuses_runs_of_another_length_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    std::fs::write(p("d.csv"), "t,x_n\n0,0\n0.001,0.001\n").unwrap();
    std::fs::write(p("m.csv"), "t,x_n\n0,0\n").unwrap();
    let out = forcegen(&[
        "score",
        "--desired",
        &p("d.csv"),
        "--measured",
        &p("m.csv"),
        "--out",
        &p("s.csv"),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("m.csv") && err.contains("1 rows"), "{err}");
    assert!(!dir.path().join("s.csv").exists());
}

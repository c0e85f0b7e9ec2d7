//! Bad data rather than bad files: an outlier in a demonstration, a query no receptive
//! field supports, a flag value that is not a usable number, a time that runs back, an
//! axis that never moves, and a desired trajectory at another rate than the policy's.

mod common;
use common::forcegen;

use std::path::{Path, PathBuf};

use common::fixture;

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `demo1.csv` with f_n = 1e99 on file line `line` (data row `line − 1`).
fn with_outlier(dir: &Path, line: usize) -> PathBuf {
    let text = std::fs::read_to_string(fixture("demo1.csv")).unwrap();
    let out: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(k, l)| {
            if k + 1 == line {
                let mut cells: Vec<&str> = l.split(',').collect();
                cells[5] = "1e99";
                cells.join(",")
            } else {
                l.to_string()
            }
        })
        .collect();
    let p = dir.join("bad1.csv");
    std::fs::write(&p, out.join("\n") + "\n").unwrap();
    p
}

#[test]
fn fit_refuses_an_outlier_naming_file_line_column_and_value_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let bad = with_outlier(dir.path(), 3002);
    let out = dir.path().join("p.fgp");
    let (d2, d3) = (s(&fixture("demo2.csv")), s(&fixture("demo3.csv")));
    let o = forcegen(&["fit", "--method", "gwdl", "--out", &s(&out), &s(&bad), &d2, &d3]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("bad1.csv: line 3002, column `f_n`: 1e99") && err.contains("--allow-outliers"),
        "{err}"
    );
    assert!(!out.exists());
    // Accepted on request: the clamp then comes from the forces without the outlier, so
    // the forces along demo1 stay within a few newtons of the demonstrated −0.16 to 10.2 N.
    let o = forcegen(&[
        "fit",
        "--method",
        "gwdl",
        "--allow-outliers",
        "--out",
        &s(&out),
        &s(&bad),
        &d2,
        &d3,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let f = dir.path().join("f.csv");
    let o = forcegen(&[
        "predict",
        "--policy",
        &s(&out),
        "--desired",
        &s(&fixture("demo1.csv")),
        "--out",
        &s(&f),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&f).unwrap();
    for l in text.lines().skip(1) {
        let f_n: f64 = l.split(',').nth(1).unwrap().parse().unwrap();
        assert!((-5.0..=16.6).contains(&f_n), "{l}");
    }
}

#[test]
fn the_fixtures_raise_no_outlier_and_predict_writes_the_trust_gate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.fgp");
    let demos: Vec<String> = (1..=3).map(|k| s(&fixture(&format!("demo{k}.csv")))).collect();
    for derivatives in ["recompute", "logged"] {
        let mut args = vec!["fit", "--method", "gwdl", "--derivatives", derivatives, "--out"];
        let o_s = s(&out);
        args.push(&o_s);
        args.extend(demos.iter().map(String::as_str));
        let o = forcegen(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!stderr(&o).contains("outlier"), "{derivatives}: {}", stderr(&o));
    }
    let o = forcegen(&["predict", "--policy", &s(&out), "--desired", &demos[1]]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (sn, tn) = (col("status_n"), col("trusted_n"));
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        assert_eq!(c[tn] == "1", c[sn] == "0", "{l}");
    }
}

#[test]
fn regress_lwpr_writes_rows_no_field_supports() {
    let dir = tempfile::tempdir().unwrap();
    let (t, q) = (dir.path().join("train.csv"), dir.path().join("query.csv"));
    std::fs::write(&t, common::sine_plane_csv()).unwrap();
    // The middle row is far from every receptive field of the init_D = 50 configuration.
    std::fs::write(&q, "a,b\n0.3,0.2\n50,50\n-1.1,-0.5\n").unwrap();
    for method in ["lwpr", "rfwr"] {
        let o = forcegen(&[
            "regress",
            "--method",
            method,
            "--train",
            &s(&t),
            "--query",
            &s(&q),
            "--set",
            "init_d=50",
        ]);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows[0], "y_pred,confidence,supported", "{method}");
        assert_eq!(rows.len(), 4, "{method}: {text}");
        assert_eq!(rows[2], "0,,0", "{method}: {text}");
        assert!(rows[1].ends_with(",1") && rows[3].ends_with(",1"), "{method}: {text}");
    }
}

#[test]
fn an_infinite_clamp_is_the_parameter_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.fgp");
    let demos: Vec<String> = (1..=3).map(|k| s(&fixture(&format!("demo{k}.csv")))).collect();
    let o =
        forcegen(&["fit", "--method", "lr", "--out", &s(&out), &demos[0], &demos[1], &demos[2]]);
    assert!(o.status.success(), "{}", stderr(&o));
    for bad in ["-inf", "inf", "-3"] {
        let o =
            forcegen(&["predict", "--policy", &s(&out), "--desired", &demos[1], "--clamp", bad]);
        assert_eq!(o.status.code(), Some(1), "--clamp {bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("invalid parameter `clamp`"), "{}", stderr(&o));
    }
    // A desired trajectory at 700 Hz with --resample: one force per desired sample.
    let d700 = dir.path().join("d700.csv");
    let o = forcegen(&["resample", &demos[1], "--rate", "700", "--out", &s(&d700)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = forcegen(&["predict", "--policy", &s(&out), "--desired", &s(&d700), "--resample"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = String::from_utf8(o.stdout).unwrap().lines().count();
    let want = std::fs::read_to_string(&d700).unwrap().lines().count();
    assert_eq!(rows, want);
}

#[test]
fn score_refuses_a_desired_time_that_runs_back_or_stands_still() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(fixture("demo1.csv")).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let header = lines.remove(0);
    let reversed = std::iter::once(header).chain(lines.iter().rev().copied()).collect::<Vec<_>>();
    let rev = dir.path().join("rev.csv");
    std::fs::write(&rev, reversed.join("\n") + "\n").unwrap();
    let constant: Vec<String> = std::iter::once(header.to_string())
        .chain(lines.iter().map(|l| format!("0{}", &l[l.find(',').unwrap()..])))
        .collect();
    let flat = dir.path().join("flat.csv");
    std::fs::write(&flat, constant.join("\n") + "\n").unwrap();
    for desired in [&rev, &flat] {
        let o =
            forcegen(&["score", "--desired", &s(desired), "--measured", &s(&fixture("demo1.csv"))]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("data row 2") && stderr(&o).contains("must increase"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn a_constant_input_axis_is_named_with_the_axes_to_keep() {
    let dir = tempfile::tempdir().unwrap();
    // A planar task logged with a third axis z that never moves.
    let mut paths = Vec::new();
    for k in 1..=3 {
        let text = std::fs::read_to_string(fixture(&format!("demo{k}.csv"))).unwrap();
        let mut out = String::new();
        for (j, l) in text.lines().enumerate() {
            out.push_str(l);
            out.push_str(if j == 0 { ",x_z,v_z,f_z\n" } else { ",0,0,0.5\n" });
        }
        let p = dir.path().join(format!("planar{k}.csv"));
        std::fs::write(&p, out).unwrap();
        paths.push(s(&p));
    }
    let o = forcegen(&[
        "fit",
        "--method",
        "lr",
        "--out",
        &s(&dir.path().join("p.fgp")),
        &paths[0],
        &paths[1],
        &paths[2],
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("`x_z`") && err.contains("--axes n,p"), "{err}");
}

#[test]
fn align_names_an_outliers_file_line_and_column_too() {
    let dir = tempfile::tempdir().unwrap();
    let bad = with_outlier(dir.path(), 3002);
    let out = dir.path().join("al");
    let (d2, d3) = (s(&fixture("demo2.csv")), s(&fixture("demo3.csv")));
    let o = forcegen(&["align", "--out-dir", &s(&out), &s(&bad), &d2, &d3]);
    let err = stderr(&o);
    assert!(err.contains("bad1.csv: line 3002, column `f_n`: 1e99"), "{err}");
    assert!(!err.contains(": sample "), "{err}");
}

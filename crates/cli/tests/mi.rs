//! `forcegen mi` and `forcegen relevance --measure mi` on files a user brings.

mod common;
use common::forcegen;

use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// 400 samples of x on [−1, 1] (a fixed irrational stride) and y = x², as two files.
fn parabola(dir: &Path, header: bool) -> (String, String, Vec<f64>, Vec<f64>) {
    let x: Vec<f64> = (0..400).map(|i| ((i as f64 * 0.618_034) % 1.0) * 2.0 - 1.0).collect();
    let y: Vec<f64> = x.iter().map(|v| v * v).collect();
    let text = |name: &str, v: &[f64]| {
        let mut s = if header { format!("{name}\n") } else { String::new() };
        for a in v {
            s.push_str(&format!("{a}\n"));
        }
        s
    };
    let (xs, ys) = (text("x", &x), text("y", &y));
    (write(dir, "x.csv", &xs), write(dir, "y.csv", &ys), x, y)
}

#[test]
fn mi_json_matches_the_library_and_sees_a_parabola() {
    let dir = tempfile::tempdir().unwrap();
    let (xf, yf, x, y) = parabola(dir.path(), true);
    let out = forcegen(&["mi", "--x", &xf, "--y", &yf, "--k", "4", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The CSV text round-trips every f64, so the CLI sees the library's input.
    let lib = regress::MiParams::default().k(4).estimate(&x, &y).unwrap();
    assert_eq!(json["mi"].as_f64(), Some(lib));
    assert_eq!((json["k"].as_u64(), json["n"].as_u64()), (Some(4), Some(400)));
    assert!(lib > 1.0, "{lib}");
    // Without a header, plain text: the same number.
    let dir2 = tempfile::tempdir().unwrap();
    let (xf, yf, _, _) = parabola(dir2.path(), false);
    let out = forcegen(&["mi", "--x", &xf, "--y", &yf, "--k", "4", "--no-header"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: f64 = String::from_utf8(out.stdout).unwrap().trim().parse().unwrap();
    assert_eq!(v, lib);
}

#[test]
fn mi_refuses_bad_files_with_their_names() {
    let dir = tempfile::tempdir().unwrap();
    let x = write(dir.path(), "x.csv", "x\n1\n2\n3\n4\n5\n");
    let short = write(dir.path(), "short.csv", "y\n1\n2\n3\n");
    let two = write(dir.path(), "two.csv", "a,b\n1,2\n3,4\n5,6\n7,8\n9,0\n");
    let nan = write(dir.path(), "nan.csv", "y\n1\n2\nNaN\n4\n5\n");
    let cases: [(&[&str], &str); 5] = [
        (&["mi", "--x", &x, "--y", &short], "short.csv has 3"),
        (&["mi", "--x", &x, "--y", &two], "two.csv: 2 columns"),
        (&["mi", "--x", &x, "--y", &nan], "nan.csv"),
        (&["mi", "--x", &x, "--y", &x, "--k", "5"], "needs more samples than k"),
        (&["mi", "--x", &x, "--y", &x, "--k", "0"], "`k` = 0"),
    ];
    for (args, expect) in cases {
        let out = forcegen(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
        assert!(err.contains(expect), "{args:?}: {err}");
    }
}

//! `forcegen dtw` on files a user brings.

mod common;
use common::forcegen;

use std::path::Path;
use std::process::Output;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "stderr: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn distance_json_and_path_agree_with_the_library() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a.csv", "x,y\n0,0\n1,2\n2,4\n3,3\n");
    let b = write(dir.path(), "b.csv", "x,y\n0,0\n1,2\n1,2\n2,4.5\n3,3\n");
    let d: f64 = stdout(&forcegen(&["dtw", &a, &b])).trim().parse().unwrap();
    let sa = [0.0, 0.0, 1.0, 2.0, 2.0, 4.0, 3.0, 3.0];
    let sb = [0.0, 0.0, 1.0, 2.0, 1.0, 2.0, 2.0, 4.5, 3.0, 3.0];
    let lib = align::dtw(&sa, &sb, 2, &Default::default()).unwrap();
    assert_eq!(d, lib.distance);
    assert!(d > 0.0);

    let json: serde_json::Value =
        serde_json::from_str(&stdout(&forcegen(&["dtw", &a, &b, "--json", "--path"]))).unwrap();
    assert_eq!(json["distance"].as_f64(), Some(lib.distance));
    assert_eq!(json["cost"].as_f64(), Some(lib.cost));
    assert_eq!((json["n"].as_u64(), json["m"].as_u64()), (Some(4), Some(5)));
    let path: Vec<(usize, usize)> = json["path"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_u64().unwrap() as usize, p[1].as_u64().unwrap() as usize))
        .collect();
    assert_eq!(path, lib.path);
    let no_path: serde_json::Value =
        serde_json::from_str(&stdout(&forcegen(&["dtw", &a, &b, "--json"]))).unwrap();
    assert!(no_path.get("path").is_none());

    let text = stdout(&forcegen(&["dtw", &a, &b, "--path"]));
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap().parse::<f64>().unwrap(), lib.distance);
    assert_eq!(lines.next(), Some("i,j"));
    assert_eq!(lines.count(), lib.path.len());
}

#[test]
fn band_normalization_and_headerless_files() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a.csv", "0\n1\n5\n1\n0\n0\n");
    let b = write(dir.path(), "b.csv", "0\n0\n0\n1\n5\n1\n0\n");
    let full: f64 = stdout(&forcegen(&["dtw", &a, &b, "--no-header"])).trim().parse().unwrap();
    let banded: f64 =
        stdout(&forcegen(&["dtw", &a, &b, "--no-header", "--band", "0"])).trim().parse().unwrap();
    assert_eq!(full, 0.0);
    assert!(banded > full);
    let scaled = write(dir.path(), "c.csv", "0\n10\n50\n10\n0\n0\n");
    let z: f64 = stdout(&forcegen(&["dtw", &a, &scaled, "--no-header", "--normalize", "series"]))
        .trim()
        .parse()
        .unwrap();
    assert!(z < 1e-12, "z-scored, a scaled copy is at distance 0: {z}");
    let raw: f64 = stdout(&forcegen(&["dtw", &a, &scaled, "--no-header"])).trim().parse().unwrap();
    assert!(raw > 1.0);
}

#[test]
fn errors_name_the_files_and_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a.csv", "x,y\n0,0\n1,2\n");
    let b = write(dir.path(), "b.csv", "x\n0\n1\n");
    let e = forcegen(&["dtw", &a, &b]);
    assert!(!e.status.success());
    let msg = String::from_utf8_lossy(&e.stderr);
    assert!(msg.contains("a.csv") && msg.contains("2 channels") && msg.contains("1"), "{msg}");
    let empty = write(dir.path(), "e.csv", "x,y\n");
    let msg = String::from_utf8_lossy(&forcegen(&["dtw", &a, &empty]).stderr).to_string();
    assert!(msg.contains("e.csv") && msg.contains("empty"), "{msg}");
    let bad = write(dir.path(), "bad.csv", "x,y\n0,0\n1,zz\n");
    let msg = String::from_utf8_lossy(&forcegen(&["dtw", &a, &bad]).stderr).to_string();
    assert!(msg.contains("bad.csv") && msg.contains("line 3"), "{msg}");
}

#[test]
fn threads_print_the_one_thread_answer() {
    let dir = tempfile::tempdir().unwrap();
    // Long enough for several groups of row blocks, banded and not.
    let series = |phase: f64, n: usize| -> String {
        let mut s = String::from("x,y\n");
        for i in 0..n {
            let t = i as f64 * 0.01;
            s.push_str(&format!("{},{}\n", (t + phase).sin(), (2.0 * t).cos() * phase));
        }
        s
    };
    let a = write(dir.path(), "a.csv", &series(0.3, 700));
    let b = write(dir.path(), "b.csv", &series(0.5, 650));
    for band in [None, Some("40")] {
        let mut args = vec!["dtw", a.as_str(), b.as_str(), "--json", "--path"];
        if let Some(w) = band {
            args.extend(["--band", w]);
        }
        let one = stdout(&forcegen(&args));
        for threads in ["2", "3"] {
            let mut more = args.clone();
            more.extend(["--threads", threads]);
            assert_eq!(stdout(&forcegen(&more)), one, "band {band:?}, {threads} threads");
        }
    }
}

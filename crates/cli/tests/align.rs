//! `forcegen align` on demonstration CSVs a user brings.

mod common;
use common::forcegen;

use std::path::Path;

/// A demonstration CSV (axes n, p; 1 kHz) of one stroke after `delay` samples of rest.
fn stroke_csv(delay: usize, tail: usize, axis_p: &str) -> String {
    let len = 150;
    let mut s = format!("t,x_n,x_{axis_p},v_n,v_{axis_p},f_n,f_{axis_p}\n");
    for k in 0..delay + len + tail {
        let u = (k.saturating_sub(delay).min(len)) as f64 / len as f64;
        let bump = (std::f64::consts::PI * u).sin().powi(4);
        let mj = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let t = k as f64 * 1e-3;
        s.push_str(&format!(
            "{t},{},{},0,0,{},{}\n",
            -0.002 * bump,
            0.05 * mj,
            -5.0 * bump - 1.0,
            2.0 * bump + mj
        ));
    }
    s
}

fn setup(dir: &Path) -> Vec<String> {
    [(20, 40), (40, 20), (30, 30)]
        .iter()
        .enumerate()
        .map(|(k, &(d, t))| {
            let p = dir.join(format!("demo{}.csv", k + 1));
            std::fs::write(&p, stroke_csv(d, t, "p")).unwrap();
            p.to_str().unwrap().to_string()
        })
        .collect()
}

#[test]
fn aligned_files_share_the_reference_timeline_and_keep_every_channel() {
    let dir = tempfile::tempdir().unwrap();
    let files = setup(dir.path());
    let out = dir.path().join("aligned");
    let mut args = vec!["align", "--reference", "3", "--out-dir", out.to_str().unwrap()];
    args.extend(files.iter().map(String::as_str));
    let o = forcegen(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = String::from_utf8(o.stdout).unwrap();
    assert!(report.contains("reference:") && report.contains("demo3.csv"), "{report}");

    let reference = motion::read_demonstration(Path::new(&files[2]), &Default::default()).unwrap();
    let logged =
        motion::ReadOptions { derivatives: motion::DerivativeMode::Logged, ..Default::default() };
    for k in 1..=3 {
        let path = out.join(format!("demo{k}.csv"));
        let table = motion::Table::read(&path, true).unwrap();
        for col in ["t", "x_n", "v_p", "a_n", "a_p", "f_p"] {
            assert!(table.get(col).is_some(), "{col} missing in {}", path.display());
        }
        let d = motion::read_demonstration(&path, &logged).unwrap();
        assert_eq!(d.t(), reference.t());
        // The copies are one stroke shifted in time: aligned, they nearly coincide.
        for axis in 0..2 {
            let want = reference.force(axis);
            let peak = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err =
                want.iter().zip(d.force(axis)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err < 0.05 * peak, "demo{k} axis {axis}: {err}");
        }
        if k == 3 {
            assert_eq!(d, reference, "the aligned reference is the reference");
        }
    }

    // The medoid by default, and DBA.
    for extra in [&[][..], &["--reference", "dba", "--dba-iterations", "2"][..]] {
        let out2 = dir.path().join("medoid");
        let mut args = vec!["align", "--out-dir", out2.to_str().unwrap()];
        args.extend_from_slice(extra);
        args.extend(files.iter().map(String::as_str));
        let o = forcegen(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(out2.join("demo1.csv").exists());
    }
}

#[test]
fn errors_name_the_file_or_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = setup(dir.path());
    let out = dir.path().join("o");
    let run = |extra: &[&str], files: &[String]| {
        let mut args = vec!["align", "--out-dir", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        args.extend(files.iter().map(String::as_str));
        let o = forcegen(&args);
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    let msg = run(&["--reference", "4"], &files);
    assert!(msg.contains("--reference 4") && msg.contains("1..=3"), "{msg}");
    let other = dir.path().join("q.csv");
    std::fs::write(&other, stroke_csv(10, 10, "q")).unwrap();
    files.push(other.to_str().unwrap().to_string());
    let msg = run(&[], &files);
    assert!(msg.contains("q.csv") && msg.contains("axes"), "{msg}");
    files.pop();
    let sub = dir.path().join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::copy(&files[0], sub.join("demo1.csv")).unwrap();
    files.push(sub.join("demo1.csv").to_str().unwrap().to_string());
    let msg = run(&[], &files);
    assert!(msg.contains("would both be written"), "{msg}");
}

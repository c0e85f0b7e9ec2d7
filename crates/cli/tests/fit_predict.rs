//! `forcegen fit` and `forcegen predict` end to end on demonstrations written as CSV.

mod common;
use common::{forcegen, ok};

use std::path::{Path, PathBuf};

use motion::{Demonstration, SavitzkyGolay, Trajectory, WriteOptions};

fn axes() -> Vec<String> {
    vec!["n".into(), "p".into()]
}

/// A plunge (normal) then stroke (parallel) of `n` samples; force from a nonlinear law.
fn plunge(n: usize, depth: f64, length: f64) -> Demonstration {
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
    let s = |u: f64| {
        let u = u.clamp(0.0, 1.0);
        u * u * (3.0 - 2.0 * u)
    };
    let xn = (0..n).map(|k| depth * s(k as f64 / (0.4 * n as f64))).collect();
    let xp = (0..n).map(|k| length * s((k as f64 - 0.4 * n as f64) / (0.5 * n as f64))).collect();
    let tr =
        Trajectory::from_positions(axes(), t, vec![xn, xp], &SavitzkyGolay::default()).unwrap();
    let f = (0..2)
        .map(|i| {
            let j = 1 - i;
            (0..n)
                .map(|k| {
                    40.0 * tr.acceleration(i)[k]
                        + 30.0 * tr.velocity(i)[k]
                        + 3000.0 * tr.position(i)[k].powi(2)
                        + 200.0 * tr.position(j)[k] * (1.0 + tr.velocity(j)[k])
                })
                .collect()
        })
        .collect();
    Demonstration::new(tr, f).unwrap()
}

fn write(dir: &Path, name: &str, d: &Demonstration) -> String {
    let p = dir.join(name);
    motion::write_demonstration(&p, d, &WriteOptions::default()).unwrap();
    p.to_string_lossy().into_owned()
}

fn write_desired(dir: &Path, name: &str, t: &Trajectory, axes_kept: &[usize]) -> String {
    let mut h = vec!["t".to_string()];
    let mut c = vec![t.t().to_vec()];
    for &i in axes_kept {
        let a = &t.axes()[i];
        h.extend([format!("x_{a}"), format!("v_{a}"), format!("a_{a}")]);
        c.extend([t.position(i).to_vec(), t.velocity(i).to_vec(), t.acceleration(i).to_vec()]);
    }
    let p: PathBuf = dir.join(name);
    motion::Table::new(h, c).unwrap().write(&p).unwrap();
    p.to_string_lossy().into_owned()
}

fn read_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn fit_then_predict_every_method_on_unaligned_demonstrations() {
    let dir = tempfile::tempdir().unwrap();
    let demos: Vec<String> = [(260, 0.010, 0.050), (290, 0.011, 0.054), (320, 0.012, 0.058)]
        .iter()
        .enumerate()
        .map(|(k, &(n, d, l))| write(dir.path(), &format!("demo{}.csv", k + 1), &plunge(n, d, l)))
        .collect();
    let desired = plunge(320, 0.0096, 0.058);
    let dpath = write_desired(dir.path(), "desired.csv", desired.trajectory(), &[0, 1]);
    for m in ["gwdl", "dlwr", "lwr", "lwpr", "lr"] {
        let model = dir.path().join(format!("{m}.fgp")).to_string_lossy().into_owned();
        let mut args = vec!["fit", "--method", m, "--out", &model, "--reference", "3"];
        args.extend(demos.iter().map(String::as_str));
        let msg = ok(&args);
        assert!(msg.contains("3 demonstrations × 320 aligned points"), "{msg}");
        let out = dir.path().join(format!("f_{m}.csv")).to_string_lossy().into_owned();
        ok(&["predict", "--policy", &model, "--desired", &dpath, "--out", &out]);
        let (h, rows) = read_csv(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(
            h,
            [
                "t",
                "f_n",
                "f_p",
                "dist_n",
                "dist_p",
                "status_n",
                "status_p",
                "trusted_n",
                "trusted_p"
            ]
        );
        assert_eq!(rows.len(), 320);
        // Finite forces and distances; statuses are flag sets (0..16).
        let bad = rows.iter().find(|r| {
            !(r.iter().all(|v| v.is_finite())
                && r[5..7].iter().all(|s| s.fract() == 0.0 && (0.0..16.0).contains(s))
                && (0..2).all(|i| r[7 + i] == f64::from(u8::from(r[5 + i] == 0.0))))
        });
        assert!(bad.is_none(), "{m}: {bad:?}");
        // Stdout when no --out.
        let text = ok(&["predict", "--policy", &model, "--desired", &dpath]);
        assert_eq!(text, std::fs::read_to_string(&out).unwrap());
    }
    // A desired trajectory without axis p is refused with a clear message.
    let only_n = write_desired(dir.path(), "only_n.csv", desired.trajectory(), &[0]);
    let model = dir.path().join("gwdl.fgp").to_string_lossy().into_owned();
    let out = forcegen(&["predict", "--policy", &model, "--desired", &only_n]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no axis `p`"), "{err}");
    // A damaged model file is refused.
    let bytes = std::fs::read(&model).unwrap();
    let cut = dir.path().join("cut.fgp");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let out = forcegen(&["predict", "--policy", cut.to_str().unwrap(), "--desired", &dpath]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("truncated"));
    // Bad options are refused before fitting.
    let out = forcegen(&[
        "fit",
        "--method",
        "gwdl",
        "--out",
        &model,
        "--set",
        "fields=abc",
        &demos[0],
        &demos[1],
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("fields"));
}

#[test]
fn aligned_logged_uses_the_files_columns_as_written() {
    // Velocities and accelerations that are not derivatives of the positions; the force
    // is linear in them, so LR reproduces it only if the columns are used as written.
    let dir = tempfile::tempdir().unwrap();
    let n = 200;
    let w = [1.5, -2.0, 0.5, 3.0, 0.25];
    let make = |seed: f64| {
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
        let g = |a: f64, b: f64| -> Vec<f64> {
            (0..n).map(|k| (a * k as f64 * 0.01 + b * seed).sin()).collect()
        };
        let x = vec![g(1.0, 1.0), g(1.7, 2.0)];
        let v = vec![g(2.3, 3.0), g(0.7, 4.0)];
        let a = vec![g(3.1, 5.0), g(1.3, 6.0)];
        let f = (0..2)
            .map(|i| {
                let j = 1 - i;
                (0..n)
                    .map(|k| {
                        w[0] * x[i][k]
                            + w[1] * v[i][k]
                            + w[2] * a[i][k]
                            + w[3] * x[j][k]
                            + w[4] * v[j][k]
                            + 0.5
                    })
                    .collect()
            })
            .collect();
        Demonstration::new(Trajectory::new(axes(), t, x, v, a).unwrap(), f).unwrap()
    };
    let demos: Vec<String> =
        (0..3).map(|k| write(dir.path(), &format!("d{k}.csv"), &make(k as f64 + 0.3))).collect();
    let model = dir.path().join("lr.fgp").to_string_lossy().into_owned();
    let mut args =
        vec!["fit", "--method", "lr", "--out", &model, "--aligned", "--derivatives", "logged"];
    args.extend(demos.iter().map(String::as_str));
    ok(&args);
    let q = make(7.7);
    let dpath = write_desired(dir.path(), "q.csv", q.trajectory(), &[0, 1]);
    let (_, rows) = read_csv(&ok(&["predict", "--policy", &model, "--desired", &dpath]));
    for (k, r) in rows.iter().enumerate() {
        assert!((r[1] - q.force(0)[k]).abs() < 1e-8, "row {k}: {} vs {}", r[1], q.force(0)[k]);
        assert!((r[2] - q.force(1)[k]).abs() < 1e-8);
    }
    // Unequal lengths with --aligned are an error naming both files; the model already
    // saved is kept.
    let saved = std::fs::read(&model).unwrap();
    let short = write(dir.path(), "short.csv", &plunge(150, 0.01, 0.05));
    let out = forcegen(&["fit", "--method", "lr", "--out", &model, "--aligned", &demos[0], &short]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("equal lengths") && err.contains("without --aligned"), "{err}");
    assert!(err.contains(&format!("{short}: demonstration 2 has 150 samples")), "{err}");
    assert_eq!(std::fs::read(&model).unwrap(), saved);
}

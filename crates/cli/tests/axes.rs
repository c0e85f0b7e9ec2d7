//! Demonstrations logged with extra columns: explicit axes read only what they name, and
//! auto-detection refuses an ambiguous header with the candidates and the flag to use.

mod common;
use common::forcegen;

use std::fmt::Write as _;

/// A 3-axis wiping log at 1 kHz with an `x_cmd` column (a commanded value, no force) and
/// a `status` column: smooth motion, force a nonlinear function of the state.
fn wiping_log(n: usize, scale: f64) -> String {
    let mut s = String::from("t,x_cmd,x_x,x_y,x_z,status,f_x,f_y,f_z\n");
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let u = t / (n as f64 * 1e-3);
        let x = scale * 0.02 * (3.0 * u).sin();
        let y = 0.01 * (2.0 * u * scale).cos();
        let z = 0.005 * u * u * scale;
        let f = [3.0 * x + 40.0 * y * y, -2.0 * y + x, 10.0 + 500.0 * z];
        writeln!(s, "{t},{},{x},{y},{z},1,{},{},{}", 0.5 * x, f[0], f[1], f[2]).unwrap();
    }
    s
}

#[test]
fn extra_columns_need_named_axes_and_are_then_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let paths: Vec<String> = [1.0, 1.1, 0.9]
        .iter()
        .enumerate()
        .map(|(k, &scale)| {
            let p = dir.path().join(format!("wipe{k}.csv"));
            std::fs::write(&p, wiping_log(600, scale)).unwrap();
            p.to_string_lossy().into_owned()
        })
        .collect();
    let model = dir.path().join("wipe.fgp").to_string_lossy().into_owned();
    let mut args = vec!["fit", "--method", "gwdl", "--out", &model];
    args.extend(paths.iter().map(String::as_str));
    let out = forcegen(&args);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("ambiguous") && err.contains("[cmd]"), "{err}");
    assert!(err.contains("--axes x,y,z"), "{err}");
    assert!(!std::path::Path::new(&model).exists());

    let mut args = vec!["fit", "--method", "gwdl", "--axes", "x,y,z", "--out", &model];
    args.extend(paths.iter().map(String::as_str));
    let out = forcegen(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let msg = String::from_utf8_lossy(&out.stdout);
    assert!(msg.contains("on axes [x, y, z]"), "{msg}");

    // An axis that is not in the file is named in the error.
    let mut args = vec!["fit", "--method", "gwdl", "--axes", "x,w", "--out", &model];
    args.extend(paths.iter().map(String::as_str));
    let out = forcegen(&args);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("x_w") && err.contains("wipe0.csv"), "{err}");

    // The desired trajectory keeps its extra columns; the policy takes its axes by name.
    let forces = dir.path().join("f.csv").to_string_lossy().into_owned();
    let out = forcegen(&["predict", "--policy", &model, "--desired", &paths[1], "--out", &forces]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let header = std::fs::read_to_string(&forces).unwrap();
    assert!(header.starts_with("t,f_x,f_y,f_z,"), "{}", &header[..40]);
}

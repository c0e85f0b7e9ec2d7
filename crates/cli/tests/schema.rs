//! Logs in other names, units and rates: `--column`, `--unit`, `--rate` on the commands
//! that read demonstrations, and `forcegen resample`.

mod common;
use common::forcegen;

use std::fmt::Write as _;
use std::path::Path;

fn ok(args: &[&str]) -> (String, String) {
    let out = forcegen(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    (String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

fn fails(args: &[&str], code: i32) -> String {
    let out = forcegen(args);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8(out.stderr).unwrap()
}

/// The motion and force of a 2-axis stroke at time t (s), in SI, scaled by `s`.
fn signals(t: f64, s: f64) -> ([f64; 2], [f64; 2]) {
    // Deeper demonstrations are also faster, so that they differ in timing too.
    let t = t * (0.8 + 0.2 * s);
    let x =
        [0.004 * s * (1.0 - (1.7 * t).cos()), 0.05 * s * (0.9 * t).sin() + 0.003 * (4.0 * t).sin()];
    let f = [8.0 + 2000.0 * x[0] + 30.0 * x[1], 3.0 * x[1] * s + 200.0 * x[0] * x[0]];
    (x, f)
}

/// A robot's log: time in ms at `hz` with `jitter` ms of stamp jitter, positions in mm,
/// forces in N, under its own names, with columns no schema knows about.
fn robot_log(s: f64, hz: f64, jitter: f64, drop: Option<usize>) -> String {
    let mut out = String::from("stamp_ms,seq,tool_px_mm,tool_py_mm,x_cmd,ft_fx,ft_fy,temp_c\n");
    let n = (4.0 * hz) as usize;
    for k in 0..n {
        if drop.is_some_and(|d| (d..d + 3).contains(&k)) {
            continue;
        }
        let j = jitter * (((k * 7919) % 13) as f64 / 6.0 - 1.0);
        let t_ms = k as f64 * 1000.0 / hz + j;
        let (x, f) = signals(t_ms * 1e-3, s);
        writeln!(out, "{t_ms},{k},{},{},0.5,{},{},31.5", x[0] * 1e3, x[1] * 1e3, f[0], f[1])
            .unwrap();
    }
    out
}

const MAP: [&str; 10] = [
    "--axes",
    "n,p",
    "--column",
    "t=stamp_ms",
    "--column",
    "x_n=tool_px_mm",
    "--column",
    "x_p=tool_py_mm",
    "--unit",
    "t=ms,x=mm",
];

fn with_forces() -> Vec<&'static str> {
    let mut m = MAP.to_vec();
    m.extend(["--column", "f_n=ft_fx", "--column", "f_p=ft_fy"]);
    m
}

#[test]
fn a_log_with_other_names_units_and_extra_columns_fits() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<String> = [0.9, 1.0, 1.2]
        .iter()
        .enumerate()
        .map(|(k, &s)| {
            let p = dir.path().join(format!("log{k}.csv"));
            std::fs::write(&p, robot_log(s, 500.0, 0.0, None)).unwrap();
            p.to_string_lossy().into_owned()
        })
        .collect();
    let model = dir.path().join("m.fgp").to_string_lossy().into_owned();
    let mut args = vec!["fit", "--method", "gwdl", "--out", &model];
    args.extend(with_forces());
    args.extend(files.iter().map(String::as_str));
    let (text, _) = ok(&args);
    assert!(text.contains("on axes [n, p]") && text.contains("Δt = 0.002 s"), "{text}");
    // The same log converted by hand to the schema gives the same Δt and forces within
    // rounding of the unit conversion.
    let mut si = String::from("t,x_n,x_p,f_n,f_p\n");
    for k in 0..2000 {
        let t = k as f64 * 2e-3;
        let (x, f) = signals(t, 1.0);
        writeln!(si, "{t},{},{},{},{}", x[0], x[1], f[0], f[1]).unwrap();
    }
    let desired = dir.path().join("si.csv");
    std::fs::write(&desired, si).unwrap();
    let forces = dir.path().join("f.csv").to_string_lossy().into_owned();
    ok(&["predict", "--policy", &model, "--desired", &desired.to_string_lossy(), "--out", &forces]);
    let mapped = dir.path().join("f2.csv").to_string_lossy().into_owned();
    let mut args = vec!["predict", "--policy", &model, "--desired", &files[1], "--out", &mapped];
    args.extend(MAP);
    ok(&args);
    let a = motion::Table::read(forces.as_ref(), true).unwrap();
    let b = motion::Table::read(mapped.as_ref(), true).unwrap();
    for c in ["f_n", "f_p"] {
        for (u, v) in a.column(c).unwrap().iter().zip(b.column(c).unwrap()) {
            assert!((u - v).abs() < 1e-6 * (1.0 + u.abs()), "{c}: {u} vs {v}");
        }
    }
    // Without the mapping the header is not the schema's, and the error says which
    // columns there are; a unit of the wrong kind, a role that does not exist.
    let err = fails(&["fit", "--method", "gwdl", "--out", &model, &files[0], &files[1]], 1);
    assert!(err.contains("log0.csv") && err.contains("x_cmd"), "{err}");
    let mut args = vec!["fit", "--method", "lr", "--out", &model, "--unit", "x=ms"];
    args.extend([&files[0], &files[1]].map(String::as_str));
    let err = fails(&args, 1);
    assert!(err.contains("--unit x=ms") && err.contains("`ms` is not a unit of role `x`"), "{err}");
    let err = fails(
        &["fit", "--method", "lr", "--out", &model, "--column", "q_n=a", &files[0], &files[1]],
        2,
    );
    assert!(err.contains("not a role of the schema"), "{err}");
    let mut args =
        vec!["fit", "--method", "lr", "--out", &model, "--column", "x_n=nope", "--axes", "n"];
    args.extend([&files[0], &files[1]].map(String::as_str));
    let err = fails(&args, 1);
    assert!(err.contains("column `nope`: missing column, mapped to `x_n`"), "{err}");
}

#[test]
fn jittered_logs_need_a_rate_and_gaps_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<String> = [0.9, 1.0, 1.2]
        .iter()
        .enumerate()
        .map(|(k, &s)| {
            let p = dir.path().join(format!("j{k}.csv"));
            std::fs::write(&p, robot_log(s, 500.0, 0.3, (k == 1).then_some(700))).unwrap();
            p.to_string_lossy().into_owned()
        })
        .collect();
    let model = dir.path().join("m.fgp").to_string_lossy().into_owned();
    let mut args = vec!["fit", "--method", "gwdl", "--out", &model];
    args.extend(with_forces());
    args.extend(files.iter().map(String::as_str));
    let err = fails(&args, 1);
    assert!(err.contains("not uniform") && err.contains("--rate HZ"), "{err}");
    args.extend(["--rate", "500"]);
    let (text, err) = ok(&args);
    assert!(text.contains("Δt = 0.002 s"), "{text}");
    // Three dropped samples: a gap of about 4 median steps, bridged with a warning.
    assert!(err.contains("j1.csv: no sample for") && err.contains("bridged"), "{err}");
    assert!(!err.contains("j0.csv"), "{err}");
    args.extend(["--max-gap", "3"]);
    let err = fails(&args, 1);
    assert!(
        err.contains("j1.csv") && err.contains("column `t`") && err.contains("--max-gap"),
        "{err}"
    );
}

#[test]
fn resample_writes_the_schema_at_the_new_rate() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("log.csv");
    std::fs::write(&input, robot_log(1.0, 500.0, 0.2, None)).unwrap();
    let out = dir.path().join("r.csv");
    let mut args =
        vec!["resample", input.to_str().unwrap(), "--rate", "1000", "--out", out.to_str().unwrap()];
    args.extend(with_forces());
    let (text, _) = ok(&args);
    assert!(text.contains("2000 samples") && text.contains("at 1000 Hz"), "{text}");
    let t = motion::Table::read(&out, true).unwrap();
    assert_eq!(t.headers(), ["t", "x_n", "x_p", "v_n", "v_p", "a_n", "a_p", "f_n", "f_p"]);
    let time = t.column("t").unwrap();
    motion::check_uniform_time(time).unwrap();
    assert!((time[1] - time[0] - 1e-3).abs() < 1e-12);
    // Linear interpolation of a smooth signal sampled at 500 Hz: within h²/8·|x''|.
    for (k, &tk) in time.iter().enumerate() {
        let (x, _) = signals(tk, 1.0);
        assert!((t.column("x_p").unwrap()[k] - x[1]).abs() < 1e-7, "row {k}");
    }
    // A trajectory without forces is written without them; the input is never the output.
    let traj_out = dir.path().join("tr.csv");
    let mut args = vec![
        "resample",
        input.to_str().unwrap(),
        "--rate",
        "250",
        "--out",
        traj_out.to_str().unwrap(),
    ];
    args.extend(MAP);
    let (text, _) = ok(&args);
    assert!(text.contains("no force columns"), "{text}");
    let t = motion::Table::read(&traj_out, true).unwrap();
    assert_eq!(t.headers(), ["t", "x_n", "x_p", "v_n", "v_p", "a_n", "a_p"]);
    let before = std::fs::read(&input).unwrap();
    let mut args = vec![
        "resample",
        input.to_str().unwrap(),
        "--rate",
        "250",
        "--out",
        input.to_str().unwrap(),
    ];
    args.extend(MAP);
    assert!(fails(&args, 1).contains("would destroy that input"));
    assert_eq!(std::fs::read(&input).unwrap(), before);
    let mut args = vec![
        "resample",
        input.to_str().unwrap(),
        "--rate",
        "0",
        "--out",
        traj_out.to_str().unwrap(),
    ];
    args.extend(MAP);
    assert!(fails(&args, 1).contains("rate"));
    assert!(Path::new(&traj_out).exists());
}

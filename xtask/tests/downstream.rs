//! Builds `examples/downstream`, a crate outside the workspace that depends on `forcegen`
//! by path only, as a downstream user's crate would; runs the README's library example
//! there (fit GWDL from the fixtures, save the policy), then loads the saved policy and
//! steps it through 10 000 control-loop periods.
//!
//! This is the slow test: the first run compiles forcegen and its dependencies for the
//! example, in `target/downstream` so later runs reuse them.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask sits in the workspace root").into()
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn downstream_crate_fits_saves_loads_and_runs_a_policy() {
    let root = root();
    let example = root.join("examples/downstream");
    let target = root.join("target/downstream");
    run(Command::new(env!("CARGO"))
        .args(["build", "--locked", "--bins", "--manifest-path"])
        .arg(example.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", &target)
        .current_dir(&example));

    // The README example reads fixtures/ and writes gwdl.fgp relative to where it runs.
    let work = tempfile::tempdir().unwrap();
    fs::create_dir(work.path().join("fixtures")).unwrap();
    for name in ["demo1.csv", "demo2.csv", "demo3.csv"] {
        fs::copy(root.join("fixtures").join(name), work.path().join("fixtures").join(name))
            .unwrap();
    }
    let bin = target.join("debug");
    let readme = run(Command::new(bin.join("forcegen-downstream-example")).current_dir(&work));
    assert!(readme.starts_with("first forces: n "), "README example printed:\n{readme}");
    assert!(work.path().join("gwdl.fgp").is_file(), "the README example saves gwdl.fgp");

    let report = run(Command::new(bin.join("control_loop"))
        .args(["gwdl.fgp", "fixtures/demo2.csv"])
        .current_dir(&work));
    assert!(report.contains("steps: 10000\n"), "control loop printed:\n{report}");
    assert!(report.contains("method: Gwdl, axes: n, p\n"), "control loop printed:\n{report}");
    // Demonstration 2 is one of the three the policy learned from: along it, the queries
    // stay within the threshold.
    for axis in ["n", "p"] {
        let line = format!("axis {axis}: not inside the data 0 of 10000 steps");
        assert!(report.contains(&line), "expected `{line}`, control loop printed:\n{report}");
    }
}

//! Where outputs go: a fitted policy always loads again, special files stay what they
//! are, a symlink writes its target, permissions are kept, outputs written together are
//! all staged first, and a terminated run leaves no temporary file behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::BIN;

fn fixture(k: usize) -> PathBuf {
    common::fixture(&format!("demo{k}.csv"))
}

fn run(args: &[&str]) -> Output {
    common::forcegen(args)
}

fn ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A GWDL policy of the fixtures in `dir`.
fn policy(dir: &Path) -> PathBuf {
    let p = dir.join("gwdl.fgp");
    let demos = [fixture(1), fixture(2), fixture(3)];
    ok(&["fit", "--method", "gwdl", "--out", s(&p), s(&demos[0]), s(&demos[1]), s(&demos[2])]);
    p
}

/// The values of `forcegen tune`'s LWPR grid that gave policies the loader refused.
#[test]
fn lwpr_policies_fitted_at_the_tune_grids_init_d_load_and_predict() {
    let dir = tempfile::tempdir().unwrap();
    let demos = [fixture(1), fixture(2), fixture(3)];
    for init_d in ["6.25", "1.5625"] {
        let p = dir.path().join(format!("lwpr-{init_d}.fgp"));
        let set = format!("init_d={init_d}");
        ok(&["fit", "--method", "lwpr", "--set", &set, "--out", s(&p)]
            .into_iter()
            .chain(demos.iter().map(|d| s(d)))
            .collect::<Vec<_>>());
        let out = ok(&["predict", "--policy", s(&p), "--desired", s(&demos[1])]);
        assert!(out.stdout.len() > 1000, "init_d = {init_d}: no prediction");
    }
}

#[cfg(target_os = "linux")]
#[test]
fn dev_null_fifos_and_links_to_stdout_are_written_in_place_never_replaced() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = tempfile::tempdir().unwrap();
    let p = policy(dir.path());
    let desired = fixture(2);
    let predict = |out: &Path| {
        run(&["predict", "--policy", s(&p), "--desired", s(&desired), "--out", s(out)])
    };
    let reference = ok(&["predict", "--policy", s(&p), "--desired", s(&desired)]).stdout;

    let out = predict(Path::new("/dev/null"));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());

    // A FIFO with a reader gets the whole output and stays a FIFO.
    let fifo = dir.path().join("fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let out = predict(&fifo);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(reader.join().unwrap(), reference);
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());

    // A link to the process's own standard output: the output reaches it.
    let link = dir.path().join("to-stdout.csv");
    std::os::unix::fs::symlink("/proc/self/fd/1", &link).unwrap();
    let out = predict(&link);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.stdout, reference);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());

    // A directory is refused, with the reason.
    let out = predict(dir.path());
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("is a directory"));
}

#[cfg(unix)]
#[test]
fn a_symlink_writes_its_target_and_permissions_are_kept() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().unwrap();
    let p = policy(dir.path());
    let desired = fixture(2);
    let target = dir.path().join("forces.csv");
    std::fs::write(&target, "old").unwrap();
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o600)).unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    ok(&["predict", "--policy", s(&p), "--desired", s(&desired), "--out", s(&link)]);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    let written = std::fs::read_to_string(&target).unwrap();
    assert!(written.starts_with("t,"), "{}", &written[..written.len().min(40)]);
    assert_eq!(std::fs::metadata(&target).unwrap().permissions().mode() & 0o777, 0o600);
}

#[test]
fn proc_files_are_refused_with_the_reason() {
    if !Path::new("/proc/version").exists() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let p = policy(dir.path());
    let desired = fixture(2);
    let out =
        run(&["predict", "--policy", s(&p), "--desired", s(&desired), "--out", "/proc/version"]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("/proc/version") && e.contains("temporary file"), "{e}");
}

/// `align --out-dir` writes nothing until every output can be written: the second output
/// blocked (a folder where the file would go) leaves the first untouched.
#[test]
fn align_replaces_no_output_when_any_cannot_be_written() {
    let dir = tempfile::tempdir().unwrap();
    let demos: Vec<PathBuf> = (1..=3).map(fixture).collect();
    let out_dir = dir.path().join("al");
    std::fs::create_dir(&out_dir).unwrap();
    std::fs::write(out_dir.join("demo1.csv"), "keep").unwrap();
    std::fs::create_dir(out_dir.join("demo2.csv")).unwrap();
    let mut args = vec!["align", "--out-dir", s(&out_dir)];
    args.extend(demos.iter().map(|d| s(d)));
    let out = run(&args);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("demo2.csv"));
    assert_eq!(std::fs::read(out_dir.join("demo1.csv")).unwrap(), b"keep");
    assert!(!out_dir.join("demo3.csv").exists());
    let names: Vec<String> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "no temporary left: {names:?}");
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".forcegen-tmp-"))
        .collect()
}

/// SIGTERM while outputs are staged: the temporaries are removed, nothing is replaced,
/// and the exit status is 128 + 15. The run is held between staging and renaming by an
/// output that is a FIFO nobody reads yet.
#[cfg(target_os = "linux")]
#[test]
fn sigterm_removes_the_staged_temporaries_and_replaces_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let demos: Vec<PathBuf> = (1..=3).map(fixture).collect();
    let out_dir = dir.path().join("al");
    std::fs::create_dir(&out_dir).unwrap();
    std::fs::write(out_dir.join("demo1.csv"), "keep").unwrap();
    assert!(Command::new("mkfifo").arg(out_dir.join("demo2.csv")).status().unwrap().success());
    let mut child = Command::new(BIN)
        .args(["align", "--out-dir", s(&out_dir)])
        .args(&demos)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while temporaries(&out_dir).len() < 2 {
        assert!(start.elapsed() < Duration::from_secs(120), "no output was staged");
        std::thread::sleep(Duration::from_millis(20));
    }
    // Both regular outputs are staged; the FIFO's open is waiting for a reader.
    std::thread::sleep(Duration::from_millis(100));
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "{status:?}");
    assert_eq!(temporaries(&out_dir), Vec::<String>::new());
    assert_eq!(std::fs::read(out_dir.join("demo1.csv")).unwrap(), b"keep");
    assert!(!out_dir.join("demo3.csv").exists());
}

/// A run killed with SIGKILL cannot clean up; the next write to the same output removes
/// what it left.
#[cfg(target_os = "linux")]
#[test]
fn the_next_run_removes_temporaries_of_killed_runs() {
    let dir = tempfile::tempdir().unwrap();
    let p = policy(dir.path());
    let desired = fixture(2);
    let out = dir.path().join("forces.csv");
    // A pid above the kernel's limit (2^22) names a process that cannot be running.
    let stale = dir.path().join(".forces.csv.forcegen-tmp-4294967295-0");
    std::fs::write(&stale, vec![0u8; 4096]).unwrap();
    ok(&["predict", "--policy", s(&p), "--desired", s(&desired), "--out", s(&out)]);
    assert!(!stale.exists());
    assert!(out.exists());
}

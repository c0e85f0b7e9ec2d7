//! What every test of the command line shares: running the binary (plain, or under an
//! address-space limit and a deadline) and finding the fixtures. Each test file uses
//! part of it.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_forcegen");

/// `forcegen args…`, run to its end.
pub fn forcegen<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(BIN).args(args).output().expect("run forcegen")
}

/// `forcegen args…`, which must succeed: its standard output.
pub fn ok<S: AsRef<OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let out = forcegen(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// A fixture of the repository's `fixtures/` folder.
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").join(name)
}

/// The address-space limit of every [`forcegen_limited`] run.
pub const ADDRESS_SPACE: u64 = 4 << 30;
/// A [`forcegen_limited`] run still going after this long is killed and the test fails.
pub const DEADLINE: Duration = Duration::from_secs(60);

/// The end of a [`forcegen_limited`] run.
pub struct Run {
    /// The exit code (`None`: ended by a signal).
    pub code: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

/// `forcegen args…` under `prlimit --as` ([`ADDRESS_SPACE`]: a run that reads or
/// allocates without bound aborts instead of succeeding slowly) and [`DEADLINE`].
pub fn forcegen_limited(args: &[&str]) -> Run {
    let mut child = Command::new("prlimit")
        .arg(format!("--as={ADDRESS_SPACE}"))
        .arg(BIN)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("prlimit (util-linux) runs");
    let start = Instant::now();
    // Drained on threads so a long message cannot block the child.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).ok();
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > DEADLINE {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("forcegen {args:?} still ran after {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Run { code: status.code(), stdout: out.join().unwrap(), stderr: err.join().unwrap() }
}

/// Training rows of y = sin(2 a) + 0.5 b on a 25 × 8 grid of a ∈ [−1.5, 1.5],
/// b ∈ [−1, 1], as CSV with the columns a, b, y.
pub fn sine_plane_csv() -> String {
    let mut train = String::from("a,b,y\n");
    for i in 0..25 {
        for k in 0..8 {
            let a = -1.5 + 3.0 * i as f64 / 24.0;
            let b = -1.0 + 2.0 * k as f64 / 7.0;
            train.push_str(&format!("{a},{b},{}\n", (2.0 * a).sin() + 0.5 * b));
        }
    }
    train
}

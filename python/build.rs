//! Records the commit and the compiler the module is built from, the provenance a claims
//! map run from Python writes by default (as `cargo xtask claims-map` records its own).

use std::process::Command;

fn output(program: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(program).args(args).output().ok()?;
    let text = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (out.status.success() && !text.is_empty()).then_some(text)
}

fn main() {
    let commit = output("git", &["rev-parse", "HEAD"]).map_or_else(
        || "unknown".to_string(),
        |c| {
            let dirty = output("git", &["status", "--porcelain", "--untracked-files=no"]);
            if dirty.is_some() { format!("{c}-dirty") } else { c }
        },
    );
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = output(&rustc, &["--version"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=FORCEGEN_BUILD_COMMIT={commit}");
    println!("cargo:rustc-env=FORCEGEN_BUILD_RUSTC={version}");
    // A new commit or a changed index is a new provenance.
    for path in ["../.git/HEAD", "../.git/index"] {
        println!("cargo:rerun-if-changed={path}");
    }
}

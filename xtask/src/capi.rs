//! `cargo xtask capi [--release] [--prefix DIR]`: builds libforcegen (the C ABI,
//! `crates/capi`) and writes its pkg-config file `forcegen.pc` next to the built libraries,
//! or installs the libraries, the headers and the pkg-config file under a prefix as a C
//! library is installed (`DIR/lib`, `DIR/include`, `DIR/lib/pkgconfig`).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{TaskResult, root};

/// Arguments of `cargo xtask capi`.
#[derive(clap::Args)]
pub struct Args {
    /// Build the release profile (default: the dev profile).
    #[arg(long)]
    release: bool,
    /// Install under this prefix (lib/, include/, lib/pkgconfig/) instead of writing
    /// forcegen.pc next to the built libraries.
    #[arg(long, value_name = "DIR")]
    prefix: Option<PathBuf>,
}

/// The pkg-config file of the template `crates/capi/forcegen.pc.in`.
fn pc_file(libdir: &Path, includedir: &Path) -> Result<String, Box<dyn std::error::Error>> {
    let template = root().join("crates/capi/forcegen.pc.in");
    let text =
        std::fs::read_to_string(&template).map_err(|e| format!("{}: {e}", template.display()))?;
    Ok(text
        .replace("@LIBDIR@", &libdir.display().to_string())
        .replace("@INCLUDEDIR@", &includedir.display().to_string())
        .replace("@VERSION@", env!("CARGO_PKG_VERSION")))
}

/// Runs `cargo xtask capi`.
pub fn run(args: Args) -> TaskResult {
    let root = root();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut build = Command::new(cargo);
    build.current_dir(&root).args(["build", "-p", "forcegen-capi"]);
    if args.release {
        build.arg("--release");
    }
    if !build.status()?.success() {
        return Err("cargo build -p forcegen-capi failed".into());
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let built = target.join(if args.release { "release" } else { "debug" });
    let headers = root.join("crates/capi/include");
    match args.prefix {
        None => {
            let pc = built.join("forcegen.pc");
            std::fs::write(&pc, pc_file(&built, &headers)?)?;
            println!(
                "{} and libforcegen.{{so,a}} are in {}: PKG_CONFIG_PATH={} pkg-config --cflags --libs forcegen",
                pc.display(),
                built.display(),
                built.display()
            );
        }
        Some(prefix) => {
            let prefix = std::path::absolute(&prefix)?;
            let (lib, include) = (prefix.join("lib"), prefix.join("include"));
            let pkgconfig = lib.join("pkgconfig");
            for dir in [&lib, &include, &pkgconfig] {
                std::fs::create_dir_all(dir)?;
            }
            for name in ["libforcegen.so", "libforcegen.a"] {
                std::fs::copy(built.join(name), lib.join(name))?;
            }
            for name in ["forcegen.h", "forcegen.hpp"] {
                std::fs::copy(headers.join(name), include.join(name))?;
            }
            std::fs::write(pkgconfig.join("forcegen.pc"), pc_file(&lib, &include)?)?;
            println!(
                "installed libforcegen under {}: PKG_CONFIG_PATH={} pkg-config --cflags --libs forcegen",
                prefix.display(),
                pkgconfig.display()
            );
        }
    }
    Ok(())
}

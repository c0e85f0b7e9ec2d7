//! libforcegen from C and C++, compiled with the system's `cc` and `c++` (`CC`, `CXX`):
//! the fixtures' GWDL and DLWR policies stepped along `fixtures/demo2.csv` by a C program
//! written against `forcegen.h` and by the C++ example `examples/control_loop.cpp` give
//! `TaskPolicy::force_profile`'s forces and status (what `forcegen predict` writes) bit for
//! bit; the loop makes no allocation; the error contract of the C API and of the C++
//! wrapper holds, under AddressSanitizer and UndefinedBehaviorSanitizer too.
//!
//! The test builds the libraries first (`cargo build -p forcegen-capi`). Without a C
//! compiler it says so and passes, unless `FORCEGEN_REQUIRE_CC` is set
//! (`.ci/run` sets it). With `FORCEGEN_CLI` naming a `forcegen` binary, `forcegen
//! predict`'s own output is compared as well.

use std::path::{Path, PathBuf};
use std::process::Command;

use generalize::{Method, PolicyParams, TaskPolicy};
use motion::{DerivativeMode, ReadOptions, WriteOptions};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The folder of the built libraries: this test runs from `<target>/<profile>/deps`.
fn lib_dir() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT.get_or_init(build_libraries).clone()
}

/// `cargo test` builds no cdylib or staticlib: `cargo build -p forcegen-capi` (of this
/// test's profile, into its target folder) builds them, or finds them up to date.
fn build_libraries() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(Path::parent).unwrap().to_path_buf();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args(["build", "-p", "forcegen-capi", "--target-dir"]).arg(dir.parent().unwrap());
    if dir.file_name().is_some_and(|n| n == "release") {
        cmd.arg("--release");
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{cmd:?} failed:\n{}", String::from_utf8_lossy(&o.stderr));
    for lib in ["libforcegen.so", "libforcegen.a"] {
        assert!(dir.join(lib).exists(), "{cmd:?} did not write {}", dir.join(lib).display());
    }
    dir
}

/// The compilers, or `None` (the test then passes without running) when there are none
/// and `FORCEGEN_REQUIRE_CC` is not set.
fn compilers() -> Option<(String, String)> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "c++".into());
    let works =
        |c: &str| Command::new(c).arg("--version").output().is_ok_and(|o| o.status.success());
    if works(&cc) && works(&cxx) {
        return Some((cc, cxx));
    }
    assert!(
        std::env::var_os("FORCEGEN_REQUIRE_CC").is_none(),
        "FORCEGEN_REQUIRE_CC is set but `{cc}` or `{cxx}` does not run"
    );
    eprintln!("c_api: no C and C++ compiler (`{cc}`, `{cxx}`): the C tests did not run");
    None
}

/// Compiles `sources` into `out` with `flags`; panics with the compiler's message.
fn compile(compiler: &str, sources: &[PathBuf], flags: &[String], out: &Path) {
    let include = crate_dir().join("include");
    let mut cmd = Command::new(compiler);
    cmd.args(sources).arg(format!("-I{}", include.display())).args(flags).arg("-o").arg(out);
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "{cmd:?} failed:\n{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Links against the shared library, found at run time through its rpath.
fn shared(libs: &Path) -> Vec<String> {
    vec![
        format!("-L{}", libs.display()),
        format!("-Wl,-rpath,{}", libs.display()),
        "-lforcegen".into(),
        "-lm".into(),
    ]
}

/// Links the static library and what it needs (the pkg-config file's private libraries).
fn static_(libs: &Path) -> Vec<String> {
    let mut flags = vec![libs.join("libforcegen.a").display().to_string()];
    flags.extend(private_libs());
    flags
}

fn private_libs() -> Vec<String> {
    let pc = std::fs::read_to_string(crate_dir().join("forcegen.pc.in")).unwrap();
    let line = pc.lines().find_map(|l| l.strip_prefix("Libs.private:")).unwrap();
    line.split_whitespace().map(String::from).collect()
}

const SANITIZE: &str = "-fsanitize=address,undefined";

fn sanitized(flags: Vec<String>) -> Vec<String> {
    let mut f = vec![SANITIZE.into(), "-fno-sanitize-recover=all".into(), "-g".into()];
    f.extend(flags);
    f
}

fn run(cmd: &mut Command) -> String {
    // Leaks are errors too; a sanitizer report fails the run.
    cmd.env("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=0:halt_on_error=1")
        .env("UBSAN_OPTIONS", "halt_on_error=1:print_stacktrace=1");
    let o = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{cmd:?} failed:\n{}{err}", String::from_utf8_lossy(&o.stdout));
    assert!(!err.contains("Sanitizer"), "{cmd:?}: a sanitizer report:\n{err}");
    String::from_utf8(o.stdout).unwrap()
}

/// A policy fitted on the three fixtures, and the trajectory `forcegen predict` reads
/// from `fixtures/demo2.csv` for it.
fn fit(method: Method) -> (TaskPolicy, motion::Trajectory) {
    let fixtures = crate_dir().join("../../fixtures");
    let demos: Vec<_> = (1..=3)
        .map(|k| {
            motion::read_demonstration(
                &fixtures.join(format!("demo{k}.csv")),
                &ReadOptions::default(),
            )
            .unwrap()
        })
        .collect();
    let policy =
        PolicyParams::new(method).band(Some(500)).check().unwrap().fit(&demos).unwrap().policy;
    let opts = ReadOptions { derivatives: policy.derivatives(), ..ReadOptions::default() };
    let desired = motion::read_trajectory(&fixtures.join("demo2.csv"), &opts).unwrap();
    (policy, desired)
}

/// `t, f_<axis>..., status_<axis>...` as written by the C and C++ programs: forces and
/// status per axis.
fn read_forces(path: &Path, axes: &[String]) -> (Vec<Vec<f64>>, Vec<Vec<u8>>) {
    let table = motion::Table::read(path, true).unwrap();
    let forces = axes.iter().map(|a| table.column(&format!("f_{a}")).unwrap().to_vec()).collect();
    let status = axes
        .iter()
        .map(|a| {
            let c = table.column(&format!("status_{a}")).unwrap();
            c.iter().map(|&s| s as u8).collect()
        })
        .collect();
    (forces, status)
}

/// Every force and status of `path` is the profile's, bit for bit.
fn assert_same(what: &str, path: &Path, profile: &generalize::ForceProfile) {
    let (forces, status) = read_forces(path, &profile.axes);
    for (i, axis) in profile.axes.iter().enumerate() {
        assert_eq!(forces[i].len(), profile.t.len(), "{what}: samples of axis {axis}");
        for (k, (&c, &r)) in forces[i].iter().zip(&profile.force[i]).enumerate() {
            assert_eq!(c.to_bits(), r.to_bits(), "{what}: f_{axis} at sample {k}: {c} against {r}");
        }
        let want: Vec<u8> = profile.status[i].iter().map(|s| s.bits()).collect();
        assert_eq!(status[i], want, "{what}: status_{axis}");
    }
}

#[test]
fn c_and_cpp_loops_give_the_library_s_forces_bit_for_bit_and_the_error_contract_holds() {
    let Some((cc, cxx)) = compilers() else { return };
    let libs = lib_dir();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let c_src = crate_dir().join("tests/c/step_loop.c");
    let wrapper_src = crate_dir().join("tests/c/wrapper.cpp");
    let example_src = crate_dir().join("examples/control_loop.cpp");
    let c99 = |mut f: Vec<String>| {
        f.insert(0, "-std=c99".into());
        f.insert(1, "-D_GNU_SOURCE".into());
        f.extend(["-Wall".into(), "-Werror".into()]);
        f
    };
    let cpp17 = |mut f: Vec<String>| {
        f.insert(0, "-std=c++17".into());
        f.extend(["-Wall".into(), "-Werror".into()]);
        f
    };
    let step_loop = d.join("step_loop");
    compile(&cc, std::slice::from_ref(&c_src), &c99(shared(&libs)), &step_loop);
    let counting = d.join("step_loop_counting");
    let mut flags = c99(shared(&libs));
    flags.push("-DFG_COUNT_MALLOC".into());
    compile(&cc, std::slice::from_ref(&c_src), &flags, &counting);
    let step_loop_asan = d.join("step_loop_asan");
    compile(&cc, std::slice::from_ref(&c_src), &c99(sanitized(shared(&libs))), &step_loop_asan);
    let wrapper_asan = d.join("wrapper_asan");
    compile(&cxx, &[wrapper_src], &cpp17(sanitized(shared(&libs))), &wrapper_asan);
    let example = d.join("control_loop");
    compile(&cxx, &[example_src], &cpp17(static_(&libs)), &example);

    for method in [Method::Gwdl, Method::Dlwr] {
        let (policy, desired) = fit(method);
        let profile = policy.force_profile(&desired).unwrap();
        assert!(profile.t.len() == 7200, "{method}: all of demo2.csv");
        let policy_path = d.join(format!("{method}.fgp"));
        policy.save(&policy_path).unwrap();
        // The trajectory predict reads, with its velocities and accelerations written out
        // (shortest round-trip digits): what the C loop steps on.
        let desired_path = d.join(format!("desired-{method}.csv"));
        motion::trajectory_table(&desired, &WriteOptions::default()).write(&desired_path).unwrap();
        let logged = ReadOptions { derivatives: DerivativeMode::Logged, ..ReadOptions::default() };
        let back = motion::read_trajectory(&desired_path, &logged).unwrap();
        for i in 0..2 {
            for (a, b) in [
                (back.position(i), desired.position(i)),
                (back.velocity(i), desired.velocity(i)),
                (back.acceleration(i), desired.acceleration(i)),
            ] {
                assert!(a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }

        let out = d.join(format!("c-{method}.csv"));
        run(Command::new(&step_loop).arg(&policy_path).arg(&desired_path).arg(&out));
        assert_same(&format!("{method} from C"), &out, &profile);
        let out = d.join(format!("c-asan-{method}.csv"));
        run(Command::new(&step_loop_asan).arg(&policy_path).arg(&desired_path).arg(&out));
        assert_same(&format!("{method} from C under ASan+UBSan"), &out, &profile);
        let out = d.join(format!("cpp-{method}.csv"));
        let said = run(Command::new(&example)
            .arg(&policy_path)
            .arg(&desired_path)
            .arg("--out")
            .arg(&out)
            .arg("--no-wait"));
        assert!(said.contains("7200 steps of 2 axes") && said.contains("median step"), "{said}");
        assert_same(&format!("{method} from the C++ example, statically linked"), &out, &profile);
        let o = Command::new(&counting)
            .arg(&policy_path)
            .arg(&desired_path)
            .arg(d.join("n.csv"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success() && err.contains("7200 steps, no allocation"), "{method}: {err}");

        if let Some(cli) = std::env::var_os("FORCEGEN_CLI") {
            let predicted = d.join(format!("predict-{method}.csv"));
            let demo2 = crate_dir().join("../../fixtures/demo2.csv");
            let o = Command::new(cli)
                .args(["predict", "--policy"])
                .arg(&policy_path)
                .arg("--desired")
                .arg(&demo2)
                .arg("--out")
                .arg(&predicted)
                .output()
                .unwrap();
            assert!(o.status.success(), "forcegen predict: {}", String::from_utf8_lossy(&o.stderr));
            assert_same(&format!("{method}: forcegen predict"), &predicted, &profile);
        }

        if method == Method::Gwdl {
            // The error contract, on a policy file cut in half.
            let bytes = std::fs::read(&policy_path).unwrap();
            let bad = d.join("truncated.fgp");
            std::fs::write(&bad, &bytes[..bytes.len() / 2]).unwrap();
            let said =
                run(Command::new(&step_loop_asan).arg("--bad-inputs").arg(&policy_path).arg(&bad));
            assert!(said.contains(", 0 failed"), "{said}");
            let said = run(Command::new(&wrapper_asan).arg(&policy_path).arg(&bad));
            assert!(said.contains(", 0 failed"), "{said}");
            // The example at 1 kHz, as a control loop runs it (7.2 s).
            let said = run(Command::new(&example).arg(&policy_path).arg(&desired_path));
            assert!(said.contains("at 1 kHz: median step"), "{said}");
            eprintln!("c_api: {method}: {}", said.trim());
        }
    }
}

/// The pkg-config file, written from its template as `cargo xtask capi` writes it, gives
/// the flags that build a C program against the library.
#[test]
fn pkg_config_flags_build_a_c_program() {
    let Some((cc, _)) = compilers() else { return };
    if Command::new("pkg-config").arg("--version").output().is_err() {
        assert!(std::env::var_os("FORCEGEN_REQUIRE_CC").is_none(), "pkg-config is missing");
        eprintln!("c_api: no pkg-config: its test did not run");
        return;
    }
    let libs = lib_dir();
    let dir = tempfile::tempdir().unwrap();
    let pc = std::fs::read_to_string(crate_dir().join("forcegen.pc.in"))
        .unwrap()
        .replace("@LIBDIR@", &libs.display().to_string())
        .replace("@INCLUDEDIR@", &crate_dir().join("include").display().to_string())
        .replace("@VERSION@", env!("CARGO_PKG_VERSION"));
    std::fs::write(dir.path().join("forcegen.pc"), pc).unwrap();
    let o = Command::new("pkg-config")
        .args(["--cflags", "--libs", "forcegen"])
        .env("PKG_CONFIG_PATH", dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let flags: Vec<String> =
        String::from_utf8(o.stdout).unwrap().split_whitespace().map(String::from).collect();
    assert!(flags.contains(&"-lforcegen".to_string()), "{flags:?}");
    let prog = dir.path().join("prog.c");
    std::fs::write(
        &prog,
        "#include <forcegen.h>\n#include <stdio.h>\n#include <string.h>\n\
         int main(void) { fg_policy *p = NULL; char err[128];\n\
         int code = fg_policy_load(\"/nonexistent\", &p, err, sizeof err);\n\
         printf(\"%s %d %s\\n\", fg_version(), code, err); return code == FG_ERR_IO ? 0 : 1; }\n",
    )
    .unwrap();
    let exe = dir.path().join("prog");
    let mut f = flags.clone();
    f.extend([format!("-Wl,-rpath,{}", libs.display()), "-Wall".into(), "-Werror".into()]);
    compile(&cc, &[prog], &f, &exe);
    let said = run(&mut Command::new(&exe));
    assert!(
        said.starts_with(&format!("{} {} /nonexistent", env!("CARGO_PKG_VERSION"), 1)),
        "{said}"
    );

    // The README's step loop builds with those flags as it is written.
    let readme = std::fs::read_to_string(crate_dir().join("README.md")).unwrap();
    let snippet = readme.split("```c\n").nth(1).and_then(|r| r.split("```").next()).unwrap();
    let prog = dir.path().join("readme.c");
    std::fs::write(
        &prog,
        format!(
            "{snippet}\nstatic void command(const double *f) {{ (void)f; }}\n\
             int main(void) {{ const double x[1][2] = {{{{0.0, 0.0}}}};\n\
             return run(\"/nonexistent\", 1, x, x, x, command) == 1 ? 0 : 1; }}\n"
        ),
    )
    .unwrap();
    let exe = dir.path().join("readme");
    compile(&cc, &[prog], &f, &exe);
    run(&mut Command::new(&exe));
}

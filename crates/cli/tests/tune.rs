//! `forcegen tune` end to end: the grid it prints, the options file it writes, and
//! `forcegen fit --options` reading that file back into the policy it saves.

mod common;
use common::forcegen;

#[path = "support/fixture_slices.rs"]
mod fixture_slices;
use fixture_slices::fixture_slices as slices;

#[test]
fn tune_scores_the_lwpr_grid_and_fit_reads_the_chosen_init_d() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = slices(tmp.path());
    let opts = tmp.path().join("opts.json");
    let mut args: Vec<&std::ffi::OsStr> = [
        "tune",
        "--method",
        "lwpr",
        "--grid",
        "epochs=2",
        "--grid",
        "init_d=6.25,25",
        "--set",
        "cutoff=0.001",
        "--write-options",
    ]
    .iter()
    .map(|s| s.as_ref())
    .collect();
    args.push(opts.as_os_str());
    args.extend(demos.iter().map(|d| d.as_os_str()));
    let out = forcegen(&args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The cutoff fixed by --set is off the grid: epochs × init_d, 1 × 2 candidates.
    assert!(stdout.contains("2 candidates"), "{stdout}");
    for row in ["epochs=2 cutoff=0.001 init_d=6.25\t", "epochs=2 cutoff=0.001 init_d=25\t"] {
        assert!(stdout.contains(row), "no row `{row}` in:\n{stdout}");
    }
    let chosen = stdout
        .lines()
        .find_map(|l| l.strip_prefix("chosen: "))
        .unwrap_or_else(|| panic!("no `chosen:` line in:\n{stdout}"));
    let init_d = if chosen.contains("init_d=6.25 ") { "6.25" } else { "25" };
    assert!(chosen.contains(&format!("init_d={init_d} ")), "{chosen}");

    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&opts).unwrap()).unwrap();
    assert_eq!(written["method"], "lwpr");
    assert!(
        written["set"].as_array().unwrap().iter().any(|kv| kv[0] == "init_d" && kv[1] == init_d),
        "{written}"
    );

    // `fit --options` applies the file: the saved policy records the chosen init_d.
    let policy = tmp.path().join("lwpr.fgp");
    let mut fit: Vec<&std::ffi::OsStr> =
        ["fit", "--method", "lwpr", "--options"].iter().map(|s| s.as_ref()).collect();
    fit.push(opts.as_os_str());
    fit.push("--out".as_ref());
    fit.push(policy.as_os_str());
    fit.extend(demos.iter().map(|d| d.as_os_str()));
    let out = forcegen(&fit);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let loaded = generalize::TaskPolicy::load(&policy).unwrap();
    match &loaded.training().method {
        generalize::MethodParams::Lwpr(o) => {
            assert_eq!(o.init_d, init_d.parse::<f64>().unwrap());
            assert_eq!((o.epochs, o.cutoff), (2, 0.001));
        }
        other => panic!("the policy's method is {other:?}"),
    }
}

#[test]
fn a_key_both_fixed_and_gridded_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = slices(tmp.path());
    let mut args: Vec<&std::ffi::OsStr> =
        ["tune", "--method", "lwpr", "--set", "init_d=25", "--grid", "init_d=6.25,25"]
            .iter()
            .map(|s| s.as_ref())
            .collect();
    args.extend(demos.iter().map(|d| d.as_os_str()));
    let out = forcegen(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("--set init_d=25 fixes `init_d`, which --grid also varies"),
        "{stderr}"
    );
}

#[test]
fn an_lwpr_init_d_that_is_not_positive_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = slices(tmp.path());
    let policy = tmp.path().join("lwpr.fgp");
    let mut fit: Vec<&std::ffi::OsStr> = ["fit", "--method", "lwpr", "--set", "init_d=0", "--out"]
        .iter()
        .map(|s| s.as_ref())
        .collect();
    fit.push(policy.as_os_str());
    fit.extend(demos.iter().map(|d| d.as_os_str()));
    let out = forcegen(&fit);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("`init_d` = 0: must be finite and > 0"), "{stderr}");
    assert!(!policy.exists(), "a refused fit wrote {}", policy.display());
    // The key belongs to LWPR only; LWR lists its own keys.
    fit[2] = "lwr".as_ref();
    let out = forcegen(&fit);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("fields, bandwidth, ridge"), "{stderr}");
}

/// `tune` takes `fit`'s alignment flags: `--band` bounds every fold's DTW (a band of 0 on
/// demonstrations of equal lengths warps nothing, so its report is `--aligned`'s), a band
/// changes the report against full DTW, and `--band` with `--aligned` is refused.
#[test]
fn tune_takes_the_band_of_fit() {
    let tmp = tempfile::tempdir().unwrap();
    let demos = slices(tmp.path());
    let tune = |extra: &[&str]| {
        let mut args: Vec<&std::ffi::OsStr> =
            ["tune", "--method", "lwr", "--grid", "fields=8,12", "--json"]
                .iter()
                .chain(extra)
                .map(|s| s.as_ref())
                .collect();
        args.extend(demos.iter().map(|d| d.as_os_str()));
        forcegen(&args)
    };
    let report = |extra: &[&str]| {
        let out = tune(extra);
        assert!(out.status.success(), "{extra:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let banded = report(&["--band", "0"]);
    assert_eq!(banded, report(&["--aligned"]));
    assert_ne!(banded, report(&[]), "full DTW warps these demonstrations");
    let out = tune(&["--aligned", "--band", "3"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--band sets the alignment"), "{stderr}");
}

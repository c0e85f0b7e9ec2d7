//! The command line under bad input: every case must exit non-zero without a panic, say
//! what is wrong in words the case names, and leave an existing output byte-identical.

use std::path::PathBuf;
use std::process::{Command, Stdio};

mod common;

const SENTINEL: &[u8] = b"an existing output that no failed run may change\n";

struct Files {
    dir: tempfile::TempDir,
}

impl Files {
    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
    fn s(&self, name: &str) -> String {
        self.path(name).to_string_lossy().into_owned()
    }
    fn write(&self, name: &str, text: impl AsRef<[u8]>) {
        std::fs::write(self.path(name), text).unwrap();
    }
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(common::fixture(name)).unwrap()
}

/// `text` with every data row passed through `f(row index, cells)`.
fn map_rows(text: &str, f: impl Fn(usize, &mut Vec<String>)) -> String {
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for (k, l) in lines.enumerate() {
        let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
        f(k, &mut cells);
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// `text` with cell `col` of data row `row` replaced by `value`.
fn with_cell(text: &str, row: usize, col: usize, value: &str) -> String {
    map_rows(text, |k, c| {
        if k == row {
            c[col] = value.into()
        }
    })
}

fn setup() -> Files {
    let files = Files { dir: tempfile::tempdir().unwrap() };
    let demo1 = fixture("demo1.csv");
    for k in 1..=3 {
        files.write(&format!("d{k}.csv"), fixture(&format!("demo{k}.csv")));
    }
    std::fs::create_dir(files.path("sub")).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(files.path("d1.csv"), files.path("link.csv")).unwrap();
    std::fs::hard_link(files.path("d1.csv"), files.path("hard.csv")).unwrap();
    files.write("empty.csv", "");
    files.write("header_only.csv", "t,x_n,x_p,v_n,v_p,f_n,f_p\n");
    files.write("nan.csv", with_cell(&demo1, 7, 2, "NaN"));
    files.write("text.csv", with_cell(&demo1, 7, 2, "abc"));
    files.write(
        "ragged.csv",
        map_rows(&demo1, |k, c| {
            if k == 7 {
                c.pop();
            }
        }),
    );
    files.write("ms.csv", map_rows(&demo1, |k, c| c[0] = k.to_string()));
    files.write("short.csv", demo1.lines().take(11).map(|l| format!("{l}\n")).collect::<String>());
    files.write("jitter.csv", with_cell(&demo1, 50, 0, "0.05004"));
    files.write("backwards.csv", with_cell(&demo1, 50, 0, "0.0001"));
    files.write("huge.csv", with_cell(&demo1, 3000, 2, "1e300"));
    let no_fp: String =
        demo1.lines().map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n").collect();
    files.write("no_fp.csv", no_fp);
    let one_axis: String = demo1
        .lines()
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            [c[0], c[1], c[3], c[5]].join(",") + "\n"
        })
        .collect();
    files.write("one_axis.csv", one_axis);
    files.write(
        "still_force.csv",
        map_rows(&demo1, |_, c| {
            c[1] = "0".into();
            c[3] = "0".into();
            c[5] = "0".into();
        }),
    );
    files.write("no_x.csv", "t,y\n0,1\n0.001,2\n0.002,3\n");
    files.write("dup.csv", "t,x_n,x_n\n0,1,1\n");
    files.write("series3.csv", "a,b,c\n1,2,3\n4,5,6\n");
    files.write("series2.csv", "a,b\n1,2\n4,5\n");
    let column = |name: &str, rows: usize, nan_at: Option<usize>| {
        let mut text = format!("{name}\n");
        for i in 0..rows {
            let v = if Some(i) == nan_at {
                "NaN".to_string()
            } else {
                ((i * 37 % 101) as f64 / 101.0).to_string()
            };
            text.push_str(&v);
            text.push('\n');
        }
        text
    };
    files.write("col_a.csv", column("a", 50, None));
    files.write("col_b.csv", column("b", 50, None));
    files.write("col_b40.csv", column("b", 40, None));
    files.write("col_nan.csv", column("a", 50, Some(5)));
    files.write("train.csv", "x,y\n0,1\n1,3\n2,5\n3,7\n");
    files.write("train_text.csv", "x,y\n0,1\n1,three\n");
    files.write("forces_2ms.csv", "t,f_n,f_p\n0,0,0\n0.002,0,0\n0.004,0,0\n");
    files.write("garbage.fgp", (0..400u32).map(|i| (i * 37 % 251) as u8).collect::<Vec<_>>());
    let out = Command::new(common::BIN)
        .args(["fit", "--method", "lr", "--out"])
        .arg(files.path("policy.fgp"))
        .args(["d1.csv", "d2.csv", "d3.csv"].map(|f| files.path(f)))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let policy = std::fs::read(files.path("policy.fgp")).unwrap();
    files.write("truncated.fgp", &policy[..policy.len() / 2]);
    files
}

/// One bad invocation: its arguments (`@name` is a file of the set), the words its
/// message must contain, and the existing output it must leave alone.
struct Case {
    args: Vec<String>,
    expect: Vec<&'static str>,
    out: Option<&'static str>,
}

fn case(args: &str, expect: &[&'static str], out: Option<&'static str>) -> Case {
    Case { args: args.split_whitespace().map(String::from).collect(), expect: expect.to_vec(), out }
}

fn cases() -> Vec<Case> {
    let fit = "fit --method lr --out @out.fgp";
    let predict = "predict --policy @policy.fgp --desired @d1.csv --out @out.csv";
    let align = "align --out-dir @sub";
    let import = "import --wrench-topic /w --pose-topic /p --rate 500";
    let three = "@d1.csv @d2.csv @d3.csv";
    let o = Some;
    vec![
        // fit
        case(
            "fit --method lr --out @d1.csv @d1.csv @d2.csv @d3.csv",
            &["is the input"],
            o("d1.csv"),
        ),
        case(
            "fit --method lr --out @link.csv @d1.csv @d2.csv @d3.csv",
            &["is the input"],
            o("link.csv"),
        ),
        case(
            "fit --method lr --out @hard.csv @d1.csv @d2.csv @d3.csv",
            &["is the input"],
            o("hard.csv"),
        ),
        case(
            "fit --method lr --out @sub/../d2.csv @d1.csv @d2.csv @d3.csv",
            &["is the input"],
            o("d2.csv"),
        ),
        case(&format!("{fit} @d1.csv"), &["2 values"], o("out.fgp")),
        case("fit --method best --out @out.fgp @d1.csv @d2.csv", &["best", "gwdl"], o("out.fgp")),
        case(
            "fit --method dlwr --out @out.fgp --set fields=abc @d1.csv @d2.csv",
            &["fields", "whole number"],
            o("out.fgp"),
        ),
        case(
            &format!("{fit} --set fields=30 @d1.csv @d2.csv"),
            &["fields", "lr does not use this key", "coupling, nearest"],
            o("out.fgp"),
        ),
        case(
            "fit --method dlwr --out @out.fgp --set fields=100000 @d1.csv @d2.csv",
            &["fields", "between 2 and 1000"],
            o("out.fgp"),
        ),
        case(
            "fit --method dlwr --out @out.fgp --set method=lwpr @d1.csv @d2.csv",
            &["use --method"],
            o("out.fgp"),
        ),
        case(&format!("{fit} --set fields @d1.csv @d2.csv"), &["key=value"], o("out.fgp")),
        case(
            &format!("{fit} --set colour=red @d1.csv @d2.csv"),
            &["colour", "does not use this key"],
            o("out.fgp"),
        ),
        case(&format!("{fit} @empty.csv @d2.csv"), &["empty.csv", "empty"], o("out.fgp")),
        case(&format!("{fit} @header_only.csv @d2.csv"), &["header_only.csv"], o("out.fgp")),
        case(
            &format!("{fit} @nan.csv @d2.csv"),
            &["nan.csv", "line 9", "x_p", "not finite"],
            o("out.fgp"),
        ),
        case(
            &format!("{fit} @text.csv @d2.csv"),
            &["text.csv", "line 9", "not a number"],
            o("out.fgp"),
        ),
        case(
            &format!("{fit} @ragged.csv @d2.csv"),
            &["ragged.csv", "line 9", "6 fields"],
            o("out.fgp"),
        ),
        case(&format!("{fit} @ms.csv @d2.csv"), &["ms.csv", "Δt = 1 s", "seconds"], o("out.fgp")),
        case(
            &format!("{fit} @short.csv @d2.csv"),
            &["short.csv", "10 samples", "--derivatives logged"],
            o("out.fgp"),
        ),
        case(
            &format!("{fit} @jitter.csv @d2.csv"),
            &["jitter.csv", "not uniform", "resample"],
            o("out.fgp"),
        ),
        case(
            &format!("{fit} @backwards.csv @d2.csv"),
            &["backwards.csv", "strictly increase"],
            o("out.fgp"),
        ),
        case(
            &format!("{fit} @no_fp.csv @d2.csv"),
            &["no_fp.csv", "f_p missing", "ambiguous", "--axes n"],
            o("out.fgp"),
        ),
        case(
            &format!("{fit} --axes n,p @no_fp.csv @d2.csv"),
            &["no_fp.csv", "f_p", "missing column"],
            o("out.fgp"),
        ),
        case(&format!("{fit} @one_axis.csv @d2.csv"), &["one_axis.csv", "axes"], o("out.fgp")),
        case(&format!("{fit} @missing.csv @d2.csv"), &["missing.csv"], o("out.fgp")),
        case(
            &format!("{fit} --reference 9 @d1.csv @d2.csv"),
            &["--reference 9", "1..=2"],
            o("out.fgp"),
        ),
        case(
            "fit --method gwdl --out @out.fgp @d1.csv @d1.csv @d1.csv",
            &["same recording", "differences"],
            o("out.fgp"),
        ),
        // predict
        case(
            "predict --policy @policy.fgp --desired @d1.csv --out @d1.csv",
            &["is the input"],
            o("d1.csv"),
        ),
        case(
            "predict --policy @policy.fgp --desired @d1.csv --out @policy.fgp",
            &["is the input"],
            o("policy.fgp"),
        ),
        case(
            "predict --policy @garbage.fgp --desired @d1.csv --out @out.csv",
            &["garbage.fgp"],
            o("out.csv"),
        ),
        case(
            "predict --policy @truncated.fgp --desired @d1.csv --out @out.csv",
            &["truncated.fgp", "truncated"],
            o("out.csv"),
        ),
        case(
            "predict --policy @d1.csv --desired @d1.csv --out @out.csv",
            &["d1.csv", "not a forcegen policy file"],
            o("out.csv"),
        ),
        case(
            &format!("{predict} --distance-threshold -1"),
            &["distance_threshold", "-1"],
            o("out.csv"),
        ),
        case(&format!("{predict} --clamp -5"), &["clamp", "-5"], o("out.csv")),
        case(&format!("{predict} --clamp nan"), &["clamp", "NaN"], o("out.csv")),
        case(
            "predict --policy @policy.fgp --desired @huge.csv --out @out.csv",
            &["huge.csv", "line 3002", "column `x_p`", "beyond ±1e100"],
            o("out.csv"),
        ),
        case(
            &format!("{fit} @d1.csv @d2.csv @huge.csv"),
            &["huge.csv", "line 3002", "column `x_p`", "beyond ±1e100"],
            o("out.fgp"),
        ),
        case(
            "predict --policy @policy.fgp --desired @one_axis.csv --out @out.csv",
            &["p"],
            o("out.csv"),
        ),
        case(
            "predict --policy @policy.fgp --desired @ms.csv --out @out.csv",
            &["ms.csv", "seconds"],
            o("out.csv"),
        ),
        // align
        case("align --out-dir @. @d1.csv @d2.csv", &["--out-dir", "is the input"], o("d1.csv")),
        case(&format!("{align} @d1.csv @one_axis.csv"), &["one_axis.csv", "axes"], o("sub/d1.csv")),
        case(
            &format!("{align} --reference 0 @d1.csv @d2.csv"),
            &["--reference 0"],
            o("sub/d1.csv"),
        ),
        case(&format!("{align} --band -1 @d1.csv @d2.csv"), &["--band", "-1"], o("sub/d1.csv")),
        case(
            &format!("{align} --max-cells 10 @d1.csv @d2.csv @d3.csv"),
            &["DTW cells", "--max-cells", "--band"],
            o("sub/d1.csv"),
        ),
        case(
            &format!("{align} --max-path-mib 0 @d1.csv @d2.csv"),
            &["warping-path memory", "--max-path-mib"],
            o("sub/d1.csv"),
        ),
        case(&format!("{align} @d1.csv @sub/d1.csv"), &["would both be written"], o("sub/d1.csv")),
        // dtw
        case("dtw @series3.csv @series2.csv", &["series3.csv", "3 channels", "2"], None),
        case("dtw @empty.csv @series2.csv", &["empty.csv", "empty"], None),
        case(
            "dtw --path --max-path-mib 0 --max-cells 1 @d1.csv @d2.csv",
            &["DTW cells", "--max-cells"],
            None,
        ),
        case("dtw @nan.csv @d2.csv", &["nan.csv", "not finite"], None),
        case("dtw --band -3 @d1.csv @d2.csv", &["--band", "-3"], None),
        case("dtw --threads 0 @d1.csv @d2.csv", &["threads", "at least one thread"], None),
        case("dtw --threads -2 @d1.csv @d2.csv", &["--threads", "-2"], None),
        // regress
        case(
            "regress --method lr --train @train.csv --query @train.csv --out @train.csv",
            &["is the input"],
            o("train.csv"),
        ),
        case(
            "regress --method lr --train @train.csv --query @train.csv --target z --out @out.csv",
            &["z"],
            o("out.csv"),
        ),
        case(
            "regress --method lr --set ridge=1 --train @train.csv --query @train.csv --out @out.csv",
            &["ridge", "no parameters"],
            o("out.csv"),
        ),
        case(
            "regress --method lr --train @train_text.csv --query @train.csv --out @out.csv",
            &["train_text.csv", "line 3", "not a number"],
            o("out.csv"),
        ),
        case(
            "regress --method lwpr --epochs -2 --train @train.csv --query @train.csv --out @out.csv",
            &["--epochs", "-2"],
            o("out.csv"),
        ),
        // plant
        case(
            "plant execute --forces @forces_2ms.csv --out @forces_2ms.csv",
            &["is the input"],
            o("forces_2ms.csv"),
        ),
        case(
            "plant execute --forces @forces_2ms.csv --out @out.csv",
            &["forces_2ms.csv", "0.002 s", "0.001 s"],
            o("out.csv"),
        ),
        case("plant oracle --desired @ms.csv --out @out.csv", &["ms.csv", "seconds"], o("out.csv")),
        case("plant demonstrate --demo 7 --out-dir @sub", &["--demo", "7"], None),
        case(
            "plant force --states @train.csv --out @out.csv",
            &["train.csv", "missing column"],
            o("out.csv"),
        ),
        // relevance
        case("relevance @still_force.csv", &["data row 1", "pearson", "constant"], None),
        // score
        case(
            "score --desired @d1.csv --measured @d2.csv --out @d2.csv",
            &["is the input"],
            o("d2.csv"),
        ),
        case(
            "score --desired @d1.csv --measured @d2.csv --out @out.csv",
            &["d2.csv", "rows"],
            o("out.csv"),
        ),
        case(
            "score --desired @no_x.csv --measured @d2.csv --out @out.csv",
            &["no_x.csv", "x_"],
            o("out.csv"),
        ),
        case(
            "score --desired @d1.csv --measured @d1.csv --oracle @train.csv --out @out.csv",
            &["train.csv", "f_n"],
            o("out.csv"),
        ),
        // import
        case(
            &format!("{import} --out @out.csv @d1.csv"),
            &["d1.csv", "not an MCAP file"],
            o("out.csv"),
        ),
        case(&format!("{import} --out @d1.csv @d1.csv"), &["is the input"], o("d1.csv")),
        case(
            "import --wrench-topic /w --pose-topic /p --rate -5 --out @out.csv @d1.csv",
            &["rate", "-5", "positive"],
            o("out.csv"),
        ),
        case("import --list @missing.mcap", &["missing.mcap"], None),
        // resample
        case("resample --rate 500 --out @d1.csv @d1.csv", &["is the input"], o("d1.csv")),
        case(
            "resample --rate 0 --out @out.csv @d1.csv",
            &["d1.csv", "rate", "positive"],
            o("out.csv"),
        ),
        case(
            "resample --rate 500 --out @out.csv @backwards.csv",
            &["backwards.csv", "strictly increase"],
            o("out.csv"),
        ),
        // tune
        case(&format!("tune --method gwdl {three}"), &["gwdl", "no hyperparameters"], None),
        case(
            &format!("tune --method lwr --grid epochs=5 {three}"),
            &["epochs", "lwr does not tune", "fields, bandwidth, ridge"],
            None,
        ),
        case(
            &format!("tune --method lwr --grid fields=abc {three}"),
            &["fields=abc", "not a whole number ≥ 0"],
            None,
        ),
        case(
            &format!("tune --method lwr --set bandwidth=2 --grid bandwidth=1,2 {three}"),
            &["bandwidth", "give one of them"],
            None,
        ),
        case(
            &format!("tune --method lwr --write-options @d1.csv {three}"),
            &["is the input"],
            o("d1.csv"),
        ),
        case("tune --method lwr @nan.csv @d2.csv @d3.csv", &["nan.csv", "not finite"], None),
        // mi
        case(
            "mi --x @series2.csv --y @col_a.csv",
            &["series2.csv", "2 columns", "one column"],
            None,
        ),
        case("mi --x @col_nan.csv --y @col_a.csv", &["col_nan.csv", "not finite"], None),
        case("mi --k 0 --x @col_a.csv --y @col_b.csv", &["k", "1 to 64"], None),
        case(
            "mi --x @col_a.csv --y @col_b40.csv",
            &["col_a.csv", "col_b40.csv", "row by row"],
            None,
        ),
    ]
}

#[test]
fn every_bad_input_fails_clearly_and_keeps_the_output() {
    let files = setup();
    let all = cases();
    assert!(all.len() >= 40);
    let mut failures = Vec::new();
    for c in &all {
        let args: Vec<String> = c
            .args
            .iter()
            .map(|a| match a.strip_prefix('@') {
                Some(name) => files.s(name),
                None => a.clone(),
            })
            .collect();
        let before = c.out.map(|name| {
            let p = files.path(name);
            if !p.exists() {
                std::fs::write(&p, SENTINEL).unwrap();
            }
            (p.clone(), std::fs::read(&p).unwrap())
        });
        let out = Command::new(common::BIN).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        let mut problems = Vec::new();
        if out.status.success() {
            problems.push("exited 0".to_string());
        }
        if code == Some(101) || stderr.contains("panicked") {
            problems.push("panicked".into());
        }
        for word in &c.expect {
            if !stderr.contains(word) {
                problems.push(format!("message lacks `{word}`"));
            }
        }
        if let Some((p, bytes)) = &before
            && std::fs::read(p).ok().as_ref() != Some(bytes)
        {
            problems.push(format!("{} changed", p.display()));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{:?}: {}\n    stderr: {}",
                c.args,
                problems.join("; "),
                stderr.trim()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n{}",
        failures.len(),
        all.len(),
        failures.join("\n")
    );
}

/// A closed standard output (`forcegen predict | head`) ends with 141 and no message; a
/// closed standard error loses the message but keeps the exit code.
#[test]
fn closed_pipes_end_quietly() {
    let files = setup();
    let mut child = Command::new(common::BIN)
        .args(["predict", "--policy", &files.s("policy.fgp"), "--desired", &files.s("d1.csv")])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    let mut child = Command::new(common::BIN)
        .args(["predict", "--policy", &files.s("policy.fgp"), "--desired", &files.s("d1.csv")])
        .args(["--clamp", "-1"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    assert_eq!(child.wait().unwrap().code(), Some(1));
}

/// The fit command's summary line to a closed pipe: the model is saved whole, and the
/// command ends with 141 instead of a panic.
#[test]
fn fit_into_a_closed_pipe_saves_the_model_and_ends_with_141() {
    let files = setup();
    let mut child = Command::new(common::BIN)
        .args(["fit", "--method", "lr", "--out", &files.s("again.fgp")])
        .args(["d1.csv", "d2.csv", "d3.csv"].map(|f| files.s(f)))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(141), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(
        std::fs::read(files.path("again.fgp")).unwrap(),
        std::fs::read(files.path("policy.fgp")).unwrap()
    );
}

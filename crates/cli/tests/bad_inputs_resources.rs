//! The command line under inputs that would take the machine down: a sample rate whose
//! Savitzky–Golay window is tens of thousands of samples, devices and files of zeros as
//! any input, files above a reader's size limit, bags whose chunks claim or inflate to
//! hundreds of megabytes, a 10 MB cell, numbers that are long in plain decimals, and a
//! topic with channels of two types. Each case runs the CLI under `prlimit --as` (a 4 GiB
//! address-space limit, so a run that reads or allocates without bound aborts instead of
//! succeeding slowly) and must end well within a deadline (a guard against reading
//! without end, not a speed goal) with the message the case names.

#[path = "../../motion/examples/support/ros2_bag.rs"]
mod ros2_bag;

mod common;

use std::path::Path;

use common::{Run, forcegen_limited as forcegen};

/// The run failed with exit code 1 (an error, not an abort) and a message holding every
/// one of `needles`.
fn fails_with(run: &Run, needles: &[&str]) {
    assert_eq!(run.code, Some(1), "exit code; stderr: {}", cut(&run.stderr));
    for n in needles {
        assert!(run.stderr.contains(n), "`{n}` not in: {}", cut(&run.stderr));
    }
    assert!(!run.stderr.contains("panicked"), "{}", cut(&run.stderr));
}

fn cut(s: &str) -> &str {
    &s[..s.char_indices().nth(2000).map_or(s.len(), |(i, _)| i)]
}

fn fixture(name: &str) -> String {
    common::fixture(name).to_string_lossy().into()
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `forcegen fit --method lr` with the flags `extra` on the first two fixtures, writing
/// `out`.
fn fit_lr(extra: &[&str], out: &Path) -> Run {
    let (d1, d2) = (fixture("demo1.csv"), fixture("demo2.csv"));
    let mut args = vec!["fit", "--method", "lr"];
    args.extend(extra);
    args.extend(["--out", s(out), &d1, &d2]);
    forcegen(&args)
}

#[test]
fn a_rate_of_one_megahertz_is_refused_naming_the_rate_and_the_window() {
    let dir = tmp();
    let out = dir.path().join("r.csv");
    let run = forcegen(&["resample", &fixture("demo1.csv"), "--rate", "1000000", "--out", s(&out)]);
    fails_with(&run, &["demo1.csv", "51001 samples at 1000000 Hz", "0.051 s", "limit of 1e10"]);
    assert!(!out.exists());
}

#[test]
fn a_log_sampled_every_microsecond_is_refused_without_any_rate() {
    // 250 000 rows 1 µs apart (0.25 s): a window of 51 001 samples, whose square table
    // of weights alone was 20.8 GB.
    let dir = tmp();
    let csv = dir.path().join("fast.csv");
    let mut text = String::from("t,x_n,v_n,f_n\n");
    for k in 0..250_000u32 {
        let t = f64::from(k) * 1e-6;
        text.push_str(&format!("{t},{},0,1\n", t * t));
    }
    std::fs::write(&csv, text).unwrap();
    let out = dir.path().join("p.fgp");
    let run = forcegen(&["fit", "--method", "lr", "--out", s(&out), s(&csv), s(&csv)]);
    fails_with(&run, &["fast.csv", "51001 samples at 1000000", "multiply-adds"]);
}

#[test]
fn dev_zero_as_the_desired_motion_fails_at_its_first_byte() {
    let dir = tmp();
    let policy = dir.path().join("p.fgp");
    let fit = fit_lr(&[], &policy);
    assert_eq!(fit.code, Some(0), "{}", fit.stderr);
    let out = dir.path().join("o.csv");
    let run =
        forcegen(&["predict", "--policy", s(&policy), "--desired", "/dev/zero", "--out", s(&out)]);
    fails_with(&run, &["/dev/zero: line 1: a NUL byte at byte 0", "a CSV file is text"]);
}

#[test]
fn dev_zero_as_the_policy_is_not_a_policy_file() {
    let dir = tmp();
    let out = dir.path().join("o.csv");
    let run = forcegen(&[
        "predict",
        "--policy",
        "/dev/zero",
        "--desired",
        &fixture("demo1.csv"),
        "--out",
        s(&out),
    ]);
    fails_with(&run, &["/dev/zero", "not a forcegen policy file"]);
}

#[test]
fn dev_zero_as_the_options_file_fails_at_its_first_byte() {
    let dir = tmp();
    let out = dir.path().join("p.fgp");
    let run = fit_lr(&["--options", "/dev/zero"], &out);
    fails_with(&run, &["/dev/zero: line 1: a NUL byte at byte 0", "an options file is text"]);
}

#[test]
fn an_options_file_above_its_limit_is_refused_with_the_limit() {
    let dir = tmp();
    let options = dir.path().join("big.json");
    std::fs::write(&options, " ".repeat(2 << 20)).unwrap();
    let out = dir.path().join("p.fgp");
    let run = fit_lr(&["--options", s(&options)], &out);
    fails_with(
        &run,
        &["big.json", "(2097152 bytes)", "limit of 1048576 bytes (1 MiB) for an options file"],
    );
}

#[test]
fn dev_zero_as_the_training_set_fails_at_its_first_byte() {
    let dir = tmp();
    let out = dir.path().join("o.csv");
    let run = forcegen(&[
        "regress",
        "--method",
        "lr",
        "--train",
        "/dev/zero",
        "--query",
        &fixture("regress/query.csv"),
        "--out",
        s(&out),
    ]);
    fails_with(&run, &["/dev/zero: line 1: a NUL byte", "a CSV file is text"]);
}

#[test]
fn dev_zero_as_a_bag_to_list_is_not_an_mcap_file() {
    let run = forcegen(&["import", "--list", "/dev/zero"]);
    fails_with(&run, &["/dev/zero", "not an MCAP file"]);
}

#[test]
fn a_gigabyte_of_sparse_zeros_as_a_csv_fails_at_its_first_byte() {
    let dir = tmp();
    let csv = dir.path().join("zeros.csv");
    std::fs::File::create(&csv).unwrap().set_len(1 << 30).unwrap();
    let out = dir.path().join("r.csv");
    let run = forcegen(&["resample", s(&csv), "--rate", "1000", "--out", s(&out)]);
    fails_with(&run, &["zeros.csv: line 1: a NUL byte at byte 0"]);
}

#[test]
fn a_csv_above_its_limit_is_refused_before_it_is_read() {
    let dir = tmp();
    let csv = dir.path().join("huge.csv");
    std::fs::File::create(&csv).unwrap().set_len((1 << 30) + 1).unwrap();
    let out = dir.path().join("r.csv");
    let run = forcegen(&["resample", s(&csv), "--rate", "1000", "--out", s(&out)]);
    fails_with(
        &run,
        &["huge.csv", "(1073741825 bytes)", "limit of 1073741824 bytes (1 GiB) for a CSV file"],
    );
}

/// A bag with one zstd chunk holding one 32 MiB message of zeros on a wrench topic.
fn zero_bomb() -> Vec<u8> {
    let topics = [ros2_bag::Topic {
        name: "/ft".into(),
        type_name: ros2_bag::WRENCH.into(),
        messages: vec![(1, vec![0u8; 32 << 20])],
    }];
    ros2_bag::mcap_bytes(&topics, ros2_bag::Compress::Zstd)
}

/// The byte offsets of the chunk records (opcode 0x06) of an MCAP file.
fn chunks(bytes: &[u8]) -> Vec<usize> {
    let mut at = 8;
    let mut found = Vec::new();
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == 0x06 {
            found.push(at);
        }
        at += 9 + len;
    }
    found
}

#[test]
fn a_chunk_inflating_a_thousandfold_is_refused_naming_the_chunk_and_the_numbers() {
    let dir = tmp();
    let bag = dir.path().join("bomb.mcap");
    let bytes = zero_bomb();
    let at = chunks(&bytes)[0];
    std::fs::write(&bag, &bytes).unwrap();
    let run = forcegen(&["import", "--list", s(&bag)]);
    fails_with(
        &run,
        &[
            "bomb.mcap",
            &format!(
                "the chunk at byte {at} (zstd) declares {} uncompressed bytes",
                chunk_uncompressed(&bytes, at)
            ),
            "a ratio above the limit of 1000 to 1",
        ],
    );
}

/// The uncompressed size the chunk at `at` declares.
fn chunk_uncompressed(bytes: &[u8], at: usize) -> usize {
    u64::from_le_bytes(bytes[at + 9 + 16..at + 9 + 24].try_into().unwrap()) as usize
}

#[test]
fn chunks_claiming_512_mib_are_refused_by_the_record_limit() {
    let dir = tmp();
    let bag = dir.path().join("claim.mcap");
    // An ordinary 0.2 s bag whose every chunk is made to claim 512 MiB uncompressed.
    let topics = ros2_bag::demo_topics(1.0, 0.2, 500.0, 200.0, 0, false);
    let mut bytes = ros2_bag::mcap_bytes(&topics, ros2_bag::Compress::Lz4);
    let all = chunks(&bytes);
    assert!(!all.is_empty());
    for &at in &all {
        bytes[at + 9 + 16..at + 9 + 24].copy_from_slice(&(512u64 << 20).to_le_bytes());
    }
    std::fs::write(&bag, &bytes).unwrap();
    let run = forcegen(&["import", "--list", s(&bag)]);
    fails_with(
        &run,
        &[
            "claim.mcap",
            &format!("the chunk at byte {} (lz4) declares 536870912 uncompressed bytes", all[0]),
            "more than the limit of 67108864 bytes per record",
        ],
    );
}

#[test]
fn a_ten_megabyte_cell_is_not_echoed_whole() {
    let dir = tmp();
    let csv = dir.path().join("cell.csv");
    std::fs::write(
        &csv,
        format!("t,x_n,v_n,f_n\n0,{},0,0\n", "9".repeat(5) + &"x".repeat(10_000_000)),
    )
    .unwrap();
    let out = dir.path().join("r.csv");
    let run = forcegen(&["resample", s(&csv), "--rate", "1000", "--out", s(&out)]);
    fails_with(&run, &["cell.csv: line 2: column `x_n`", "99999xxx", "… (10000005 bytes)"]);
    assert!(run.stderr.len() < 1000, "{} bytes of message", run.stderr.len());
}

#[test]
fn tiny_and_huge_numbers_are_written_in_exponent_form() {
    let dir = tmp();
    let csv = dir.path().join("tiny.csv");
    let mut text = String::from("t,x_n,v_n,f_n\n");
    for k in 0..200 {
        text.push_str(&format!("{},{},0,1e-300\n", f64::from(k) * 1e-3, f64::from(k) * 1e-3));
    }
    std::fs::write(&csv, text).unwrap();
    let out = dir.path().join("r.csv");
    let run = forcegen(&["resample", s(&csv), "--rate", "1000", "--out", s(&out)]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let written = std::fs::read_to_string(&out).unwrap();
    let f: Vec<&str> = written.lines().skip(1).map(|l| l.rsplit(',').next().unwrap()).collect();
    assert_eq!(f.len(), 200);
    assert!(f.iter().all(|c| *c == "1e-300"), "{:?}", &f[..3]);
    // Short plain forms stay plain.
    assert!(
        written.lines().nth(2).unwrap().starts_with("0.001,0.001,"),
        "{}",
        written.lines().nth(2).unwrap()
    );
}

#[test]
fn a_topic_with_channels_of_two_types_is_listed_once_per_type() {
    let dir = tmp();
    let bag = dir.path().join("two.mcap");
    let topics = [
        ros2_bag::Topic {
            name: "/arm".into(),
            type_name: ros2_bag::WRENCH.into(),
            messages: (0..5)
                .map(|k| (k * 1_000_000, ros2_bag::wrench(k as i64, [0.0; 3])))
                .collect(),
        },
        ros2_bag::Topic {
            name: "/arm".into(),
            type_name: ros2_bag::POSE.into(),
            messages: (0..3).map(|k| (k * 1_000_000, ros2_bag::pose(k as i64, [0.0; 3]))).collect(),
        },
    ];
    std::fs::write(&bag, ros2_bag::mcap_bytes(&topics, ros2_bag::Compress::None)).unwrap();
    let run = forcegen(&["import", "--list", s(&bag)]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let rows: Vec<&str> = run.stdout.lines().filter(|l| l.contains("/arm")).collect();
    assert_eq!(rows.len(), 2, "{}", run.stdout);
    assert!(rows.iter().any(|r| r.contains(ros2_bag::WRENCH) && r.contains('5')), "{}", run.stdout);
    assert!(rows.iter().any(|r| r.contains(ros2_bag::POSE) && r.contains('3')), "{}", run.stdout);
}

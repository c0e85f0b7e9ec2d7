//! `forcegen import` on ROS 2 bags written by the test (the `mcap` crate's writer, CDR
//! encoded by hand in `crates/motion/examples/support/ros2_bag.rs`), then `fit` and
//! `predict` on what it wrote; and every bad bag or flag fails with a message that names
//! the file, the topic and the time.

mod common;
use common::{forcegen, ok};

#[path = "../../motion/examples/support/ros2_bag.rs"]
mod ros2_bag;

use std::path::Path;

use ros2_bag::Compress;

fn fails(args: &[&str]) -> String {
    let out = forcegen(args);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8(out.stderr).unwrap()
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn bag(dir: &Path, name: &str, scale: f64, twist: bool) -> String {
    let topics = ros2_bag::demo_topics(scale, 4.0, 1000.0, 250.0, 200_000, twist);
    let p = dir.join(name);
    ros2_bag::write_file(&p, &ros2_bag::mcap_bytes(&topics, Compress::Zstd));
    s(&p)
}

/// Three bags (wrench at 1 kHz, pose at 250 Hz, jittered) → `import` at 500 Hz → `fit`
/// → a policy; a 1 kHz desired trajectory needs `--resample` and then gets one force
/// per desired sample.
#[test]
fn bags_to_a_policy_to_forces_at_another_rate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut demos = Vec::new();
    for (k, scale) in [0.9, 1.0, 1.15].into_iter().enumerate() {
        let b = bag(d, &format!("demo{k}.mcap"), scale, k == 1);
        let out = s(&d.join(format!("demo{k}.csv")));
        let mut args = vec![
            "import",
            &b,
            "--wrench-topic",
            "/ft_sensor/wrench",
            "--pose-topic",
            "/tool/pose",
            "--rate",
            "500",
            "--out",
            &out,
        ];
        if k == 1 {
            args.extend(["--twist-topic", "/tool/twist"]);
        }
        let text = ok(&args);
        assert!(text.contains("samples at 500 Hz on axes [x, y, z]"), "{text}");
        assert!(text.contains("/ft_sensor/wrench: 4001 messages"), "{text}");
        assert!(text.contains("t = 0 is header stamp 1750000000.00"), "{text}");
        let head = std::fs::read_to_string(&out).unwrap();
        assert!(head.starts_with("t,x_x,x_y,x_z,v_x,v_y,v_z,a_x,a_y,a_z,f_x,f_y,f_z\n"), "{head}");
        demos.push(out);
    }
    let model = s(&d.join("p.fgp"));
    let mut args = vec!["fit", "--method", "gwdl", "--band", "200", "--out", &model];
    args.extend(demos.iter().map(String::as_str));
    let text = ok(&args);
    assert!(text.contains("on axes [x, y, z]") && text.contains("Δt = 0.002 s"), "{text}");

    let desired = s(&d.join("desired1k.csv"));
    let text = ok(&["resample", &demos[1], "--rate", "1000", "--out", &desired]);
    assert!(text.contains("at 1000 Hz"), "{text}");
    let forces = s(&d.join("forces.csv"));
    let err = fails(&["predict", "--policy", &model, "--desired", &desired, "--out", &forces]);
    assert!(
        err.contains("(1000 Hz)") && err.contains("(500 Hz)") && err.contains("--resample"),
        "{err}"
    );
    assert!(err.contains("forcegen resample"), "{err}");
    assert!(!Path::new(&forces).exists());
    ok(&["predict", "--policy", &model, "--desired", &desired, "--resample", "--out", &forces]);
    let table = motion::Table::read(forces.as_ref(), true).unwrap();
    let want = motion::Table::read(desired.as_ref(), true).unwrap();
    assert_eq!(table.column("t").unwrap(), want.column("t").unwrap());
    // At the desired times that are on the policy's grid (every other one), the force is
    // the one predicted on the 500 Hz trajectory itself.
    let direct = s(&d.join("direct.csv"));
    ok(&["predict", "--policy", &model, "--desired", &demos[1], "--out", &direct]);
    let direct = motion::Table::read(direct.as_ref(), true).unwrap();
    let (a, b) = (table.column("f_z").unwrap(), direct.column("f_z").unwrap());
    let mut worst = 0.0f64;
    for k in 100..b.len() - 100 {
        worst = worst.max((a[2 * k] - b[k]).abs());
    }
    // The 1 kHz file's positions are the 500 Hz ones interpolated, resampled back onto
    // the same 500 Hz times: equal up to rounding, so the forces differ only by rounding.
    assert!(worst < 1e-6 * b.iter().fold(0.0f64, |m, v| m.max(v.abs())), "{worst}");
}

#[test]
fn lists_the_topics_of_a_bag() {
    let dir = tempfile::tempdir().unwrap();
    let b = bag(dir.path(), "b.mcap", 1.0, true);
    let text = ok(&["import", "--list", &b]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "topic\ttype\tencoding\tmessages\trate_hz");
    assert!(
        lines[1].starts_with("/ft_sensor/wrench\tgeometry_msgs/msg/WrenchStamped\tcdr\t4001\t"),
        "{text}"
    );
    assert!(
        lines[2].starts_with("/tool/pose\tgeometry_msgs/msg/PoseStamped\tcdr\t1001\t"),
        "{text}"
    );
    assert!(
        lines[3].starts_with("/tool/twist\tgeometry_msgs/msg/TwistStamped\tcdr\t1001\t"),
        "{text}"
    );
}

#[test]
fn bad_bags_and_flags_fail_with_file_topic_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let b = bag(d, "b.mcap", 1.0, false);
    let out = s(&d.join("o.csv"));
    let import = |extra: &[&str]| {
        let mut a = vec!["import", &b, "--rate", "500", "--out", &out];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let run = |a: Vec<String>| fails(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let err = run(import(&["--wrench-topic", "/ft_sensor/wrench", "--pose-topic", "/pose"]));
    assert!(
        err.contains("b.mcap: topic `/pose`: 0 messages") && err.contains("/tool/pose"),
        "{err}"
    );
    let err = run(import(&["--wrench-topic", "/tool/pose", "--pose-topic", "/ft_sensor/wrench"]));
    assert!(
        // Both topics are of the wrong type; the pose topic is checked first.
        err.contains("topic `/ft_sensor/wrench`")
            && err.contains("expected `geometry_msgs/msg/PoseStamped`"),
        "{err}"
    );
    let ok_topics = ["--wrench-topic", "/ft_sensor/wrench", "--pose-topic", "/tool/pose"];
    let err = run(import(&[&ok_topics[..], &["--axes", "n,p"]].concat()));
    assert!(err.contains("three names"), "{err}");
    let err = run(import(&[&ok_topics[..], &["--twist-topic", "/tool/twist"]].concat()));
    assert!(err.contains("topic `/tool/twist`: 0 messages"), "{err}");
    assert!(!Path::new(&out).exists());
    // Truncated mid-chunk; the bag as its own output.
    let bytes = std::fs::read(&b).unwrap();
    assert!(bytes.starts_with(mcap::MAGIC) && bytes.ends_with(mcap::MAGIC));
    let cut = s(&d.join("cut.mcap"));
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let err = fails(&[
        "import",
        &cut,
        "--rate",
        "500",
        "--out",
        &out,
        ok_topics[0],
        ok_topics[1],
        ok_topics[2],
        ok_topics[3],
    ]);
    assert!(err.contains("cut.mcap") && err.contains("truncated"), "{err}");
    let err = fails(&[
        "import",
        &b,
        "--rate",
        "500",
        "--out",
        &b,
        ok_topics[0],
        ok_topics[1],
        ok_topics[2],
        ok_topics[3],
    ]);
    assert!(err.contains("would destroy that input"), "{err}");
    assert_eq!(std::fs::read(&b).unwrap(), bytes);
    // Without --list, the topics, the rate and the output are needed (a usage error).
    let out2 = forcegen(&["import", &b, "--rate", "500"]);
    assert_eq!(out2.status.code(), Some(2));
    // A pose gap of 40 ms (10 steps) is refused with the topic and its time.
    let mut topics = ros2_bag::demo_topics(1.0, 2.0, 1000.0, 250.0, 0, false);
    let start = ros2_bag::EPOCH_NS + 1_000_000;
    topics[1].messages.retain(|m| {
        let ns = m.0 as i64 - 300_000;
        !(ns > start + 1_000_000_000 && ns < start + 1_040_000_000)
    });
    let gap = s(&d.join("gap.mcap"));
    ros2_bag::write_file(gap.as_ref(), &ros2_bag::mcap_bytes(&topics, Compress::Lz4));
    let err = fails(&[
        "import",
        &gap,
        "--rate",
        "500",
        "--out",
        &out,
        ok_topics[0],
        ok_topics[1],
        ok_topics[2],
        ok_topics[3],
    ]);
    assert!(err.contains("topic `/tool/pose`: at t = 1.001 s: no message for 0.04 s"), "{err}");
    assert!(err.contains("--max-gap"), "{err}");
    let text = ok(&[
        "import",
        &gap,
        "--rate",
        "500",
        "--max-gap",
        "12",
        "--out",
        &out,
        ok_topics[0],
        ok_topics[1],
        ok_topics[2],
        ok_topics[3],
    ]);
    assert!(text.contains("samples at 500 Hz"), "{text}");
}

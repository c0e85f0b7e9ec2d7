//! ROS 2 bags written by the `mcap` crate's writer with hand-encoded CDR messages (the
//! layout in `crates/motion/examples/support/ros2_bag.rs`), read back by `import_bag`.

#[path = "../examples/support/ros2_bag.rs"]
mod ros2_bag;

use forcegen_motion::{
    BagOptions, Error, MessageKind, decode_stamped, import_bag, list_bag_topics,
};
use ros2_bag::{Compress, EPOCH_NS, Topic};

fn write(dir: &std::path::Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    ros2_bag::write_file(&p, bytes);
    p
}

fn opts() -> BagOptions {
    BagOptions::new("/ft_sensor/wrench", "/tool/pose", 500.0)
}

#[test]
fn decodes_the_hand_encoded_layout_exactly() {
    let stamp = EPOCH_NS + 123_456_789;
    let w =
        decode_stamped(MessageKind::WrenchStamped, &ros2_bag::wrench(stamp, [1.5, -2.25, 1e-300]))
            .unwrap();
    assert_eq!(w.stamp_ns, stamp);
    assert_eq!(w.frame_id, "ft_sensor");
    assert_eq!(w.value, [1.5, -2.25, 1e-300]);
    let p = decode_stamped(MessageKind::PoseStamped, &ros2_bag::pose(-5, [0.1, 0.2, 0.3])).unwrap();
    assert_eq!((p.stamp_ns, p.value), (-5, [0.1, 0.2, 0.3]));
    // Frame ids of every length shift the padding before the first float64.
    for frame in ["", "a", "abc", "abcd", "base_link_7"] {
        let b = ros2_bag::cdr(7, frame, &[4.0, 5.0, 6.0, 0.0, 0.0, 0.0]);
        let t = decode_stamped(MessageKind::TwistStamped, &b).unwrap();
        assert_eq!((t.frame_id.as_str(), t.value), (frame, [4.0, 5.0, 6.0]));
    }
    // Big-endian CDR, written here by hand as well.
    let mut be = vec![0, 0, 0, 0];
    be.extend_from_slice(&3i32.to_be_bytes());
    be.extend_from_slice(&4u32.to_be_bytes());
    be.extend_from_slice(&2u32.to_be_bytes());
    be.extend_from_slice(b"f\0");
    be.extend_from_slice(&[0; 2]);
    for v in [1.0f64, 2.0, 3.0, 0.0, 0.0, 0.0] {
        be.extend_from_slice(&v.to_be_bytes());
    }
    let b = decode_stamped(MessageKind::WrenchStamped, &be).unwrap();
    assert_eq!((b.stamp_ns, b.value), (3_000_000_004, [1.0, 2.0, 3.0]));
    // Truncated, foreign encapsulation, a bad nanosecond field.
    let full = ros2_bag::wrench(stamp, [1.0, 2.0, 3.0]);
    let e = decode_stamped(MessageKind::WrenchStamped, &full[..full.len() - 9]).unwrap_err();
    assert!(e.contains("CDR"), "{e}");
    let mut pl = full.clone();
    pl[1] = 3;
    assert!(decode_stamped(MessageKind::WrenchStamped, &pl).unwrap_err().contains("not plain CDR"));
    let mut ns = full;
    ns[8..12].copy_from_slice(&1_000_000_000u32.to_le_bytes());
    assert!(decode_stamped(MessageKind::WrenchStamped, &ns).unwrap_err().contains("nanosec"));
    assert!(decode_stamped(MessageKind::PoseStamped, &[0, 1]).is_err());
}

/// A wrench at 1 kHz and a pose and a twist at 250 Hz, header stamps jittered by up to
/// 0.2 ms, in zstd, lz4 and uncompressed chunks: the demonstration on a 500 Hz grid
/// matches the generating signals to the error of linear interpolation.
#[test]
fn two_rates_with_jitter_onto_one_grid() {
    let dir = tempfile::tempdir().unwrap();
    let topics = ros2_bag::demo_topics(1.0, 3.0, 1000.0, 250.0, 200_000, true);
    let mut first = None;
    for c in [Compress::Zstd, Compress::Lz4, Compress::None] {
        let path = write(dir.path(), &format!("{c:?}.mcap"), &ros2_bag::mcap_bytes(&topics, c));
        let mut o = opts();
        o.twist_topic = Some("/tool/twist".into());
        let import = import_bag(&path, &o).unwrap();
        let d = &import.demonstration;
        assert_eq!(d.axes(), ["x", "y", "z"]);
        // The common span starts at the latest first stamp (the twist's, 2 ms in).
        let start = topics.iter().map(first_stamp).max().unwrap();
        assert_eq!(import.start_stamp_ns, start);
        assert_eq!(d.t()[0], 0.0);
        assert!((d.dt() - 2e-3).abs() < 1e-12);
        let t0 = (start - EPOCH_NS) as f64 * 1e-9;
        let (mut ex, mut ef, mut ev) = (0.0f64, 0.0f64, 0.0f64);
        for (k, &t) in d.t().iter().enumerate() {
            let (x, f, v) = (
                ros2_bag::position(t0 + t, 1.0),
                ros2_bag::force(t0 + t, 1.0),
                ros2_bag::velocity(t0 + t, 1.0),
            );
            for i in 0..3 {
                ex = ex.max((d.trajectory().position(i)[k] - x[i]).abs());
                ef = ef.max((d.force(i)[k] - f[i]).abs());
                ev = ev.max((d.trajectory().velocity(i)[k] - v[i]).abs());
            }
        }
        // Linear interpolation over steps h ≤ 4.4 ms errs by at most h²/8·max|x''|
        // (|x''| ≤ 0.03 m/s² here: 7.3e-8 m); the force's h is at most 1.4 ms
        // (|f''| ≤ 13 N/s²: 3.2e-6 N).
        assert!(ex < 1e-7, "position error {ex}");
        assert!(ef < 1e-5, "force error {ef}");
        assert!(ev < 1e-6, "velocity error {ev}");
        assert_eq!(import.topics.len(), 3);
        let w = &import.topics[0];
        assert_eq!((w.messages, w.frame_id.as_str()), (3001, "ft_sensor"));
        assert!((w.median_step - 1e-3).abs() < 3e-4, "{}", w.median_step);
        assert!(!w.gap_is_suspicious());
        match &first {
            None => first = Some(import),
            Some(f) => assert_eq!(f, &import, "{c:?} reads differently"),
        }
    }
}

fn first_stamp(t: &Topic) -> i64 {
    t.messages.iter().map(|m| decode_any(&m.1)).min().unwrap()
}

fn decode_any(b: &[u8]) -> i64 {
    decode_stamped(MessageKind::TwistStamped, b)
        .or_else(|_| decode_stamped(MessageKind::PoseStamped, b))
        .unwrap()
        .stamp_ns
}

#[test]
fn lists_topics_with_types_counts_and_rates() {
    let dir = tempfile::tempdir().unwrap();
    let topics = ros2_bag::demo_topics(1.0, 2.0, 1000.0, 100.0, 0, false);
    let path = write(dir.path(), "b.mcap", &ros2_bag::mcap_bytes(&topics, Compress::Lz4));
    let list = list_bag_topics(&path).unwrap();
    assert_eq!(list.len(), 2);
    assert_eq!(list[0].topic, "/ft_sensor/wrench");
    assert_eq!(list[0].message_type, ros2_bag::WRENCH);
    assert_eq!((list[0].encoding.as_str(), list[0].messages), ("cdr", 2001));
    assert!((list[0].rate.unwrap() - 1000.0).abs() < 1e-6);
    assert_eq!((list[1].messages, list[1].message_type.as_str()), (201, ros2_bag::POSE));
    assert!((list[1].rate.unwrap() - 100.0).abs() < 1e-6);
}

#[test]
fn a_missing_topic_names_the_topics_there_are() {
    let dir = tempfile::tempdir().unwrap();
    let topics = ros2_bag::demo_topics(1.0, 1.0, 1000.0, 250.0, 0, false);
    let path = write(dir.path(), "b.mcap", &ros2_bag::mcap_bytes(&topics[..1], Compress::Zstd));
    let e = import_bag(&path, &opts()).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(&e, Error::Bag { topic: Some(t), .. } if t == "/tool/pose"), "{msg}");
    assert!(
        msg.contains("b.mcap") && msg.contains("0 messages") && msg.contains("--list"),
        "{msg}"
    );
    // A twist topic that is not there either.
    let path = write(dir.path(), "c.mcap", &ros2_bag::mcap_bytes(&topics, Compress::Zstd));
    let mut o = opts();
    o.twist_topic = Some("/tool/twist".into());
    let msg = import_bag(&path, &o).unwrap_err().to_string();
    assert!(msg.contains("`/tool/twist`") && msg.contains("/ft_sensor/wrench"), "{msg}");
}

#[test]
fn a_wrong_type_names_both_types() {
    let dir = tempfile::tempdir().unwrap();
    let topics = ros2_bag::demo_topics(1.0, 1.0, 1000.0, 250.0, 0, false);
    let path = write(dir.path(), "b.mcap", &ros2_bag::mcap_bytes(&topics, Compress::None));
    let o = BagOptions::new("/tool/pose", "/ft_sensor/wrench", 500.0);
    // The first message of either topic is the first seen to be of the other type.
    let msg = import_bag(&path, &o).unwrap_err().to_string();
    let pose_as_wrench = format!(
        "topic `/tool/pose`: its messages are `{}`, expected `{}`",
        ros2_bag::POSE,
        ros2_bag::WRENCH
    );
    let wrench_as_pose = format!(
        "topic `/ft_sensor/wrench`: its messages are `{}`, expected `{}`",
        ros2_bag::WRENCH,
        ros2_bag::POSE
    );
    assert!(msg.contains(&pose_as_wrench) || msg.contains(&wrench_as_pose), "{msg}");
}

#[test]
fn a_bag_truncated_mid_chunk_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let topics = ros2_bag::demo_topics(1.0, 2.0, 1000.0, 250.0, 100_000, false);
    for c in [Compress::Zstd, Compress::None] {
        let bytes = ros2_bag::mcap_bytes(&topics, c);
        // Half-way through the file is inside a chunk (they are 4 KiB, the file larger).
        assert!(bytes.len() > 40_000, "{}", bytes.len());
        let path = write(dir.path(), "cut.mcap", &bytes[..bytes.len() / 2]);
        let msg = import_bag(&path, &opts()).unwrap_err().to_string();
        assert!(msg.contains("cut.mcap") && msg.contains("truncated"), "{c:?}: {msg}");
        assert!(list_bag_topics(&path).is_err());
    }
    let path = write(dir.path(), "not.mcap", b"t,x_n\n0,1\n");
    let msg = import_bag(&path, &opts()).unwrap_err().to_string();
    assert!(msg.contains("not.mcap") && msg.contains("not an MCAP file"), "{msg}");
}

fn with_pose_stamps(stamps: &[i64]) -> Vec<Topic> {
    let mut topics = ros2_bag::demo_topics(1.0, 1.0, 1000.0, 250.0, 0, false);
    topics[1].messages = stamps
        .iter()
        .enumerate()
        .map(|(k, &ns)| (k as u64, ros2_bag::pose(ns, [k as f64, 0.0, 0.0])))
        .collect();
    topics
}

#[test]
fn repeated_or_backward_stamps_and_long_gaps_are_errors_with_topic_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let base: Vec<i64> = (0..=250).map(|k| EPOCH_NS + k * 4_000_000).collect();
    let mut dup = base.clone();
    dup[100] = dup[99];
    let path =
        write(dir.path(), "d.mcap", &ros2_bag::mcap_bytes(&with_pose_stamps(&dup), Compress::Zstd));
    let e = import_bag(&path, &opts()).unwrap_err();
    assert!(
        matches!(&e, Error::Bag { topic: Some(t), time: Some(s), .. } if t == "/tool/pose" && (*s - 0.396).abs() < 1e-9),
        "{e}"
    );
    assert!(e.to_string().contains("message 101 repeats"), "{e}");
    let mut back = base.clone();
    back.swap(50, 51);
    let path = write(
        dir.path(),
        "o.mcap",
        &ros2_bag::mcap_bytes(&with_pose_stamps(&back), Compress::Zstd),
    );
    let msg = import_bag(&path, &opts()).unwrap_err().to_string();
    assert!(msg.contains("goes back") && msg.contains("at t = 0.2 s"), "{msg}");
    // 30 ms without a pose (7.5 steps of 4 ms) is over the limit of 5; 12 ms passes
    // with a warning in the report.
    let gap: Vec<i64> = base
        .iter()
        .copied()
        .filter(|&ns| !(ns > EPOCH_NS + 400_000_000 && ns < EPOCH_NS + 430_000_000))
        .collect();
    let path =
        write(dir.path(), "g.mcap", &ros2_bag::mcap_bytes(&with_pose_stamps(&gap), Compress::Zstd));
    let msg = import_bag(&path, &opts()).unwrap_err().to_string();
    assert!(
        msg.contains("/tool/pose")
            && msg.contains("at t = 0.4 s")
            && msg.contains("no message for 0.032 s"),
        "{msg}"
    );
    let mut o = opts();
    o.max_gap_steps = 10.0;
    let import = import_bag(&path, &o).unwrap();
    assert!(import.topics[1].gap_is_suspicious());
    assert_eq!(import.topics[1].gap_start, 0.4);
    let small: Vec<i64> = base
        .iter()
        .copied()
        .filter(|&ns| ns != EPOCH_NS + 400_000_000 && ns != EPOCH_NS + 404_000_000)
        .collect();
    let path = write(
        dir.path(),
        "s.mcap",
        &ros2_bag::mcap_bytes(&with_pose_stamps(&small), Compress::Zstd),
    );
    let import = import_bag(&path, &opts()).unwrap();
    let p = &import.topics[1];
    assert!(p.gap_is_suspicious() && (p.largest_gap - 0.012).abs() < 1e-12, "{p:?}");
}

#[test]
fn options_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let topics = ros2_bag::demo_topics(1.0, 1.0, 1000.0, 250.0, 0, false);
    let path = write(dir.path(), "b.mcap", &ros2_bag::mcap_bytes(&topics, Compress::Zstd));
    let mut o = opts();
    o.rate = 0.0;
    assert!(import_bag(&path, &o).unwrap_err().to_string().contains("rate"));
    let o = BagOptions::new("/tool/pose", "/tool/pose", 500.0);
    assert!(import_bag(&path, &o).unwrap_err().to_string().contains("two roles"));
    let e = import_bag(&dir.path().join("none.mcap"), &opts()).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
}

/// A string length field made huge (the topic of every channel record, in a chunk and in
/// the summary) is refused before the `mcap` reader reserves that many bytes.
#[test]
fn a_corrupt_string_length_is_refused_before_anything_is_reserved() {
    let dir = tempfile::tempdir().unwrap();
    let topics = ros2_bag::demo_topics(1.0, 2.0, 1000.0, 250.0, 2_000, false);
    let topic = b"/ft_sensor/wrench";
    let mut needle = (topic.len() as u32).to_le_bytes().to_vec();
    needle.extend_from_slice(topic);
    for c in [Compress::None, Compress::Zstd] {
        let mut bytes = ros2_bag::mcap_bytes(&topics, c);
        let hits: Vec<usize> =
            (0..bytes.len() - needle.len()).filter(|&i| bytes[i..].starts_with(&needle)).collect();
        assert!(!hits.is_empty(), "{c:?}");
        for i in hits {
            bytes[i..i + 4].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
        }
        let path = write(dir.path(), "huge-string.mcap", &bytes);
        for msg in [
            import_bag(&path, &opts()).unwrap_err().to_string(),
            list_bag_topics(&path).unwrap_err().to_string(),
        ] {
            assert!(
                msg.contains("huge-string.mcap")
                    && msg.contains("a channel record")
                    && msg.contains("string of 4294967280 bytes"),
                "{c:?}: {msg}"
            );
        }
    }
}

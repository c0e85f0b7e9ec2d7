//! Writes ROS 2 bags (MCAP) of wrench, pose and twist topics with the `mcap` crate's
//! writer, the messages CDR-encoded by hand. Shared by `examples/example_bags.rs` and
//! the tests of `forcegen-motion` and `forcegen-cli`.
//!
//! The byte layout written is the ROS 2 rmw serialization (OMG CDR, CORBA 3.4 Part 2
//! §9.3, with the DDS-RTPS 2.3 §10.5 encapsulation header): `00 01 00 00` (CDR, little
//! endian), then `int32 sec`, `uint32 nanosec`, `uint32` length of the frame id counting
//! its NUL, its bytes and the NUL, zero padding to a multiple of 8 counted from the byte
//! after the encapsulation header, then the `float64`s of the message (a wrench's force
//! and torque, a pose's position and orientation quaternion x, y, z, w, a twist's linear
//! and angular velocity), little endian.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::io::{Cursor, Write};

/// The ROS 2 type names.
pub const WRENCH: &str = "geometry_msgs/msg/WrenchStamped";
/// The ROS 2 type names.
pub const POSE: &str = "geometry_msgs/msg/PoseStamped";
/// The ROS 2 type names.
pub const TWIST: &str = "geometry_msgs/msg/TwistStamped";

/// One message: header stamp (ns), frame, and the float64 fields after the header.
pub fn cdr(stamp_ns: i64, frame: &str, fields: &[f64]) -> Vec<u8> {
    let mut b = vec![0x00, 0x01, 0x00, 0x00];
    let sec = stamp_ns.div_euclid(1_000_000_000) as i32;
    let nanosec = stamp_ns.rem_euclid(1_000_000_000) as u32;
    b.extend_from_slice(&sec.to_le_bytes());
    b.extend_from_slice(&nanosec.to_le_bytes());
    b.extend_from_slice(&(frame.len() as u32 + 1).to_le_bytes());
    b.extend_from_slice(frame.as_bytes());
    b.push(0);
    while (b.len() - 4) % 8 != 0 {
        b.push(0);
    }
    for f in fields {
        b.extend_from_slice(&f.to_le_bytes());
    }
    b
}

/// A wrench message: force (x, y, z), torque zero.
pub fn wrench(stamp_ns: i64, force: [f64; 3]) -> Vec<u8> {
    cdr(stamp_ns, "ft_sensor", &[force[0], force[1], force[2], 0.0, 0.0, 0.0])
}

/// A pose message: position (x, y, z), identity orientation.
pub fn pose(stamp_ns: i64, position: [f64; 3]) -> Vec<u8> {
    cdr(stamp_ns, "ft_sensor", &[position[0], position[1], position[2], 0.0, 0.0, 0.0, 1.0])
}

/// A twist message: linear velocity (x, y, z), angular zero.
pub fn twist(stamp_ns: i64, linear: [f64; 3]) -> Vec<u8> {
    cdr(stamp_ns, "ft_sensor", &[linear[0], linear[1], linear[2], 0.0, 0.0, 0.0])
}

/// A topic to write: name, type, and its messages as (log time ns, CDR bytes).
pub struct Topic {
    /// The topic name.
    pub name: String,
    /// The ROS 2 type name.
    pub type_name: String,
    /// (log time, data), in the order to write them.
    pub messages: Vec<(u64, Vec<u8>)>,
}

/// Chunk compression of a written bag.
#[derive(Clone, Copy, Debug)]
pub enum Compress {
    /// Uncompressed chunks.
    None,
    /// zstd chunks.
    Zstd,
    /// lz4 chunks.
    Lz4,
}

/// The bytes of an MCAP bag with these topics, messages interleaved by log time, in
/// small chunks (4 KiB) so that a bag holds many.
pub fn mcap_bytes(topics: &[Topic], compress: Compress) -> Vec<u8> {
    let compression = match compress {
        Compress::None => None,
        Compress::Zstd => Some(mcap::Compression::Zstd),
        Compress::Lz4 => Some(mcap::Compression::Lz4),
    };
    let opts = mcap::WriteOptions::new()
        .compression(compression)
        .chunk_size(Some(4096))
        .profile("ros2")
        .library("forcegen test writer");
    let mut w = opts.create(Cursor::new(Vec::new())).unwrap();
    let mut ids = Vec::new();
    for t in topics {
        let schema = w.add_schema(&t.type_name, "ros2msg", b"").unwrap();
        ids.push(w.add_channel(schema, &t.name, "cdr", &BTreeMap::new()).unwrap());
    }
    let mut all: Vec<(u64, usize, usize)> = Vec::new();
    for (k, t) in topics.iter().enumerate() {
        all.extend(t.messages.iter().enumerate().map(|(j, m)| (m.0, k, j)));
    }
    all.sort();
    let mut seq = vec![0u32; topics.len()];
    for (log, k, j) in all {
        let header = mcap::records::MessageHeader {
            channel_id: ids[k],
            sequence: seq[k],
            log_time: log,
            publish_time: log,
        };
        seq[k] += 1;
        w.write_to_known_channel(&header, &topics[k].messages[j].1).unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// How fast a demonstration of scale `s` goes through its motion (1/s): faster when
/// deeper, so that demonstrations differ in timing as well as in amplitude.
fn pace(s: f64) -> f64 {
    0.5 + 0.2 * (s - 1.0)
}

/// The signals of a generated demonstration: position (m), velocity (m/s) and force (N)
/// at time t (s), for a plunge-and-stroke whose depth, length and speed scale with `s`.
pub fn position(t: f64, s: f64) -> [f64; 3] {
    let u = t * pace(s);
    [
        0.04 * s * (1.0 - (1.3 * u).cos()) + 0.002 * (5.0 * u).sin(),
        0.01 * (2.1 * u * s).sin(),
        -0.003 * s * (1.0 - (-3.0 * u).exp()) + 0.0005 * (7.0 * u).sin(),
    ]
}

/// The time derivative of [`position`].
pub fn velocity(t: f64, s: f64) -> [f64; 3] {
    let du = pace(s);
    let u = t * du;
    [
        du * (0.04 * s * 1.3 * (1.3 * u).sin() + 0.002 * 5.0 * (5.0 * u).cos()),
        du * 0.01 * 2.1 * s * (2.1 * u * s).cos(),
        du * (-0.003 * s * 3.0 * (-3.0 * u).exp() + 0.0005 * 7.0 * (7.0 * u).cos()),
    ]
}

/// The force at time t: a nonlinear function of the state (a viscous drag growing with
/// depth, a spring along the surface).
pub fn force(t: f64, s: f64) -> [f64; 3] {
    let x = position(t, s);
    let v = velocity(t, s);
    let depth = -x[2];
    [
        -(200.0 + 4e4 * depth) * v[0],
        -300.0 * x[1] - 50.0 * v[1],
        8.0 + 3000.0 * depth + 400.0 * v[2],
    ]
}

/// A jitter in [−amplitude, amplitude] ns for message k (a fixed hash, no random crate).
pub fn jitter(k: u64, amplitude: i64) -> i64 {
    let h = k.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17);
    (h % (2 * amplitude as u64 + 1)) as i64 - amplitude
}

/// The stamps of a topic at `hz` over `seconds` from `start_ns`, jittered by up to
/// `jitter_ns` (with a different phase per `salt`).
pub fn stamps(start_ns: i64, hz: f64, seconds: f64, jitter_ns: i64, salt: u64) -> Vec<i64> {
    let n = (seconds * hz).floor() as i64 + 1;
    let step = 1e9 / hz;
    (0..n)
        .map(|k| {
            start_ns + (k as f64 * step).round() as i64 + jitter(k as u64 * 31 + salt, jitter_ns)
        })
        .collect()
}

/// A demonstration bag: wrench at `wrench_hz`, pose at `pose_hz`, twist at `pose_hz`
/// (when `with_twist`), all jittered by up to `jitter_ns`, over `seconds`, signals of
/// scale `s`. Stamps start at a realistic epoch time; log times are the stamps plus a
/// transport delay.
pub fn demo_topics(
    s: f64,
    seconds: f64,
    wrench_hz: f64,
    pose_hz: f64,
    jitter_ns: i64,
    with_twist: bool,
) -> Vec<Topic> {
    let epoch = EPOCH_NS;
    let secs = |ns: i64| (ns - epoch) as f64 * 1e-9;
    let log = |ns: i64| (ns + 300_000) as u64;
    let mut topics = vec![
        Topic {
            name: "/ft_sensor/wrench".into(),
            type_name: WRENCH.into(),
            messages: stamps(epoch, wrench_hz, seconds, jitter_ns, 1)
                .into_iter()
                .map(|ns| (log(ns), wrench(ns, force(secs(ns), s))))
                .collect(),
        },
        Topic {
            name: "/tool/pose".into(),
            type_name: POSE.into(),
            messages: stamps(epoch + 1_000_000, pose_hz, seconds, jitter_ns, 2)
                .into_iter()
                .map(|ns| (log(ns), pose(ns, position(secs(ns), s))))
                .collect(),
        },
    ];
    if with_twist {
        topics.push(Topic {
            name: "/tool/twist".into(),
            type_name: TWIST.into(),
            messages: stamps(epoch + 2_000_000, pose_hz, seconds, jitter_ns, 3)
                .into_iter()
                .map(|ns| (log(ns), twist(ns, velocity(secs(ns), s))))
                .collect(),
        });
    }
    topics
}

/// The first header stamp of [`demo_topics`] (ns).
pub const EPOCH_NS: i64 = 1_750_000_000_000_000_000;

/// Writes `bytes` to `path`.
pub fn write_file(path: &std::path::Path, bytes: &[u8]) {
    std::fs::File::create(path).unwrap().write_all(bytes).unwrap();
}

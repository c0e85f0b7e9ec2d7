//! Demonstrations from ROS 2 bags in the MCAP format.
//!
//! A bag holds a `geometry_msgs/msg/WrenchStamped` topic (the force–torque sensor), a
//! `geometry_msgs/msg/PoseStamped` topic (the tool's position) and perhaps a
//! `geometry_msgs/msg/TwistStamped` topic (its velocity), each at its own rate with its
//! own jittered header stamps. [`import_bag`] reads them (zstd, lz4 or uncompressed
//! chunks; the messages decoded from CDR by `cdr-encoding`), takes the header stamps as
//! the time base, interpolates every topic linearly onto one uniform grid over the time
//! they all cover, and returns a [`Demonstration`] with axes `x, y, z` (or the names
//! given): positions from the pose, forces from the wrench, velocities from the twist
//! when given (its derivative gives the accelerations), otherwise Savitzky–Golay
//! derivatives of the positions. Orientation and torque are not read; every vector is
//! taken in the frame its message names (no transform is applied; frames that differ
//! are reported).
//!
//! The messages are decoded in `cdr.rs` (whose documentation gives their byte layout);
//! the MCAP container is read in `container.rs`.

mod cdr;
mod container;

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::resampling::{DEFAULT_MAX_GAP_STEPS, GAP_WARNING_STEPS, MAX_RESAMPLED_SAMPLES};
use crate::savgol::SavitzkyGolay;
use crate::trajectory::{Demonstration, Trajectory};

pub use cdr::{MessageKind, StampedVector, decode_stamped};
use container::{bag_err, for_each_message, read_bytes};

/// What to read from a bag and how.
#[derive(Debug, Clone, PartialEq)]
pub struct BagOptions {
    /// The `geometry_msgs/msg/WrenchStamped` topic.
    pub wrench_topic: String,
    /// The `geometry_msgs/msg/PoseStamped` topic.
    pub pose_topic: String,
    /// The `geometry_msgs/msg/TwistStamped` topic, if any.
    pub twist_topic: Option<String>,
    /// The rate of the demonstration's grid (Hz).
    pub rate: f64,
    /// The names of the three axes (x, y, z of the messages).
    pub axes: [String; 3],
    /// The longest gap between messages of a topic that is bridged, in that topic's
    /// median steps ([`DEFAULT_MAX_GAP_STEPS`] by default).
    pub max_gap_steps: f64,
    /// The filter for the derivatives.
    pub savgol: SavitzkyGolay,
}

impl BagOptions {
    /// Options for these topics at `rate` Hz: no twist, axes `x, y, z`, default limits.
    pub fn new(wrench_topic: &str, pose_topic: &str, rate: f64) -> Self {
        Self {
            wrench_topic: wrench_topic.into(),
            pose_topic: pose_topic.into(),
            twist_topic: None,
            rate,
            axes: ["x".into(), "y".into(), "z".into()],
            max_gap_steps: DEFAULT_MAX_GAP_STEPS,
            savgol: SavitzkyGolay::default(),
        }
    }
}

/// What was read from one topic.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicReport {
    /// The topic.
    pub topic: String,
    /// Its message type.
    pub kind: MessageKind,
    /// The frame of its first message.
    pub frame_id: String,
    /// Messages read.
    pub messages: usize,
    /// First and last header stamps, seconds after the first stamp of the topics read.
    pub span: (f64, f64),
    /// Median step between stamps (s).
    pub median_step: f64,
    /// Largest step between consecutive stamps inside the common span (s).
    pub largest_gap: f64,
    /// Seconds after the first stamp of the topics read at which that gap starts.
    pub gap_start: f64,
}

impl TopicReport {
    /// Whether the largest gap is at least [`GAP_WARNING_STEPS`] median steps.
    pub fn gap_is_suspicious(&self) -> bool {
        self.largest_gap >= GAP_WARNING_STEPS * self.median_step
    }
}

/// A demonstration read from a bag, with what was read.
#[derive(Debug, Clone, PartialEq)]
pub struct BagImport {
    /// The demonstration; its time 0 is the start of the common span.
    pub demonstration: Demonstration,
    /// The header stamp of its time 0 (ns).
    pub start_stamp_ns: i64,
    /// Seconds from the first stamp of the topics read to the demonstration's time 0.
    pub start_offset: f64,
    /// Wrench, pose and, when read, twist, in this order.
    pub topics: Vec<TopicReport>,
}

/// One topic of a bag as `list_bag_topics` sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicInfo {
    /// The topic.
    pub topic: String,
    /// Its schema name (the message type), empty when it has none.
    pub message_type: String,
    /// Its message encoding (`cdr` for ROS 2).
    pub encoding: String,
    /// Messages on it.
    pub messages: u64,
    /// Messages per second of log time, when there are at least two at distinct times.
    pub rate: Option<f64>,
}

/// The topics of a bag with their types, message counts and rates (from log times), in
/// topic order; a topic with channels of two types or encodings is one row for each.
pub fn list_bag_topics(path: &Path) -> Result<Vec<TopicInfo>> {
    list_bag_topics_bytes(&read_bytes(path)?, path)
}

/// [`list_bag_topics`] of a bag already in memory; `source` names it in errors.
pub fn list_bag_topics_bytes(bytes: &[u8], source: &Path) -> Result<Vec<TopicInfo>> {
    let path = source;
    // (topic, type, encoding) -> (count, first, last): two channels of one topic with
    // different types are two rows.
    let mut seen: BTreeMap<(String, String, String), (u64, u64, u64)> = BTreeMap::new();
    for_each_message(path, bytes, |topic, ty, enc, log, _| {
        let e = seen.entry((topic.into(), ty.into(), enc.into())).or_insert((0, log, log));
        e.0 += 1;
        e.1 = e.1.min(log);
        e.2 = e.2.max(log);
        Ok(())
    })?;
    if let Ok(Some(summary)) = mcap::Summary::read(bytes) {
        for c in summary.channels.values() {
            let ty = c.schema.as_ref().map_or(String::new(), |s| s.name.clone());
            seen.entry((c.topic.clone(), ty, c.message_encoding.clone())).or_insert((0, 0, 0));
        }
    }
    Ok(seen
        .into_iter()
        .map(|((topic, message_type, encoding), (messages, first, last))| TopicInfo {
            topic,
            message_type,
            encoding,
            messages,
            rate: (messages >= 2 && last > first)
                .then(|| (messages - 1) as f64 / ((last - first) as f64 / 1e9)),
        })
        .collect())
}

struct Series {
    topic: String,
    kind: MessageKind,
    frame_id: String,
    stamps: Vec<i64>,
    values: Vec<[f64; 3]>,
}

/// Reads a demonstration from a ROS 2 bag (see the module documentation). Errors name
/// the file and, where it applies, the topic and the time (seconds after the first
/// header stamp of the topics read): a topic that is missing or of another type,
/// messages that do not decode, stamps that repeat or go back, gaps longer than the
/// limit, topics that do not overlap, a truncated file.
pub fn import_bag(path: &Path, opts: &BagOptions) -> Result<BagImport> {
    // Bad options are refused before the file is read.
    check_bag_options(opts)?;
    import_bag_bytes(&read_bytes(path)?, path, opts)
}

fn check_bag_options(opts: &BagOptions) -> Result<()> {
    crate::resampling::check_rate_and_gap(opts.rate, opts.max_gap_steps)
}

/// [`import_bag`] of a bag already in memory (received over a network, say); `source`
/// names it in errors.
pub fn import_bag_bytes(bytes: &[u8], source: &Path, opts: &BagOptions) -> Result<BagImport> {
    check_bag_options(opts)?;
    let path = source;
    let mut wanted: Vec<(String, MessageKind)> = vec![
        (opts.wrench_topic.clone(), MessageKind::WrenchStamped),
        (opts.pose_topic.clone(), MessageKind::PoseStamped),
    ];
    if let Some(t) = &opts.twist_topic {
        wanted.push((t.clone(), MessageKind::TwistStamped));
    }
    for (k, (t, _)) in wanted.iter().enumerate() {
        if wanted[..k].iter().any(|(o, _)| o == t) {
            return Err(bag_err(path, Some(t), None, "given for two roles".into()));
        }
    }
    let mut series: Vec<Series> = wanted
        .iter()
        .map(|(t, k)| Series {
            topic: t.clone(),
            kind: *k,
            frame_id: String::new(),
            stamps: Vec::new(),
            values: Vec::new(),
        })
        .collect();
    let mut others: BTreeMap<String, String> = BTreeMap::new();
    for_each_message(path, bytes, |topic, ty, enc, _, data| {
        let Some(s) = series.iter_mut().find(|s| s.topic == topic) else {
            others.entry(topic.to_string()).or_insert_with(|| ty.to_string());
            return Ok(());
        };
        let err = |m: String| bag_err(path, Some(topic), None, m);
        if ty != s.kind.type_name() {
            return Err(err(format!(
                "its messages are `{}`, expected `{}`",
                if ty.is_empty() { "(no schema)" } else { ty },
                s.kind.type_name()
            )));
        }
        if enc != "cdr" {
            return Err(err(format!("message encoding `{enc}`, expected `cdr` (ROS 2)")));
        }
        let m = decode_stamped(s.kind, data)
            .map_err(|e| err(format!("message {} does not decode: {e}", s.stamps.len() + 1)))?;
        if let Some(c) = m.value.iter().find(|v| !v.is_finite()) {
            return Err(err(format!(
                "message {} holds the non-finite value {c}",
                s.stamps.len() + 1
            )));
        }
        if s.stamps.is_empty() {
            s.frame_id = m.frame_id;
        }
        s.stamps.push(m.stamp_ns);
        s.values.push(m.value);
        Ok(())
    })?;
    let present = |missing: &str| {
        let mut list: Vec<String> = series
            .iter()
            .filter(|s| s.topic != missing && !s.stamps.is_empty())
            .map(|s| format!("{} ({})", s.topic, s.kind.type_name()))
            .collect();
        list.extend(others.iter().map(|(t, ty)| format!("{t} ({ty})")));
        if list.is_empty() { "none".to_string() } else { list.join(", ") }
    };
    for s in &series {
        if s.stamps.len() < 2 {
            return Err(bag_err(
                path,
                Some(&s.topic),
                None,
                format!(
                    "{} messages, at least 2 needed (topics in the bag: {}; `forcegen import \
                     --list` lists them)",
                    s.stamps.len(),
                    present(&s.topic)
                ),
            ));
        }
    }
    let base = series.iter().map(|s| s.stamps[0]).min().unwrap_or(0);
    let secs = |ns: i64| (ns - base) as f64 / 1e9;
    for s in &series {
        for k in 1..s.stamps.len() {
            if s.stamps[k] <= s.stamps[k - 1] {
                let what =
                    if s.stamps[k] == s.stamps[k - 1] { "repeats" } else { "goes back from" };
                return Err(bag_err(
                    path,
                    Some(&s.topic),
                    Some(secs(s.stamps[k])),
                    format!(
                        "the header stamp of message {} {what} the previous one ({} s): stamps \
                         must strictly increase",
                        k + 1,
                        secs(s.stamps[k - 1])
                    ),
                ));
            }
        }
    }
    let start = series.iter().map(|s| s.stamps[0]).max().unwrap_or(0);
    let end = series.iter().map(|s| s.stamps[s.stamps.len() - 1]).min().unwrap_or(0);
    if end <= start {
        let spans: Vec<String> = series
            .iter()
            .map(|s| {
                format!(
                    "{} {}–{} s",
                    s.topic,
                    secs(s.stamps[0]),
                    secs(s.stamps[s.stamps.len() - 1])
                )
            })
            .collect();
        return Err(bag_err(
            path,
            None,
            None,
            format!("the topics do not overlap in time ({})", spans.join(", ")),
        ));
    }
    let span = (end - start) as f64 / 1e9;
    if span * opts.rate >= MAX_RESAMPLED_SAMPLES as f64 {
        return Err(Error::InvalidParameter {
            name: "rate",
            value: opts.rate.to_string(),
            reason: "gives more than 20 000 000 samples over the bag".into(),
        });
    }
    let count = (span * opts.rate + 1e-9).floor() as usize + 1;
    let grid: Vec<f64> = (0..count).map(|k| k as f64 / opts.rate).collect();
    let mut reports = Vec::new();
    let mut channels: Vec<Vec<Vec<f64>>> = Vec::new();
    for s in &series {
        let mut steps: Vec<i64> = s.stamps.windows(2).map(|w| w[1] - w[0]).collect();
        let mid = steps.len() / 2;
        let median = *steps.select_nth_unstable(mid).1;
        // The largest gap among the steps that reach into the common span.
        let (mut gap, mut gap_at) = (0i64, s.stamps[0]);
        for w in s.stamps.windows(2) {
            if w[1] > start && w[0] < end && w[1] - w[0] > gap {
                gap = w[1] - w[0];
                gap_at = w[0];
            }
        }
        let median_s = median as f64 / 1e9;
        let gap_s = gap as f64 / 1e9;
        if gap as f64 > opts.max_gap_steps * median as f64 {
            return Err(bag_err(
                path,
                Some(&s.topic),
                Some(secs(gap_at)),
                format!(
                    "no message for {gap_s} s ({:.1} median steps of {median_s} s, above the \
                     limit of {} steps): interpolation would invent what happened in between; \
                     raise the limit (`--max-gap STEPS`, `BagOptions::max_gap_steps`) to \
                     bridge it",
                    gap as f64 / median as f64,
                    opts.max_gap_steps
                ),
            ));
        }
        reports.push(TopicReport {
            topic: s.topic.clone(),
            kind: s.kind,
            frame_id: s.frame_id.clone(),
            messages: s.stamps.len(),
            span: (secs(s.stamps[0]), secs(s.stamps[s.stamps.len() - 1])),
            median_step: median_s,
            largest_gap: gap_s,
            gap_start: secs(gap_at),
        });
        // Times relative to the grid's start, exact in integer nanoseconds first.
        let times: Vec<f64> = s.stamps.iter().map(|&ns| (ns - start) as f64 / 1e9).collect();
        let mut out: Vec<Vec<f64>> = (0..3).map(|_| Vec::with_capacity(count)).collect();
        let mut seg = 0;
        for &tq in &grid {
            while seg + 2 < times.len() && times[seg + 1] < tq {
                seg += 1;
            }
            let u = ((tq - times[seg]) / (times[seg + 1] - times[seg])).clamp(0.0, 1.0);
            for (c, o) in out.iter_mut().enumerate() {
                let (a, b) = (s.values[seg][c], s.values[seg + 1][c]);
                o.push(a + u * (b - a));
            }
        }
        channels.push(out);
    }
    let axes = opts.axes.to_vec();
    let dt = 1.0 / opts.rate;
    let x = channels[1].clone();
    let traj = match channels.get(2) {
        Some(v) => {
            let a = v.iter().map(|vi| opts.savgol.derivative(vi, dt, 1)).collect::<Result<_>>();
            Trajectory::new(axes, grid, x, v.clone(), a.map_err(|e| in_bag(path, e))?)
        }
        None => Trajectory::from_positions(axes, grid, x, &opts.savgol),
    }
    .map_err(|e| in_bag(path, e))?;
    let demonstration =
        Demonstration::new(traj, channels[0].clone()).map_err(|e| in_bag(path, e))?;
    Ok(BagImport {
        demonstration,
        start_stamp_ns: start,
        start_offset: secs(start),
        topics: reports,
    })
}

fn in_bag(path: &Path, e: Error) -> Error {
    match e {
        Error::Bag { .. } | Error::Io { .. } => e,
        other => bag_err(path, None, None, other.to_string()),
    }
}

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
//! # The byte layout of a message
//!
//! A ROS 2 message in a bag is the rmw serialization: a 4-byte encapsulation header
//! (`00 01 00 00` for little-endian CDR, `00 00 00 00` for big-endian; OMG DDS-RTPS
//! 2.3, §10.5, "CDR_LE"/"CDR_BE"), then the fields in order, OMG CDR (CORBA 3.4 Part 2,
//! §9.3): every primitive aligned to its own size counted from the first byte after the
//! header, a string as a `uint32` length that counts its terminating NUL, then its
//! bytes and the NUL. A `std_msgs/msg/Header` is `int32 sec, uint32 nanosec, string
//! frame_id`; the vectors after it are `float64` triples (a pose's position and a
//! quaternion of four, a wrench's force and torque, a twist's linear and angular
//! velocity), aligned to 8.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::resampling::{DEFAULT_MAX_GAP_STEPS, GAP_WARNING_STEPS, MAX_RESAMPLED_SAMPLES};
use crate::savgol::SavitzkyGolay;
use crate::trajectory::{Demonstration, Trajectory};

/// The message types forcegen reads, by their ROS 2 names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    /// `geometry_msgs/msg/WrenchStamped`: its force is read.
    WrenchStamped,
    /// `geometry_msgs/msg/PoseStamped`: its position is read.
    PoseStamped,
    /// `geometry_msgs/msg/TwistStamped`: its linear velocity is read.
    TwistStamped,
}

impl MessageKind {
    /// The ROS 2 type name (`geometry_msgs/msg/WrenchStamped`, …).
    pub fn type_name(self) -> &'static str {
        match self {
            Self::WrenchStamped => "geometry_msgs/msg/WrenchStamped",
            Self::PoseStamped => "geometry_msgs/msg/PoseStamped",
            Self::TwistStamped => "geometry_msgs/msg/TwistStamped",
        }
    }
}

#[derive(Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}
#[derive(Deserialize)]
struct Header {
    stamp: Time,
    frame_id: String,
}
#[derive(Deserialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}
#[derive(Deserialize)]
struct Quaternion {
    _x: f64,
    _y: f64,
    _z: f64,
    _w: f64,
}
#[derive(Deserialize)]
struct Pair {
    first: Vector3,
    _second: Vector3,
}
#[derive(Deserialize)]
struct Pose {
    position: Vector3,
    _orientation: Quaternion,
}
#[derive(Deserialize)]
struct StampedPair {
    header: Header,
    body: Pair,
}
#[derive(Deserialize)]
struct PoseStamped {
    header: Header,
    pose: Pose,
}

/// One decoded message: its header stamp, frame and the vector forcegen reads.
#[derive(Debug, Clone, PartialEq)]
pub struct StampedVector {
    /// Header stamp, nanoseconds since the epoch of the recording's clock.
    pub stamp_ns: i64,
    /// The header's frame.
    pub frame_id: String,
    /// Force (wrench), position (pose) or linear velocity (twist): x, y, z.
    pub value: [f64; 3],
}

/// Decodes one CDR-serialized message of `kind` (the layout in the module's
/// documentation). Errors say what is wrong with the bytes.
pub fn decode_stamped(
    kind: MessageKind,
    data: &[u8],
) -> std::result::Result<StampedVector, String> {
    if data.len() < 4 {
        return Err(format!("{} bytes, shorter than the 4-byte CDR header", data.len()));
    }
    let payload = &data[4..];
    let little = match (data[0], data[1]) {
        (0, 1) => true,
        (0, 0) => false,
        (a, b) => {
            return Err(format!(
                "encapsulation {a:02x} {b:02x} is not plain CDR (00 00 or 00 01): another \
                 serialization than ROS 2's default"
            ));
        }
    };
    fn de<'a, T: Deserialize<'a>>(p: &'a [u8], little: bool) -> std::result::Result<T, String> {
        let r = if little {
            cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(p)
        } else {
            cdr_encoding::from_bytes::<T, byteorder::BigEndian>(p)
        };
        r.map(|(v, _)| v).map_err(|e| format!("CDR: {e}"))
    }
    let (header, v) = match kind {
        MessageKind::WrenchStamped | MessageKind::TwistStamped => {
            let m: StampedPair = de(payload, little)?;
            (m.header, m.body.first)
        }
        MessageKind::PoseStamped => {
            let m: PoseStamped = de(payload, little)?;
            (m.header, m.pose.position)
        }
    };
    if header.stamp.nanosec >= 1_000_000_000 {
        return Err(format!("header stamp nanosec = {} is not below 10⁹", header.stamp.nanosec));
    }
    Ok(StampedVector {
        stamp_ns: i64::from(header.stamp.sec) * 1_000_000_000 + i64::from(header.stamp.nanosec),
        frame_id: header.frame_id,
        value: [v.x, v.y, v.z],
    })
}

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

fn bag_err(file: &Path, topic: Option<&str>, time: Option<f64>, message: String) -> Error {
    Error::Bag { file: file.to_path_buf(), topic: topic.map(str::to_string), time, message }
}

/// The bag's bytes: at most [`crate::MAX_BAG_BYTES`]; a file that does not start with
/// the MCAP magic is not read past its first bytes (the reader then says so).
fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    crate::limits::read_limited(
        path,
        crate::limits::MAX_BAG_BYTES,
        "an MCAP bag",
        crate::limits::Expect::Magic(mcap::MAGIC),
    )
}

/// The most uncompressed bytes a compressed chunk may declare per compressed byte. Data
/// that compresses better than this is a compression bomb (zeros, or a repeated
/// pattern), not a recording: 64 MiB of messages need at least 64 KiB of chunk.
pub const MAX_CHUNK_RATIO: u64 = 1000;

fn mcap_err(path: &Path, bytes: &[u8], read: u64, e: &mcap::McapError) -> Error {
    let hint = if !bytes.starts_with(mcap::MAGIC) {
        " (not an MCAP file: it does not start with the MCAP magic)"
    } else if !bytes.ends_with(mcap::MAGIC) {
        " (the file is truncated: it does not end with the MCAP magic; a recording cut \
         short by a crash or a full disk ends like this)"
    } else {
        ""
    };
    bag_err(path, None, None, format!("after {read} messages: {e}{hint}"))
}

/// The longest record (a message, a chunk's compressed data) read from a bag of `len`
/// bytes: 16 times the file, at least 64 MiB, at most 4 GiB (a ROS 2 message is sized
/// by 32-bit lengths). A longer one is a corrupt length field, not data.
const fn record_length_limit(len: usize) -> usize {
    const MIN: usize = 64 << 20;
    const MAX: usize = 4 << 30;
    let l = len.saturating_mul(16);
    if l < MIN {
        MIN
    } else if l > MAX {
        MAX
    } else {
        l
    }
}

/// Checks what the `mcap` reader (0.26) trusts without checking: that every record
/// inside an uncompressed chunk ends inside that chunk (it subtracts each inner record's
/// length from what remains of the chunk, which overflows, a panic in builds with
/// overflow checks, on a corrupt length), and that an attachment record holds its own
/// fields (it slices the CRC off the end, a panic when the record is too short). Other
/// top-level record lengths are its to check. Returns a description of the first
/// offending record, with its byte offset.
fn check_record_bounds(bytes: &[u8]) -> std::result::Result<(), String> {
    let limit = record_length_limit(bytes.len()) as u64;
    const CHUNK: u8 = 0x06;
    const ATTACHMENT: u8 = 0x09;
    fn u32_at(b: &[u8], at: usize) -> Option<u32> {
        Some(u32::from_le_bytes(b.get(at..at.checked_add(4)?)?.try_into().ok()?))
    }
    fn u64_at(b: &[u8], at: usize) -> Option<u64> {
        Some(u64::from_le_bytes(b.get(at..at.checked_add(8)?)?.try_into().ok()?))
    }
    let magic = mcap::MAGIC.len();
    let mut at = magic;
    // Top-level records: opcode, u64 length, body. A record that does not fit is left to
    // the reader, which reports it.
    while let (Some(&op), Some(len)) = (bytes.get(at), u64_at(bytes, at + 1)) {
        let body_start = at + 9;
        let body_end = usize::try_from(len).ok().and_then(|l| body_start.checked_add(l));
        // The part of the record that is in the file: the reader streams a chunk's
        // records before it has the whole chunk, so a chunk cut short is checked as far as
        // it goes.
        let body =
            &bytes[body_start.min(bytes.len())..body_end.unwrap_or(usize::MAX).min(bytes.len())];
        let complete = body_end.is_some_and(|end| end <= bytes.len());
        if op == ATTACHMENT && complete {
            // log time, create time (u64 each), name and media type (u32 length + bytes
            // each), data length (u64), data, CRC (u32): the reader slices the CRC off the
            // end without checking that the fields before it are there.
            let name_len = u32_at(body, 16).map_or(usize::MAX, |n| n as usize);
            let media_at = 20usize.saturating_add(name_len);
            let media_len = u32_at(body, media_at).map_or(usize::MAX, |n| n as usize);
            let fields = media_at.saturating_add(4).saturating_add(media_len).saturating_add(8);
            if body.len() < fields.saturating_add(4) {
                return Err(format!(
                    "the attachment record at byte {at} is shorter than its own fields"
                ));
            }
        }
        if op == CHUNK {
            // start time, end time, uncompressed size (u64 each), uncompressed CRC (u32),
            // compression (u32 length + bytes), records length (u64), records.
            let Some(name_len) = u32_at(body, 28) else { return Ok(()) };
            let name_end = 32usize.saturating_add(name_len as usize);
            let Some(records_len) = u64_at(body, name_end) else { return Ok(()) };
            // The chunk is decompressed whole: what it declares is bounded by the record
            // limit and, when compressed, by MAX_CHUNK_RATIO times its compressed size.
            if let Some(uncompressed) = u64_at(body, 16) {
                let compression = body
                    .get(32..name_end)
                    .map_or_else(String::new, |n| String::from_utf8_lossy(n).into_owned());
                let of = |what: String| {
                    format!(
                        "the chunk at byte {at} ({}) declares {uncompressed} uncompressed bytes \
                         from {records_len} bytes of records: {what}",
                        if name_len == 0 {
                            "uncompressed".to_string()
                        } else {
                            compression.clone()
                        }
                    )
                };
                if uncompressed > limit {
                    return Err(of(format!(
                        "more than the limit of {limit} bytes per record for a file of {} bytes",
                        bytes.len()
                    )));
                }
                if name_len > 0 && uncompressed > records_len.saturating_mul(MAX_CHUNK_RATIO) {
                    return Err(of(format!(
                        "a ratio above the limit of {MAX_CHUNK_RATIO} to 1 (a compression bomb \
                         or a corrupt size)"
                    )));
                }
            }
            let records_start = name_end.saturating_add(8);
            let records = body.get(records_start..).unwrap_or(&[]);
            // Every inner record (opcode, u64 length, body) must end within the chunk's
            // declared records length; one cut short by the end of the file is the
            // reader's to report.
            let mut inner: u64 = 0;
            while name_len == 0 && inner < records_len {
                let Some(l) = usize::try_from(inner).ok().and_then(|i| u64_at(records, i + 1))
                else {
                    break;
                };
                match inner.checked_add(9).and_then(|e| e.checked_add(l)) {
                    Some(end) if end <= records_len => inner = end,
                    _ => {
                        return Err(format!(
                            "the record at byte {} of the chunk at byte {at} runs past the \
                             end of its chunk",
                            records_start as u64 + inner
                        ));
                    }
                }
            }
        }
        match body_end {
            Some(end) if complete => at = end,
            _ => return Ok(()),
        }
    }
    Ok(())
}

/// Checks that every string the `mcap` reader (0.26) will parse fits in its record: the
/// reader reserves a string's declared length (a u32, up to 4 GiB) before it reads the
/// bytes, so one corrupt length field would ask for gigabytes, which a small robot
/// computer refuses with an abort. Walks the records as the reader yields them, those
/// inside compressed chunks included (same options, so the same limits), and checks each
/// string field of the records that have them. An error of the reader itself ends the
/// walk: the reading pass reports it. Returns a description of the first offending
/// record: its number in read order, its kind and the lengths.
fn check_string_lengths(
    bytes: &[u8],
    options: mcap::sans_io::LinearReaderOptions,
) -> std::result::Result<(), String> {
    use mcap::sans_io::LinearReadEvent;
    let mut reader = mcap::sans_io::LinearReader::new_with_options(options);
    let mut at = 0;
    let mut record = 0u64;
    while let Some(event) = reader.next_event() {
        match event {
            Err(_) => return Ok(()),
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let take = need.min(bytes.len() - at);
                reader.insert(take).copy_from_slice(&bytes[at..at + take]);
                reader.notify_read(take);
                at += take;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                record += 1;
                record_strings_fit(opcode, data).map_err(|(kind, len, left)| {
                    format!(
                        "record {record} (a {kind} record) declares a string of {len} bytes \
                         where {left} bytes of the record remain: a corrupt length field"
                    )
                })?;
            }
        }
    }
    Ok(())
}

/// One field of a record's fixed layout, as far as its strings.
#[derive(Clone, Copy)]
enum Field {
    /// A fixed-size field of this many bytes.
    Fixed(usize),
    /// A u32 length and that many bytes, read into a reserved buffer.
    Str,
    /// A u32 byte length and string key–value pairs within it.
    StrMap,
    /// A u32 byte length and fixed-size entries within it (no strings).
    FixedMap,
}

/// Whether the strings of one record (opcode `op`, body `body`) fit in it; else the
/// record's kind, the declared length and the bytes left. A field that is cut short
/// ends the check: the reader reports it without reserving anything.
fn record_strings_fit(op: u8, body: &[u8]) -> std::result::Result<(), (&'static str, u32, usize)> {
    use Field::{Fixed, FixedMap, Str, StrMap};
    let (kind, layout): (&str, &[Field]) = match op {
        0x01 => ("header", &[Str, Str]),
        0x03 => ("schema", &[Fixed(2), Str, Str]),
        0x04 => ("channel", &[Fixed(4), Str, Str, StrMap]),
        0x06 => ("chunk", &[Fixed(28), Str]),
        0x08 => ("chunk index", &[Fixed(32), FixedMap, Fixed(8), Str]),
        0x09 => ("attachment", &[Fixed(16), Str, Str]),
        0x0A => ("attachment index", &[Fixed(40), Str, Str]),
        0x0C => ("metadata", &[Str, StrMap]),
        0x0D => ("metadata index", &[Fixed(16), Str]),
        _ => return Ok(()),
    };
    let u32_at = |at: usize| -> Option<u32> {
        Some(u32::from_le_bytes(body.get(at..at.checked_add(4)?)?.try_into().ok()?))
    };
    // The position after the string at `at`, or why it does not fit.
    let string = |at: usize| -> std::result::Result<Option<usize>, (&'static str, u32, usize)> {
        let Some(len) = u32_at(at) else { return Ok(None) };
        let left = body.len() - (at + 4);
        if len as usize > left {
            return Err((kind, len, left));
        }
        Ok(Some(at + 4 + len as usize))
    };
    let mut at = 0;
    for field in layout {
        match *field {
            Fixed(n) => at += n,
            Str => match string(at)? {
                Some(next) => at = next,
                None => return Ok(()),
            },
            FixedMap => {
                let Some(map_len) = u32_at(at) else { return Ok(()) };
                at = (at + 4).saturating_add(map_len as usize);
            }
            StrMap => {
                let Some(map_len) = u32_at(at) else { return Ok(()) };
                let start = at + 4;
                let end = start.saturating_add(map_len as usize);
                at = start;
                while at < end {
                    let Some(after_key) = string(at)? else { return Ok(()) };
                    let Some(after_value) = string(after_key)? else { return Ok(()) };
                    at = after_value;
                }
            }
        }
        if at > body.len() {
            return Ok(());
        }
    }
    Ok(())
}

/// Every message of the bag `bytes` (read from `path`, which errors name), in file
/// order, passed to `each(topic, type, encoding, log_time, data)`.
fn for_each_message(
    path: &Path,
    bytes: &[u8],
    mut each: impl FnMut(&str, &str, &str, u64, &[u8]) -> Result<()>,
) -> Result<()> {
    check_record_bounds(bytes).map_err(|m| bag_err(path, None, None, m))?;
    // A length field read from a corrupt file must not size an allocation (the reader's
    // own message stream has no bound): records longer than the limit are errors.
    let options = mcap::sans_io::LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_record_length_limit(record_length_limit(bytes.len()));
    check_string_lengths(bytes, options.clone()).map_err(|m| bag_err(path, None, None, m))?;
    let messages = mcap::io::MessageReader::new_with_options(bytes, options);
    for (read, m) in (0u64..).zip(messages) {
        let m = m.map_err(|e| mcap_err(path, bytes, read, &e))?;
        let ty = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        each(&m.channel.topic, ty, &m.channel.message_encoding, m.log_time, &m.data)?;
    }
    Ok(())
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
    if !(opts.rate.is_finite() && opts.rate > 0.0) {
        return Err(Error::InvalidParameter {
            name: "rate",
            value: opts.rate.to_string(),
            reason: "must be a positive number of Hz".into(),
        });
    }
    if opts.max_gap_steps.is_nan() || opts.max_gap_steps < 1.0 {
        return Err(Error::InvalidParameter {
            name: "max_gap_steps",
            value: opts.max_gap_steps.to_string(),
            reason: "must be at least 1 (median steps)".into(),
        });
    }
    Ok(())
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
